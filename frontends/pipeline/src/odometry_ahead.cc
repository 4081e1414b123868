// SPDX-License-Identifier: BSD-3-Clause
#include "odometry_ahead.h"

#include "mbfuse/common/stopwatch.h"

namespace mbfuse {

OdometryAhead::OdometryAhead(std::unique_ptr<RgbdOdometry> odometry)
    : odometry_(std::move(odometry)) {}

OdometryAhead::~OdometryAhead() { thread_.reset(); }

OdometryResult OdometryAhead::Take(const RgbdFrame& frame, double* ms, bool* ahead) {
  FinishPreparing();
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
  FinishPreparing();
  if (!running_)
    return;
  running_ = false;
  try {
    thread_->Wait();
  } catch (const std::exception&) {  // Nobody takes this result, nor what went wrong in it.
  }
}

void OdometryAhead::Start(const RgbdFrame& next) {
  FinishPreparing();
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

void OdometryAhead::Prepare() {
  if (running_ || preparing_)
    return;
  if (!thread_)
    thread_ = std::make_unique<WorkerThread>();
  preparing_ = true;
  thread_->Start([this] { odometry_->Prepare(); });
}

void OdometryAhead::FinishPreparing() {
  if (!preparing_)
    return;
  preparing_ = false;
  try {
    thread_->Wait();
  } catch (const std::exception&) {
    // Lost with the closures it was making: extra measurements, which no frame waits for.
  }
}

}  // namespace mbfuse
