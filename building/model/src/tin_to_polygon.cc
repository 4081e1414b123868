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

#include "t_junctions.h"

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

/// Weld, drop degenerate triangles and split T-junctions; labels follow their triangles (all 0
/// when there are none).
TriangleMesh Prepare(const TriangleMesh& input,
                     const std::vector<int>& labels,
                     const TinToPolygonOptions& o,
                     TinToPolygonReport* report) {
  TriangleMesh mesh = Weld(input, o.weld_tolerance_m, &report->welded_vertices);
  // Degenerate triangles (repeated vertices or zero area) carry no surface: drop them.
  std::vector<std::array<int, 3>> kept;
  std::vector<int> kept_labels;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    if (mesh.Area(i) > 1e-12) {
      kept.push_back(mesh.triangles[i]);
      kept_labels.push_back(labels.empty() ? 0 : labels[i]);
    } else {
      ++report->degenerate_triangles;
    }
  }
  mesh.triangles = kept;
  mesh.labels = kept_labels;
  if (mesh.triangles.empty())
    throw std::invalid_argument("TinToPolygon: every triangle is degenerate");
  internal::SplitTJunctions(&mesh, o.weld_tolerance_m * 10.0, &report->t_junction_splits);
  return mesh;
}

struct Regions {
  std::vector<int> of_triangle;
  std::vector<std::vector<int>> triangles;
  std::vector<Eigen::Vector3d> normals;  ///< The seed triangle's.
  std::vector<double> offsets;           ///< normal . x on the region's plane.
};

/// Region growing, breadth first (no recursion depth limit): neighbours across two-triangle edges
/// with the same label, a parallel normal and all vertices on the seed's plane. Triangles wound
/// against a coplanar neighbour are flipped.
Regions GrowRegions(const TinToPolygonOptions& o, TriangleMesh* mesh, TinToPolygonReport* report) {
  const size_t n = mesh->triangles.size();
  std::map<Edge, std::vector<int>> edge_triangles;
  for (size_t i = 0; i < n; ++i) {
    const auto& t = mesh->triangles[i];
    for (int k = 0; k < 3; ++k)
      edge_triangles[Undirected(t[k], t[(k + 1) % 3])].push_back(static_cast<int>(i));
  }
  report->non_manifold_edges = 0;
  for (const auto& [edge, triangles] : edge_triangles)
    report->non_manifold_edges += triangles.size() > 2;

  const double cos_tolerance = std::cos(o.normal_tolerance_deg * M_PI / 180.0);
  Regions regions;
  regions.of_triangle.assign(n, -1);
  for (size_t seed = 0; seed < n; ++seed) {
    if (regions.of_triangle[seed] >= 0)
      continue;
    const int id = static_cast<int>(regions.triangles.size());
    const Eigen::Vector3d normal = mesh->Normal(seed);
    const Eigen::Vector3d origin = mesh->vertices[mesh->triangles[seed][0]];
    regions.triangles.push_back({});
    regions.normals.push_back(normal);
    regions.offsets.push_back(normal.dot(origin));
    std::deque<int> queue = {static_cast<int>(seed)};
    regions.of_triangle[seed] = id;
    while (!queue.empty()) {
      const int i = queue.front();
      queue.pop_front();
      regions.triangles[id].push_back(i);
      const auto& t = mesh->triangles[i];
      for (int k = 0; k < 3; ++k) {
        const auto& neighbours = edge_triangles[Undirected(t[k], t[(k + 1) % 3])];
        if (neighbours.size() != 2)
          continue;  // Border or non-manifold edge: regions stop here.
        for (int j : neighbours) {
          if (regions.of_triangle[j] >= 0 || mesh->labels[j] != mesh->labels[seed])
            continue;
          const double alignment = mesh->Normal(j).dot(normal);
          bool coplanar = true;
          for (int v : mesh->triangles[j])
            coplanar = coplanar &&
                       std::abs((mesh->vertices[v] - origin).dot(normal)) <= o.plane_tolerance_m;
          if (!coplanar)
            continue;
          if (alignment <= -cos_tolerance) {  // Wound the other way: repair by flipping.
            std::swap(mesh->triangles[j][1], mesh->triangles[j][2]);
            ++report->flipped_triangles;
          } else if (alignment < cos_tolerance) {
            continue;
          }
          regions.of_triangle[j] = id;
          queue.push_back(j);
        }
      }
    }
  }
  report->regions = static_cast<int>(regions.triangles.size());
  return regions;
}

