// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "mbfuse/common/stamped_pose.h"

namespace mbfuse {

/// Writes a TUM RGB-D trajectory ("timestamp tx ty tz qx qy qz qw", seconds, one pose a line),
/// which evo and the TUM tools read. The file is replaced whole (WriteFileAtomically): a process
/// killed meanwhile leaves the earlier file, never a part of the new one.
/// @throws std::runtime_error naming the path if the file cannot be written.
void WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses);

/// A TUM trajectory written as it grows: the header when opened, then one line per Append(),
/// flushed to the operating system at once, so that a process killed at any moment leaves a file
/// that parses and holds every pose appended before (the lines are those WriteTumTrajectory
/// writes).
class TumTrajectoryWriter {
 public:
  /// @throws std::runtime_error naming the path if it cannot be written.
  explicit TumTrajectoryWriter(const std::string& path);
  void Append(const StampedPose& pose);

 private:
  std::string path_;
  std::ofstream out_;
};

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
