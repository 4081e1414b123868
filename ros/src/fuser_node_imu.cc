// SPDX-License-Identifier: BSD-3-Clause
// FuserNode's IMU (~imu0, docs/ros.md): readings into the fuser (measurements) or held for the
// pipeline's frames (images), odometry held for them, and the twist from the estimate.
#include <cmath>

#include "fuser_node.h"

namespace mbfuse::ros_bridge {
namespace {

constexpr double kLogEveryS = 5.0;
// Images: a frame waits for a reading this far after its stamp, as mbfuse_run gives them...
constexpr int64_t kImuLeadNs = 10'000'000;
// ...for at most this long (the IMU stalled, or the recording ended).
constexpr std::chrono::milliseconds kImuWaitForFrame{200};

}  // namespace

int64_t FuserNode::OnCameraClock(int64_t imu_t_ns) const {
  return imu_t_ns - std::llround(parameters_.run.pipeline.fuser.imu.time_shift_s * 1e9);
}

void FuserNode::NoteReading(const ImuSample& sample) {
  if (last_reading_ns_ != 0)
    reading_interval_s_ = static_cast<double>(sample.t_ns - last_reading_ns_) * 1e-9;
  last_reading_ns_ = sample.t_ns;
  last_gyro_ = sample.gyro;
}

void FuserNode::FuseReleasedOdometry() {
  int64_t without_readings = 0;
  for (const RelativePose& odometry : odometry_hold_->Release(&without_readings))
    FuseOdometry(odometry);
  if (without_readings > 0) {
    counts_["odometry_without_imu"] += without_readings;
    ROS_WARN_THROTTLE(kLogEveryS,
                      "mbfuse_node: odometry waited for the IMU in vain; fused without readings");
  }
}

void FuserNode::OnImu(const sensor_msgs::Imu::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_["imu_received"];
  const ImuResult result = ToImuSample(*msg, parameters_.imu_frame);
  if (!result.rejected.empty()) {
    Reject("imu", result.rejected);
    return;
  }
  const ImuSample& sample = *result.sample;
  if (!fuser_) {
    // Images: held for the frames; the pipeline takes them on the worker's thread.
    if (!readings_for_frames_.empty() && sample.t_ns <= readings_for_frames_.back().t_ns) {
      Reject("imu", reject::kStampNotIncreasing);
      return;
    }
    readings_for_frames_.push_back(sample);
    latest_reading_camera_ns_ = OnCameraClock(sample.t_ns);
    queue_changed_.notify_all();
    return;
  }
  try {
    fuser_->AddImu(sample);
  } catch (const std::invalid_argument& e) {  // Out of order, or a repeated stamp.
    Reject("imu", "fuser_refused");
    ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: %s", e.what());
    return;
  }
  ++counts_["imu"];
  NoteReading(sample);
  odometry_hold_->AddReadingStamp(OnCameraClock(sample.t_ns));
  FuseReleasedOdometry();
}

std::vector<ImuSample> FuserNode::TakeReadingsFor(const RgbdFrame& frame,
                                                  std::unique_lock<std::mutex>& lock) {
  if (parameters_.imu_topic.empty())
    return {};
  const int64_t until = frame.t_ns + kImuLeadNs;
  const bool reached = queue_changed_.wait_for(
      lock, kImuWaitForFrame, [&] { return stopping_ || latest_reading_camera_ns_ >= until; });
  if (!reached) {
    ++counts_["frames_without_imu"];
    ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: a frame waited for the IMU in vain");
  }
  std::vector<ImuSample> readings;
  while (!readings_for_frames_.empty() &&
         OnCameraClock(readings_for_frames_.front().t_ns) <= until) {
    readings.push_back(readings_for_frames_.front());
    readings_for_frames_.pop_front();
  }
  return readings;
}

void FuserNode::GiveReadings(const std::vector<ImuSample>& readings, Pipeline* pipeline) {
  for (const ImuSample& sample : readings) {
    try {
      pipeline->AddImu(sample);
      ++counts_["imu"];
      NoteReading(sample);
    } catch (const std::invalid_argument& e) {  // Older than a reading before a restart.
      Reject("imu", "fuser_refused");
      ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: %s", e.what());
    }
  }
}

void FuserNode::PublishWithTwist(const PoseEstimate& estimate) {
  std::optional<MotionEstimate> motion;
  if (fuser_)
    motion = fuser_->LatestMotion();
  else if (pipeline_)
    motion = pipeline_->LatestMotion();
  if (!motion || motion->t_ns != estimate.t_ns || reading_interval_s_ <= 0.0) {
    output_.Publish(estimate);
    return;
  }
  const BodyTwist twist = TwistOfBody(estimate,
                                      *motion,
                                      last_gyro_,
                                      reading_interval_s_,
                                      parameters_.run.pipeline.fuser.imu,
                                      parameters_.T_B_C);
  output_.Publish(estimate, &twist);
}

}  // namespace mbfuse::ros_bridge
