// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model_import/import_building.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "ifc_mesh.h"
#include "scene_mesh.h"

namespace mbfuse {
namespace {

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) {
    return static_cast<char>(std::tolower(c));
  });
  return ext;
}

/// Everything but the polygons; throws as ImportBuilding does.
ImportedBuilding ReadMeshes(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error(path + ": no such model file");
  const std::string ext = LowerExtension(path);
  ImportedBuilding out;
  if (ext == ".ifc") {
    IfcMeshes ifc = ReadIfcMeshes(path);
    out.mesh = std::move(ifc.building);
    out.furniture = std::move(ifc.furniture);
    out.storeys = std::move(ifc.storeys);
    out.elements = std::move(ifc.elements);
    out.geometry_errors = ifc.geometry_errors;
    out.first_geometry_error = std::move(ifc.first_geometry_error);
  } else if (ext == ".gltf" || ext == ".glb") {
    out.mesh = ReadGltfMesh(path);
    out.elements["mesh"] = 1;
  } else if (ext == ".obj" || ext == ".ply") {
    out.mesh = ReadMesh(path);
    out.elements["mesh"] = 1;
  } else {
    throw std::runtime_error(path +
                             ": unknown model format (expected .cao, .ifc, .gltf, .glb, .obj "
                             "or .ply)");
  }
  return out;
}

/// A building within 1,000 km of its origin: beyond, the polygon and ray-cast grids (and
/// Embree's single precision) are meaningless, and a coordinate that large is a broken file.
void CheckExtent(const TriangleMesh& mesh, const std::string& path) {
  constexpr double kLimit = 1e6;
  for (const auto& v : mesh.vertices) {
    if (v.cwiseAbs().maxCoeff() > kLimit)
      throw std::runtime_error(path + ": a vertex " + std::to_string(v.cwiseAbs().maxCoeff()) +
                               " m from the origin (more than 1,000 km: a broken file, or a site "
                               "placed in world coordinates)");
  }
}

std::string NoSurface(const std::string& path, const ImportedBuilding& building) {
  return path + ": the file holds no building surface" +
         (building.first_geometry_error.empty()
              ? std::string()
              : " (first reader error: " + building.first_geometry_error + ")");
}

/// The triangles of the kinds the tracker follows (an IFC file's labels are ElementKind).
TriangleMesh TrackedPart(const TriangleMesh& mesh, const std::vector<ElementKind>& kinds) {
  TriangleMesh part;
  part.vertices = mesh.vertices;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto kind = static_cast<ElementKind>(mesh.labels[i]);
    if (std::find(kinds.begin(), kinds.end(), kind) != kinds.end()) {
      part.triangles.push_back(mesh.triangles[i]);
      part.labels.push_back(mesh.labels[i]);
    }
  }
  return part;
}

/// Drops faces under `min_area` and the points no face or line uses any more; returns how many.
int DropSmallFaces(double min_area, PolygonModel* model) {
  std::vector<PolygonFace> kept;
  for (size_t i = 0; i < model->faces.size(); ++i) {
    if (model->Area(i) >= min_area)
      kept.push_back(model->faces[i]);
  }
  const int dropped = static_cast<int>(model->faces.size() - kept.size());
  std::vector<int> remap(model->points.size(), -1);
  std::vector<Eigen::Vector3d> points;
  auto use = [&](int& index) {
    if (remap[index] < 0) {
      remap[index] = static_cast<int>(points.size());
      points.push_back(model->points[index]);
    }
    index = remap[index];
  };
  for (PolygonFace& face : kept)
    for (int& v : face.vertices) use(v);
  for (auto& line : model->lines)
    for (int& v : line) use(v);
  model->faces = std::move(kept);
  model->points = std::move(points);
  return dropped;
}

}  // namespace

const char* ElementKindName(ElementKind kind) {
  static const char* const kNames[] = {"wall",
                                       "slab",
                                       "roof",
                                       "door",
                                       "window",
                                       "stair",
                                       "railing",
                                       "column",
                                       "beam",
                                       "member",
                                       "plate",
                                       "covering",
                                       "furniture",
                                       "other"};
  static_assert(std::size(kNames) == static_cast<size_t>(ElementKind::kOther) + 1);
  return kNames[static_cast<size_t>(kind)];
}

std::vector<ElementKind> ParseElementKinds(const std::string& names) {
  std::vector<ElementKind> kinds;
  std::stringstream list(names);
  constexpr int kKinds = static_cast<int>(ElementKind::kOther) + 1;
  for (std::string name; std::getline(list, name, ',');) {
    if (name.empty())
      continue;
    int k = 0;
    while (k < kKinds && name != ElementKindName(static_cast<ElementKind>(k))) ++k;
    if (k == kKinds) {
      std::string known;
      for (int j = 0; j < kKinds; ++j)
        known += std::string(j ? ", " : "") + ElementKindName(static_cast<ElementKind>(j));
      throw std::invalid_argument("unknown element kind '" + name + "' (" + known + ")");
    }
    kinds.push_back(static_cast<ElementKind>(k));
  }
  return kinds;
}

bool IsImportableModel(const std::string& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".ifc" || ext == ".gltf" || ext == ".glb" || ext == ".obj" || ext == ".ply";
}

bool IsPolygonModelFile(const std::string& path) {
  return IsCaoFile(path) || IsImportableModel(path);
}

ImportedBuilding ImportBuilding(const std::string& path, const ImportOptions& options) {
  ImportedBuilding out = ReadMeshes(path);
  const bool ifc = LowerExtension(path) == ".ifc";
  TriangleMesh polygons_from = ifc ? TrackedPart(out.mesh, options.tracked_kinds) : out.mesh;
  if (options.furniture_in_model)
    polygons_from.Append(out.furniture);
  if (polygons_from.triangles.empty())
    throw std::runtime_error(NoSurface(path, out));
  ValidateMesh(polygons_from, path);
  CheckExtent(polygons_from, path);
  try {
    out.model = TinToPolygon(polygons_from, options.polygons, &out.polygons);
    out.small_faces_dropped = DropSmallFaces(options.min_face_area_m2, &out.model);
    ValidatePolygonModel(out.model, path);
    if (out.model.faces.empty())
      throw std::invalid_argument("no face of the tracker's model is larger than " +
                                  std::to_string(options.min_face_area_m2) + " m^2");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return out;
}

TriangleMesh ReadBuildingMesh(const std::string& path) {
  ImportedBuilding building = ReadMeshes(path);
  if (building.mesh.triangles.empty())
    throw std::runtime_error(NoSurface(path, building));
  ValidateMesh(building.mesh, path);
  return std::move(building.mesh);
}

PolygonModel ReadPolygonModel(const std::string& path) {
  if (IsCaoFile(path))
    return ReadCao(path);
  return ImportBuilding(path).model;
}

}  // namespace mbfuse
