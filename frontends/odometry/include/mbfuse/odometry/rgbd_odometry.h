// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mbfuse/estimator/types.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/io/frame_source.h"

namespace mbfuse {

struct OdometryOptions {
  // Features and matching.
  std::string features = "orb";  ///< "orb" (default, as RGBDSLAM v2) or "sift" (the paper's).
  int max_features = 1000;
  /// Scale each grey image to a mean of 128 before detecting features: FAST's threshold is in
  /// grey levels, so an image made darker by the camera's exposure (not by the scene) loses its
  /// corners otherwise. The descriptors do not change with a gain.
  bool normalise_brightness = true;
  double ratio = 0.8;        ///< Lowe's ratio test on the two nearest descriptors.
  double min_depth_m = 0.3;  ///< Keypoints without depth in [min, max] are not used.
  double max_depth_m = 6.0;
  // Motion: RANSAC on 3D-3D matches, then Ceres on reprojection + depth errors.
  int ransac_iterations = 200;
  double inlier_px = 3.0;  ///< Reprojection gate of an inlier (and 3 sigma_z in depth).
  int min_inliers = 20;
  uint64_t seed = 1;         ///< RANSAC sampling; results are deterministic for a seed.
  double pixel_sigma = 1.0;  ///< Keypoint position noise, px.
  double depth_sigma_coefficient = 1.425e-3;  ///< sigma_z = c z^2 + floor (Kinect).
  double depth_sigma_floor_m = 0.002;
  // Covariance: the refinement's (J^T W J)^-1 times the a-posteriori variance factor, times this
  // inflation (calibrated on synthetic sequences, benchmarks/README.md), plus floors.
  double covariance_inflation = 1.0;
  double sigma_position_floor_m = 0.0005;
  double sigma_rotation_floor_rad = 0.0002;
  /// Beyond these standard deviations the geometry is degenerate: no measurement.
  double max_sigma_position_m = 0.05;
  double max_sigma_rotation_deg = 2.0;
  /// The motion must carry at least this share of the current frame's depth onto the reference
  /// frame's (within 3 sigma of the depth noise and 1 cm): features on one thing that moves (a
  /// person walking by where nothing else has texture) give its motion, and the walls' depth
  /// disagrees. Measured (benchmarks/README.md, "People crossing"): 0.95-1.0 for right motions,
  /// 0.74 beside people crossing the view, 0.45 for a person's own motion, 0.49 for a 5 cm wrong
  /// step after a blank stretch. 0: not checked.
  double min_static_depth_agreement = 0.6;
  /// After this many failed frames in a row the chain restarts from the current frame.
  int max_failures_in_a_row = 15;
  // Keyframes and small loop closures.
  int keyframes = 10;  ///< The paper kept 10.
  double keyframe_distance_m = 0.3;
  double keyframe_angle_deg = 15.0;
  int loop_every_n_frames = 5;             ///< Try closures on every n-th successful frame...
  int max_loop_candidates = 2;             ///< ...against at most this many keyframes...
  double loop_candidate_distance_m = 2.0;  ///< ...that odometry says are this close.
  double loop_candidate_angle_deg = 45.0;
};

struct OdometryResult {
  /// From the last frame that chained (normally the previous one) to this frame; unset on failure.
  std::optional<RelativePose> odometry;
  /// Extra relative poses from older keyframes to an earlier frame (for Fuser::AddLoopClosure):
  /// the feature odometry delivers a closing frame's closures with the next frame's result, so
  /// that the closing frame's pose does not wait for them (RgbdOdometry::TakeLoopClosures).
  std::vector<RelativePose> loop_closures;
  std::string failure;     ///< Why there is no odometry (empty when there is).
  bool restarted = false;  ///< The chain restarted at this frame after repeated failures.
  int matches = 0;
  int inliers = 0;
  double time_ms = 0.0;
};

/// RGB-D visual odometry: relative camera poses between frames with covariances the estimator can
/// trust, or no measurement and why (too few features, matches or inliers, degenerate geometry,
/// no depth). The first frame gives no odometry.
class RgbdOdometry {
 public:
  virtual ~RgbdOdometry() = default;
  virtual OdometryResult Process(const RgbdFrame& frame) = 0;
  /// The loop closures of the last closing frame, matched now if they have not been, which the
  /// next Process() then does not return. The feature odometry matches a closing frame's closures
  /// after its result, so that its pose does not wait for them: a caller with a thread idle
  /// between frames takes them there; Process() returns those nobody took. The closures are the
  /// same either way. Never call it while a Process() runs.
  virtual std::vector<RelativePose> TakeLoopClosures() { return {}; }
};

/// Feature-based odometry (OpenCV ORB or SIFT, RANSAC, Ceres refinement, keyframe closures).
/// Throws std::invalid_argument for unknown feature types or invalid options.
std::unique_ptr<RgbdOdometry> MakeFeatureOdometry(const PinholeCamera& camera,
                                                  const OdometryOptions& options = {});

/// OpenCV contrib's dense odometry for comparison: "rgbd" (RgbdOdometry, photometric), "icp"
/// (ICPOdometry) or "rgbd_icp". It gives no covariance of its own: a fixed diagonal one
/// (sigma_m, sigma_rad per frame) is reported. No loop closures.
std::unique_ptr<RgbdOdometry> MakeDenseOdometry(const PinholeCamera& camera,
                                                const std::string& kind,
                                                double sigma_m = 0.005,
                                                double sigma_rad = 0.003);

}  // namespace mbfuse
