// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/building.h"

#include <algorithm>

#include <Eigen/Geometry>

namespace mbfuse {

using Eigen::Vector3d;

void AddRectangle(const Vector3d& corner,
                  const Vector3d& u,
                  const Vector3d& v,
                  const Vector3d& normal,
                  Material material,
                  TriangleMesh* mesh) {
  if (u.norm() < 1e-9 || v.norm() < 1e-9)
    return;  // Zero-width pieces between adjacent doors.
  const int base = static_cast<int>(mesh->vertices.size());
  mesh->vertices.push_back(corner);
  mesh->vertices.push_back(corner + u);
  mesh->vertices.push_back(corner + u + v);
  mesh->vertices.push_back(corner + v);
  const bool flip = u.cross(v).dot(normal) < 0.0;
  const std::array<int, 3> a = flip ? std::array<int, 3>{0, 2, 1} : std::array<int, 3>{0, 1, 2};
  const std::array<int, 3> b = flip ? std::array<int, 3>{0, 3, 2} : std::array<int, 3>{0, 2, 3};
  mesh->triangles.push_back({base + a[0], base + a[1], base + a[2]});
  mesh->triangles.push_back({base + b[0], base + b[1], base + b[2]});
  mesh->labels.push_back(static_cast<int>(material));
  mesh->labels.push_back(static_cast<int>(material));
}

void AddFace(std::vector<Vector3d> corners,
             const Vector3d& normal,
             const std::string& name,
             PolygonModel* model) {
  PolygonFace face;
  face.name = name;
  const int base = static_cast<int>(model->points.size());
  for (size_t k = 0; k < corners.size(); ++k) face.vertices.push_back(base + static_cast<int>(k));
  model->points.insert(model->points.end(), corners.begin(), corners.end());
  model->faces.push_back(face);
  if (model->Normal(model->faces.size() - 1).dot(normal) < 0.0) {
    std::reverse(model->faces.back().vertices.begin(), model->faces.back().vertices.end());
  }
}

namespace {

/// Appends a corner to an outline unless it repeats the last one (a door at the wall's end).
void AddCorner(const Vector3d& corner, std::vector<Vector3d>* outline) {
  if (outline->empty() || (outline->back() - corner).norm() > 1e-9)
    outline->push_back(corner);
}

/// A vertical wall from `start` to `end` (on the floor) facing `normal`, with door recesses centred
/// at the given distances along it.
struct WallSpec {
  Vector3d start;
  Vector3d end;
  Vector3d normal;
  bool plain;
  std::vector<double> doors_at_m;
  std::string name;
};

void AddWall(const WallSpec& wall, const BuildingOptions& o, Building* building) {
  const Vector3d axis = (wall.end - wall.start).normalized();
  const double length = (wall.end - wall.start).norm();
  const Vector3d up = Vector3d::UnitZ();
  const Material material = wall.plain ? Material::kPlainWall : Material::kWall;
  TriangleMesh& mesh = building->mesh;
  std::vector<double> doors = wall.doors_at_m;
  std::sort(doors.begin(), doors.end());
  double s = 0.0;
  std::vector<Vector3d> outline = {wall.start};
  for (double centre : doors) {
    const double a = centre - 0.5 * o.door_width_m;
    const double b = centre + 0.5 * o.door_width_m;
    const Vector3d p_a = wall.start + a * axis;
    const Vector3d back = -o.door_depth_m * wall.normal;  // The recess goes into the wall.
    AddRectangle(
        wall.start + s * axis, (a - s) * axis, o.height_m * up, wall.normal, material, &mesh);
    // Lintel above the opening, then the recess: jambs, head, sill and the door leaf at the back.
    AddRectangle(p_a + o.door_height_m * up,
                 o.door_width_m * axis,
                 (o.height_m - o.door_height_m) * up,
                 wall.normal,
                 material,
                 &mesh);
    AddRectangle(p_a, back, o.door_height_m * up, axis, Material::kDoorFrame, &mesh);
    AddRectangle(p_a + o.door_width_m * axis,
                 back,
                 o.door_height_m * up,
                 -axis,
                 Material::kDoorFrame,
                 &mesh);
    AddRectangle(
        p_a + o.door_height_m * up, o.door_width_m * axis, back, -up, Material::kDoorFrame, &mesh);
    AddRectangle(p_a, o.door_width_m * axis, back, up, Material::kSill, &mesh);
    AddRectangle(p_a + back,
                 o.door_width_m * axis,
                 o.door_height_m * up,
                 wall.normal,
                 Material::kDoorLeaf,
                 &mesh);
    Door door;
    door.name = "door_" + std::to_string(building->doors.size());
    door.normal = wall.normal;
    // Seen from the corridor (looking along -normal), "left" is the side `normal x up` points to.
    const Vector3d left = wall.normal.cross(up);
    const Vector3d p_b = wall.start + b * axis;
    const bool axis_is_left = axis.dot(left) > 0.0;
    const Vector3d bottom_left = axis_is_left ? p_b : p_a;
    const Vector3d bottom_right = axis_is_left ? p_a : p_b;
    door.corners = {bottom_left,
                    bottom_right,
                    bottom_right + o.door_height_m * up,
                    bottom_left + o.door_height_m * up};
    AddFace(
        {door.corners.begin(), door.corners.end()}, wall.normal, door.name, &building->wireframe);
    building->doors.push_back(door);
    // The wall's outline runs around the opening: the wall surface is not there.
    const Vector3d head = o.door_height_m * up;
    for (const Vector3d& corner : std::vector<Vector3d>{p_a, p_a + head, p_b + head, p_b})
      AddCorner(corner, &outline);
    s = b;
  }
  AddRectangle(
      wall.start + s * axis, (length - s) * axis, o.height_m * up, wall.normal, material, &mesh);
  const Vector3d top = o.height_m * up;
  for (const Vector3d& corner : std::vector<Vector3d>{wall.end, wall.end + top, wall.start + top})
    AddCorner(corner, &outline);
  AddFace(outline, wall.normal, wall.name, &building->wireframe);
}

}  // namespace

bool Building::InCorridor(const Eigen::Vector3d& p, double margin) const {
  const BuildingOptions& o = options;
  const bool in_outline = p.x() > margin && p.x() < o.length_m - margin && p.y() > margin &&
                          p.y() < o.width_m - margin && p.z() > margin &&
                          p.z() < o.height_m - margin;
  const double w = o.corridor_width_m;
  const bool in_block = p.x() > w - margin && p.x() < o.length_m - w + margin &&
                        p.y() > w - margin && p.y() < o.width_m - w + margin;
  return in_outline && !in_block;
}

Building MakeBuilding(const BuildingOptions& o) {
  Building building;
  building.options = o;
  const double L = o.length_m;
  const double W = o.width_m;
  const double w = o.corridor_width_m;
  const double half = 0.5 * w;
  const Vector3d x = Vector3d::UnitX();
  const Vector3d y = Vector3d::UnitY();
  // Door 0 ends the south corridor (the door_sweep target); three doors line the south corridor's
  // outer wall (hallway); the others are spread around the loop. The west stretch has none.
  const std::vector<WallSpec> walls = {
      {Vector3d(L, 0, 0), Vector3d(L, W, 0), -x, false, {half, 0.5 * W}, "east_outer"},
      {Vector3d(0, 0, 0), Vector3d(L, 0, 0), y, false, {5.0, 9.5, 14.0}, "south_outer"},
      {Vector3d(w, w, 0), Vector3d(L - w, w, 0), -y, false, {7.0, 12.5}, "south_inner"},
      {Vector3d(0, W, 0), Vector3d(L, W, 0), -y, false, {6.0, 13.0}, "north_outer"},
      {Vector3d(w, W - w, 0), Vector3d(L - w, W - w, 0), y, false, {8.0}, "north_inner"},
      {Vector3d(L - w, w, 0),
       Vector3d(L - w, W - w, 0),
       x,
       false,
       {0.5 * (W - 2 * w)},
       "east_inner"},
      {Vector3d(0, 0, 0), Vector3d(0, W, 0), x, true, {}, "west_outer"},
      {Vector3d(w, w, 0), Vector3d(w, W - w, 0), -x, true, {}, "west_inner"},
  };
  for (const WallSpec& wall : walls) AddWall(wall, o, &building);

  // Floor and ceiling: the west strip (plain) and three textured strips around the block.
  struct Strip {
    Vector3d corner;
    Vector3d u;
    Vector3d v;
    bool plain;
  };
  const std::vector<Strip> strips = {{Vector3d(0, 0, 0), w * x, W * y, true},
                                     {Vector3d(w, 0, 0), (L - w) * x, w * y, false},
                                     {Vector3d(w, W - w, 0), (L - w) * x, w * y, false},
                                     {Vector3d(L - w, w, 0), w * x, (W - 2 * w) * y, false}};
  const Vector3d up = Vector3d::UnitZ();
  // In the wireframe: the plain west strip and the U-shaped textured rest, on floor and ceiling.
  const std::vector<Vector3d> textured = {{w, 0, 0},
                                          {L, 0, 0},
                                          {L, W, 0},
                                          {w, W, 0},
                                          {w, W - w, 0},
                                          {L - w, W - w, 0},
                                          {L - w, w, 0},
                                          {w, w, 0}};
  const std::vector<Vector3d> plain = {{0, 0, 0}, {w, 0, 0}, {w, W, 0}, {0, W, 0}};
  const Vector3d ceiling = o.height_m * up;
  auto raised = [&](std::vector<Vector3d> corners) {
    for (Vector3d& c : corners) c += ceiling;
    return corners;
  };
  AddFace(textured, up, "floor", &building.wireframe);
  AddFace(plain, up, "floor_plain", &building.wireframe);
  AddFace(raised(textured), -up, "ceiling", &building.wireframe);
  AddFace(raised(plain), -up, "ceiling_plain", &building.wireframe);
  for (const Strip& s : strips) {
    AddRectangle(
        s.corner, s.u, s.v, up, s.plain ? Material::kPlainFloor : Material::kFloor, &building.mesh);
    AddRectangle(s.corner + o.height_m * up,
                 s.u,
                 s.v,
                 -up,
                 s.plain ? Material::kPlainCeiling : Material::kCeiling,
                 &building.mesh);
  }
  return building;
}

}  // namespace mbfuse