/// Moves each shallow relief (a region parallel to a larger "host" region, within `relief_m` of
/// its plane, joined to it by strips perpendicular to it) onto the host's plane, so the strips
/// collapse to zero area. A relief is left alone where moving its vertices would bend a face that
/// is neither the relief nor perpendicular to the host. Each moved relief gets a label of its own
/// so it stays a face. Returns the number moved.
int FlattenReliefs(const TinToPolygonOptions& o, const Regions& regions, TriangleMesh* mesh) {
  const size_t count = regions.triangles.size();
  const double cos_tolerance = std::cos(o.normal_tolerance_deg * M_PI / 180.0);
  const double sin_tolerance = std::sin(o.normal_tolerance_deg * M_PI / 180.0);
  std::vector<std::set<int>> vertex_regions(mesh->vertices.size());
  std::vector<std::vector<int>> vertex_triangles(mesh->vertices.size());
  std::vector<std::set<int>> region_vertices(count);
  std::vector<double> area(count, 0.0);
  for (size_t t = 0; t < mesh->triangles.size(); ++t) {
    const int r = regions.of_triangle[t];
    area[r] += mesh->Area(t);
    for (int v : mesh->triangles[t]) {
      vertex_regions[v].insert(r);
      vertex_triangles[v].push_back(static_cast<int>(t));
      region_vertices[r].insert(v);
    }
  }
  std::vector<std::set<int>> neighbours(count);  // Regions sharing a vertex.
  for (size_t r = 0; r < count; ++r) {
    for (int v : region_vertices[r])
      neighbours[r].insert(vertex_regions[v].begin(), vertex_regions[v].end());
    neighbours[r].erase(static_cast<int>(r));
  }
  // A strip of host `w`: perpendicular to it and no deeper than the relief limit.
  auto is_strip = [&](int s, const Eigen::Vector3d& n) {
    if (std::abs(regions.normals[s].dot(n)) > sin_tolerance)
      return false;
    double low = 1e300, high = -1e300;
    for (int v : region_vertices[s]) {
      low = std::min(low, n.dot(mesh->vertices[v]));
      high = std::max(high, n.dot(mesh->vertices[v]));
    }
    return high - low <= o.flatten_relief_m + o.plane_tolerance_m;
  };

  std::vector<bool> moved(mesh->vertices.size(), false);
  int flattened = 0;
  int next_label = 1 + *std::max_element(mesh->labels.begin(), mesh->labels.end());
  for (size_t r = 0; r < count; ++r) {
    const Eigen::Vector3d& p = mesh->vertices[*region_vertices[r].begin()];
    int host = -1;
    double best_depth = o.flatten_relief_m;
    for (int s : neighbours[r]) {
      for (int w : neighbours[s]) {
        if (w == static_cast<int>(r) || area[w] <= area[r] ||
            regions.normals[w].dot(regions.normals[r]) < cos_tolerance ||
            !is_strip(s, regions.normals[w]))
          continue;
        const double depth = std::abs(regions.normals[w].dot(p) - regions.offsets[w]);
        if (depth > o.plane_tolerance_m && depth <= best_depth) {
          best_depth = depth;
          host = w;
        }
      }
    }
    if (host < 0)
      continue;
    const Eigen::Vector3d& n = regions.normals[host];
    bool safe = true;
    for (int v : region_vertices[r]) {
      safe = safe && !moved[v];
      for (int t : vertex_triangles[v]) {
        safe = safe && (regions.of_triangle[t] == static_cast<int>(r) ||
                        std::abs(mesh->Normal(t).dot(n)) <= sin_tolerance);
      }
    }
    if (!safe)
      continue;
    for (int v : region_vertices[r]) {
      mesh->vertices[v] -= (n.dot(mesh->vertices[v]) - regions.offsets[host]) * n;
      moved[v] = true;
    }
    for (int t : regions.triangles[r]) mesh->labels[t] = next_label;
    ++next_label;
    ++flattened;
  }
  return flattened;
}

