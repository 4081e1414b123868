// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/sim/building.h"

namespace mbfuse {

/// A key of a camera path: where the camera is and where it looks at time t.
struct PathKey {
  double t_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_deg = 0.0;    ///< Heading about M's z axis; 0 looks along +x (east), 90 along +y.
  double pitch_deg = 0.0;  ///< Positive looks up.
};

/// A named camera motion through the building (keys interpolated with C1 cubic Hermite splines,
/// at rest at the first and last key) plus a small seeded hand-held shake.
struct Scenario {
  std::string name;
  std::string description;
  std::vector<PathKey> keys;
  int init_door =
      0;  ///< The door in view in the first frame (the one a user clicks to initialise).
  double shake_m = 0.004;
  double shake_deg = 0.4;

  double duration_s() const { return keys.empty() ? 0.0 : keys.back().t_s; }
};

/// door_sweep, hallway, fast_turn, blank_wall, loop.
std::vector<std::string> ScenarioNames();
/// Throws std::invalid_argument listing the known names for an unknown one.
Scenario MakeScenario(const std::string& name, const Building& building);

/// Camera pose T_M_C (optical frame: z forward, x right, y down) at time t, for a seed.
Pose3 ScenarioPose(const Scenario& scenario, double t_s, uint64_t seed);

/// Camera orientation looking along yaw/pitch with the image upright (roll 0).
Eigen::Quaterniond LookRotation(double yaw_deg, double pitch_deg, double roll_deg = 0.0);

}  // namespace mbfuse
