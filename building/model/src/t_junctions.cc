// SPDX-License-Identifier: BSD-3-Clause
#include "t_junctions.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace mbfuse {
namespace internal {
namespace {

using Cell = std::array<int64_t, 3>;

struct CellHash {
  size_t operator()(const Cell& c) const {
    // Unsigned: wraps where signed products would overflow (far-out coordinates).
    return static_cast<size_t>(static_cast<uint64_t>(c[0]) * 73856093u ^
                               static_cast<uint64_t>(c[1]) * 19349663u ^
                               static_cast<uint64_t>(c[2]) * 83492791u);
  }
};

/// Each vertex in every cell its tolerance ball touches: a vertex within the tolerance of a
/// segment is then in a cell the segment passes through.
class VertexGrid {
 public:
  /// `cell` is the grid's spacing: about the length of a typical edge, so that a dense patch
  /// (a window's frame) fills many cells instead of crowding one.
  VertexGrid(const std::vector<Eigen::Vector3d>& vertices, double tolerance, double cell) {
    cell_ = std::max({cell, 4.0 * tolerance, 1e-9});
    const Eigen::Vector3d ball = Eigen::Vector3d::Constant(tolerance);
    for (size_t i = 0; i < vertices.size(); ++i) {
      const Cell lo = CellOf(vertices[i] - ball), hi = CellOf(vertices[i] + ball);
      for (int64_t x = lo[0]; x <= hi[0]; ++x)
        for (int64_t y = lo[1]; y <= hi[1]; ++y)
          for (int64_t z = lo[2]; z <= hi[2]; ++z) cells_[{x, y, z}].push_back(static_cast<int>(i));
    }
  }

  /// The vertices in the cells the segment a-b passes through (3D DDA), each once.
  std::vector<int> Near(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    std::vector<int> found;
    Cell c = CellOf(a);
    const Cell end = CellOf(b);
    const Eigen::Vector3d d = b - a;
    std::array<int, 3> step{};
    Eigen::Vector3d t_max, t_delta;
    for (int k = 0; k < 3; ++k) {
      step[k] = d[k] > 0 ? 1 : (d[k] < 0 ? -1 : 0);
      if (step[k] == 0) {
        t_max[k] = t_delta[k] = std::numeric_limits<double>::infinity();
        continue;
      }
      const double boundary = static_cast<double>(c[k] + (step[k] > 0 ? 1 : 0)) * cell_;
      t_max[k] = (boundary - a[k]) / d[k];
      t_delta[k] = cell_ / std::abs(d[k]);
    }
    int64_t remaining = 3;
    for (int k = 0; k < 3; ++k) remaining += std::abs(end[k] - c[k]);
    Collect(c, &found);
    while (c != end && remaining-- > 0) {
      int k = 0;
      if (t_max[1] < t_max[k])
        k = 1;
      if (t_max[2] < t_max[k])
        k = 2;
      if (t_max[k] > 1.0)
        break;
      c[k] += step[k];
      t_max[k] += t_delta[k];
      Collect(c, &found);
    }
    Collect(end, &found);  // Rounding may stop the walk a cell short.
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    return found;
  }

 private:
  Cell CellOf(const Eigen::Vector3d& p) const {
    return {static_cast<int64_t>(std::floor(p.x() / cell_)),
            static_cast<int64_t>(std::floor(p.y() / cell_)),
            static_cast<int64_t>(std::floor(p.z() / cell_))};
  }
  void Collect(const Cell& c, std::vector<int>* found) const {
    const auto it = cells_.find(c);
    if (it != cells_.end())
      found->insert(found->end(), it->second.begin(), it->second.end());
  }

