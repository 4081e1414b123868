// SPDX-License-Identifier: BSD-3-Clause
#include "fuser_node.h"

#include <algorithm>

#include <diagnostic_msgs/DiagnosticStatus.h>

#include "image_input.h"
#include "mbfuse/model/polygon_model.h"
#include "ros_conversions.h"

namespace mbfuse::ros_bridge {
namespace {

constexpr double kLogEveryS = 5.0;
constexpr uint32_t kInputQueue = 50;  // Measurements are small; images are queued by the worker.
constexpr uint32_t kImuQueue = 400;   // Two seconds of a 200 Hz IMU.
// Measurements: odometry waits for the IMU's readings while at most this much newer odometry
// comes (3 frames at 30 Hz): long enough for a reading published after the frame, short for a
// stalled IMU.
constexpr int64_t kMaxImuWaitNs = 100'000'000;

const char* InputName(NodeParameters::Input input) {
  return input == NodeParameters::Input::kImages ? "images" : "measurements";
}

}  // namespace

FuserNode::FuserNode(const ros::NodeHandle& nh, NodeParameters parameters)
    : nh_(nh),
      parameters_(std::move(parameters)),
      output_(nh_,
              parameters_.frames,
              parameters_.publish_tf,
              parameters_.transform_time_offset_s,
              parameters_.transform_timeout_s) {
  if (parameters_.input == NodeParameters::Input::kMeasurements) {
    fuser_ = MakeFuser(parameters_.run.pipeline.mode,
                       parameters_.run.pipeline.fuser,
                       parameters_.run.pipeline.smoother);
    differential_.emplace(parameters_.frames, parameters_.T_B_C);
    odometry_sub_ =
        nh_.subscribe(parameters_.odom_topic, kInputQueue, &FuserNode::OnOdometry, this);
    pose_sub_ = nh_.subscribe(parameters_.pose_topic, kInputQueue, &FuserNode::OnPose, this);
    if (!parameters_.imu_topic.empty())
      odometry_hold_.emplace(kMaxImuWaitNs);
  } else {
    color_sub_ =
        std::make_unique<message_filters::Subscriber<Image>>(nh_, "rgb/image_rect_color", 5);
    depth_sub_ =
        std::make_unique<message_filters::Subscriber<Image>>(nh_, "depth_registered/image_raw", 5);
    // The latest camera serves every frame: a latched CameraInfo published once is enough.
    info_sub_ = nh_.subscribe("rgb/camera_info", 5, &FuserNode::OnCameraInfo, this);
    sync_ = std::make_unique<message_filters::Synchronizer<SyncPolicy>>(
        SyncPolicy(10), *color_sub_, *depth_sub_);
    sync_->registerCallback(&FuserNode::OnImages, this);
    sync_->registerDropCallback(&FuserNode::OnIncompleteFrame, this);
    worker_ = std::thread(&FuserNode::ProcessFrames, this);
  }
  if (!parameters_.imu_topic.empty())
    imu_sub_ = nh_.subscribe(parameters_.imu_topic, kImuQueue, &FuserNode::OnImu, this);
  set_pose_sub_ = nh_.subscribe("set_pose", 5, &FuserNode::OnSetPoseTopic, this);
  set_pose_srv_ = nh_.advertiseService("set_pose", &FuserNode::OnSetPoseService, this);
  reset_srv_ = nh_.advertiseService("reset", &FuserNode::OnReset, this);
  diagnostics_timer_ = nh_.createTimer(ros::Duration(parameters_.diagnostics_period_s),
                                       [this](const ros::TimerEvent&) { PublishDiagnostics(); });
  // Subscribed: what is published from now on is received, or counted where it is refused.
  ROS_INFO("mbfuse_node: %s input, mode %s: subscribed",
           InputName(parameters_.input),
           ToString(parameters_.run.pipeline.mode));
  PublishDiagnostics();
}

FuserNode::~FuserNode() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  queue_changed_.notify_all();
  if (worker_.joinable())
    worker_.join();
}

void FuserNode::Reject(const std::string& what, const std::string& reason) {
  ++counts_["rejected_" + reason];
  ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: %s rejected: %s", what.c_str(), reason.c_str());
}

