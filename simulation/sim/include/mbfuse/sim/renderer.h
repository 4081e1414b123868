// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/geometry/triangle_index.h"
#include "mbfuse/sim/building.h"
#include "mbfuse/sim/people.h"
#include "mbfuse/sim/texture.h"

namespace mbfuse {

/// Kinect-like depth errors (docs/model_tracker.md, "Depth check"): axial Gaussian noise growing
/// with z^2 (Khoshelham & Elberink 2012), quantisation in the disparity domain, no depth outside
/// the range, at grazing angles and on the far side of depth discontinuities.
struct DepthNoiseOptions {
  double axial_sigma_coefficient = 1.425e-3;  ///< sigma_z = c z^2 (metres).
  /// Disparity quantisation: z = k / round(k / z) with k = subpixel_steps * f * baseline.
  double baseline_m = 0.075;
  double disparity_subpixel_steps = 8.0;
  double min_depth_m = 0.4;
  double max_depth_m = 5.0;
  /// Depth drops out with probability rising from 0 to 1 between these angles of incidence.
  double grazing_start_deg = 70.0;
  double grazing_end_deg = 80.0;
  /// A pixel farther than a 4-neighbour by this much is in the projector's shadow...
  double discontinuity_m = 0.08;
  /// ...and is dropped with this probability.
  double discontinuity_dropout = 0.7;
  /// Flying pixels: this share of the pixels on either side of a discontinuity report a depth
  /// between the two surfaces (a mixed return), uniformly between them. 0: none.
  double flying_pixel_fraction = 0.0;
  /// Dark surfaces: where the rendered brightness (0-1) is below dark_level, the depth is missing
  /// with probability dark_dropout (too little light returns). 0: none.
  double dark_level = 0.0;
  double dark_dropout = 0.0;
};

struct RenderOptions {
  bool noise = true;               ///< Off: ideal colour and exact depth (for tests).
  double image_noise_sigma = 2.0;  ///< Gaussian noise on each 8-bit channel.
  DepthNoiseOptions depth;
  /// Motion blur: average this many renders spread over the exposure (1 = none).
  int motion_blur_samples = 1;
  uint64_t texture_seed = 0;
  /// Photon shot noise on top of image_noise_sigma: sigma = shot_noise * sqrt(value) in 8-bit
  /// units (a brighter pixel is noisier). 0: none.
  double shot_noise = 0.0;
  /// Vignetting: brightness times 1 - vignetting * (r / r_corner)^2, r from the principal point.
  double vignetting = 0.0;
};

/// A sensor's profile: "kinect" (the defaults above: Kinect v1-class depth, even colour) or
/// "d435" (a RealSense D435-class active stereo pair: more depth noise growing with z^2 and a
/// finer disparity step, 0.3-6 m, more dropout at grazing angles and on dark surfaces, flying
/// pixels at depth edges, shot noise and vignetting in colour). Throws std::invalid_argument
/// naming the known profiles for another name.
RenderOptions SensorProfile(const std::string& name);

/// One rendered frame: colour (CV_8UC3, BGR as OpenCV stores it), depth in metres (CV_32FC1, 0 = no
/// depth) and, on request, the triangle seen at each pixel (CV_32SC1, -1 = nothing).
struct RenderedFrame {
  cv::Mat bgr;
  cv::Mat depth_m;
  cv::Mat triangle_ids;
};

/// CPU ray caster over the building's mesh (Embree BVH, packets of 8 rays along image rows).
/// Single-threaded and deterministic for a seed. A camera with lens distortion is rendered through
/// its lens: pixel (u, v) sees along the ray the camera's distortion maps to (u, v), so the images
/// are what that camera records (camera.yaml then carries the distortion).
class Renderer {
 public:
  Renderer(const Building& building, const PinholeCamera& camera, const RenderOptions& options);

  /// Renders the view from T_M_C. `exposure_poses` (optional) are poses spread over the exposure
  /// for motion blur; depth always comes from T_M_C. `seed` drives every noise draw of this frame.
  /// `gain` scales the colour before noise (an auto-exposure step). `moving` (optional) are
  /// surfaces that are there at this instant only (people walking); their triangle id is -2.
  RenderedFrame Render(const Pose3& T_M_C,
                       uint64_t seed,
                       bool with_triangle_ids = false,
                       const std::vector<Pose3>& exposure_poses = {},
                       double gain = 1.0,
                       const MovingSurfaces* moving = nullptr) const;

  const PinholeCamera& camera() const { return camera_; }
  const TriangleIndex& index() const { return *index_; }

 private:
  /// Ideal colour (linear, [0, 1] floats, CV_32FC3), depth, triangle ids and the cosine of the
  /// angle of incidence from one pose.
  struct Trace {
    cv::Mat color;
    cv::Mat depth;
    cv::Mat ids;
    cv::Mat cos_incidence;
  };
  /// The rays (z = 1) that a distorted camera's pixels see, row by row.
  static std::vector<Eigen::Vector2d> DistortedRays(const PinholeCamera& camera);
  /// The ray (z = 1) pixel (u, v) sees, through the lens.
  Eigen::Vector3d Ray(int u, int v) const;
  void TraceView(const Pose3& T_M_C, const MovingSurfaces* moving, Trace* trace) const;
  void AddDepthNoise(const cv::Mat& cos_incidence,
                     const cv::Mat& color,
                     uint64_t seed,
                     cv::Mat* depth) const;

  PinholeCamera camera_;
  std::vector<Eigen::Vector2d> distorted_rays_;  // Empty without distortion.
  RenderOptions options_;
  std::unique_ptr<TriangleIndex> index_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<Material> materials_;
  SurfaceTexture texture_;
};

}  // namespace mbfuse
