// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/geometry/pinhole_camera.h"

#include <cmath>
#include <optional>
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

double ReadNumber(const YAML::Node& root, const std::string& path, const char* key) {
  const std::optional<double> value = root[key] ? YamlNumber(root[key]) : std::nullopt;
  if (!value)
    throw std::runtime_error(path + ": missing or non-numeric key '" + key + "'");
  return *value;
}

/// A whole number of pixels; refused before the conversion to int, which is undefined out of
/// range (found by fuzzing: 4e+80).
int ReadImageSize(const YAML::Node& root, const std::string& path, const char* key) {
  constexpr double kMaxPixels = 100000.0;
  const double value = ReadNumber(root, path, key);
  if (!(value >= 1.0 && value <= kMaxPixels) || value != std::floor(value)) {
    throw std::runtime_error(path + ": '" + key + "' must be a whole number of pixels in [1, " +
                             std::to_string(static_cast<int>(kMaxPixels)) + "]");
  }
  return static_cast<int>(value);
}

}  // namespace

PinholeCamera ReadCameraYaml(const std::string& path) {
  const YAML::Node root = ReadYamlFile(path, "camera file");
  PinholeCamera camera;
  camera.width = ReadImageSize(root, path, "image_width");
  camera.height = ReadImageSize(root, path, "image_height");
  camera.fx = ReadNumber(root, path, "fx");
  camera.fy = ReadNumber(root, path, "fy");
  camera.cx = ReadNumber(root, path, "cx");
  camera.cy = ReadNumber(root, path, "cy");
  camera.depth_scale = ReadNumber(root, path, "depth_scale");
  if (const YAML::Node distortion = root["distortion"]) {
    if (!distortion.IsSequence() || distortion.size() > camera.distortion.size())
      throw std::runtime_error(path + ": 'distortion' must be a list of at most 5 numbers");
    for (size_t i = 0; i < distortion.size(); ++i) {
      const std::optional<double> k = YamlNumber(distortion[i]);
      if (!k)
        throw std::runtime_error(path + ": 'distortion' must be a list of at most 5 numbers");
      camera.distortion[i] = *k;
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
