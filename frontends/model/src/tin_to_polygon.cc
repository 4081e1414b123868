// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/tin_to_polygon.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <stdexcept>

#include <Eigen/Geometry>

namespace mbfuse {
namespace {

using Edge = std::pair<int, int>;
Edge Undirected(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

/// Merges vertices closer than `tolerance` (grid hashing), returning the remapped mesh.
TriangleMesh Weld(const TriangleMesh& in, double tolerance, int* welded) {
  TriangleMesh out;
  std::map<std::array<int64_t, 3>, int> cells;
  std::vector<int> remap(in.vertices.size());
  for (size_t i = 0; i < in.vertices.size(); ++i) {
    const Eigen::Vector3d& v = in.vertices[i];
    const std::array<int64_t, 3> key = {std::llround(v.x() / tolerance),
                                        std::llround(v.y() / tolerance),
                                        std::llround(v.z() / tolerance)};
    const auto it = cells.find(key);
    if (it != cells.end()) {
      remap[i] = it->second;
      ++*welded;
    } else {
      remap[i] = static_cast<int>(out.vertices.size());
      cells.emplace(key, remap[i]);
      out.vertices.push_back(v);
    }
  }
  for (const auto& t : in.triangles)
    out.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  return out;
}

/// Splits triangles where a vertex lies inside one of their edges (T-junctions), until none is
/// left.
void SplitTJunctions(TriangleMesh* mesh, double tolerance, int* splits) {
  bool changed = true;
  while (changed) {
    changed = false;
    std::vector<std::array<int, 3>> result;
    std::vector<int> labels;
    for (size_t ti = 0; ti < mesh->triangles.size(); ++ti) {
      const auto& t = mesh->triangles[ti];
      const int label = mesh->labels[ti];
      bool split = false;
      for (int k = 0; k < 3 && !split; ++k) {
        const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
        const Eigen::Vector3d& pa = mesh->vertices[a];
        const Eigen::Vector3d& pb = mesh->vertices[b];
        const Eigen::Vector3d ab = pb - pa;
        const double length_sq = ab.squaredNorm();
        for (size_t v = 0; v < mesh->vertices.size(); ++v) {
          if (static_cast<int>(v) == a || static_cast<int>(v) == b || static_cast<int>(v) == c)
            continue;
          const Eigen::Vector3d& p = mesh->vertices[v];
          const double s = (p - pa).dot(ab) / length_sq;
          if (s <= 1e-9 || s >= 1.0 - 1e-9)
            continue;
          if ((pa + s * ab - p).norm() > tolerance)
            continue;
          result.push_back({a, static_cast<int>(v), c});  // Same winding as (a, b, c).
          result.push_back({static_cast<int>(v), b, c});
          labels.push_back(label);
          labels.push_back(label);
          split = true;
          ++*splits;
          break;
        }
      }
      if (!split) {
        result.push_back(t);
        labels.push_back(label);
      }
      changed = changed || split;
    }
    mesh->triangles = result;
    mesh->labels = labels;
  }
}

/// Chains directed boundary edges into closed loops.
std::vector<std::vector<int>> Loops(std::multimap<int, int> next) {
  std::vector<std::vector<int>> loops;
  while (!next.empty()) {
    std::vector<int> loop;
    const int start = next.begin()->first;
    int current = start;
    while (true) {
      const auto it = next.find(current);
      if (it == next.end())
        break;  // Open chain (non-manifold input): keep what there is.
      loop.push_back(current);
      current = it->second;
      next.erase(it);
      if (current == start)
        break;
    }
    if (loop.size() >= 3)
      loops.push_back(loop);
  }
  return loops;
}

std::vector<int> DropCollinear(const std::vector<int>& loop,
                               const std::vector<Eigen::Vector3d>& points,
                               double tolerance) {
  std::vector<int> kept = loop;
  bool changed = true;
  while (changed && kept.size() > 3) {
    changed = false;
    for (size_t i = 0; i < kept.size() && kept.size() > 3; ++i) {
      const Eigen::Vector3d& prev = points[kept[(i + kept.size() - 1) % kept.size()]];
      const Eigen::Vector3d& p = points[kept[i]];
      const Eigen::Vector3d& next = points[kept[(i + 1) % kept.size()]];
      const Eigen::Vector3d d = (next - prev).normalized();
      if (((p - prev) - (p - prev).dot(d) * d).norm() < tolerance) {
        kept.erase(kept.begin() + static_cast<long>(i));
        changed = true;
      }
    }
  }
  return kept;
}

double LoopArea(const std::vector<int>& loop,
                const std::vector<Eigen::Vector3d>& points,
                const Eigen::Vector3d& n) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < loop.size(); ++k)
    sum += points[loop[k]].cross(points[loop[(k + 1) % loop.size()]]);
  return 0.5 * sum.dot(n);
}

}  // namespace

