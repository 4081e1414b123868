// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/localization/edge_fit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "mbfuse/model/model_projection.h"

namespace mbfuse {
namespace {

/// The parameter along a_C + lambda (b_C - a_C) of the point that projects to `px` (the pixel ends
/// of a VisibleEdge are clipped to the image, its 3D ends only at the near plane).
double LineParameterAt(const VisibleEdge& edge,
                       const PinholeCamera& camera,
                       const Eigen::Vector2d& px) {
  const Eigen::Vector3d a = edge.a_C;
  const Eigen::Vector3d d = edge.b_C - edge.a_C;
  const double u = px.x() - camera.cx, v = px.y() - camera.cy;
  const double den_u = camera.fx * d.x() - u * d.z();
  const double den_v = camera.fy * d.y() - v * d.z();
  if (std::abs(den_u) >= std::abs(den_v))
    return den_u != 0.0 ? (u * a.z() - camera.fx * a.x()) / den_u : 0.0;
  return (v * a.z() - camera.fy * a.y()) / den_v;
}

}  // namespace

EdgeDistanceImage::EdgeDistanceImage(const cv::Mat& bgr, const EdgeFitOptions& options) {
  cv::Mat grey;
  if (bgr.type() == CV_8UC3)
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  else if (bgr.type() == CV_8UC1)
    grey = bgr;
  else
    throw std::invalid_argument("EdgeDistanceImage: the image is not 8-bit BGR or grey");
  cv::GaussianBlur(grey, grey, cv::Size(5, 5), 1.2);
  cv::Mat edges, gx, gy;
  cv::Canny(grey, edges, options.canny_low, options.canny_high);
  cv::Sobel(grey, gx, CV_32F, 1, 0);
  cv::Sobel(grey, gy, CV_32F, 0, 1);
  width_ = grey.cols;
  height_ = grey.rows;
  cv::Mat not_edges[kBins];
  for (cv::Mat& m : not_edges)
    m = cv::Mat((grey.rows + 1) / 2, (grey.cols + 1) / 2, CV_8UC1, cv::Scalar(255));
  for (int v = 0; v < edges.rows; ++v) {
    for (int u = 0; u < edges.cols; ++u) {
      if (edges.at<uint8_t>(v, u) == 0)
        continue;
      double angle = std::atan2(gy.at<float>(v, u), gx.at<float>(v, u));
      if (angle < 0.0)
        angle += M_PI;  // Orientation, not direction: dark-to-light and back alike.
      const int bin = static_cast<int>(std::lround(angle / (M_PI / kBins))) % kBins;
      not_edges[bin].at<uint8_t>(v / 2, u / 2) = 0;
    }
  }
  for (int k = 0; k < kBins; ++k) cv::distanceTransform(not_edges[k], distance_[k], cv::DIST_L2, 3);
  std::vector<cv::Vec4i> segments;
  cv::HoughLinesP(edges, segments, 1.0, M_PI / 180.0, 40, options.min_line_px, 4.0);
  for (const cv::Vec4i& s : segments) {
    const Eigen::Vector2d a(s[0], s[1]), b(s[2], s[3]);
    const double length = (b - a).norm();
    const Eigen::Vector2d normal = Eigen::Vector2d(-(b - a).y(), (b - a).x()) / length;
    const int n = std::max(1, static_cast<int>(length / options.line_sample_step_px));
    for (int i = 0; i < n; ++i) lines_.push_back({a + (b - a) * ((i + 0.5) / n), normal});
  }
}

std::array<int, 2> EdgeDistanceImage::Bins(const Eigen::Vector2d& normal) {
  double bins = std::atan2(normal.y(), normal.x()) / (M_PI / kBins);
  bins -= std::floor(bins / kBins) * kBins;  // In [0, kBins).
  // The nearest bin and the next one on the normal's side of it.
  const int nearest = static_cast<int>(std::lround(bins)) % kBins;
  const int next = (bins >= std::round(bins) ? nearest + 1 : nearest + kBins - 1) % kBins;
  return {nearest, next};
}

EdgeFit FitEdges(const EdgeDistanceImage& edges,
                 const PolygonModel& model,
                 const ModelSurface& surface,
                 const PinholeCamera& camera,
                 const Pose3& T_M_C,
                 double truncate_px,
                 const EdgeFitOptions& o,
                 bool explain) {
  EdgeFit fit;
  const Eigen::Matrix3d R = T_M_C.rotation().toRotationMatrix();
  Eigen::Matrix<double, 3, 8> directions;
  Eigen::Vector2d pixels[8];
  std::array<int, 2> bins[8];
  Eigen::Vector2d normals[8];
  RayHit hits[8];
  int lanes = 0;
  double sum = 0.0;
  std::vector<LineSample> visible;  // For `explain`.
  auto flush = [&] {
    if (lanes == 0)
      return;
    surface.index().Intersect8(T_M_C.translation(), directions, lanes, 1.0, hits);
    for (int k = 0; k < lanes; ++k) {
      // The sample is at ray parameter 1: a face hit clearly before it hides it.
      const double margin = o.occlusion_margin_m / directions.col(k).norm();
      if (hits[k].hit && hits[k].distance < 1.0 - margin)
        continue;
      const int u = static_cast<int>(std::lround(pixels[k].x()));
      const int v = static_cast<int>(std::lround(pixels[k].y()));
      if (u < 0 || v < 0 || u >= edges.width() || v >= edges.height())
        continue;
      const double d = std::min<double>(edges.At(u, v, bins[k]), truncate_px);
      ++fit.samples;
      fit.matched += d <= o.match_px;
      if (explain)
        visible.push_back({pixels[k], normals[k]});
      sum += d;
    }
    lanes = 0;
  };
  for (const VisibleEdge& edge :
       VisibleEdges(model, camera, o.near_m, T_M_C, o.skip_faces_out_of_view)) {
    const double length_px = (edge.b_px - edge.a_px).norm();
    const Eigen::Vector2d along = edge.b_px - edge.a_px;
    const Eigen::Vector2d normal =
        length_px > 0.0 ? Eigen::Vector2d(Eigen::Vector2d(-along.y(), along.x()) / length_px)
                        : Eigen::Vector2d(Eigen::Vector2d::UnitX());
    const std::array<int, 2> edge_bins = EdgeDistanceImage::Bins(normal);
    const int n = std::max(1, static_cast<int>(length_px / o.sample_step_px));
    const double first = std::clamp(LineParameterAt(edge, camera, edge.a_px), 0.0, 1.0);
    const double last = std::clamp(LineParameterAt(edge, camera, edge.b_px), 0.0, 1.0);
    for (int i = 0; i < n; ++i) {
      const double s = first + (last - first) * (i + 0.5) / n;
      const Eigen::Vector3d p_C = edge.a_C + s * (edge.b_C - edge.a_C);
      directions.col(lanes) = R * p_C;
      pixels[lanes] = camera.Project(p_C);
      normals[lanes] = normal;
      bins[lanes] = edge_bins;
      if (++lanes == 8)
        flush();
    }
  }
  flush();
  fit.mean_distance_px = fit.samples > 0 ? sum / fit.samples : truncate_px;
  if (explain) {
    const double near2 =
        (o.explain_px + 0.5 * o.sample_step_px) * (o.explain_px + 0.5 * o.sample_step_px);
    const double cos_limit = std::cos(o.explain_deg * M_PI / 180.0);
    for (const LineSample& line : edges.lines()) {
      ++fit.line_samples;
      for (const LineSample& model_sample : visible) {
        if ((model_sample.px - line.px).squaredNorm() <= near2 &&
            std::abs(model_sample.normal.dot(line.normal)) >= cos_limit) {
          ++fit.explained;
          break;
        }
      }
    }
  }
  return fit;
}

}  // namespace mbfuse
