// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/model/model_surface.h"
#include "mbfuse/model/polygon_model.h"

namespace mbfuse {

struct EdgeFitOptions {
  /// Canny's hysteresis thresholds on the blurred grey image: high enough that the walls' and
  /// floors' mottled texture gives few edges and door frames and corners give theirs.
  double canny_low = 40.0;
  double canny_high = 100.0;
  double sample_step_px = 6.0;  ///< Along each projected model edge.
  double near_m = 0.1;          ///< Model edges are clipped at this depth.
  double match_px = 2.0;        ///< A sample within this of an image edge is matched.
  /// A sample is hidden when the model, cast from the camera, has a face this much nearer.
  double occlusion_margin_m = 0.05;
  /// The image's straight edges (probabilistic Hough on the Canny edges) at least this long: door
  /// frames, corners. Each should lie along a model edge at the right pose.
  double min_line_px = 40.0;
  double line_sample_step_px = 8.0;
  double explain_px =
      4.0;  ///< A line sample this near a model sample of its orientation is explained.
  double explain_deg = 30.0;
  /// Leave out the faces wholly outside the view before projecting (VisibleEdges): set by the
  /// localizer for a big model, where the projection is most of a fit's cost.
  bool skip_faces_out_of_view = false;
};

/// A point on a straight edge (the image's or a projected model edge's) and the edge's unit normal.
struct LineSample {
  Eigen::Vector2d px;
  Eigen::Vector2d normal;
};

/// The distance from every pixel to the nearest image edge of a given orientation (Canny edges
/// sorted by their gradient's direction into four 45-degree bins, a distance transform of each),
/// computed once per frame and looked up by every pose scored against it. The orientation matters:
/// textured walls have edges everywhere, but few along a model edge's direction.
class EdgeDistanceImage {
 public:
  static constexpr int kBins = 4;
  /// bgr: CV_8UC3 (or CV_8UC1 grey).
  EdgeDistanceImage(const cv::Mat& bgr, const EdgeFitOptions& options);
  /// The two orientation bins that hold gradients within about 45 degrees of a normal (the model
  /// edge's normal in the image, any sign).
  static std::array<int, 2> Bins(const Eigen::Vector2d& normal);
  /// Pixels to the nearest edge in either bin; large where the image has none. The transforms are
  /// at half resolution (a quarter of the cost), so distances are good to about a pixel.
  float At(int u, int v, const std::array<int, 2>& bins) const {
    return 2.0f * std::min(distance_[bins[0]].at<float>(v / 2, u / 2),
                           distance_[bins[1]].at<float>(v / 2, u / 2));
  }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<LineSample>& lines() const { return lines_; }

 private:
  int width_ = 0, height_ = 0;
  cv::Mat distance_[kBins];  // CV_32FC1, bin k: gradients at k * 45 degrees (mod 180) +- 22.5.
  std::vector<LineSample> lines_;
};

/// How well the model's edges, seen from a pose, lie on the image's edges.
struct EdgeFit {
  int samples = 0;                ///< Visible samples along the projected model edges.
  int matched = 0;                ///< Within match_px of an image edge.
  double mean_distance_px = 0.0;  ///< Mean of each sample's distance, truncated at `truncate_px`.
  int line_samples = 0;           ///< Samples on the image's straight edges...
  int explained = 0;              ///< ...that lie along a visible model edge.

  double fraction() const { return samples > 0 ? static_cast<double>(matched) / samples : 0.0; }
  /// The other way round: how much of the image's structure the model explains (1 with no lines).
  double explained_fraction() const {
    return line_samples > 0 ? static_cast<double>(explained) / line_samples : 1.0;
  }
};

/// Samples the model edges that face the camera at T_M_C (clipped to the image, hidden samples
/// dropped by casting at the model's surface) and looks up each sample's distance to an image edge;
/// with `explain` also how many of the image's straight-edge samples a visible model sample
/// explains.
EdgeFit FitEdges(const EdgeDistanceImage& edges,
                 const PolygonModel& model,
                 const ModelSurface& surface,
                 const PinholeCamera& camera,
                 const Pose3& T_M_C,
                 double truncate_px,
                 const EdgeFitOptions& options,
                 bool explain = false);

}  // namespace mbfuse
