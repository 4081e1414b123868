// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>

#include "mbfuse/common/tum_trajectory.h"
#include "mbfuse/runner/run.h"

namespace mbfuse {

/// The files of one run in a folder, written so that a run stopped at any moment leaves what it
/// had done and nothing half-written (docs/executables.md, "A run that is stopped"):
///  - online.txt and trajectory.txt grow by one line per frame with a pose, flushed at once; until
///    the run ends, trajectory.txt holds the same online estimates;
///  - at the end (also after Ctrl-C) trajectory.txt is replaced by the best estimates, and
///    report.json is written, each whole or not at all.
/// A run killed before its end therefore has no report.json: an earlier run's report in the same
/// folder is removed at the run's first frame, so that it cannot pass for this run's. A run that
/// is refused before its first frame (a missing sequence or model) changes nothing in the folder.
class RunFiles {
 public:
  explicit RunFiles(const std::string& folder);

  /// The frame's estimate, if it has one, on a line of each file. The first call creates the
  /// folder and starts online.txt and trajectory.txt.
  /// @throws std::runtime_error naming the file that cannot be written.
  void Append(const PipelineFrame& frame);
  /// Replaces trajectory.txt with the best estimates, writes online.txt if no frame came, and
  /// writes report.json.
  void Finish(const RunOutput& run);

 private:
  void Start();

  std::string folder_;
  std::optional<TumTrajectoryWriter> online_, provisional_;
};

}  // namespace mbfuse
