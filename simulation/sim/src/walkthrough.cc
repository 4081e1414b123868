// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/walkthrough.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>

namespace mbfuse {
namespace {

Material MaterialOf(ElementKind kind, const Eigen::Vector3d& normal) {
  switch (kind) {
    case ElementKind::kSlab:
    case ElementKind::kRoof:
    case ElementKind::kCovering:
      if (normal.z() > 0.7)
        return Material::kFloor;
      if (normal.z() < -0.7)
        return Material::kCeiling;
      return Material::kWall;
    case ElementKind::kWindow:
    case ElementKind::kStair:
    case ElementKind::kRailing:
    case ElementKind::kMember:
    case ElementKind::kPlate:
      return Material::kDoorFrame;
    case ElementKind::kFurniture:
      return Material::kDoorLeaf;
    default:
      return Material::kWall;
  }
}

void AppendWithMaterials(const TriangleMesh& from, TriangleMesh* to) {
  const int base = static_cast<int>(to->vertices.size());
  to->vertices.insert(to->vertices.end(), from.vertices.begin(), from.vertices.end());
  for (size_t i = 0; i < from.triangles.size(); ++i) {
    const auto kind = static_cast<ElementKind>(from.labels[i]);
    if (kind == ElementKind::kDoor)
      continue;  // Doors open: a walk goes through them.
    const auto& t = from.triangles[i];
    to->triangles.push_back({base + t[0], base + t[1], base + t[2]});
    to->labels.push_back(static_cast<int>(MaterialOf(kind, from.Normal(i))));
  }
}

/// Dijkstra over the free cells (8 neighbours), each step dearer near walls: the path keeps to
/// the middle of rooms and doorways. Returns the cells from `from` to `to`, or none.
std::vector<int> CentredPath(const FloorPlan& plan,
                             const std::vector<char>& free,
                             int from,
                             int to) {
  const int w = plan.width;
  std::vector<double> cost(free.size(), std::numeric_limits<double>::infinity());
  std::vector<int> previous(free.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  cost[static_cast<size_t>(from)] = 0;
  queue.push({0.0, from});
  while (!queue.empty()) {
    const auto [c, i] = queue.top();
    queue.pop();
    if (c > cost[static_cast<size_t>(i)])
      continue;
    if (i == to)
      break;
    const int x = i % w, y = i / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = x + dx, v = y + dy;
        if ((dx == 0 && dy == 0) || u < 0 || v < 0 || u >= w || v >= plan.height)
          continue;
        const int j = v * w + u;
        if (!free[static_cast<size_t>(j)])
          continue;
        const double near_wall = std::max(0.0, 1.2 - plan.clearance_m[static_cast<size_t>(j)]);
        const double step = std::hypot(dx, dy) * (1.0 + 4.0 * near_wall);
        if (c + step < cost[static_cast<size_t>(j)]) {
          cost[static_cast<size_t>(j)] = c + step;
          previous[static_cast<size_t>(j)] = i;
          queue.push({c + step, j});
        }
      }
    }
  }
  std::vector<int> path;
  for (int i = to; i >= 0; i = previous[static_cast<size_t>(i)]) {
    path.push_back(i);
    if (i == from)
      break;
  }
  if (path.back() != from)
    return {};
  std::reverse(path.begin(), path.end());
  return path;
}

/// Geodesic distance (4 neighbours, cells) from `from` over the free cells; -1 where unreachable.
std::vector<int> Reach(const FloorPlan& plan, const std::vector<char>& free, int from) {
  std::vector<int> d(free.size(), -1);
  std::queue<int> queue;
  d[static_cast<size_t>(from)] = 0;
  queue.push(from);
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop();
    const int x = i % plan.width, y = i / plan.width;
    const int next[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& n : next) {
      const int u = x + n[0], v = y + n[1];
      const int j = v * plan.width + u;
      if (u < 0 || v < 0 || u >= plan.width || v >= plan.height || !free[static_cast<size_t>(j)] ||
          d[static_cast<size_t>(j)] >= 0)
        continue;
      d[static_cast<size_t>(j)] = d[static_cast<size_t>(i)] + 1;
      queue.push(j);
    }
  }
  return d;
}

/// The places to walk to: the most open cell, then again and again the open cell farthest (by
/// the way there) from those chosen; in that order, which goes out to the far rooms first.
std::vector<int> Destinations(const FloorPlan& plan, const std::vector<char>& free, int rooms) {
  const auto& clear = plan.clearance_m;
  const int start = static_cast<int>(std::max_element(clear.begin(), clear.end()) - clear.begin());
  std::vector<int> chosen = {start};
  std::vector<int> nearest = Reach(plan, free, start);
  const double open = std::min(0.8, 0.6 * clear[static_cast<size_t>(start)]);
  while (static_cast<int>(chosen.size()) < rooms + 1) {
    int best = -1;
    for (size_t i = 0; i < free.size(); ++i) {
      if (nearest[i] > 0 && clear[i] >= open &&
          (best < 0 || nearest[i] > nearest[static_cast<size_t>(best)]))
        best = static_cast<int>(i);
    }
    if (best < 0 || nearest[static_cast<size_t>(best)] * plan.cell_m < 2.0)
      break;  // Every open place is within 2 m of one chosen.
    chosen.push_back(best);
    const std::vector<int> d = Reach(plan, free, best);
    for (size_t i = 0; i < free.size(); ++i) {
      if (d[i] >= 0 && d[i] < nearest[i])
        nearest[i] = d[i];
    }
  }
  return chosen;
}

