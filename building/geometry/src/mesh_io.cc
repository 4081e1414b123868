// SPDX-License-Identifier: BSD-3-Clause
// PLY and OBJ reading and writing for meshes and point clouds.
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "mbfuse/geometry/triangle_mesh.h"

namespace mbfuse {
namespace {

// ---- PLY --------------------------------------------------------------------------------------

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
};

std::runtime_error PlyError(const std::string& path, const std::string& what) {
  return std::runtime_error(path + ": " + what);
}

PlyType ParsePlyType(const std::string& word, const std::string& path, int line) {
  static const std::map<std::string, PlyType> kTypes = {{"char", PlyType::kInt8},
                                                        {"int8", PlyType::kInt8},
                                                        {"uchar", PlyType::kUint8},
                                                        {"uint8", PlyType::kUint8},
                                                        {"short", PlyType::kInt16},
                                                        {"int16", PlyType::kInt16},
                                                        {"ushort", PlyType::kUint16},
                                                        {"uint16", PlyType::kUint16},
                                                        {"int", PlyType::kInt32},
                                                        {"int32", PlyType::kInt32},
                                                        {"uint", PlyType::kUint32},
                                                        {"uint32", PlyType::kUint32},
                                                        {"float", PlyType::kFloat32},
                                                        {"float32", PlyType::kFloat32},
                                                        {"double", PlyType::kFloat64},
                                                        {"float64", PlyType::kFloat64}};
  const auto it = kTypes.find(word);
  if (it == kTypes.end()) {
    throw PlyError(path, "line " + std::to_string(line) + ": unknown PLY type '" + word + "'");
  }
  return it->second;
}

size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

template <typename T>
T LoadLittleEndian(const char* bytes) {
  T value;
  std::memcpy(&value, bytes, sizeof(T));  // x86 and ARM are little-endian, like the file.
  return value;
}

double DecodeBinary(PlyType type, const char* bytes) {
  switch (type) {
    case PlyType::kInt8:
      return LoadLittleEndian<int8_t>(bytes);
    case PlyType::kUint8:
      return LoadLittleEndian<uint8_t>(bytes);
    case PlyType::kInt16:
      return LoadLittleEndian<int16_t>(bytes);
    case PlyType::kUint16:
      return LoadLittleEndian<uint16_t>(bytes);
    case PlyType::kInt32:
      return LoadLittleEndian<int32_t>(bytes);
    case PlyType::kUint32:
      return LoadLittleEndian<uint32_t>(bytes);
    case PlyType::kFloat32:
      return LoadLittleEndian<float>(bytes);
    case PlyType::kFloat64:
      return LoadLittleEndian<double>(bytes);
  }
  return 0.0;
}

/// Reads every element of a PLY file and hands each row (scalars, then list values flattened after
/// their property's position) to `on_row(element_index, values, list_values)`.
class PlyReader {
 public:
  explicit PlyReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_)
      throw PlyError(path, std::string("cannot open: ") + std::strerror(errno));
    ReadHeader();
  }

  const std::vector<PlyElement>& elements() const { return elements_; }

  // Row callback: scalar values by property index; list values of the (single) list property.
  template <typename OnRow>
  void ReadBody(OnRow&& on_row) {
    std::vector<double> scalars;
    std::vector<double> list;
    for (size_t e = 0; e < elements_.size(); ++e) {
      const PlyElement& element = elements_[e];
      for (size_t row = 0; row < element.count; ++row) {
        scalars.assign(element.properties.size(), 0.0);
        list.clear();
        if (binary_) {
          ReadBinaryRow(element, row, &scalars, &list);
        } else {
          ReadAsciiRow(element, row, &scalars, &list);
        }
        on_row(e, scalars, list);
      }
    }
  }

 private:
  void ReadHeader() {
    std::string line;
    int line_number = 0;
    auto next_line = [&]() {
      if (!std::getline(in_, line)) {
        throw PlyError(
            path_, "line " + std::to_string(line_number + 1) + ": header ends before 'end_header'");
      }
      ++line_number;
      if (!line.empty() && line.back() == '\r')
        line.pop_back();
    };
    next_line();
    if (line != "ply")
      throw PlyError(path_, "line 1: not a PLY file (no 'ply' magic)");
    for (;;) {
      next_line();
      std::istringstream words(line);
      std::string keyword;
      words >> keyword;
      const std::string at = "line " + std::to_string(line_number) + ": ";
      if (keyword == "end_header")
        break;
      if (keyword == "comment" || keyword == "obj_info" || keyword.empty())
        continue;
      if (keyword == "format") {
        std::string format;
        words >> format;
        if (format == "ascii") {
          binary_ = false;
        } else if (format == "binary_little_endian") {
          binary_ = true;
        } else {
          throw PlyError(path_, at + "unsupported PLY format '" + format + "'");
        }
      } else if (keyword == "element") {
        PlyElement element;
        long long count = -1;
        words >> element.name >> count;
        if (!words || count < 0)
          throw PlyError(path_, at + "malformed element line");
        element.count = static_cast<size_t>(count);
        elements_.push_back(element);
      } else if (keyword == "property") {
        if (elements_.empty())
          throw PlyError(path_, at + "property before any element");
        PlyProperty property;
        std::string type;
        words >> type;
        if (type == "list") {
          std::string count_type;
          words >> count_type >> type;
          property.is_list = true;
          property.count_type = ParsePlyType(count_type, path_, line_number);
        }
        property.type = ParsePlyType(type, path_, line_number);
        words >> property.name;
        if (property.name.empty())
          throw PlyError(path_, at + "property without a name");
        elements_.back().properties.push_back(property);
      } else {
        throw PlyError(path_, at + "unknown header keyword '" + keyword + "'");
      }
    }
  }

  void ReadBinaryRow(const PlyElement& element,
                     size_t row,
                     std::vector<double>* scalars,
                     std::vector<double>* list) {
    char bytes[8];
    for (size_t p = 0; p < element.properties.size(); ++p) {
      const PlyProperty& property = element.properties[p];
      if (property.is_list) {
        ReadBytes(bytes, PlyTypeSize(property.count_type), element, row);
        const double count = DecodeBinary(property.count_type, bytes);
        if (!(count >= 0 && count <= 1e6))  // NaN too: a float count type can hold one.
          throw Truncated(element, row, "bad list length");
        for (int i = 0; i < static_cast<int>(count); ++i) {
          ReadBytes(bytes, PlyTypeSize(property.type), element, row);
          list->push_back(DecodeBinary(property.type, bytes));
        }
      } else {
        ReadBytes(bytes, PlyTypeSize(property.type), element, row);
        (*scalars)[p] = DecodeBinary(property.type, bytes);
      }
    }
  }

  void ReadAsciiRow(const PlyElement& element,
                    size_t row,
                    std::vector<double>* scalars,
                    std::vector<double>* list) {
    std::string line;
    do {
      if (!std::getline(in_, line))
        throw Truncated(element, row, "file ends early");
    } while (line.find_first_not_of(" \t\r") == std::string::npos);
    std::istringstream words(line);
    for (size_t p = 0; p < element.properties.size(); ++p) {
      double value = 0.0;
      if (!(words >> value))
        throw Truncated(element, row, "missing or non-numeric value");
      if (element.properties[p].is_list) {
        if (!(value >= 0 && value <= 1e6))
          throw Truncated(element, row, "bad list length");
        for (int i = 0; i < static_cast<int>(value); ++i) {
          double item = 0.0;
          if (!(words >> item))
            throw Truncated(element, row, "list shorter than its length");
          list->push_back(item);
        }
      } else {
        (*scalars)[p] = value;
      }
    }
  }

  void ReadBytes(char* bytes, size_t size, const PlyElement& element, size_t row) {
    if (!in_.read(bytes, static_cast<std::streamsize>(size))) {
      throw Truncated(element, row, "file ends early");
    }
  }

  std::runtime_error Truncated(const PlyElement& element, size_t row, const std::string& what) {
    return PlyError(path_,
                    element.name + " " + std::to_string(row) + " of " +
                        std::to_string(element.count) + ": " + what);
  }

  std::string path_;
  std::ifstream in_;
  bool binary_ = false;
  std::vector<PlyElement> elements_;
};

