// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/geometry/triangle_index.h"
#include "mbfuse/sim/building.h"
#include "mbfuse/sim/scenario.h"

namespace mbfuse {

/// A person crossing the camera's view: a person-sized box walking at a steady pace along a
/// straight line on the floor, from one side of the free space ahead of the camera to the other,
/// and then gone (through a door). In the images and the depth, never in the model.
struct Person {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();  ///< Its footprint's centre on the floor.
  Eigen::Vector3d to = Eigen::Vector3d::Zero();
  double start_s = 0.0;  ///< Scenario time it sets off from `from`...
  double end_s = 0.0;    ///< ...and reaches `to`.
  Eigen::Vector3d size = Eigen::Vector3d(0.5, 0.3, 1.75);  ///< Across, along its walk, up.
};

/// Where the person's footprint centre is at scenario time t, or false when not walking then.
bool PersonAt(const Person& person, double t_s, Eigen::Vector3d* position);

/// `count` people spread over the scenario: the k-th sets off at (k + 1) / (count + 1) of it, 2.5 m
/// ahead of the camera (less where a surface is nearer, none nearer than 1.2 m), and walks across
/// the camera's view (perpendicular to it, level) at 1.3 m/s, as far as every surface stays 0.35 m
/// away (at most 3 m to either side), and the camera, walking on, stays 0.8 m from them all the
/// way. A person with no room to cross there (under 1 m), or in the camera's way, is tried
/// 0.5 s later, up to the
/// scenario's end. The floor is found by a ray cast down from the crossing; drawn from the seed:
/// the side each sets off from.
std::vector<Person> PlacePeople(int count,
                                const Scenario& scenario,
                                uint64_t seed,
                                const TriangleIndex& building);

/// The surfaces of what moves at one instant, for the renderer: the people walking then, as boxes.
/// Each triangle keeps the offset of its person from where it set off, so that a texture moves
/// with its surface instead of sliding over it.
struct MovingSurfaces {
  std::unique_ptr<TriangleIndex> index;  ///< Null when nothing moves in view at that time.
  std::vector<Eigen::Vector3d> normals;
  std::vector<Material> materials;
  std::vector<Eigen::Vector3d> texture_offsets;
};
MovingSurfaces PeopleAt(const std::vector<Person>& people, double t_s);

}  // namespace mbfuse