void FuserNode::OnOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_["odometry_received"];
  const DifferentialOdometry::Result result = differential_->Add(*msg);
  if (!result.rejected.empty()) {
    Reject("odometry", result.rejected);
    return;
  }
  if (!result.relative)
    return;
  if (!odometry_hold_) {
    FuseOdometry(*result.relative);
    return;
  }
  odometry_hold_->AddOdometry(*result.relative);
  FuseReleasedOdometry();
}

void FuserNode::FuseOdometry(const RelativePose& odometry) {
  try {
    fuser_->AddOdometry(odometry);
    ++counts_["odometry"];
  } catch (const std::invalid_argument& e) {
    Reject("odometry", "fuser_refused");
    ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: %s", e.what());
    return;
  }
  if (const auto latest = fuser_->Latest(); latest && latest->t_ns == odometry.t_to_ns)
    PublishEstimate(*latest);
}

void FuserNode::OnPose(const PoseMsg::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_["pose_received"];
  const AbsoluteResult result = ToAbsolutePose(*msg, parameters_.frames, parameters_.T_B_C);
  if (!result.rejected.empty()) {
    Reject("pose", result.rejected);
    return;
  }
  // Latest() is not free (the smoother's marginal covariance): only asked when it decides.
  if (!parameters_.smooth_lagged_data) {
    const std::optional<PoseEstimate> latest = fuser_->Latest();
    if (latest && result.pose->t_ns < latest->t_ns) {
      Reject("pose", "lagged");
      return;
    }
  }
  try {
    const Verdict verdict = fuser_->AddAbsolute(*result.pose);
    ++counts_[std::string("pose_") + ToString(verdict)];
    if (verdict == Verdict::kInitialized || verdict == Verdict::kAccepted) {
      if (const auto latest = fuser_->Latest())
        PublishEstimate(*latest);
    }
  } catch (const std::invalid_argument& e) {
    Reject("pose", "fuser_refused");
    ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: %s", e.what());
  }
}

void FuserNode::OnImages(const Image::ConstPtr& color, const Image::ConstPtr& depth) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_["frames_received"];
  waiting_for_camera_.emplace_back(color, depth);
  if (static_cast<int>(waiting_for_camera_.size()) > parameters_.queue_size) {
    waiting_for_camera_.pop_front();
    ++counts_["frames_without_camera_info"];
    ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: no usable camera_info yet; dropping frames");
  }
  if (camera_)
    QueueWaitingPairs();
}

void FuserNode::OnCameraInfo(const CameraInfo::ConstPtr& info) {
  std::string why;
  const std::optional<PinholeCamera> camera = FromCameraInfo(*info, &why);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!camera) {
    Reject("camera_info", "bad_camera_info");
    ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: camera_info: %s", why.c_str());
    return;
  }
  if (!camera_ || !SameCamera(*camera_, *camera)) {
    undistortion_.reset();
    if (camera->HasDistortion())
      undistortion_.emplace(*camera);
  }
  camera_ = camera;
  QueueWaitingPairs();
}

void FuserNode::QueueWaitingPairs() {
  for (; !waiting_for_camera_.empty(); waiting_for_camera_.pop_front()) {
    const auto& [color, depth] = waiting_for_camera_.front();
    FrameResultOrReason converted =
        ToRgbdFrame(*color, *depth, *camera_, undistortion_ ? &*undistortion_ : nullptr);
    if (!converted.frame) {
      Reject("image", converted.rejected);
      continue;
    }
    if (converted.frame->t_ns <= last_frame_ns_) {
      Reject("image", reject::kStampNotIncreasing);
      continue;
    }
    last_frame_ns_ = converted.frame->t_ns;
    converted.frame->index = frames_++;
    QueueFrame(std::move(*converted.frame));
  }
}

void FuserNode::QueueFrame(RgbdFrame frame) {
  ++counts_["frames_queued"];
  queue_.push_back(std::move(frame));
  if (static_cast<int>(queue_.size()) > parameters_.queue_size) {
    queue_.pop_front();
    ++counts_["frames_dropped"];
    ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: the pipeline is behind; dropping frames");
  }
  pending_max_ = std::max(pending_max_, FramesHeld());
  queue_changed_.notify_one();
}

