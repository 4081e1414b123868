// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include <opencv2/core/mat.hpp>

#include "mbfuse/depth_model/depth_check.h"
#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/model/model_surface.h"

namespace mbfuse {

/// A face needs this many rays with depth on it before it can be found seen through.
inline constexpr int kMinSeeThroughRays = 20;

struct DepthAlignmentOptions {
  bool enabled = true;
  int grid_step_px = 10;  ///< Depth pixels on a grid this coarse: ~3,000 at 640 x 480.
  int iterations = 6;     ///< Gauss-Newton steps from the prediction.
  /// A point farther than this from the face its ray hits is not on it (clutter, wrong face; a
  /// door leaf 0.12 m behind the model's flush door face, which pulled fixes near doors 20 cm
  /// across a corridor at 0.12)...
  double max_residual_m = 0.06;
  /// ...after the first steps, which search as far as the prediction may be off
  /// (AlignDepthToModel's search_m), halving each step, at most this far.
  double max_search_m = 1.0;
  double huber_sigmas = 2.0;  ///< Points beyond this many sigmas get Huber weights.
  /// A direction known worse than this (metres; radians count as metres at 1 m) is unobserved.
  double max_sigma = 0.5;
  /// The depth's error is far from independent pixel to pixel (one wall a little off the model
  /// moves every point on it), so the pixels' information is scaled down by this factor...
  double information_scale = 0.002;
  /// ...and these are added to the covariance of every observed direction (metres, radians).
  double sigma_position_floor_m = 0.003;
  double sigma_rotation_floor_rad = 0.002;
  int min_points = 100;
  /// A fit whose residuals, each in its own sensor sigma, have a larger rms than this has locked
  /// onto the wrong surfaces: no fix. Around the loop (DepthAlignmentCalibration) the right fixes
  /// had 0.9-2.0 and the locks onto door leaves 2.8-4.6. 0: not checked.
  double max_rms_sigmas = 2.5;
  /// A fit in which fewer than this share of the depth points lie on the model's faces has
  /// aligned the wrong place: after a kidnap into another room the alignment from the old pose
  /// fitted 15-29 % of the depth, and right fixes fitted 47 % or more (1st percentile, with
  /// clutter and people crossing the view; benchmarks/README.md). 0: not checked.
  double min_model_share = 0.35;
  /// A face that the depth sees through is not in the building (a wall the model has and the
  /// building lacks; clutter and people stand in front of faces, never behind): where the fit
  /// ended, at least this share of the rays that hit the face, and at least kMinSeeThroughRays,
  /// found depth behind its plane by more than twice max_residual_m and 3 sensor sigmas, and
  /// some of its points were inliers. The fit is then done again from the prediction without
  /// such faces, so that the few points that happen to lie within the band behind one do not
  /// pull the fix along directions nothing else observes. 1 (the default): not checked; in the
  /// everything world it helped one run of four and made two worse (benchmarks/README.md).
  double see_through_share = 1.0;
  DepthNoiseModel noise;
};

/// Depth aligned to the model's planes (point-to-plane Gauss-Newton from a predicted pose), as a
/// measurement of the directions the visible planes pin down.
struct DepthAlignment {
  bool ok = false;
  std::string why;  ///< When not ok.
  Pose3 T_M_C;      ///< The aligned pose (the prediction along unobserved directions).
  /// Over the Pose3Manifold tangent of T_M_C; rank = observed directions (0 to 6). A straight
  /// corridor gives 5: nothing along its axis.
  Matrix6d information = Matrix6d::Zero();
  int rank = 0;
  /// Depth points on a model face within max_residual_m at the end (where the fit stopped, when
  /// it failed).
  int points = 0;
  int depth_points = 0;        ///< Depth points on the grid (with depth): what `points` are of.
  double rms_m = 0.0;          ///< Their point-to-plane residuals' root mean square.
  double rms_sigmas = 0.0;     ///< The same, each residual in its own sigma.
  int faces_seen_through = 0;  ///< Faces left out of the fit (see_through_share).
  double time_ms = 0.0;

  /// The share of the depth points that lie on the model's faces (0 without depth points).
  double ModelShare() const {
    return depth_points > 0 ? static_cast<double>(points) / depth_points : 0.0;
  }
};

/// Aligns depth_m (CV_32FC1, metres, 0 = none) to the model from T_M_C_predicted, which may be
/// `search_m` off (e.g. 3 sigma of the prediction). Data association is projective: each pixel
/// belongs to the face its ray hits from the current pose. Throws std::invalid_argument if depth_m
/// is not CV_32FC1 of the camera's size.
DepthAlignment AlignDepthToModel(const ModelSurface& surface,
                                 const cv::Mat& depth_m,
                                 const PinholeCamera& camera,
                                 const Pose3& T_M_C_predicted,
                                 const DepthAlignmentOptions& options,
                                 double search_m = 0.5);

}  // namespace mbfuse
