// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/geometry/pinhole_camera.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "mbfuse/geometry/yaml_file.h"

namespace mbfuse {

bool PinholeCamera::HasDistortion() const {
  for (double k : distortion) {
    if (k != 0.0)
      return true;
  }
  return false;
}

double PinholeCamera::HorizontalFov() const { return 2.0 * std::atan(0.5 * width / fx); }
double PinholeCamera::VerticalFov() const { return 2.0 * std::atan(0.5 * height / fy); }

PinholeCamera KinectCamera() { return PinholeCamera{}; }

void ValidateCamera(const PinholeCamera& camera, const std::string& where) {
  auto fail = [&](const std::string& what) { throw std::invalid_argument(where + ": " + what); };
  if (camera.width <= 0 || camera.height <= 0)
    fail("image size must be positive");
  if (!(camera.fx > 0.0) || !(camera.fy > 0.0) || !std::isfinite(camera.fx) ||
      !std::isfinite(camera.fy)) {
    fail("focal lengths must be positive and finite");
  }
  if (!std::isfinite(camera.cx) || !std::isfinite(camera.cy))
    fail("principal point is not finite");
  for (double k : camera.distortion) {
    if (!std::isfinite(k))
      fail("distortion is not finite");
  }
  if (!(camera.depth_scale > 0.0) || !std::isfinite(camera.depth_scale)) {
    fail("depth_scale must be positive");
  }
}

namespace {

double ReadNumber(const cv::FileStorage& fs, const std::string& path, const char* key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || (!node.isReal() && !node.isInt())) {
    throw std::runtime_error(path + ": missing or non-numeric key '" + key + "'");
  }
  return static_cast<double>(node);
}

/// A whole number of pixels; refused before the conversion to int, which is undefined out of
/// range (found by fuzzing: 4e+80).
int ReadImageSize(const cv::FileStorage& fs, const std::string& path, const char* key) {
  constexpr double kMaxPixels = 100000.0;
  const double value = ReadNumber(fs, path, key);
  if (!(value >= 1.0 && value <= kMaxPixels) || value != std::floor(value)) {
    throw std::runtime_error(path + ": '" + key + "' must be a whole number of pixels in [1, " +
                             std::to_string(static_cast<int>(kMaxPixels)) + "]");
  }
  return static_cast<int>(value);
}

}  // namespace

PinholeCamera ReadCameraYaml(const std::string& path) {
  const cv::FileStorage fs = OpenYamlFile(path, "camera file");
  PinholeCamera camera;
  camera.width = ReadImageSize(fs, path, "image_width");
  camera.height = ReadImageSize(fs, path, "image_height");
  camera.fx = ReadNumber(fs, path, "fx");
  camera.fy = ReadNumber(fs, path, "fy");
  camera.cx = ReadNumber(fs, path, "cx");
  camera.cy = ReadNumber(fs, path, "cy");
  camera.depth_scale = ReadNumber(fs, path, "depth_scale");
  const cv::FileNode distortion = fs["distortion"];
  if (!distortion.empty()) {
    if (!distortion.isSeq() || distortion.size() > 5) {
      throw std::runtime_error(path + ": 'distortion' must be a list of at most 5 numbers");
    }
    for (size_t i = 0; i < distortion.size(); ++i) {
      camera.distortion[i] = static_cast<double>(distortion[static_cast<int>(i)]);
    }
  }
  ValidateCamera(camera, path);
  return camera;
}

void WriteCameraYaml(const std::string& path, const PinholeCamera& camera) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened())
    throw std::runtime_error("cannot write " + path);
  fs << "image_width" << camera.width << "image_height" << camera.height;
  fs << "fx" << camera.fx << "fy" << camera.fy << "cx" << camera.cx << "cy" << camera.cy;
  fs << "distortion"
     << "[";
  for (double k : camera.distortion) fs << k;
  fs << "]";
  fs << "depth_scale" << camera.depth_scale;
}

}  // namespace mbfuse