/// Each region's outlines: its directed edges that its other triangles do not use in reverse,
/// chained into loops; the largest is the face, the rest (holes) are faces of their own unless
/// another region's face fills them exactly.
PolygonModel Outlines(const TriangleMesh& mesh,
                      const Regions& regions,
                      const TinToPolygonOptions& o,
                      TinToPolygonReport* report) {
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
  report->holes = 0;
  std::vector<std::pair<std::vector<int>, std::string>> outer, holes;
  for (size_t r = 0; r < regions.triangles.size(); ++r) {
    std::set<Edge> directed;
    for (int i : regions.triangles[r]) {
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
    const Eigen::Vector3d& normal = regions.normals[r];
    std::sort(loops.begin(), loops.end(), [&](const auto& a, const auto& b) {
      return std::abs(LoopArea(a, mesh.vertices, normal)) >
             std::abs(LoopArea(b, mesh.vertices, normal));
    });
    for (size_t l = 0; l < loops.size(); ++l) {
      if (LoopArea(loops[l], mesh.vertices, normal) < 0.0)
        std::reverse(loops[l].begin(), loops[l].end());  // Holes run the other way.
      const std::string name =
          "region_" + std::to_string(r) + (l == 0 ? "" : "_inner_" + std::to_string(l));
      (l == 0 ? outer : holes).push_back({loops[l], name});
    }
  }
  // A hole that another region fills exactly (a flattened relief in it) is that region's face.
  auto key = [](std::vector<int> loop) {
    std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
    std::vector<int> reversed(loop.rbegin(), loop.rend());
    std::rotate(
        reversed.begin(), std::min_element(reversed.begin(), reversed.end()), reversed.end());
    return std::min(loop, reversed);
  };
  std::set<std::vector<int>> filled;
  for (const auto& [loop, name] : outer) filled.insert(key(loop));
  for (const auto& [loop, name] : holes) {
    if (filled.insert(key(loop)).second) {
      outer.push_back({loop, name});
      ++report->holes;
    }
  }
  for (const auto& [loop, name] : outer) {
    PolygonFace face;
    face.name = name;
    for (int v : loop) face.vertices.push_back(point(v));
    model.faces.push_back(face);
  }
  return model;
}

}  // namespace

PolygonModel TinToPolygon(const TriangleMesh& input,
                          const TinToPolygonOptions& o,
                          TinToPolygonReport* report_out) {
  TinToPolygonReport report;
  if (input.triangles.empty())
    throw std::invalid_argument("TinToPolygon: the mesh has no triangles");
  ValidateMesh(input, "TinToPolygon");
  const bool labels = o.split_by_label && !input.labels.empty();
  TriangleMesh mesh = Prepare(input, labels ? input.labels : std::vector<int>{}, o, &report);
  Regions regions = GrowRegions(o, &mesh, &report);
  if (o.flatten_relief_m > 0.0) {
    report.flattened_reliefs = FlattenReliefs(o, regions, &mesh);
    if (report.flattened_reliefs > 0) {
      // The strips between a relief and its host now have zero area: prepare and grow again.
      TinToPolygonReport again;
      mesh = Prepare(mesh, mesh.labels, o, &again);
      report.collapsed_triangles = again.degenerate_triangles;
      regions = GrowRegions(o, &mesh, &again);
      report.regions = again.regions;
      report.flipped_triangles += again.flipped_triangles;
    }
  }
  PolygonModel model = Outlines(mesh, regions, o, &report);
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
