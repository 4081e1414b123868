// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/geometry/triangle_mesh.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace mbfuse {

Eigen::Vector3d TriangleMesh::Normal(size_t i) const {
  const auto& t = triangles[i];
  const Eigen::Vector3d n =
      (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
  const double norm = n.norm();
  return norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
}

double TriangleMesh::Area(size_t i) const {
  const auto& t = triangles[i];
  return 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
}

void TriangleMesh::Append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  const bool keep_labels = !other.labels.empty() || !labels.empty();
  if (keep_labels && labels.empty())
    labels.assign(triangles.size(), 0);
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (size_t i = 0; i < other.triangles.size(); ++i) {
    const auto& t = other.triangles[i];
    triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    if (keep_labels)
      labels.push_back(other.labels.empty() ? 0 : other.labels[i]);
  }
}

void ValidateMesh(const TriangleMesh& mesh, const std::string& where) {
  const int n = static_cast<int>(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite()) {
      throw std::invalid_argument(where + ": vertex " + std::to_string(v) + " is not finite");
    }
  }
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int index : mesh.triangles[i]) {
      if (index < 0 || index >= n) {
        throw std::invalid_argument(where + ": triangle " + std::to_string(i) +
                                    " has vertex index " + std::to_string(index) + " (mesh has " +
                                    std::to_string(n) + " vertices)");
      }
    }
  }
  if (!mesh.labels.empty() && mesh.labels.size() != mesh.triangles.size()) {
    throw std::invalid_argument(where + ": " + std::to_string(mesh.labels.size()) + " labels for " +
                                std::to_string(mesh.triangles.size()) + " triangles");
  }
}

}  // namespace mbfuse
