// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// A pose at a time, optionally with a covariance over the Pose3Manifold tangent
/// (docs/conventions.md): what sequence readers give as ground truth, TUM files hold, and
/// evaluation compares.
struct StampedPose {
  int64_t t_ns = 0;
  Pose3 T_M_C;
  Matrix6d covariance = Matrix6d::Zero();
};

}  // namespace mbfuse
