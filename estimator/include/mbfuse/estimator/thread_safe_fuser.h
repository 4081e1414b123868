// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <mutex>

#include "mbfuse/estimator/fuser.h"

namespace mbfuse {

/// Serialises every call to a Fuser with one mutex, for measurements that arrive from several
/// sensor callbacks. Calls are processed in the order they take the lock; the fuser's own input
/// contract (chained odometry, ...) still applies, so callbacks should not reorder one stream.
class ThreadSafeFuser final : public Fuser {
 public:
  explicit ThreadSafeFuser(std::unique_ptr<Fuser> fuser) : fuser_(std::move(fuser)) {}

  void AddOdometry(const RelativePose& odometry) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    fuser_->AddOdometry(odometry);
  }
  Verdict AddAbsolute(const AbsolutePose& measurement) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->AddAbsolute(measurement);
  }
  Verdict AddPartialAbsolute(const PartialAbsolutePose& measurement) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->AddPartialAbsolute(measurement);
  }
  Verdict AddLoopClosure(const RelativePose& closure) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->AddLoopClosure(closure);
  }
  std::vector<Verdict> AddLoopClosures(const std::vector<RelativePose>& closures) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->AddLoopClosures(closures);
  }
  void AddImu(const ImuSample& sample) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    fuser_->AddImu(sample);
  }
  bool AddInertialState(int64_t t_ns) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->AddInertialState(t_ns);
  }
  void SetPose(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    fuser_->SetPose(t_ns, T_M_C, covariance);
  }
  void Reset() override {
    const std::lock_guard<std::mutex> lock(mutex_);
    fuser_->Reset();
  }
  [[nodiscard]] std::optional<PoseEstimate> Latest() const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->Latest();
  }
  [[nodiscard]] std::optional<MotionEstimate> LatestMotion() const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->LatestMotion();
  }
  [[nodiscard]] std::vector<PoseEstimate> Trajectory() const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->Trajectory();
  }
  [[nodiscard]] Diagnostics diagnostics() const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return fuser_->diagnostics();
  }

 private:
  mutable std::mutex mutex_;
  std::unique_ptr<Fuser> fuser_;
};

}  // namespace mbfuse
