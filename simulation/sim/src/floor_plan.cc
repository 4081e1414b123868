// SPDX-License-Identifier: BSD-3-Clause
// The free floor of a storey, for walks through imported buildings (walkthrough.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "mbfuse/geometry/triangle_index.h"
#include "mbfuse/sim/walkthrough.h"

namespace mbfuse {
namespace {

constexpr double kAnkle = 0.15;  // Between these heights above the floor nothing may stand.
constexpr double kHead = 2.0;

/// The storey's floor and the height its free space reaches (the next storey, or 4 m up).
std::pair<double, double> StoreyBand(const Building& building, int storey) {
  const auto& storeys = building.storeys;
  if (storey < 0 || storey >= static_cast<int>(storeys.size()))
    throw std::invalid_argument("storey " + std::to_string(storey) +
                                " out of range: the building has " +
                                std::to_string(storeys.size()) + " storeys");
  const double floor = storeys[storey].elevation_m;
  const double top =
      storey + 1 < static_cast<int>(storeys.size()) ? storeys[storey + 1].elevation_m : floor + 4.0;
  return {floor, std::max(top, floor + kHead + 0.5)};
}

/// Marks the cells under every surface point between ankle and head height (sampled every 5 cm
/// over each triangle).
void MarkObstacles(const TriangleMesh& mesh,
                   double floor,
                   FloorPlan* plan,
                   std::vector<char>* blocked) {
  const double lo = floor + kAnkle, hi = floor + kHead;
  const double step = 0.05;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    if (std::max({a.z(), b.z(), c.z()}) < lo || std::min({a.z(), b.z(), c.z()}) > hi)
      continue;
    const double longest = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / step)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (i / double(n)) + (c - a) * (j / double(n));
        if (p.z() < lo || p.z() > hi)
          continue;
        const int x = static_cast<int>(std::lround((p.x() - plan->origin.x()) / plan->cell_m));
        const int y = static_cast<int>(std::lround((p.y() - plan->origin.y()) / plan->cell_m));
        if (x >= 0 && y >= 0 && x < plan->width && y < plan->height)
          (*blocked)[static_cast<size_t>(y * plan->width + x)] = 1;
      }
    }
  }
}

/// Two-pass chamfer distance (3-4 weights, in cells) from every blocked cell, in metres.
std::vector<float> Clearance(const std::vector<char>& blocked, int w, int h, double cell) {
  const float inf = std::numeric_limits<float>::max() / 4;
  std::vector<float> d(blocked.size());
  for (size_t i = 0; i < d.size(); ++i) d[i] = blocked[i] ? 0.0f : inf;
  auto relax = [&](int x, int y, int dx, int dy, float cost) {
    const int u = x + dx, v = y + dy;
    if (u < 0 || v < 0 || u >= w || v >= h)
      return;
    float& here = d[static_cast<size_t>(y * w + x)];
    here = std::min(here, d[static_cast<size_t>(v * w + u)] + cost);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      relax(x, y, -1, 0, 3), relax(x, y, 0, -1, 3), relax(x, y, -1, -1, 4), relax(x, y, 1, -1, 4);
    }
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x) {
      relax(x, y, 1, 0, 3), relax(x, y, 0, 1, 3), relax(x, y, 1, 1, 4), relax(x, y, -1, 1, 4);
    }
  for (float& v : d) v = static_cast<float>(v / 3.0 * cell);
  return d;
}

}  // namespace

FloorPlan MakeFloorPlan(const Building& building, int storey) {
  const auto [floor, top] = StoreyBand(building, storey);
  FloorPlan plan;
  plan.floor_z = floor;
  Eigen::AlignedBox2d box;
  for (const auto& v : building.mesh.vertices) {
    if (v.z() >= floor - 0.5 && v.z() <= top)
      box.extend(v.head<2>());
  }
  if (box.isEmpty())
    throw std::invalid_argument("storey " + std::to_string(storey) + " has no surface");
  plan.origin = box.min();
  plan.width = static_cast<int>(std::ceil(box.sizes().x() / plan.cell_m)) + 1;
  plan.height = static_cast<int>(std::ceil(box.sizes().y() / plan.cell_m)) + 1;
  // Inside: a floor within reach below a point at 1 m, something above it below the next storey.
  const TriangleIndex index(building.mesh);
  std::vector<char> blocked(static_cast<size_t>(plan.width * plan.height), 0);
  for (int i = 0; i < plan.width * plan.height; ++i) {
    const Eigen::Vector2d c = plan.Centre(i);
    const Eigen::Vector3d p(c.x(), c.y(), floor + 1.0);
    const RayHit down = index.Intersect(p, -Eigen::Vector3d::UnitZ(), 1.3);
    const RayHit up = index.Intersect(p, Eigen::Vector3d::UnitZ(), top - floor + 0.5);
    const bool on_floor =
        down.hit && building.mesh.Normal(static_cast<size_t>(down.triangle)).z() > 0.7;
    blocked[static_cast<size_t>(i)] = !(on_floor && up.hit);
  }
  MarkObstacles(building.mesh, floor, &plan, &blocked);
  plan.clearance_m = Clearance(blocked, plan.width, plan.height, plan.cell_m);
  return plan;
}

}  // namespace mbfuse
