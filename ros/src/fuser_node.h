// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <climits>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Empty.h>

#include "imu_input.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/io/lens_undistortion.h"
#include "mbfuse/pipeline/pipeline.h"
#include "mbfuse_ros/SetPose.h"
#include "measurement_input.h"
#include "node_parameters.h"
#include "output_publisher.h"

namespace mbfuse::ros_bridge {

/// mbfuse_node (docs/ros.md): the fuser behind ROS topics, in one of two inputs.
///  - Images: colour + registered depth synchronised by stamp, with the latest CameraInfo (so a
///    driver that publishes it once, latched, works too), run through the whole pipeline on a
///    worker thread. Frames wait in a queue of `queue_size`; when the pipeline falls behind, the
///    oldest waiting frame is dropped and counted, never queued without bound. Frames that come
///    before any CameraInfo wait for it in the same queue.
///  - Measurements: nav_msgs/Odometry as relative motion and PoseWithCovarianceStamped as
///    absolute poses, into the fuser alone, in the callback.
/// With ~imu0, sensor_msgs/Imu too (fuser_node_imu.cc): measurements hold odometry until the
/// readings pass its stamp (OdometryHold); images hold each frame until they pass it (or a
/// bounded wait); the twist comes from the estimate's velocity.
/// Bad messages are counted by reason (diagnostics) and logged at a throttled rate; none stops
/// the node.
class FuserNode {
 public:
  /// `nh`: where the topics and services go; the parameters are read beforehand (from ~).
  FuserNode(const ros::NodeHandle& nh, NodeParameters parameters);
  ~FuserNode();
  FuserNode(const FuserNode&) = delete;
  FuserNode& operator=(const FuserNode&) = delete;

 private:
  using Image = sensor_msgs::Image;
  using CameraInfo = sensor_msgs::CameraInfo;
  using PoseMsg = geometry_msgs::PoseWithCovarianceStamped;
  using SyncPolicy = message_filters::sync_policies::ExactTime<Image, Image>;

  void OnOdometry(const nav_msgs::Odometry::ConstPtr& msg);
  void OnPose(const PoseMsg::ConstPtr& msg);
  void OnImu(const sensor_msgs::Imu::ConstPtr& msg);
  /// Fuses odometry (under the mutex) and publishes its estimate.
  void FuseOdometry(const RelativePose& odometry);
  /// Fuses the odometry the IMU's readings have reached (under the mutex).
  void FuseReleasedOdometry();
  /// Images: the readings up to a little after the frame (on the camera's clock), once they have
  /// come or after a bounded wait (the lock released meanwhile), as mbfuse_run gives them.
  std::vector<ImuSample> TakeReadingsFor(const RgbdFrame& frame,
                                         std::unique_lock<std::mutex>& lock);
  /// Images: the readings to the pipeline, before its frame (the worker, under the mutex).
  void GiveReadings(const std::vector<ImuSample>& readings, Pipeline* pipeline);
  /// The latest reading, for the twist.
  void NoteReading(const ImuSample& sample);
  [[nodiscard]] int64_t OnCameraClock(int64_t imu_t_ns) const;
  /// odometry/filtered with the twist where the estimate has a motion at its stamp.
  void PublishWithTwist(const PoseEstimate& estimate);
  void OnImages(const Image::ConstPtr& color, const Image::ConstPtr& depth);
  void OnCameraInfo(const CameraInfo::ConstPtr& info);
  /// A stamp for which only the colour or only the depth image came (the other was lost or is
  /// stamped apart): counted, since it never becomes a frame.
  void OnIncompleteFrame(const Image::ConstPtr& color, const Image::ConstPtr& depth);
  /// Converts the pairs waiting for a camera into frames and queues them (under the mutex).
  void QueueWaitingPairs();
  /// Queues a frame for the worker, dropping (and counting) the oldest one when the queue is full.
  void QueueFrame(RgbdFrame frame);
  /// Frames queued, announced or in hand (under the mutex).
  int64_t FramesHeld() const;
  void ProcessFrames();
  /// Builds the pipeline for `camera`, initialised as the parameters (or a set_pose) say.
  void StartPipeline(const PinholeCamera& camera);
  bool OnSetPoseService(mbfuse_ros::SetPose::Request& request,
                        mbfuse_ros::SetPose::Response& response);
  void OnSetPoseTopic(const PoseMsg::ConstPtr& msg);
  bool OnReset(std_srvs::Empty::Request& request, std_srvs::Empty::Response& response);
  /// Restarts from a pose (measurements: the fuser; images: the pipeline, at the next frame).
  bool SetPose(const PoseMsg& msg);
  void Reject(const std::string& what, const std::string& reason);
  void PublishEstimate(const PoseEstimate& estimate);
  void PublishDiagnostics();

  ros::NodeHandle nh_;
  NodeParameters parameters_;
  OutputPublisher output_;

  std::mutex mutex_;  // Guards everything below: callbacks, services and the worker share it.
  std::unique_ptr<Fuser> fuser_;  // Measurements input.
  std::optional<DifferentialOdometry> differential_;
  std::optional<OdometryHold> odometry_hold_;            // With ~imu0.
  Eigen::Vector3d last_gyro_ = Eigen::Vector3d::Zero();  // The latest reading's, for the twist.
  double reading_interval_s_ = 0.0;                      // Between the last two readings.
  int64_t last_reading_ns_ = 0;
  // Images: readings waiting for their frames (IMU clock), and the latest one's camera stamp.
  std::deque<ImuSample> readings_for_frames_;
  int64_t latest_reading_camera_ns_ = INT64_MIN;
  std::unique_ptr<Pipeline> pipeline_;  // Images input; built at the first frame.
  bool restart_requested_ = false;      // Images: reset or set_pose, done at the next frame.
  std::optional<Pose3> restart_pose_;   // The set_pose's pose, if it was one.
  std::optional<Diagnostics> pipeline_diagnostics_;  // After the last frame.
  int64_t last_frame_ns_ = -1;
  int frames_ = 0;
  std::map<std::string, int64_t> counts_;
  std::optional<EstimateStatus> last_status_;

  std::optional<PinholeCamera> camera_;  // From the latest usable CameraInfo.
  // Its lens distortion taken out of every frame (made when the camera changes: ~10 ms).
  std::optional<LensUndistortion> undistortion_;
  // Colour and depth pairs that came before any usable CameraInfo (at most queue_size).
  std::deque<std::pair<Image::ConstPtr, Image::ConstPtr>> waiting_for_camera_;
  std::deque<RgbdFrame> queue_;  // Frames waiting for the pipeline.
  bool processing_ = false;      // The worker has a frame in hand.
  int64_t pending_max_ = 0;      // The most frames ever waiting or in hand at once.
  // The frame after the one being processed, announced to Process() (its odometry runs ahead).
  // Only the worker touches it.
  std::optional<RgbdFrame> announced_;
  std::condition_variable queue_changed_;
  bool stopping_ = false;
  std::thread worker_;

  ros::Subscriber odometry_sub_, pose_sub_, imu_sub_, set_pose_sub_;
  std::unique_ptr<message_filters::Subscriber<Image>> color_sub_, depth_sub_;
  ros::Subscriber info_sub_;
  std::unique_ptr<message_filters::Synchronizer<SyncPolicy>> sync_;
  ros::ServiceServer set_pose_srv_, reset_srv_;
  ros::Timer diagnostics_timer_;
};

}  // namespace mbfuse::ros_bridge
