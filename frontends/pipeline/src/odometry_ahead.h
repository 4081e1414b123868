// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <functional>
#include <memory>

#include "mbfuse/common/worker_thread.h"
#include "mbfuse/odometry/rgbd_odometry.h"

namespace mbfuse {

/// The pipeline's odometry, which can run a frame ahead on a second thread (docs/architecture.md,
/// "Threads"): odometry needs the frames and nothing else, so the next frame's can run while this
/// frame's tracker and fuser do, and every call is the same, in the same order, as on one thread.
class OdometryAhead {
 public:
  explicit OdometryAhead(std::unique_ptr<RgbdOdometry> odometry);
  /// Stops the thread (and waits for its task) before the odometry goes.
  ~OdometryAhead();

  /// This frame's odometry: the result run ahead (waited for here) or run now. `ms` is its time,
  /// `ahead` whether it ran ahead. The frame must be the one started (running()). Rethrows what
  /// the odometry threw, and then nothing is running.
  OdometryResult Take(const RgbdFrame& frame, double* ms, bool* ahead);
  /// The frame whose odometry runs ahead, or nullptr.
  const RgbdFrame* running() const { return running_ ? &frame_ : nullptr; }
  /// Waits for the odometry running ahead and drops its result (a caller broke the contract).
  void Abandon();
  /// Starts `next`'s odometry on the thread. The next Take() must be for that frame.
  void Start(const RgbdFrame& next);
  /// Where the next frame is not here yet: runs `task` (work that belongs between this frame and
  /// the next) on the thread meanwhile. Take(), Start(), Abandon() and FinishBetweenFrames() wait
  /// for it; nothing else may touch what the task does until then.
  void RunBetweenFrames(std::function<void()> task);
  /// Waits for RunBetweenFrames' task; what it threw is dropped (the task catches what it means).
  void FinishBetweenFrames();
  /// The odometry itself, for a task between frames (nothing runs ahead then).
  RgbdOdometry& odometry() { return *odometry_; }

 private:
  WorkerThread& Thread();

  std::unique_ptr<RgbdOdometry> odometry_;
  RgbdFrame frame_;  // The frame run ahead; its images are shared, not copied.
  OdometryResult result_;
  double ms_ = 0.0;
  bool running_ = false;
  bool between_frames_ = false;  // RunBetweenFrames()' task was started and not waited for.
  // Last, so that the worker stops (and its task ends) before what the task uses goes.
  std::unique_ptr<WorkerThread> thread_;
};

}  // namespace mbfuse