int64_t FuserNode::FramesHeld() const {
  return static_cast<int64_t>(queue_.size()) + (announced_ ? 1 : 0) + (processing_ ? 1 : 0);
}

void FuserNode::OnIncompleteFrame(const Image::ConstPtr& /*color*/,
                                  const Image::ConstPtr& /*depth*/) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_["frames_incomplete"];
  ROS_WARN_THROTTLE(kLogEveryS,
                    "mbfuse_node: a frame came without its colour or depth image (lost on the "
                    "way, or stamped apart)");
}

void FuserNode::StartPipeline(const PinholeCamera& camera) {
  pipeline_ =
      std::make_unique<Pipeline>(parameters_.run.model_path, camera, parameters_.run.pipeline);
  restart_requested_ = false;
  if (restart_pose_) {
    pipeline_->SetInitialization(InitMode::kPose, {}, {}, *restart_pose_);
    restart_pose_.reset();
  } else if (parameters_.run.init == InitMode::kPoints) {
    const auto points = ReadVispInitFile(parameters_.init_file);
    const auto pixels = ReadImagePoints(parameters_.clicks_file);
    pipeline_->SetInitialization(InitMode::kPoints, points, pixels);
  } else {
    pipeline_->SetInitialization(InitMode::kPose, {}, {}, parameters_.initial_pose);
  }
}

void FuserNode::ProcessFrames() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    queue_changed_.wait(lock, [this] { return stopping_ || announced_ || !queue_.empty(); });
    if (stopping_)
      return;
    RgbdFrame frame;
    if (announced_) {
      frame = std::move(*announced_);
      announced_.reset();
    } else {
      frame = std::move(queue_.front());
      queue_.pop_front();
    }
    processing_ = true;
    try {
      if (!pipeline_ || restart_requested_)
        StartPipeline(frame.camera);
    } catch (const std::exception& e) {
      // The model or init files broke after start-up checks: nothing can run; say so and wait.
      ++counts_["pipeline_start_failed"];
      processing_ = false;
      ROS_ERROR_THROTTLE(kLogEveryS, "mbfuse_node: cannot start the pipeline: %s", e.what());
      continue;
    }
    // The pipeline runs unlocked, so that callbacks queue (and drop) frames meanwhile; only this
    // thread touches pipeline_ (services ask for a restart through restart_requested_).
    Pipeline* pipeline = pipeline_.get();
    // A frame already waiting is taken off the queue (where it could be dropped) and announced:
    // its odometry runs on the pipeline's second thread while this frame's tracker and fuser run.
    if (!queue_.empty() && !restart_requested_) {
      announced_ = std::move(queue_.front());
      queue_.pop_front();
    }
    const RgbdFrame* next = announced_ ? &*announced_ : nullptr;
    const std::vector<ImuSample> readings = TakeReadingsFor(frame, lock);
    if (stopping_)
      return;
    GiveReadings(readings, pipeline);
    lock.unlock();
    PipelineFrame result;
    try {
      result = pipeline->Process(frame, next);
    } catch (const std::exception& e) {
      // A broken contract (the pipeline's own checks): start again from the next frame.
      lock.lock();
      processing_ = false;
      restart_requested_ = true;
      ++counts_["frames_failed"];
      ROS_ERROR_THROTTLE(kLogEveryS, "mbfuse_node: the pipeline failed on a frame: %s", e.what());
      continue;
    }
    lock.lock();
    processing_ = false;
    if (!result.skipped.empty()) {  // E.g. the camera's resolution changed.
      ++counts_["frames_skipped"];
      ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: frame skipped: %s", result.skipped.c_str());
      continue;
    }
    ++counts_["frames_processed"];
    if (result.track.valid())
      ++counts_["tracker_valid"];
    if (result.verdict)
      ++counts_[std::string("pose_") + ToString(*result.verdict)];
    if (!result.tracked && !result.track.reason.empty())
      ROS_WARN_THROTTLE(kLogEveryS, "mbfuse_node: tracker: %s", result.track.reason.c_str());
    if (result.estimate)
      PublishEstimate(*result.estimate);
    else
      ++counts_["frames_without_pose"];
    // After the pose is out, and unlocked: the diagnostics wait for the loop closures that the
    // pipeline fuses after the frame on its second thread.
    lock.unlock();
    const Diagnostics diagnostics = pipeline->diagnostics();
    lock.lock();
    pipeline_diagnostics_ = diagnostics;
  }
}