// Values are read as doubles; converting one outside the target type's range is undefined
// behaviour (found by fuzzing: a colour of 550), so each is checked first.
int ToInteger(double value, const std::string& path, const std::string& where) {
  if (!(value >= std::numeric_limits<int>::min() && value <= std::numeric_limits<int>::max()) ||
      value != std::floor(value)) {
    throw PlyError(path, where + ": " + std::to_string(value) + " is not an integer index");
  }
  return static_cast<int>(value);
}

uint8_t ToColour(double value, const std::string& path, const std::string& where) {
  if (!(value >= 0.0 && value <= 255.0))
    throw PlyError(path, where + ": colour " + std::to_string(value) + " is outside 0-255");
  return static_cast<uint8_t>(value);
}

int FindProperty(const PlyElement& element, std::initializer_list<const char*> names) {
  for (size_t p = 0; p < element.properties.size(); ++p) {
    for (const char* name : names) {
      if (element.properties[p].name == name)
        return static_cast<int>(p);
    }
  }
  return -1;
}

struct PlyContents {
  TriangleMesh mesh;
  std::vector<std::array<uint8_t, 3>> colors;
};

PlyContents ReadPly(const std::string& path, bool need_faces) {
  PlyReader reader(path);
  const auto& elements = reader.elements();
  int vertex_element = -1;
  int face_element = -1;
  for (size_t e = 0; e < elements.size(); ++e) {
    if (elements[e].name == "vertex")
      vertex_element = static_cast<int>(e);
    if (elements[e].name == "face")
      face_element = static_cast<int>(e);
  }
  if (vertex_element < 0)
    throw PlyError(path, "no 'vertex' element");
  const PlyElement& vertex = elements[vertex_element];
  const int x = FindProperty(vertex, {"x"});
  const int y = FindProperty(vertex, {"y"});
  const int z = FindProperty(vertex, {"z"});
  if (x < 0 || y < 0 || z < 0)
    throw PlyError(path, "vertex element lacks x, y or z");
  const int r = FindProperty(vertex, {"red", "r"});
  const int g = FindProperty(vertex, {"green", "g"});
  const int b = FindProperty(vertex, {"blue", "b"});
  const bool has_color = r >= 0 && g >= 0 && b >= 0;
  int label = -1;
  if (face_element >= 0) {
    const PlyElement& face = elements[face_element];
    if (FindProperty(face, {"vertex_indices", "vertex_index"}) < 0) {
      throw PlyError(path, "face element has no vertex_indices list");
    }
    label = FindProperty(face, {"label", "material"});
  }
  if (need_faces && face_element < 0)
    throw PlyError(path, "no 'face' element (not a mesh)");

  PlyContents contents;
  reader.ReadBody(
      [&](size_t e, const std::vector<double>& scalars, const std::vector<double>& list) {
        if (static_cast<int>(e) == vertex_element) {
          contents.mesh.vertices.emplace_back(scalars[x], scalars[y], scalars[z]);
          if (has_color) {
            const std::string where = "vertex " + std::to_string(contents.mesh.vertices.size() - 1);
            contents.colors.push_back({ToColour(scalars[r], path, where),
                                       ToColour(scalars[g], path, where),
                                       ToColour(scalars[b], path, where)});
          }
        } else if (static_cast<int>(e) == face_element) {
          if (list.size() < 3) {
            throw PlyError(path,
                           "face " + std::to_string(contents.mesh.triangles.size()) +
                               " has fewer than 3 vertices");
          }
          const std::string where = "face " + std::to_string(contents.mesh.triangles.size());
          for (size_t k = 1; k + 1 < list.size(); ++k) {  // Fan-triangulate polygons.
            contents.mesh.triangles.push_back({ToInteger(list[0], path, where),
                                               ToInteger(list[k], path, where),
                                               ToInteger(list[k + 1], path, where)});
            if (label >= 0)
              contents.mesh.labels.push_back(ToInteger(scalars[label], path, where));
          }
        }
      });
  ValidateMesh(contents.mesh, path);
  return contents;
}

