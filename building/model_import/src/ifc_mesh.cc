// SPDX-License-Identifier: BSD-3-Clause
#include "ifc_mesh.h"

#include <algorithm>
#include <array>
#include <clocale>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unordered_set>

#include <Eigen/Geometry>
#include <carve/triangulator.hpp>
#include <ifcpp/IFC4/include/IfcBuildingStorey.h>
#include <ifcpp/IFC4/include/IfcFeatureElementSubtraction.h>
#include <ifcpp/IFC4/include/IfcLabel.h>
#include <ifcpp/IFC4/include/IfcLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcProduct.h>
#include <ifcpp/IFC4/include/IfcProductRepresentation.h>
#include <ifcpp/IFC4/include/IfcRepresentation.h>
#include <ifcpp/IFC4/include/IfcRepresentationItem.h>
#include <ifcpp/geometry/Carve/GeometryConverter.h>
#include <ifcpp/model/BuildingModel.h>
#include <ifcpp/reader/ReaderSTEP.h>
#include <locale.h>

namespace mbfuse {
namespace {

// IFC++ switches the process to this locale while it parses numbers, and parses nothing (with
// no error) where the C library cannot make it.
constexpr const char* kIfcLocale = "en_US.UTF-8";

std::string Utf8(const std::wstring& text) {
  std::string out;
  for (const wchar_t wc : text) {
    const auto c = static_cast<uint32_t>(wc);
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (c < 0x800) {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      out += static_cast<char>(0xE0 | (c >> 12));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (c >> 18));
      out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return out;
}

/// IFC++ reports through a C callback; this keeps its errors (and counts them) instead of the
/// std::wcout it writes to when no callback is set.
struct IfcMessages {
  int errors = 0;
  std::string first_error;

  static void Receive(void* self, shared_ptr<StatusCallback::Message> message) {
    auto* messages = static_cast<IfcMessages*>(self);
    if (message->m_message_type != StatusCallback::MESSAGE_TYPE_ERROR)
      return;
    if (messages->errors++ == 0)
      messages->first_error = Utf8(message->m_message_text);
  }
};

/// Restores the process's locale that IFC++'s reader replaces (and leaves replaced).
class LocaleRestorer {
 public:
  LocaleRestorer() : saved_(std::setlocale(LC_ALL, nullptr)) {}
  ~LocaleRestorer() { std::setlocale(LC_ALL, saved_.c_str()); }
  LocaleRestorer(const LocaleRestorer&) = delete;
  LocaleRestorer& operator=(const LocaleRestorer&) = delete;

 private:
  std::string saved_;
};

bool IsBodyRepresentation(const std::wstring& identifier) {
  // "Axis", "FootPrint", "Box", "Clearance" and the like are not the element's surfaces.
  return identifier.empty() || identifier == L"Body" || identifier == L"Body-FallBack" ||
         identifier == L"Facetation";
}

Eigen::Vector3d ToEigen(const carve::geom::vector<3>& v) { return {v.x, v.y, v.z}; }

/// A face's corners in M, in carve's order.
std::vector<Eigen::Vector3d> Corners(const carve::mesh::Face<3>& face,
                                     const carve::math::Matrix& placement) {
  std::vector<Eigen::Vector3d> corners;
  const carve::mesh::Edge<3>* edge = face.edge;
  do {
    corners.push_back(ToEigen(placement * edge->vert->v));
    edge = edge->next;
  } while (edge != face.edge);
  return corners;
}

/// Appends one face, given its corners in M, triangulated in its own plane (faces left by the
/// opening cuts are often not convex), wound as the face is (reversed with `flip`): the side
/// its normal points to is the side the tracker sees it from.
void AppendFace(const carve::mesh::Face<3>& face,
                const std::vector<Eigen::Vector3d>& corners,
                bool flip,
                int label,
                TriangleMesh* mesh) {
  if (corners.size() < 3)
    return;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // Newell's.
  for (size_t k = 0; k < corners.size(); ++k)
    normal += corners[k].cross(corners[(k + 1) % corners.size()]);
  if (flip)
    normal = -normal;
  const int first = static_cast<int>(mesh->vertices.size());
  mesh->vertices.insert(mesh->vertices.end(), corners.begin(), corners.end());
  std::vector<carve::triangulate::tri_idx> triangles;
  if (corners.size() == 3) {
    triangles.emplace_back(0, 1, 2);
  } else {
    std::vector<carve::geom2d::P2> projected;
    const carve::mesh::Edge<3>* edge = face.edge;
    do {
      projected.push_back(face.project(edge->vert->v));
      edge = edge->next;
    } while (edge != face.edge);
    carve::triangulate::triangulate(projected, triangles);
  }
  for (const auto& t : triangles) {
    std::array<int, 3> triangle = {first + static_cast<int>(t.a),
                                   first + static_cast<int>(t.b),
                                   first + static_cast<int>(t.c)};
    const Eigen::Vector3d& a = mesh->vertices[triangle[0]];
    if ((mesh->vertices[triangle[1]] - a).cross(mesh->vertices[triangle[2]] - a).dot(normal) < 0)
      std::swap(triangle[1], triangle[2]);  // The triangulation's own winding may differ.
    mesh->triangles.push_back(triangle);
    mesh->labels.push_back(label);
  }
}

/// One carve mesh of an element, in M. A closed one that encloses a negative volume (faces wound
/// inwards) is turned outwards: a guard, since none of the four shared buildings has one.
void AppendPart(const carve::mesh::Mesh<3>& part,
                const carve::math::Matrix& placement,
                bool closed,
                int label,
                TriangleMesh* mesh) {
  std::vector<std::vector<Eigen::Vector3d>> corners;
  double volume6 = 0;  // Six times the signed volume.
  for (const carve::mesh::Face<3>* face : part.faces) {
    corners.push_back(Corners(*face, placement));
    const std::vector<Eigen::Vector3d>& c = corners.back();
    for (size_t k = 1; k + 1 < c.size(); ++k) volume6 += c[0].dot(c[k].cross(c[k + 1]));
  }
  const bool flip = closed && volume6 < 0;
  for (size_t i = 0; i < part.faces.size(); ++i)
    AppendFace(*part.faces[i], corners[i], flip, label, mesh);
}

/// The element's body surfaces, closed and open, appended to `mesh`; false if it had none.
bool AppendProduct(ProductShapeData& product, int label, TriangleMesh* mesh) {
  const carve::math::Matrix placement = product.getTransform();
  const size_t before = mesh->triangles.size();
  auto append = [&](const std::vector<shared_ptr<carve::mesh::MeshSet<3>>>& meshsets, bool closed) {
    for (const auto& meshset : meshsets) {
      for (const carve::mesh::Mesh<3>* part : meshset->meshes)
        AppendPart(*part, placement, closed, label, mesh);
    }
  };
  for (const auto& representation : product.m_vec_representations) {
    if (!IsBodyRepresentation(representation->m_representation_identifier))
      continue;
    for (const auto& item : representation->m_vec_item_data) {
      append(item->m_meshsets, /*closed=*/true);
      append(item->m_meshsets_open, /*closed=*/false);
    }
  }
  return mesh->triangles.size() > before;
}

/// IFC++'s geometry follows references it does not check (found by fuzzing): an opening's
/// placement (optional in IFC), and entries of representation lists that a broken reference
/// left empty. Empty entries are dropped; openings without a placement are left uncut, and
/// counted.
int IgnoreOpeningsWithoutPlacement(BuildingModel& model) {
  int ignored = 0;
  for (const auto& [id, entity] : model.getMapIfcEntities()) {
    if (const auto shape = dynamic_pointer_cast<IfcProductRepresentation>(entity)) {
      auto& list = shape->m_Representations;
      list.erase(std::remove(list.begin(), list.end(), nullptr), list.end());
    }
    if (const auto representation = dynamic_pointer_cast<IfcRepresentation>(entity)) {
      auto& items = representation->m_Items;
      items.erase(std::remove(items.begin(), items.end(), nullptr), items.end());
    }
    const auto opening = dynamic_pointer_cast<IfcFeatureElementSubtraction>(entity);
    if (opening && opening->m_Representation && !opening->m_ObjectPlacement) {
      opening->m_Representation.reset();
      ++ignored;
    }
  }
  return ignored;
}

std::vector<Storey> ReadStoreys(BuildingModel& model, GeometryConverter& converter) {
  std::vector<Storey> storeys;
  const double to_metres = model.getUnitConverter()->getLengthInMeterFactor();
  for (const auto& [id, entity] : model.getMapIfcEntities()) {
    const auto storey = dynamic_pointer_cast<IfcBuildingStorey>(entity);
    if (!storey)
      continue;
    Storey s;
    s.name = storey->m_Name ? Utf8(storey->m_Name->m_value) : "storey #" + std::to_string(id);
    // The placement is where the storey's elements really are; the Elevation attribute is
    // optional and relative to the building's own height.
    if (storey->m_ObjectPlacement) {
      auto shape = std::make_shared<ProductShapeData>(id);
      std::unordered_set<IfcObjectPlacement*> applied;
      converter.getRepresentationConverter()->getPlacementConverter()->convertIfcObjectPlacement(
          storey->m_ObjectPlacement, shape, applied, false);
      s.elevation_m = shape->getTransform().m[3][2];
    } else if (storey->m_Elevation) {
      s.elevation_m = storey->m_Elevation->m_value * to_metres;
    }
    storeys.push_back(s);
  }
  std::sort(storeys.begin(), storeys.end(), [](const Storey& a, const Storey& b) {
    return a.elevation_m < b.elevation_m;
  });
  return storeys;
}

}  // namespace

const ElementKind* KindOfIfcClass(const std::string& ifc_class) {
  static const std::map<std::string, ElementKind> kKinds = {
      {"IfcWall", ElementKind::kWall},
      {"IfcWallStandardCase", ElementKind::kWall},
      {"IfcWallElementedCase", ElementKind::kWall},
      {"IfcCurtainWall", ElementKind::kWall},
      {"IfcSlab", ElementKind::kSlab},
      {"IfcSlabStandardCase", ElementKind::kSlab},
      {"IfcSlabElementedCase", ElementKind::kSlab},
      {"IfcRoof", ElementKind::kRoof},
      {"IfcDoor", ElementKind::kDoor},
      {"IfcDoorStandardCase", ElementKind::kDoor},
      {"IfcWindow", ElementKind::kWindow},
      {"IfcWindowStandardCase", ElementKind::kWindow},
      {"IfcStair", ElementKind::kStair},
      {"IfcStairFlight", ElementKind::kStair},
      {"IfcRamp", ElementKind::kStair},
      {"IfcRampFlight", ElementKind::kStair},
      {"IfcRailing", ElementKind::kRailing},
      {"IfcColumn", ElementKind::kColumn},
      {"IfcColumnStandardCase", ElementKind::kColumn},
      {"IfcBeam", ElementKind::kBeam},
      {"IfcBeamStandardCase", ElementKind::kBeam},
      {"IfcMember", ElementKind::kMember},
      {"IfcMemberStandardCase", ElementKind::kMember},
      {"IfcPlate", ElementKind::kPlate},
      {"IfcPlateStandardCase", ElementKind::kPlate},
      {"IfcCovering", ElementKind::kCovering},
      {"IfcChimney", ElementKind::kWall},
      {"IfcShadingDevice", ElementKind::kMember},
      {"IfcFurnishingElement", ElementKind::kFurniture},
      {"IfcFurniture", ElementKind::kFurniture},
      {"IfcSystemFurnitureElement", ElementKind::kFurniture},
      // Revit exports furniture, fittings and anything without a class as proxies.
      {"IfcBuildingElementProxy", ElementKind::kFurniture},
      {"IfcFlowTerminal", ElementKind::kFurniture},
      {"IfcDistributionElement", ElementKind::kFurniture},
  };
  const auto it = kKinds.find(ifc_class);
  return it == kKinds.end() ? nullptr : &it->second;
}

bool IfcLocaleAvailable() {
  const locale_t probe = newlocale(LC_ALL_MASK, kIfcLocale, static_cast<locale_t>(nullptr));
  if (probe == static_cast<locale_t>(nullptr))
    return false;
  freelocale(probe);
  return true;
}

IfcMeshes ReadIfcMeshes(const std::string& path) {
  if (!IfcLocaleAvailable())
    throw std::runtime_error(path + ": reading IFC needs the " + kIfcLocale +
                             " locale, which this machine lacks (the IFC reader would load "
                             "nothing). Generate it: scripts/install_dependencies.sh does, or "
                             "uncomment it in /etc/locale.gen and run locale-gen");
  if (!std::ifstream(path).good())
    throw std::runtime_error(path + ": cannot open the file");
  IfcMessages messages;
  auto model = std::make_shared<BuildingModel>();
  auto reader = std::make_shared<ReaderSTEP>();
  reader->setMessageCallBack(&messages, &IfcMessages::Receive);
  {
    const LocaleRestorer restore_locale;
    const std::filesystem::path file(path);
    reader->loadModelFromFile(file.wstring(), model);
  }
  if (model->getMapIfcEntities().empty())
    throw std::runtime_error(path + ": no IFC entity read (not an IFC STEP file?)" +
                             (messages.first_error.empty() ? "" : " " + messages.first_error));
  IfcMeshes out;
  if (const int ignored = IgnoreOpeningsWithoutPlacement(*model))
    out.elements["skipped opening without a placement"] = ignored;
  GeometryConverter converter(model);
  converter.setMessageCallBack(&messages, &IfcMessages::Receive);
  converter.convertGeometry();

  for (const auto& [id, product] : converter.getShapeInputData()) {
    if (product->m_ifc_object_definition.expired())
      continue;
    const shared_ptr<IfcObjectDefinition> definition(product->m_ifc_object_definition);
    const std::string ifc_class = definition->className();
    const ElementKind* kind = KindOfIfcClass(ifc_class);
    if (kind == nullptr) {
      if (!product->m_vec_representations.empty())
        ++out.elements["skipped " + ifc_class];
      continue;
    }
    TriangleMesh* target = *kind == ElementKind::kFurniture ? &out.furniture : &out.building;
    if (AppendProduct(*product, static_cast<int>(*kind), target))
      ++out.elements[ifc_class];
  }
  out.storeys = ReadStoreys(*model, converter);
  out.geometry_errors = messages.errors;
  out.first_geometry_error = messages.first_error;
  return out;
}

}  // namespace mbfuse
