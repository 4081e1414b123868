// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "mbfuse/evaluation/trajectory_metrics.h"

namespace mbfuse {

/// Writes a TUM RGB-D trajectory ("timestamp tx ty tz qx qy qz qw", seconds, one pose a line),
/// which evo and the TUM tools read.
/// @throws std::runtime_error naming the path if the file cannot be written.
void WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses);

}  // namespace mbfuse