PolygonModel TinToPolygon(const TriangleMesh& input,
                          const TinToPolygonOptions& o,
                          TinToPolygonReport* report_out) {
  TinToPolygonReport report;
  if (input.triangles.empty())
    throw std::invalid_argument("TinToPolygon: the mesh has no triangles");
  ValidateMesh(input, "TinToPolygon");
  TriangleMesh mesh = Weld(input, o.weld_tolerance_m, &report.welded_vertices);
  const bool labels = o.split_by_label && !input.labels.empty();
  // Degenerate triangles (repeated vertices or zero area) carry no surface: drop them.
  std::vector<std::array<int, 3>> kept;
  std::vector<int> kept_labels;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    if (mesh.Area(i) > 1e-12) {
      kept.push_back(mesh.triangles[i]);
      kept_labels.push_back(labels ? input.labels[i] : 0);
    } else {
      ++report.degenerate_triangles;
    }
  }
  mesh.triangles = kept;
  mesh.labels = kept_labels;
  if (mesh.triangles.empty())
    throw std::invalid_argument("TinToPolygon: every triangle is degenerate");
  SplitTJunctions(&mesh, o.weld_tolerance_m * 10.0, &report.t_junction_splits);

  const size_t n = mesh.triangles.size();
  std::map<Edge, std::vector<int>> edge_triangles;
  for (size_t i = 0; i < n; ++i) {
    const auto& t = mesh.triangles[i];
    for (int k = 0; k < 3; ++k)
      edge_triangles[Undirected(t[k], t[(k + 1) % 3])].push_back(static_cast<int>(i));
  }
  for (const auto& [edge, triangles] : edge_triangles)
    report.non_manifold_edges += triangles.size() > 2;

  // Region growing, breadth first (no recursion depth limit).
  const double cos_tolerance = std::cos(o.normal_tolerance_deg * M_PI / 180.0);
  std::vector<int> region(n, -1);
  std::vector<std::vector<int>> regions;
  std::vector<Eigen::Vector3d> region_normals;
  for (size_t seed = 0; seed < n; ++seed) {
    if (region[seed] >= 0)
      continue;
    const int id = static_cast<int>(regions.size());
    const Eigen::Vector3d normal = mesh.Normal(seed);
    const Eigen::Vector3d origin = mesh.vertices[mesh.triangles[seed][0]];
    regions.push_back({});
    region_normals.push_back(normal);
    std::deque<int> queue = {static_cast<int>(seed)};
    region[seed] = id;
    while (!queue.empty()) {
      const int i = queue.front();
      queue.pop_front();
      regions[id].push_back(i);
      const auto& t = mesh.triangles[i];
      for (int k = 0; k < 3; ++k) {
        const auto& neighbours = edge_triangles[Undirected(t[k], t[(k + 1) % 3])];
        if (neighbours.size() != 2)
          continue;  // Border or non-manifold edge: regions stop here.
        for (int j : neighbours) {
          if (region[j] >= 0 || mesh.labels[j] != mesh.labels[seed])
            continue;
          const double alignment = mesh.Normal(j).dot(normal);
          bool coplanar = true;
          for (int v : mesh.triangles[j])
            coplanar = coplanar &&
                       std::abs((mesh.vertices[v] - origin).dot(normal)) <= o.plane_tolerance_m;
          if (!coplanar)
            continue;
          if (alignment <= -cos_tolerance) {  // Wound the other way: repair by flipping.
            std::swap(mesh.triangles[j][1], mesh.triangles[j][2]);
            ++report.flipped_triangles;
          } else if (alignment < cos_tolerance) {
            continue;
          }
          region[j] = id;
          queue.push_back(j);
        }
      }
    }
  }
  report.regions = static_cast<int>(regions.size());

  // Outlines: directed edges of a region that its other triangles do not use in reverse.
  PolygonModel model;
  std::map<int, int> point_index;
  auto point = [&](int v) {
    const auto it = point_index.find(v);
    if (it != point_index.end())
      return it->second;
    const int index = static_cast<int>(model.points.size());
    model.points.push_back(mesh.vertices[v]);
    point_index.emplace(v, index);
    return index;
  };
  for (size_t r = 0; r < regions.size(); ++r) {
    std::set<Edge> directed;
    for (int i : regions[r]) {
      const auto& t = mesh.triangles[i];
      for (int k = 0; k < 3; ++k) directed.insert({t[k], t[(k + 1) % 3]});
    }
    std::multimap<int, int> next;
    for (const Edge& e : directed) {
      if (!directed.count({e.second, e.first}))
        next.emplace(e.first, e.second);
    }
    std::vector<std::vector<int>> loops = Loops(next);
    for (auto& loop : loops) loop = DropCollinear(loop, mesh.vertices, o.collinear_tolerance_m);
    // The outer loop has the largest area; the rest are holes (or, for a region that touches
    // itself, further outlines), each written as a face.
    std::sort(loops.begin(), loops.end(), [&](const auto& a, const auto& b) {
      return std::abs(LoopArea(a, mesh.vertices, region_normals[r])) >
             std::abs(LoopArea(b, mesh.vertices, region_normals[r]));
    });
    for (size_t l = 0; l < loops.size(); ++l) {
      PolygonFace face;
      face.name = "region_" + std::to_string(r) + (l == 0 ? "" : "_inner_" + std::to_string(l));
      for (int v : loops[l]) face.vertices.push_back(point(v));
      if (LoopArea(loops[l], mesh.vertices, region_normals[r]) < 0.0) {
        std::reverse(face.vertices.begin(), face.vertices.end());  // Holes run the other way.
      }
      if (l > 0)
        ++report.holes;
      model.faces.push_back(face);
    }
  }
  if (report_out)
    *report_out = report;
  return model;
}

void WriteWrl(const std::string& path, const PolygonModel& model) {
  ValidatePolygonModel(model, path);
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("cannot write " + path);
  out << std::setprecision(9) << "#VRML V2.0 utf8\n\nDEF model Group {\n  children [\n";
  for (const PolygonFace& face : model.faces) {
    out << "    Shape { geometry IndexedFaceSet {\n      coord Coordinate { point [\n";
    for (int v : face.vertices) {
      const auto& p = model.points[v];
      out << "        " << p.x() << ' ' << p.y() << ' ' << p.z() << ",\n";
    }
    out << "      ] }\n      coordIndex [ ";
    for (size_t k = 0; k < face.vertices.size(); ++k) out << k << ", ";
    out << "-1 ]\n    } }\n";
  }
  out << "  ]\n}\n";
  if (!out)
    throw std::runtime_error("error while writing " + path);
}

}  // namespace mbfuse
