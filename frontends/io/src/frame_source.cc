// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/frame_source.h"

#include <cmath>
#include <stdexcept>

namespace mbfuse {

cv::Mat DepthToMetres(const cv::Mat& raw, double units_per_metre) {
  if (raw.type() != CV_16UC1)
    throw std::invalid_argument("DepthToMetres: depth must be 16-bit");
  cv::Mat depth;
  raw.convertTo(depth, CV_32FC1, 1.0 / units_per_metre);
  return depth;
}

cv::Mat DepthToUnits(const cv::Mat& depth_m, double units_per_metre) {
  if (depth_m.type() != CV_32FC1)
    throw std::invalid_argument("DepthToUnits: depth must be float");
  cv::Mat raw(depth_m.size(), CV_16UC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    auto* out = raw.ptr<uint16_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const double units = std::round(static_cast<double>(in[u]) * units_per_metre);
      out[u] = (units > 0.0 && units <= 65535.0) ? static_cast<uint16_t>(units) : 0;
    }
  }
  return raw;
}

}  // namespace mbfuse
