// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/lens_undistortion.h"

#include <array>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace mbfuse {

LensUndistortion::LensUndistortion(const PinholeCamera& distorted) : pinhole_(distorted) {
  ValidateCamera(distorted, "lens undistortion");
  pinhole_.distortion = {};
  const cv::Matx33d K(distorted.fx, 0, distorted.cx, 0, distorted.fy, distorted.cy, 0, 0, 1);
  const std::array<double, 5>& d = distorted.distortion;
  const cv::Vec<double, 5> coefficients(d[0], d[1], d[2], d[3], d[4]);
  const cv::Size size(distorted.width, distorted.height);
  // The undistorted image keeps K: each of its pixels looks up where the lens put its ray.
  cv::Mat map_x;
  cv::Mat map_y;
  cv::initUndistortRectifyMap(K, coefficients, cv::noArray(), K, size, CV_32FC1, map_x, map_y);
  // Fixed-point maps: remap reads them faster than float ones.
  cv::convertMaps(map_x, map_y, color_map_, color_map_fraction_, CV_16SC2, false);
  cv::Mat unused;
  cv::convertMaps(map_x, map_y, depth_map_, unused, CV_16SC2, /*nninterpolation=*/true);
}

bool LensUndistortion::Apply(RgbdFrame* frame) const {
  const cv::Size size(pinhole_.width, pinhole_.height);
  if (frame->bgr.size() != size || frame->depth_m.size() != size)
    return false;
  cv::Mat color;
  cv::remap(frame->bgr,
            color,
            color_map_,
            color_map_fraction_,
            cv::INTER_LINEAR,
            cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  cv::Mat depth;
  cv::remap(frame->depth_m,
            depth,
            depth_map_,
            cv::noArray(),
            cv::INTER_NEAREST,
            cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  frame->bgr = color;
  frame->depth_m = depth;
  frame->camera = pinhole_;
  return true;
}

UndistortedSource::UndistortedSource(std::unique_ptr<FrameSource> source)
    : source_(std::move(source)), undistortion_(source_->camera()) {}

FrameResult UndistortedSource::Next() {
  FrameResult result = source_->Next();
  if (result.status == FrameStatus::kFrame && !undistortion_.Apply(&result.frame)) {
    result.status = FrameStatus::kSkipped;
    result.message = "frame " + std::to_string(result.frame.index) + ": image size " +
                     std::to_string(result.frame.bgr.cols) + "x" +
                     std::to_string(result.frame.bgr.rows) + " is not the camera's";
  }
  return result;
}

std::string UndistortedSource::description() const {
  return source_->description() + ", lens distortion taken out on reading";
}

std::unique_ptr<FrameSource> WithoutLensDistortion(std::unique_ptr<FrameSource> source) {
  if (!source->camera().HasDistortion())
    return source;
  return std::make_unique<UndistortedSource>(std::move(source));
}

}  // namespace mbfuse