// ---- OBJ --------------------------------------------------------------------------------------

TriangleMesh ReadObj(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  TriangleMesh mesh;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    const std::string at = path + ":" + std::to_string(line_number) + ": ";
    if (keyword == "v") {
      Eigen::Vector3d v;
      if (!(words >> v.x() >> v.y() >> v.z()))
        throw std::runtime_error(at + "malformed vertex");
      mesh.vertices.push_back(v);
    } else if (keyword == "f") {
      std::vector<int> face;
      std::string corner;
      while (words >> corner) {
        int index = 0;
        try {
          index = std::stoi(corner.substr(0, corner.find('/')));
        } catch (const std::exception&) {
          throw std::runtime_error(at + "malformed face index '" + corner + "'");
        }
        // OBJ indices are 1-based; negative ones count back from the newest vertex.
        face.push_back(index > 0 ? index - 1 : static_cast<int>(mesh.vertices.size()) + index);
      }
      if (face.size() < 3)
        throw std::runtime_error(at + "face with fewer than 3 vertices");
      for (size_t k = 1; k + 1 < face.size(); ++k) {
        mesh.triangles.push_back({face[0], face[k], face[k + 1]});
      }
    }
  }
  ValidateMesh(mesh, path);
  return mesh;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size())
    return false;
  for (size_t i = 0; i < suffix.size(); ++i) {
    if (std::tolower(s[s.size() - suffix.size() + i]) != suffix[i])
      return false;
  }
  return true;
}

