// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/sim/building.h"
#include "mbfuse/sim/people.h"

namespace mbfuse {

/// Ways the rendered world differs from a building that is fully textured and exactly its model,
/// as real buildings do. Each is off by default, so that earlier sequences stay as they were.
struct WorldChanges {
  /// This share of the wall planes painted plain (little texture, as plaster is), chosen per
  /// plane from the seed; [0, 1].
  double plain_wall_fraction = 0.0;
  /// Furniture-sized boxes against the corridors' long walls (synthetic building only), in the
  /// images and not in the model.
  int clutter_boxes = 0;
  /// The named wall of the model (with the doors in its plane) moved this far along its normal,
  /// into the corridor for a positive offset; the images keep the building as built.
  double model_wall_offset_m = 0.0;
  std::string model_error_wall = "south_inner";
  /// People crossing the camera's view (PlacePeople), in the images and not in the model.
  int people = 0;
  /// A door the model lacks (a door name, "" for none): its face goes from the model, and its
  /// wall's outline closes over the opening; the images keep the door (synthetic building only).
  std::string model_missing_door;
  /// A wall the model has and the building does not: a partition stub kExtraWallDepthM deep,
  /// 0.1 m thick and full height, from the south corridor's outer wall between its second and
  /// third doors (synthetic building only).
  bool model_extra_wall = false;

  bool Any() const {
    return plain_wall_fraction > 0.0 || clutter_boxes > 0 || model_wall_offset_m != 0.0 ||
           people > 0 || !model_missing_door.empty() || model_extra_wall;
  }
};

/// How far the model's extra wall (WorldChanges::model_extra_wall) reaches into the corridor.
inline constexpr double kExtraWallDepthM = 0.5;

/// A clutter box: its footprint's corner on the floor and its sizes along x, y and z.
struct ClutterBox {
  Eigen::Vector3d corner;
  Eigen::Vector3d size;
};

/// What ApplyWorldChanges did, for scenario.json.
struct WorldChangeReport {
  int plain_wall_planes = 0;
  int wall_planes = 0;
  std::vector<ClutterBox> boxes;
  int moved_faces = 0;         ///< Of the model: the wall and the doors in its plane.
  int extra_wall_faces = 0;    ///< Of the model: the stub's faces, in none of the images.
  std::vector<Person> people;  ///< Placed by the generator once the camera's path is known.
};

/// Changes `building` as `changes` asks, drawing from `seed`, but for the people, who move (the
/// generator places them along the camera's path). Throws std::invalid_argument for a fraction
/// outside [0, 1], a negative box or people count, clutter, a missing door or an extra wall in
/// an imported building, or a wall or door name the model does not hold.
WorldChangeReport ApplyWorldChanges(const WorldChanges& changes, uint64_t seed, Building* building);

}  // namespace mbfuse
