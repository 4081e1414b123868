// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>

#include "mbfuse/estimator/types.h"

namespace mbfuse::ros_bridge {

/// The frames the node knows (REP-105 names, and the camera's optical frame).
struct Frames {
  std::string map = "map";
  std::string odom = "odom";
  std::string base_link = "base_link";
  std::string camera = "camera_rgb_optical_frame";
};

/// Why an input message was not used; the diagnostics count each reason apart.
namespace reject {
inline constexpr const char* kNotFinite = "not_finite";
inline constexpr const char* kBadCovariance = "bad_covariance";
inline constexpr const char* kStampNotIncreasing = "stamp_not_increasing";
inline constexpr const char* kUnknownFrame = "unknown_frame";
inline constexpr const char* kNotProvided = "not_provided";  ///< REP-145's -1 covariance.
}  // namespace reject

/// Relative motion from a stream of nav_msgs/Odometry, as robot_localization's
/// odomN_differential: the motion between two consecutive messages' poses, in the camera frame
/// (through T_B_C when child_frame_id is base_link; as is when it is the camera frame).
/// Its covariance is the twist covariance times dt^2 when the message has one (its diagonal is
/// not all zero), else the two poses' covariances propagated into the relative pose as if
/// independent (robot_localization sums them).
class DifferentialOdometry {
 public:
  DifferentialOdometry(Frames frames, const Pose3& T_B_C);

  struct Result {
    std::optional<RelativePose> relative;  ///< Nothing for the first message, or a rejected one.
    std::string rejected;                  ///< A reject:: reason, or empty.
  };
  /// A rejected message leaves the previous one as the reference, so the chain stays intact.
  Result Add(const nav_msgs::Odometry& msg);
  /// Forgets the previous message (after a reset of the fuser).
  void Reset() { previous_.reset(); }

 private:
  Frames frames_;
  Pose3 T_B_C_;
  std::optional<nav_msgs::Odometry> previous_;
};

/// An absolute camera pose from a geometry_msgs/PoseWithCovarianceStamped:
///  - header.frame_id == frames.map: the pose of base_link in the map (robot_localization's
///    poseN), moved to the camera through T_B_C;
///  - header.frame_id == frames.camera: the pose of the model (map) in the camera, as ViSP's
///    visp_tracker publishes it on object_position_covariance; inverted.
/// Anything else is refused (reject::kUnknownFrame), as are NaN and non-SPD covariances. The
/// set_pose service and topic read their pose the same way.
struct AbsoluteResult {
  std::optional<AbsolutePose> pose;
  std::string rejected;
};
AbsoluteResult ToAbsolutePose(const geometry_msgs::PoseWithCovarianceStamped& msg,
                              const Frames& frames,
                              const Pose3& T_B_C);

}  // namespace mbfuse::ros_bridge
