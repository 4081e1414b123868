// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/world_changes.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

#include <Eigen/Geometry>

#include "mbfuse/common/random.h"

namespace mbfuse {
namespace {

using Eigen::Vector3d;

/// A plane of the mesh, to centimetres: its normal and its offset along it.
using PlaneKey = std::tuple<long, long, long, long>;

PlaneKey PlaneOf(const TriangleMesh& mesh, size_t t) {
  const Vector3d n = mesh.Normal(t);
  const Vector3d& p = mesh.vertices[static_cast<size_t>(mesh.triangles[t][0])];
  return {std::lround(n.x() * 100),
          std::lround(n.y() * 100),
          std::lround(n.z() * 100),
          std::lround(n.dot(p) * 100)};
}

void PaintPlainWalls(double fraction, uint64_t seed, Building* b, WorldChangeReport* report) {
  std::map<PlaneKey, bool> plain;
  SplitMix64 rng(MixBits(seed ^ 0x91A1));
  for (size_t t = 0; t < b->mesh.triangles.size(); ++t) {
    if (b->mesh.labels[t] != static_cast<int>(Material::kWall))
      continue;
    // The first triangle of a plane decides it, in the mesh's order: the same planes for a seed.
    const auto [it, first] = plain.emplace(PlaneOf(b->mesh, t), false);
    if (first)
      it->second = rng.Uniform() < fraction;
    if (it->second)
      b->mesh.labels[t] = static_cast<int>(Material::kPlainWall);
  }
  report->wall_planes = static_cast<int>(plain.size());
  report->plain_wall_planes = static_cast<int>(
      std::count_if(plain.begin(), plain.end(), [](const auto& p) { return p.second; }));
}

void AddBox(const ClutterBox& box, TriangleMesh* mesh) {
  const Vector3d& c = box.corner;
  const Vector3d x(box.size.x(), 0, 0), y(0, box.size.y(), 0), z(0, 0, box.size.z());
  const Material m = Material::kClutter;
  AddRectangle(c + z, x, y, Vector3d::UnitZ(), m, mesh);  // Top, then the four sides.
  AddRectangle(c, x, z, -Vector3d::UnitY(), m, mesh);
  AddRectangle(c + y, x, z, Vector3d::UnitY(), m, mesh);
  AddRectangle(c, y, z, -Vector3d::UnitX(), m, mesh);
  AddRectangle(c + x, y, z, Vector3d::UnitX(), m, mesh);
}

/// Boxes against the four long walls of the synthetic building's south and north corridors,
/// clear of the doors and of each other, at most half the corridor deep.
void PlaceClutter(int count, uint64_t seed, Building* b, WorldChangeReport* report) {
  const BuildingOptions& o = b->options;
  const double w = o.corridor_width_m;
  struct Wall {
    double y;
    double into;  // +1: the corridor is towards +y.
  };
  const std::vector<Wall> walls = {{0.0, 1}, {w, -1}, {o.width_m - w, 1}, {o.width_m, -1}};
  SplitMix64 rng(MixBits(seed ^ 0xC1A7));
  auto overlaps = [](const ClutterBox& p, const ClutterBox& q, double gap) {
    for (int k = 0; k < 2; ++k) {
      if (p.corner[k] + p.size[k] + gap <= q.corner[k] ||
          q.corner[k] + q.size[k] + gap <= p.corner[k])
        return false;
    }
    return true;
  };
  std::vector<ClutterBox> doorways;  // Each door's opening and the floor before it, kept clear.
  for (const Door& door : b->doors) {
    const Vector3d lo = door.corners[0].cwiseMin(door.corners[1]) - Vector3d(0.3, 0.6, 0);
    const Vector3d hi = door.corners[0].cwiseMax(door.corners[1]) + Vector3d(0.3, 0.6, 0);
    doorways.push_back({lo, hi - lo});
  }
  for (int tries = 0; static_cast<int>(report->boxes.size()) < count && tries < 100 * count;
       ++tries) {
    const Wall& wall = walls[static_cast<size_t>(rng.Next() % walls.size())];
    ClutterBox box;
    box.size = {0.4 + 0.8 * rng.Uniform(),
                std::min(0.3 + 0.2 * rng.Uniform(), 0.5 * w - 0.2),
                0.4 + 1.0 * rng.Uniform()};
    const double x = w + 0.2 + (o.length_m - 2 * w - 0.4 - box.size.x()) * rng.Uniform();
    box.corner = {x, wall.into > 0 ? wall.y : wall.y - box.size.y(), 0.0};
    const bool blocked =
        std::any_of(doorways.begin(),
                    doorways.end(),
                    [&](const ClutterBox& d) { return overlaps(box, d, 0.0); }) ||
        std::any_of(report->boxes.begin(), report->boxes.end(), [&](const ClutterBox& other) {
          return overlaps(box, other, 0.3);
        });
    if (blocked)
      continue;
    report->boxes.push_back(box);
    AddBox(box, &b->mesh);
  }
}

std::vector<PolygonFace>::iterator FaceNamed(const std::string& name, PolygonModel* model) {
  return std::find_if(model->faces.begin(), model->faces.end(), [&](const PolygonFace& f) {
    return f.name == name;
  });
}

int MoveModelWall(const std::string& name, double offset_m, PolygonModel* model) {
  const auto named = FaceNamed(name, model);
  if (named == model->faces.end())
    throw std::invalid_argument("model_error_wall: the model has no face named '" + name + "'");
  const size_t index = static_cast<size_t>(named - model->faces.begin());
  const Vector3d n = model->Normal(index);
  const double d = n.dot(model->points[static_cast<size_t>(named->vertices[0])]);
  std::set<int> moved;  // Each point once, though faces never share them in this building.
  int faces = 0;
  for (const PolygonFace& face : model->faces) {
    const bool in_plane = std::all_of(face.vertices.begin(), face.vertices.end(), [&](int v) {
      return std::abs(n.dot(model->points[static_cast<size_t>(v)]) - d) < 1e-6;
    });
    if (!in_plane)
      continue;
    ++faces;
    moved.insert(face.vertices.begin(), face.vertices.end());
  }
  for (int v : moved) model->points[static_cast<size_t>(v)] += offset_m * n;
  return faces;
}

/// Takes the door `name` out of the model: its face goes, and its wall's outline, which ran up
/// and around the opening, runs straight along the floor past it (the head's two corners go).
void RemoveModelDoor(const std::string& name, PolygonModel* model) {
  const auto door = FaceNamed(name, model);
  if (name.rfind("door_", 0) != 0 || door == model->faces.end())
    throw std::invalid_argument("model_missing_door: the model has no door named '" + name + "'");
  std::vector<Vector3d> corners;
  for (int v : door->vertices) corners.push_back(model->points[static_cast<size_t>(v)]);
  const double top =
      std::max_element(corners.begin(), corners.end(), [](const Vector3d& a, const Vector3d& b) {
        return a.z() < b.z();
      })->z();
  std::vector<Vector3d> head;  // The door's two top corners.
  std::copy_if(corners.begin(), corners.end(), std::back_inserter(head), [&](const Vector3d& p) {
    return p.z() > top - 1e-9;
  });
  model->faces.erase(door);
  auto is_head = [&](int v) {
    return std::any_of(head.begin(), head.end(), [&](const Vector3d& h) {
      return (model->points[static_cast<size_t>(v)] - h).norm() < 1e-9;
    });
  };
  for (PolygonFace& face : model->faces) {
    if (std::count_if(face.vertices.begin(), face.vertices.end(), is_head) != 2)
      continue;
    face.vertices.erase(std::remove_if(face.vertices.begin(), face.vertices.end(), is_head),
                        face.vertices.end());
    return;
  }
  throw std::logic_error("model_missing_door: no wall runs around " + name);
}

/// The model's partition stub: from the south outer wall (y = 0) into the corridor, midway
/// between the wall's second and third doors (x 9.5 and 14.0 m), 0.1 m thick, floor to ceiling.
int AddModelWallStub(const BuildingOptions& o, PolygonModel* model) {
  constexpr double kX = 11.75;
  constexpr double kHalfThickness = 0.05;
  const double d = kExtraWallDepthM;
  const double h = o.height_m;
  const double w = kX - kHalfThickness;
  const double e = kX + kHalfThickness;
  AddFace(
      {{w, 0, 0}, {w, d, 0}, {w, d, h}, {w, 0, h}}, -Vector3d::UnitX(), "extra_wall_west", model);
  AddFace(
      {{e, 0, 0}, {e, d, 0}, {e, d, h}, {e, 0, h}}, Vector3d::UnitX(), "extra_wall_east", model);
  AddFace({{w, d, 0}, {e, d, 0}, {e, d, h}, {w, d, h}}, Vector3d::UnitY(), "extra_wall_end", model);
  return 3;
}

}  // namespace

WorldChangeReport ApplyWorldChanges(const WorldChanges& changes,
                                    uint64_t seed,
                                    Building* building) {
  if (!(changes.plain_wall_fraction >= 0.0 && changes.plain_wall_fraction <= 1.0))
    throw std::invalid_argument("plain_wall_fraction must be in [0, 1]");
  if (changes.clutter_boxes < 0)
    throw std::invalid_argument("clutter_boxes must not be negative");
  if (changes.people < 0)
    throw std::invalid_argument("people must not be negative");
  if (!std::isfinite(changes.model_wall_offset_m))
    throw std::invalid_argument("model_wall_offset_m must be finite");
  if (changes.clutter_boxes > 0 && !building->storeys.empty())
    throw std::invalid_argument(
        "clutter boxes go in the synthetic building; an imported one has --furniture");
  if ((!changes.model_missing_door.empty() || changes.model_extra_wall) &&
      !building->storeys.empty())
    throw std::invalid_argument(
        "a missing door or an extra wall goes in the synthetic building's model");
  WorldChangeReport report;
  if (changes.plain_wall_fraction > 0.0)
    PaintPlainWalls(changes.plain_wall_fraction, seed, building, &report);
  if (changes.clutter_boxes > 0)
    PlaceClutter(changes.clutter_boxes, seed, building, &report);
  if (changes.model_wall_offset_m != 0.0)
    report.moved_faces =
        MoveModelWall(changes.model_error_wall, changes.model_wall_offset_m, &building->wireframe);
  if (!changes.model_missing_door.empty())
    RemoveModelDoor(changes.model_missing_door, &building->wireframe);
  if (changes.model_extra_wall)
    report.extra_wall_faces = AddModelWallStub(building->options, &building->wireframe);
  return report;
}

}  // namespace mbfuse