void FuserNode::PublishEstimate(const PoseEstimate& estimate) {
  // Lost: no absolute pose accepted for the fused timeout; re-acquired: one accepted again.
  if (last_status_ == EstimateStatus::kFused && estimate.status == EstimateStatus::kDeadReckoning)
    ++counts_["lost"];
  if (last_status_ == EstimateStatus::kDeadReckoning && estimate.status == EstimateStatus::kFused)
    ++counts_["reacquired"];
  last_status_ = estimate.status;
  PublishWithTwist(estimate);
  ++counts_["poses_published"];
}

bool FuserNode::SetPose(const PoseMsg& msg) {
  const AbsoluteResult result = ToAbsolutePose(msg, parameters_.frames, parameters_.T_B_C);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!result.rejected.empty()) {
    Reject("set_pose", result.rejected);
    return false;
  }
  ++counts_["set_pose"];
  last_status_.reset();
  if (fuser_) {
    fuser_->SetPose(result.pose->t_ns, result.pose->T_M_C, result.pose->covariance);
    differential_->Reset();
    if (odometry_hold_)
      odometry_hold_->Clear();
  } else {
    restart_pose_ = result.pose->T_M_C;
    restart_requested_ = true;
  }
  ROS_INFO("mbfuse_node: pose set");
  return true;
}

bool FuserNode::OnSetPoseService(mbfuse_ros::SetPose::Request& request,
                                 mbfuse_ros::SetPose::Response& /*response*/) {
  return SetPose(request.pose);
}

void FuserNode::OnSetPoseTopic(const PoseMsg::ConstPtr& msg) { SetPose(*msg); }

bool FuserNode::OnReset(std_srvs::Empty::Request& /*request*/,
                        std_srvs::Empty::Response& /*response*/) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_["reset"];
  last_status_.reset();
  if (fuser_) {
    fuser_->Reset();
    differential_->Reset();
    if (odometry_hold_)
      odometry_hold_->Clear();
  } else {
    // The next frame builds a new pipeline, initialised as at start-up.
    restart_pose_.reset();
    restart_requested_ = true;
  }
  ROS_INFO("mbfuse_node: reset");
  return true;
}

void FuserNode::PublishDiagnostics() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, std::string> values;
  int64_t skipped = 0;  // Every message refused, whatever the reason.
  for (const auto& [key, count] : counts_) {
    values[key] = std::to_string(count);
    if (key.rfind("rejected_", 0) == 0)
      skipped += count;
  }
  values["skipped"] = std::to_string(skipped);
  if (parameters_.input == NodeParameters::Input::kImages) {
    // Every frame received is waiting, in hand, processed, dropped or refused (each counted).
    values["frames_pending"] =
        std::to_string(static_cast<int64_t>(waiting_for_camera_.size()) + FramesHeld());
    values["frames_pending_max"] = std::to_string(pending_max_);
  }
  values["input"] = InputName(parameters_.input);
  values["mode"] = ToString(parameters_.run.pipeline.mode);
  values["tf_parent"] =
      output_.publishes_map_to_odom() ? parameters_.frames.odom : parameters_.frames.base_link;
  const std::optional<Diagnostics> fuser =
      fuser_ ? std::optional<Diagnostics>(fuser_->diagnostics()) : pipeline_diagnostics_;
  if (fuser) {
    values["accepted"] = std::to_string(fuser->absolute_accepted);
    values["gated"] = std::to_string(fuser->absolute_gated);
    values["too_old"] = std::to_string(fuser->absolute_too_old);
  }
  uint8_t level = diagnostic_msgs::DiagnosticStatus::OK;
  std::string message = "fused";
  if (!last_status_) {
    level = diagnostic_msgs::DiagnosticStatus::WARN;
    message = "not initialised";
  } else if (*last_status_ == EstimateStatus::kDeadReckoning) {
    level = diagnostic_msgs::DiagnosticStatus::WARN;
    message = "dead reckoning";
  }
  output_.PublishDiagnostics(level, message, values);
}

}  // namespace mbfuse::ros_bridge
