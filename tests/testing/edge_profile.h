// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace mbfuse::testing {

/// Bilinear sample of a CV_32F image (the caller keeps (u, v) one pixel inside the border).
inline double Bilinear(const cv::Mat& gray, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u));
  const int v0 = static_cast<int>(std::floor(v));
  const double a = u - u0;
  const double b = v - v0;
  auto at = [&](int x, int y) { return static_cast<double>(gray.at<float>(y, x)); };
  return (1 - a) * (1 - b) * at(u0, v0) + a * (1 - b) * at(u0 + 1, v0) +
         (1 - a) * b * at(u0, v0 + 1) + a * b * at(u0 + 1, v0 + 1);
}

/// Where the image's edge is relative to a projected model segment a-b: at samples every
/// `spacing` px (`margin` px from the ends and from the image border), the signed offset along the
/// segment's normal, within +-3 px in 0.25 px steps, of the strongest intensity step (a 1-px
/// difference); samples whose strongest step is below `min_step` grey levels are left out.
inline std::vector<double> SegmentEdgeOffsets(const cv::Mat& gray,
                                              const Eigen::Vector2d& a,
                                              const Eigen::Vector2d& b,
                                              double spacing,
                                              double margin,
                                              double min_step = 12.0) {
  std::vector<double> offsets;
  const double length = (b - a).norm();
  if (length < 2 * margin)
    return offsets;
  const Eigen::Vector2d d = (b - a) / length;
  const Eigen::Vector2d n(-d.y(), d.x());
  const double border = 5.0;
  for (double s = margin; s < length - margin; s += spacing) {
    const Eigen::Vector2d p = a + s * d;
    if (p.x() < border || p.y() < border || p.x() > gray.cols - 1 - border ||
        p.y() > gray.rows - 1 - border) {
      continue;
    }
    double best = 0.0;
    double best_offset = 0.0;
    for (double o = -3.0; o <= 3.0; o += 0.25) {
      const Eigen::Vector2d q1 = p + (o - 0.5) * n;
      const Eigen::Vector2d q2 = p + (o + 0.5) * n;
      const double step = std::abs(Bilinear(gray, q2.x(), q2.y()) - Bilinear(gray, q1.x(), q1.y()));
      if (step > best) {
        best = step;
        best_offset = o;
      }
    }
    if (best >= min_step)
      offsets.push_back(best_offset);
  }
  return offsets;
}

}  // namespace mbfuse::testing
