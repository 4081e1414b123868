// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/run_files.h"

#include <filesystem>

#include "mbfuse/common/atomic_file.h"

namespace mbfuse {

RunFiles::RunFiles(const std::string& folder) : folder_(folder) {}

void RunFiles::Start() {
  std::filesystem::create_directories(folder_);
  std::filesystem::remove(folder_ + "/report.json");
  online_.emplace(folder_ + "/online.txt");
  provisional_.emplace(folder_ + "/trajectory.txt");
}

void RunFiles::Append(const PipelineFrame& frame) {
  if (!online_)
    Start();
  if (!frame.estimate)
    return;
  const StampedPose pose{frame.estimate->t_ns, frame.estimate->T_M_C, frame.estimate->covariance};
  online_->Append(pose);
  provisional_->Append(pose);
}

void RunFiles::Finish(const RunOutput& run) {
  std::filesystem::create_directories(folder_);
  // online.txt already holds run.online, line for line, when any frame was appended.
  if (!online_)
    WriteTumTrajectory(folder_ + "/online.txt", run.online);
  online_.reset();
  provisional_.reset();
  WriteTumTrajectory(folder_ + "/trajectory.txt", run.trajectory);
  WriteFileAtomically(folder_ + "/report.json", run.report.dump(2) + "\n");
}

}  // namespace mbfuse