std::ofstream OpenForWriting(const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out)
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  return out;
}

template <typename T>
void WriteLittleEndian(std::ofstream& out, T value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

}  // namespace

TriangleMesh ReadMesh(const std::string& path) {
  if (EndsWith(path, ".obj"))
    return ReadObj(path);
  if (EndsWith(path, ".ply"))
    return ReadPly(path, /*need_faces=*/true).mesh;
  throw std::runtime_error(path + ": unknown mesh format (expected .ply or .obj)");
}

void WriteMesh(const std::string& path, const TriangleMesh& mesh) {
  if (EndsWith(path, ".obj"))
    WriteObj(path, mesh);
  else
    WritePly(path, mesh);
}

void WritePly(const std::string& path, const TriangleMesh& mesh) {
  ValidateMesh(mesh, path);
  std::ofstream out = OpenForWriting(path);
  const bool labels = !mesh.labels.empty();
  out << "ply\nformat binary_little_endian 1.0\ncomment mbfuse triangle mesh\n"
      << "element vertex " << mesh.vertices.size() << "\n"
      << "property double x\nproperty double y\nproperty double z\n"
      << "element face " << mesh.triangles.size() << "\n"
      << "property list uchar int vertex_indices\n"
      << (labels ? "property int label\n" : "") << "end_header\n";
  for (const auto& v : mesh.vertices) {
    for (int k = 0; k < 3; ++k) WriteLittleEndian<double>(out, v[k]);
  }
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    WriteLittleEndian<uint8_t>(out, 3);
    for (int index : mesh.triangles[i]) WriteLittleEndian<int32_t>(out, index);
    if (labels)
      WriteLittleEndian<int32_t>(out, mesh.labels[i]);
  }
  if (!out)
    throw std::runtime_error("error while writing " + path);
}

void WriteObj(const std::string& path, const TriangleMesh& mesh) {
  ValidateMesh(mesh, path);
  std::ofstream out = OpenForWriting(path);
  out << std::setprecision(9);
  for (const auto& v : mesh.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : mesh.triangles) {
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
  if (!out)
    throw std::runtime_error("error while writing " + path);
}

PointCloud ReadPointCloudPly(const std::string& path) {
  PlyContents contents = ReadPly(path, /*need_faces=*/false);
  PointCloud cloud;
  cloud.points = std::move(contents.mesh.vertices);
  cloud.colors = std::move(contents.colors);
  return cloud;
}

void WritePointCloudPly(const std::string& path, const PointCloud& cloud) {
  const bool colors = !cloud.colors.empty();
  if (colors && cloud.colors.size() != cloud.points.size()) {
    throw std::invalid_argument(path + ": colour count differs from point count");
  }
  std::ofstream out = OpenForWriting(path);
  out << "ply\nformat binary_little_endian 1.0\ncomment mbfuse point cloud\n"
      << "element vertex " << cloud.points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << (colors ? "property uchar red\nproperty uchar green\nproperty uchar blue\n" : "")
      << "end_header\n";
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      WriteLittleEndian<float>(out, static_cast<float>(cloud.points[i][k]));
    if (colors)
      out.write(reinterpret_cast<const char*>(cloud.colors[i].data()), 3);
  }
  if (!out)
    throw std::runtime_error("error while writing " + path);
}

}  // namespace mbfuse
