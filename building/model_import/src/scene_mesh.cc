// SPDX-License-Identifier: BSD-3-Clause
#include "scene_mesh.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>

namespace mbfuse {
namespace {

/// The JSON part of a .gltf, or of a .glb's first chunk.
nlohmann::json GltfJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() >= 20 && bytes.compare(0, 4, "glTF") == 0) {
    uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    bytes = bytes.substr(20, std::min<size_t>(length, bytes.size() - 20));
  }
  try {
    return nlohmann::json::parse(bytes);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not glTF JSON: " + e.what());
  }
}

/// assimp 5.2 allocates what an accessor's count claims before it looks at the buffer (a few
/// bytes of JSON asked it for gigabytes; found by fuzzing): every accessor must fit in its
/// buffer view, and every buffer under 1 GiB.
void CheckGltfSizes(const std::string& path) {
  const nlohmann::json gltf = GltfJson(path);
  constexpr double kMaxBytes = 1024.0 * 1024.0 * 1024.0;
  auto size_of = [](const nlohmann::json& object, const char* key) -> double {
    const auto it = object.find(key);
    return it != object.end() && it->is_number() ? it->get<double>() : 0.0;
  };
  std::vector<double> view_bytes;
  for (const auto& view : gltf.value("bufferViews", nlohmann::json::array()))
    view_bytes.push_back(size_of(view, "byteLength"));
  for (const auto& buffer : gltf.value("buffers", nlohmann::json::array())) {
    if (size_of(buffer, "byteLength") > kMaxBytes)
      throw std::runtime_error(path + ": a buffer of more than 1 GiB");
  }
  static const std::map<std::string, double> kComponents = {
      {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16}};
  const nlohmann::json accessors = gltf.value("accessors", nlohmann::json::array());
  int index = 0;
  for (const auto& accessor : accessors) {
    const auto type = kComponents.find(accessor.value("type", std::string("SCALAR")));
    const double components = type == kComponents.end() ? 16 : type->second;
    const double bytes = size_of(accessor, "count") * components * 4;  // At most 4 per component.
    const auto view = accessor.find("bufferView");
    const double limit = view != accessor.end() && view->is_number_unsigned() &&
                                 view->get<size_t>() < view_bytes.size()
                             ? view_bytes[view->get<size_t>()]
                             : 0.0;  // No view: zeros, which need no more than the view would.
    if (bytes > std::max(limit, 0.0) * 4 + 4096 || bytes > kMaxBytes)
      throw std::runtime_error(path + ": accessor " + std::to_string(index) + " claims " +
                               std::to_string(static_cast<long long>(bytes)) +
                               " bytes, more than its buffer view holds");
    ++index;
  }
  // A primitive without positions made assimp count its strip's triangles from zero vertices
  // (found by fuzzing): each must name an accessor of positions, three or more for triangles.
  for (const auto& mesh : gltf.value("meshes", nlohmann::json::array())) {
    for (const auto& primitive : mesh.value("primitives", nlohmann::json::array())) {
      const nlohmann::json attributes = primitive.value("attributes", nlohmann::json::object());
      const nlohmann::json position = attributes.is_object()
                                          ? attributes.value("POSITION", nlohmann::json())
                                          : nlohmann::json();
      if (!position.is_number_unsigned() || position.get<size_t>() >= accessors.size())
        throw std::runtime_error(path + ": a mesh primitive without a POSITION accessor");
      const nlohmann::json mode = primitive.value("mode", nlohmann::json(4));
      if ((!mode.is_number_integer() || mode.get<int>() >= 4) &&
          size_of(accessors[position.get<size_t>()], "count") < 3)
        throw std::runtime_error(path + ": a triangle primitive with fewer than 3 vertices");
    }
  }
}

}  // namespace

TriangleMesh ReadGltfMesh(const std::string& path) {
  try {
    CheckGltfSizes(path);
  } catch (const nlohmann::json::exception& e) {  // A field of the wrong type.
    throw std::runtime_error(path + ": malformed glTF: " + e.what());
  }
  Assimp::Importer importer;
  // Pre-transforming bakes the node hierarchy into the vertices; points and lines are dropped.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene =
      importer.ReadFile(path,
                        aiProcess_Triangulate | aiProcess_PreTransformVertices |
                            aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (scene == nullptr)
    throw std::runtime_error(path + ": cannot read the glTF scene: " + importer.GetErrorString());
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& part = *scene->mMeshes[m];
    if (!(part.mPrimitiveTypes & aiPrimitiveType_TRIANGLE))
      continue;
    const int first = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < part.mNumVertices; ++v) {
      const aiVector3D& p = part.mVertices[v];
      mesh.vertices.emplace_back(p.x, -p.z, p.y);  // glTF's +y up is the model frame's +z.
    }
    for (unsigned f = 0; f < part.mNumFaces; ++f) {
      const aiFace& face = part.mFaces[f];
      if (face.mNumIndices != 3)
        continue;
      mesh.triangles.push_back({first + static_cast<int>(face.mIndices[0]),
                                first + static_cast<int>(face.mIndices[1]),
                                first + static_cast<int>(face.mIndices[2])});
      mesh.labels.push_back(static_cast<int>(part.mMaterialIndex));
    }
  }
  return mesh;
}

}  // namespace mbfuse
