// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mbfuse/common/stamped_pose.h"

namespace mbfuse {

/// Writes a TUM RGB-D trajectory ("timestamp tx ty tz qx qy qz qw", seconds, one pose a line),
/// which evo and the TUM tools read.
/// @throws std::runtime_error naming the path if the file cannot be written.
void WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses);

/// Reads a TUM trajectory (what WriteTumTrajectory, evo and TUM's groundtruth.txt hold). '#' lines
/// and blank lines are skipped; the quaternion is normalised. Stamps are rounded to nanoseconds.
/// @throws std::runtime_error naming the file and line for a missing file, a line that is not 8
/// numbers, a non-finite value, a zero quaternion, or a stamp not after the previous one.
std::vector<StampedPose> ReadTumTrajectory(const std::string& path);

/// Seconds (as in TUM files, possibly with more or fewer than 9 decimals) to nanoseconds, exactly
/// for up to 9 decimals. Returns false if the text is not a non-negative decimal number or does
/// not fit int64 nanoseconds (above 9223372036.854775807 s).
bool ParseSecondsToNs(const std::string& text, int64_t* t_ns);

/// t_ns as seconds with `decimals` decimals (exact for whole multiples of 10^(9 - decimals) ns).
std::string FormatSeconds(int64_t t_ns, int decimals);

}  // namespace mbfuse
