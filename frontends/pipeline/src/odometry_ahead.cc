// SPDX-License-Identifier: BSD-3-Clause
#include "odometry_ahead.h"

#include <stdexcept>

#include "mbfuse/common/stopwatch.h"

namespace mbfuse {

OdometryAhead::OdometryAhead(std::unique_ptr<RgbdOdometry> odometry)
    : odometry_(std::move(odometry)) {}

OdometryAhead::~OdometryAhead() { thread_.reset(); }

OdometryResult OdometryAhead::Take(const RgbdFrame& frame, double* ms, bool* ahead) {
  FinishBetweenFrames();
  *ahead = running_;
  if (!running_) {
    const Stopwatch time;
    OdometryResult result = odometry_->Process(frame);
    *ms = time.ElapsedMs();
    return result;
  }
  running_ = false;  // Before the wait: a throw there leaves nothing running.
  thread_->Wait();   // Rethrows what the odometry threw, where it would have thrown.
  *ms = ms_;
  return std::move(result_);
}

void OdometryAhead::Abandon() {
  FinishBetweenFrames();
  if (!running_)
    return;
  running_ = false;
  try {
    thread_->Wait();
  } catch (const std::exception&) {  // Nobody takes this result, nor what went wrong in it.
  }
}

void OdometryAhead::Start(const RgbdFrame& next) {
  FinishBetweenFrames();
  frame_ = next;
  running_ = true;
  Thread().Start([this] {
    const Stopwatch time;
    result_ = odometry_->Process(frame_);
    ms_ = time.ElapsedMs();
  });
}

void OdometryAhead::RunBetweenFrames(std::function<void()> task) {
  if (running_)
    throw std::logic_error("OdometryAhead::RunBetweenFrames: the next frame's odometry runs");
  FinishBetweenFrames();
  between_frames_ = true;
  Thread().Start(std::move(task));
}

WorkerThread& OdometryAhead::Thread() {
  if (!thread_)
    thread_ = std::make_unique<WorkerThread>();  // Only once there is work for it.
  return *thread_;
}

void OdometryAhead::FinishBetweenFrames() {
  if (!between_frames_)
    return;
  between_frames_ = false;
  try {
    thread_->Wait();
  } catch (const std::exception&) {
    // The task's own failures are caught in it; this is what it could not foresee (memory).
  }
}

}  // namespace mbfuse
