// SPDX-License-Identifier: BSD-3-Clause
#include "odometry_ahead.h"

#include <stdexcept>
#include <string>

#include "mbfuse/common/stopwatch.h"

namespace mbfuse {

OdometryAhead::OdometryAhead(std::unique_ptr<RgbdOdometry> odometry)
    : odometry_(std::move(odometry)) {}

OdometryAhead::~OdometryAhead() { thread_.reset(); }

OdometryResult OdometryAhead::Take(const RgbdFrame& frame, double* ms, bool* ahead) {
  *ahead = running_;
  if (!running_) {
    const Stopwatch time;
    OdometryResult result = odometry_->Process(frame);
    *ms = time.ElapsedMs();
    return result;
  }
  thread_->Wait();  // Rethrows what the odometry threw, where it would have thrown.
  running_ = false;
  if (frame_.t_ns != frame.t_ns || frame_.index != frame.index)
    throw std::logic_error("Pipeline::Process: got the frame at " + std::to_string(frame.t_ns) +
                           " ns, but the last call announced the one at " +
                           std::to_string(frame_.t_ns) + " ns as next");
  *ms = ms_;
  return std::move(result_);
}

void OdometryAhead::Start(const RgbdFrame& next) {
  if (!thread_)
    thread_ = std::make_unique<WorkerThread>();
  frame_ = next;
  running_ = true;
  thread_->Start([this] {
    const Stopwatch time;
    result_ = odometry_->Process(frame_);
    ms_ = time.ElapsedMs();
  });
}

}  // namespace mbfuse