double Unwrap(double yaw_deg, double previous_deg) {
  while (yaw_deg - previous_deg > 180.0) yaw_deg -= 360.0;
  while (yaw_deg - previous_deg < -180.0) yaw_deg += 360.0;
  return yaw_deg;
}

}  // namespace

Building BuildingFromImport(const std::string& path, bool furniture) {
  ImportOptions options;
  options.tracked_kinds.erase(
      std::remove(options.tracked_kinds.begin(), options.tracked_kinds.end(), ElementKind::kDoor),
      options.tracked_kinds.end());
  const ImportedBuilding imported = ImportBuilding(path, options);
  Building building;
  AppendWithMaterials(imported.mesh, &building.mesh);
  if (furniture)
    AppendWithMaterials(imported.furniture, &building.mesh);
  building.wireframe = imported.model;
  building.storeys = imported.storeys;
  if (building.storeys.empty())
    building.storeys.push_back({"ground", 0.0});  // A mesh file: its floor at z = 0.
  return building;
}

Scenario MakeWalkThrough(const Building& building, const WalkOptions& o) {
  const FloorPlan plan = MakeFloorPlan(building, o.storey);
  std::vector<char> free(plan.clearance_m.size());
  for (size_t i = 0; i < free.size(); ++i) free[i] = plan.clearance_m[i] >= o.clearance_m;
  if (std::none_of(free.begin(), free.end(), [](char f) { return f != 0; }))
    throw std::invalid_argument("storey " + std::to_string(o.storey) + ": no free floor " +
                                std::to_string(o.clearance_m) +
                                " m from every surface, under a ceiling (a roof?)");
  const std::vector<int> places = Destinations(plan, free, o.rooms);
  // The tour there and back, cell by cell.
  std::vector<int> cells = {places.front()};
  std::vector<int> order(places.begin(), places.end());
  for (auto it = places.rbegin() + 1; it != places.rend(); ++it) order.push_back(*it);
  for (size_t k = 1; k < order.size(); ++k) {
    const std::vector<int> leg = CentredPath(plan, free, cells.back(), order[k]);
    cells.insert(cells.end(), leg.begin() + (leg.empty() ? 0 : 1), leg.end());
  }
  // Keys every 0.5 m of the way, looking along it and to either side.
  Scenario s;
  s.name = "walkthrough";
  s.description = "a walk through " + std::to_string(places.size()) + " places of storey " +
                  building.storeys[static_cast<size_t>(o.storey)].name;
  s.init_door = -1;
  const double z = plan.floor_z + o.eye_height_m;
  double t = 1.0, previous_yaw = 0.0;
  const int stride = std::max(1, static_cast<int>(std::lround(0.5 / plan.cell_m)));
  std::vector<Eigen::Vector2d> points;
  for (size_t k = 0; k < cells.size(); k += static_cast<size_t>(stride))
    points.push_back(plan.Centre(cells[k]));
  if (points.size() < 2)
    throw std::invalid_argument("storey " + std::to_string(o.storey) + ": nowhere to walk");
  for (int lap = 0; t < o.duration_s + 1.0; ++lap) {
    for (size_t k = 0; k < points.size() && t < o.duration_s + 1.0; ++k) {
      const size_t i = lap % 2 == 0 ? k : points.size() - 1 - k;
      const size_t ahead = lap % 2 == 0 ? std::min(i + 2, points.size() - 1) : (i >= 2 ? i - 2 : 0);
      const Eigen::Vector2d along = points[ahead] - points[i];
      const double heading =
          along.norm() > 1e-6 ? std::atan2(along.y(), along.x()) * 180.0 / M_PI : previous_yaw;
      const double yaw = Unwrap(
          heading + o.look_around_deg * std::sin(2 * M_PI * t / o.look_period_s), previous_yaw);
      if (!s.keys.empty()) {
        const double step = (points[i] - s.keys.back().position.head<2>()).norm();
        t += step > 1e-6 ? step / o.speed_m_s : 1.5;  // At the end of the way, turn round.
      }
      s.keys.push_back({s.keys.empty() ? 0.0 : t, {points[i].x(), points[i].y(), z}, yaw, -8.0});
      previous_yaw = yaw;
    }
  }
  return s;
}

}  // namespace mbfuse
