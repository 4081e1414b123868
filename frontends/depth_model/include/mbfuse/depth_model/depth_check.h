// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <opencv2/core/mat.hpp>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/model/model_surface.h"

namespace mbfuse {

/// The depth sensor's error along its rays (docs/model_tracker.md, "Depth against the model"):
/// sigma(z) = max(min_sigma_m, axial_coefficient z^2), the Kinect-class axial noise with its
/// disparity quantisation folded in, plus how far the building may stand from its model.
struct DepthNoiseModel {
  double axial_coefficient = 2.0e-3;  ///< [1/m]; Kinect v1: 1.4e-3 noise, ~0.9e-3 quantisation.
  double min_sigma_m = 0.002;
  double model_tolerance_m = 0.02;  ///< Walls a little off the model, furniture-free models.

  /// The sensor's own standard deviation along its ray at depth z.
  double SensorSigma(double z_m) const;
  /// The standard deviation that a measured depth z may differ from the model's, sensor and model.
  double Sigma(double z_m) const;
};

struct DepthCheckOptions {
  bool enabled = true;
  int grid_step_px = 16;       ///< Rays on a grid this coarse: 1,200 at 640 x 480.
  double agree_sigmas = 3.0;   ///< A ray agrees when |z_measured - z_model| <= this * Sigma(z).
  int min_compared = 50;       ///< Fewer rays with both depths: no verdict.
  double min_agreement = 0.6;  ///< Below this fraction of agreeing rays: a wrong pose.
  /// Without a prediction to start from (the tracker alone), a pose that the depth, aligned to
  /// the model from it, moves farther than this is a wrong pose too: sharper than the agreement,
  /// which a pose 10-30 cm off can still pass with 0.65-0.85 (measured). With a prediction the
  /// tracker's jump limits bound the error already. 0: not checked.
  double unhinted_max_correction_m = 0.08;
  double unhinted_max_correction_deg = 3.0;
  /// Compare off the hit face's plane, along its normal, instead of along the ray, with the
  /// sensor's error scaled by how squarely the ray meets the face. A recess the model flattens,
  /// seen at a grazing angle, is then as far off its wall as it is deep (the localizer's choice).
  bool along_face_normal = false;
  DepthNoiseModel noise;
};

/// How well the depth image agrees with the model seen from a pose.
struct DepthAgreement {
  int rays = 0;      ///< Cast.
  int compared = 0;  ///< With a measured depth and a model face hit.
  int agree = 0;
  int nearer = 0;  ///< Measured nearer than the model: something not in the model, or a wrong pose.
  int farther = 0;  ///< Measured beyond the model: seeing through a modelled wall, a wrong pose.
  double time_ms = 0.0;

  bool checked(const DepthCheckOptions& options) const { return compared >= options.min_compared; }
  /// agree / compared (0 when nothing was compared).
  double score() const { return compared > 0 ? static_cast<double>(agree) / compared : 0.0; }
};

/// Casts options.grid_step_px-spaced camera rays at the model from T_M_C and compares the depth
/// of the first face each hits with depth_m (CV_32FC1, metres, 0 = none) at that pixel.
/// Throws std::invalid_argument if depth_m is not CV_32FC1 of the camera's size.
DepthAgreement CheckDepth(const ModelSurface& surface,
                          const cv::Mat& depth_m,
                          const PinholeCamera& camera,
                          const Pose3& T_M_C,
                          const DepthCheckOptions& options);

}  // namespace mbfuse
