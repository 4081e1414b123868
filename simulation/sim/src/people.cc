// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/people.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "mbfuse/common/random.h"

namespace mbfuse {
namespace {

using Eigen::Vector3d;

constexpr double kWalkSpeed = 1.3;        // m/s, a person's usual pace.
constexpr double kAhead = 2.5;            // Where the crossing is, along the camera's view.
constexpr double kNearestCrossing = 1.2;  // No closer to the camera than this.
constexpr double kWallClearance = 0.35;   // A person's half-width and a little.
constexpr double kMaxHalfCrossing = 3.0;  // Not endless across an open hall.
constexpr double kStep = 0.05;
constexpr double kMinCrossing = 1.0;
constexpr double kRetryS = 0.5;
constexpr double kCameraClearance = 0.8;  // No closer to the camera than this, all the way.

double FreeDistance(const TriangleIndex& building, const Vector3d& from, const Vector3d& along) {
  const RayHit hit = building.Intersect(from, along, 1e3);
  return hit.hit ? hit.distance : 1e3;
}

/// How far a person can walk from `chest` along `along` with every surface at least
/// kWallClearance away (the nearest surface, not the one straight ahead: a walk across a
/// corridor at an angle, or past a corner, comes closer to a wall than its ray says).
double ClearWalk(const TriangleIndex& building, const Vector3d& chest, const Vector3d& along) {
  double clear = -kStep;
  for (double d = 0.0; d <= kMaxHalfCrossing; d += kStep) {
    if (building.Closest(chest + d * along, kWallClearance).found)
      break;
    clear = d;
  }
  return clear;
}

/// A person crossing the view of the camera at T_M_C, or false when there is no room.
bool CrossingAt(const TriangleIndex& building,
                const Pose3& T_M_C,
                double start_s,
                bool left_first,
                Person* person) {
  // Level directions: the camera's view, and across it.
  Vector3d view = T_M_C.rotation() * Vector3d::UnitZ();
  view.z() = 0.0;
  if (view.norm() < 0.3)
    return false;  // Looking at the floor or the ceiling: nothing to cross.
  view.normalize();
  const Vector3d across = Vector3d::UnitZ().cross(view);
  const Vector3d eye = T_M_C.translation();
  const double room_ahead = FreeDistance(building, eye, view);
  const double ahead = std::min(kAhead, room_ahead - kWallClearance - 0.3);
  if (ahead < kNearestCrossing)
    return false;
  const Vector3d over = eye + ahead * view;
  const RayHit floor = building.Intersect(over, -Vector3d::UnitZ(), 10.0);
  if (!floor.hit)
    return false;
  const Vector3d on_floor = over - floor.distance * Vector3d::UnitZ();
  // Free space to either side, at the height of a person's chest.
  const Vector3d chest = on_floor + 1.2 * Vector3d::UnitZ();
  const double left = ClearWalk(building, chest, across);
  const double right = ClearWalk(building, chest, -across);
  if (left < 0.0 || right < 0.0 || left + right < kMinCrossing)
    return false;
  const Vector3d a = on_floor + left * across;
  const Vector3d b = on_floor - right * across;
  person->from = left_first ? a : b;
  person->to = left_first ? b : a;
  person->start_s = start_s;
  person->end_s = start_s + (a - b).norm() / kWalkSpeed;
  return true;
}

/// Whether the camera stays kCameraClearance from the person (level distance) all the way
/// across: a camera that walks on fast would otherwise run into someone crossing ahead of it.
bool ClearOfTheCamera(const Person& person, const Scenario& scenario, uint64_t seed) {
  constexpr double kStepS = 0.05;
  for (double t = person.start_s; t <= person.end_s + 1e-9; t += kStepS) {
    Vector3d at;
    if (!PersonAt(person, std::min(t, person.end_s), &at))
      continue;
    Vector3d apart = ScenarioPose(scenario, t, seed).translation() - at;
    apart.z() = 0.0;
    if (apart.norm() < kCameraClearance)
      return false;
  }
  return true;
}

}  // namespace

bool PersonAt(const Person& person, double t_s, Vector3d* position) {
  if (!(t_s >= person.start_s && t_s <= person.end_s))
    return false;
  const double f = (t_s - person.start_s) / std::max(person.end_s - person.start_s, 1e-9);
  *position = person.from + f * (person.to - person.from);
  return true;
}

std::vector<Person> PlacePeople(int count,
                                const Scenario& scenario,
                                uint64_t seed,
                                const TriangleIndex& building) {
  if (count < 0)
    throw std::invalid_argument("people must not be negative");
  std::vector<Person> people;
  SplitMix64 rng(MixBits(seed ^ 0x9E0E1Eull));
  const double duration = scenario.duration_s();
  for (int k = 0; k < count; ++k) {
    const bool left_first = rng.Uniform() < 0.5;
    for (double t = duration * (k + 1) / (count + 1); t < duration; t += kRetryS) {
      Person person;
      if (CrossingAt(building, ScenarioPose(scenario, t, seed), t, left_first, &person) &&
          ClearOfTheCamera(person, scenario, seed)) {
        people.push_back(person);
        break;
      }
    }
  }
  return people;
}

MovingSurfaces PeopleAt(const std::vector<Person>& people, double t_s) {
  MovingSurfaces moving;
  TriangleMesh mesh;
  for (const Person& person : people) {
    Vector3d centre;
    if (!PersonAt(person, t_s, &centre))
      continue;
    const Vector3d walk = (person.to - person.from).normalized();
    const Vector3d side = Vector3d::UnitZ().cross(walk);
    // The box's axes: across the person (its shoulders, along `side`), along its walk, up.
    const Vector3d x = person.size.x() * side;
    const Vector3d y = person.size.y() * walk;
    const Vector3d z = person.size.z() * Vector3d::UnitZ();
    const Vector3d corner = centre - 0.5 * x - 0.5 * y;
    const size_t first = mesh.triangles.size();
    const Material m = Material::kPerson;
    AddRectangle(corner + z, x, y, Vector3d::UnitZ(), m, &mesh);  // Head, then the four sides.
    AddRectangle(corner, x, z, -walk, m, &mesh);
    AddRectangle(corner + y, x, z, walk, m, &mesh);
    AddRectangle(corner, y, z, -side, m, &mesh);
    AddRectangle(corner + x, y, z, side, m, &mesh);
    moving.texture_offsets.resize(mesh.triangles.size(), centre - person.from);
    for (size_t t = first; t < mesh.triangles.size(); ++t) {
      moving.normals.push_back(mesh.Normal(t));
      moving.materials.push_back(m);
    }
  }
  if (!mesh.triangles.empty())
    moving.index = std::make_unique<TriangleIndex>(mesh);
  return moving;
}

}  // namespace mbfuse