  double cell_ = 1.0;
  std::unordered_map<Cell, std::vector<int>, CellHash> cells_;
};

/// The vertices strictly inside edge a-b (within `tolerance` of it), ordered from a to b.
std::vector<int> VerticesOnEdge(const TriangleMesh& mesh,
                                const VertexGrid& grid,
                                const std::array<int, 3>& t,
                                int k,
                                double tolerance) {
  const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
  const Eigen::Vector3d& pa = mesh.vertices[a];
  const Eigen::Vector3d ab = mesh.vertices[b] - pa;
  const double length_sq = ab.squaredNorm();
  std::vector<std::pair<double, int>> on_edge;
  for (const int v : grid.Near(pa, mesh.vertices[b])) {
    if (v == a || v == b || v == c)
      continue;
    const Eigen::Vector3d& p = mesh.vertices[v];
    const double s = (p - pa).dot(ab) / length_sq;
    if (s <= 1e-9 || s >= 1.0 - 1e-9 || (pa + s * ab - p).norm() > tolerance)
      continue;
    on_edge.emplace_back(s, v);
  }
  std::sort(on_edge.begin(), on_edge.end());
  // A vertex closer than the tolerance to the last split point or to b would cut a sliver.
  const double min_step = tolerance / std::sqrt(length_sq);
  std::vector<int> ordered;
  double last = 0;
  for (const auto& [s, v] : on_edge) {
    if (s - last < min_step || 1.0 - s < min_step)
      continue;
    ordered.push_back(v);
    last = s;
  }
  return ordered;
}

/// Whether a corner is within `tolerance` of the line through the other two: such a triangle has
/// no surface to speak of, and splitting it again at its own corners would never end.
bool IsSliver(const TriangleMesh& mesh, const std::array<int, 3>& t, double tolerance) {
  const Eigen::Vector3d& a = mesh.vertices[t[0]];
  const Eigen::Vector3d& b = mesh.vertices[t[1]];
  const Eigen::Vector3d& c = mesh.vertices[t[2]];
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  return (b - a).cross(c - a).norm() <= tolerance * longest;  // Twice the area over the base.
}

double MedianEdgeLength(const TriangleMesh& mesh) {
  std::vector<double> lengths;
  lengths.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k)
      lengths.push_back((mesh.vertices[t[k]] - mesh.vertices[t[(k + 1) % 3]]).norm());
  }
  if (lengths.empty())
    return 1.0;
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  return lengths[lengths.size() / 2];
}

}  // namespace

void SplitTJunctions(TriangleMesh* mesh, double tolerance, int* splits) {
  const VertexGrid grid(mesh->vertices, tolerance, MedianEdgeLength(*mesh));  // Splits add none.
  // Each pass splits every triangle at most once. Real exports (an IFC file's window frames)
  // have vertices a hair from an edge and from a corner at once, where splits could go on for
  // ever; after kMaxPasses what is left only costs a border between two regions.
  constexpr int kMaxPasses = 16;
  // Only the pieces of the last pass's splits can have a vertex on an edge: the vertices are the
  // same, and the other triangles were looked at already.
  std::vector<bool> fresh(mesh->triangles.size(), true);
  bool changed = true;
  for (int pass = 0; pass < kMaxPasses && changed; ++pass) {
    changed = false;
    std::vector<std::array<int, 3>> result;
    std::vector<int> labels;
    std::vector<bool> result_fresh;
    auto keep = [&](const std::array<int, 3>& t, int label, bool is_fresh) {
      result.push_back(t);
      labels.push_back(label);
      result_fresh.push_back(is_fresh);
    };
    for (size_t ti = 0; ti < mesh->triangles.size(); ++ti) {
      const std::array<int, 3> t = mesh->triangles[ti];
      const int label = mesh->labels[ti];
      bool split = false;
      for (int k = 0; k < 3 && !split && fresh[ti]; ++k) {
        const std::vector<int> inside = VerticesOnEdge(*mesh, grid, t, k, tolerance);
        if (inside.empty())
          continue;
        // A fan from the opposite corner over the edge's pieces, wound as (a, b, c) was.
        const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
        int from = a;
        for (const int v : inside) {
          if (!IsSliver(*mesh, {from, v, c}, tolerance))
            keep({from, v, c}, label, true);
          from = v;
        }
        if (!IsSliver(*mesh, {from, b, c}, tolerance))
          keep({from, b, c}, label, true);
        *splits += static_cast<int>(inside.size());
        split = true;
      }
      if (!split)
        keep(t, label, false);
      changed = changed || split;
    }
    mesh->triangles = std::move(result);
    mesh->labels = std::move(labels);
    fresh = std::move(result_fresh);
  }
}

}  // namespace internal
}  // namespace mbfuse
