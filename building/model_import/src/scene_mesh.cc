// SPDX-License-Identifier: BSD-3-Clause
#include "scene_mesh.h"

#include <stdexcept>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace mbfuse {

TriangleMesh ReadGltfMesh(const std::string& path) {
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
