// SPDX-License-Identifier: BSD-3-Clause
#include "image_input.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "ros_conversions.h"

namespace mbfuse::ros_bridge {
namespace {

// A view of the message's pixels, or an empty Mat when the buffer is shorter than its header
// says (a message can claim any step and height).
cv::Mat View(const sensor_msgs::Image& image, int type, std::size_t bytes_per_pixel) {
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * bytes_per_pixel;
  if (image.step < row_bytes ||
      image.data.size() < static_cast<std::size_t>(image.step) * image.height || image.height == 0)
    return {};
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-const-cast): read only, cloned before use.
  return cv::Mat(static_cast<int>(image.height),
                 static_cast<int>(image.width),
                 type,
                 const_cast<uint8_t*>(image.data.data()),
                 image.step);
}

// The pixels of `mat` as a message, rows packed.
sensor_msgs::Image ImageOf(const cv::Mat& mat, const char* encoding, int64_t t_ns) {
  sensor_msgs::Image image;
  image.header.stamp = ToRosTime(t_ns);
  image.width = mat.cols;
  image.height = mat.rows;
  image.encoding = encoding;
  image.step = static_cast<uint32_t>(mat.cols * mat.elemSize());
  image.data.resize(static_cast<std::size_t>(image.step) * image.height);
  const cv::Mat continuous = mat.isContinuous() ? mat : mat.clone();
  std::memcpy(image.data.data(), continuous.data, image.data.size());
  return image;
}

}  // namespace

std::optional<PinholeCamera> FromCameraInfo(const sensor_msgs::CameraInfo& info, std::string* why) {
  PinholeCamera camera;
  camera.width = static_cast<int>(info.width);
  camera.height = static_cast<int>(info.height);
  camera.fx = info.K[0];
  camera.cx = info.K[2];
  camera.fy = info.K[4];
  camera.cy = info.K[5];
  camera.depth_scale = 1000.0;  // REP 118: 16-bit depth is in millimetres.
  const bool no_distortion =
      info.D.empty() || std::all_of(info.D.begin(), info.D.end(), [](double d) { return d == 0; });
  if (!no_distortion) {
    if (info.distortion_model != "plumb_bob" || info.D.size() != 5) {
      *why = "distortion model '" + info.distortion_model + "' with " +
             std::to_string(info.D.size()) + " coefficients (plumb_bob with 5 is supported)";
      return std::nullopt;
    }
    for (int i = 0; i < 5; ++i) camera.distortion[i] = info.D[i];
  }
  try {
    ValidateCamera(camera, "camera_info");
  } catch (const std::exception& e) {
    *why = e.what();
    return std::nullopt;
  }
  return camera;
}

sensor_msgs::CameraInfo ToCameraInfo(const PinholeCamera& camera) {
  sensor_msgs::CameraInfo info;
  info.width = camera.width;
  info.height = camera.height;
  info.distortion_model = "plumb_bob";
  info.D.assign(camera.distortion.begin(), camera.distortion.end());
  info.K = {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0};
  return info;
}

bool SameCamera(const PinholeCamera& a, const PinholeCamera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion &&
         a.depth_scale == b.depth_scale;
}

FrameResultOrReason ToRgbdFrame(const sensor_msgs::Image& color,
                                const sensor_msgs::Image& depth,
                                const PinholeCamera& camera,
                                const LensUndistortion* undistortion) {
  FrameResultOrReason out;
  const auto size_matches = [&](const sensor_msgs::Image& image) {
    return static_cast<int>(image.width) == camera.width &&
           static_cast<int>(image.height) == camera.height;
  };
  if (!size_matches(color) || !size_matches(depth)) {
    out.rejected = reject::kSizeMismatch;
    return out;
  }
  if (color.is_bigendian || depth.is_bigendian) {
    out.rejected = reject::kEncoding;
    return out;
  }
  RgbdFrame frame;
  frame.t_ns = ToNanoseconds(color.header.stamp);
  frame.camera = camera;
  if (color.encoding == "bgr8" || color.encoding == "rgb8") {
    const cv::Mat view = View(color, CV_8UC3, 3);
    if (view.empty()) {
      out.rejected = reject::kTruncated;
      return out;
    }
    if (color.encoding == "rgb8")
      cv::cvtColor(view, frame.bgr, cv::COLOR_RGB2BGR);
    else
      frame.bgr = view.clone();
  } else if (color.encoding == "mono8") {
    const cv::Mat view = View(color, CV_8UC1, 1);
    if (view.empty()) {
      out.rejected = reject::kTruncated;
      return out;
    }
    cv::cvtColor(view, frame.bgr, cv::COLOR_GRAY2BGR);
  } else {
    out.rejected = reject::kEncoding;
    return out;
  }
  if (depth.encoding == "32FC1") {
    const cv::Mat view = View(depth, CV_32FC1, 4);
    if (view.empty()) {
      out.rejected = reject::kTruncated;
      return out;
    }
    frame.depth_m = view.clone();
    // NaN is "no depth" in ROS drivers (and OpenCV's comparisons do not see NaN); 0 is in mbfuse.
    for (int v = 0; v < frame.depth_m.rows; ++v) {
      float* row = frame.depth_m.ptr<float>(v);
      for (int u = 0; u < frame.depth_m.cols; ++u) {
        if (!std::isfinite(row[u]) || row[u] < 0.0F)
          row[u] = 0.0F;
      }
    }
  } else if (depth.encoding == "16UC1" || depth.encoding == "mono16") {
    const cv::Mat view = View(depth, CV_16UC1, 2);
    if (view.empty()) {
      out.rejected = reject::kTruncated;
      return out;
    }
    frame.depth_m = DepthToMetres(view, 1000.0);
  } else {
    out.rejected = reject::kEncoding;
    return out;
  }
  if (undistortion != nullptr && !undistortion->Apply(&frame)) {
    out.rejected = reject::kSizeMismatch;  // The undistortion was made for another camera.
    return out;
  }
  out.frame = std::move(frame);
  return out;
}

sensor_msgs::Image ToColorImage(const RgbdFrame& frame) {
  return ImageOf(frame.bgr, "bgr8", frame.t_ns);
}

sensor_msgs::Image ToDepthImage(const RgbdFrame& frame) {
  return ImageOf(frame.depth_m, "32FC1", frame.t_ns);
}

}  // namespace mbfuse::ros_bridge
