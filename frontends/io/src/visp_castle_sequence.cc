// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/visp_castle_sequence.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mbfuse/io/depth_registration.h"

namespace mbfuse {
namespace fs = std::filesystem;

std::string NumberedPath(const std::string& pattern, int i) {
  std::vector<char> text(pattern.size() + 32);  // Any path length (a fixed buffer cut long ones).
  std::snprintf(text.data(), text.size(), pattern.c_str(), i);
  return text.data();
}

std::string VispImagesRoot() {
  if (const char* env = std::getenv("VISP_INPUT_IMAGE_PATH")) {
    const fs::path root = fs::path(env) / "ViSP-images";
    if (fs::is_directory(root))
      return root.string();
  }
  return "/usr/share/visp-images-data/ViSP-images";
}

cv::Mat ReadVispDepthBin(const std::string& path, double metres_per_unit) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  uint32_t height = 0;
  uint32_t width = 0;
  in.read(reinterpret_cast<char*>(&height), 4);
  in.read(reinterpret_cast<char*>(&width), 4);
  if (!in || height == 0 || width == 0 || height > 10000 || width > 10000) {
    throw std::runtime_error(path + ": not a ViSP depth file (bad header)");
  }
  // The header's size is checked against the file's before allocating: a corrupt header must not
  // cost 200 MB (10000 x 10000 x 2 bytes) to find that the file is short.
  const uint64_t expected_bytes = 8 + 2ull * width * height;
  std::error_code size_error;
  const uint64_t file_bytes = std::filesystem::file_size(path, size_error);
  if (size_error || file_bytes < expected_bytes) {
    throw std::runtime_error(path + ": truncated (header says " + std::to_string(width) + "x" +
                             std::to_string(height) + ", " + std::to_string(expected_bytes) +
                             " bytes; the file has " +
                             (size_error ? std::string("?") : std::to_string(file_bytes)) + ")");
  }
  cv::Mat raw(static_cast<int>(height), static_cast<int>(width), CV_16UC1);
  in.read(reinterpret_cast<char*>(raw.data), static_cast<std::streamsize>(2ull * width * height));
  if (!in) {
    throw std::runtime_error(path + ": truncated (header says " + std::to_string(width) + "x" +
                             std::to_string(height) + ")");
  }
  cv::Mat depth;
  raw.convertTo(depth, CV_32FC1, metres_per_unit);
  return depth;
}

Pose3 ReadHomogeneousMatrix(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!(in >> T(r, c)))
        throw std::runtime_error(path + ": expected 16 numbers (a 4x4 matrix)");
    }
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if (!T.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 ||
      R.determinant() < 0.0) {
    throw std::runtime_error(path + ": not a rigid transformation");
  }
  return Pose3(T.topRightCorner<3, 1>(), Eigen::Quaterniond(R).normalized());
}

PinholeCamera ReadVispCameraXml(const std::string& path, int width, int height) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  const size_t begin = xml.find("<camera>");
  const size_t end = xml.find("</camera>");
  if (begin == std::string::npos || end == std::string::npos) {
    throw std::runtime_error(path + ": no <camera> block");
  }
  const std::string block = xml.substr(begin, end - begin);
  auto value = [&](const std::string& tag) {
    const std::regex pattern("<" + tag + ">\\s*([-+0-9.eE]+)\\s*</" + tag + ">");
    std::smatch match;
    if (!std::regex_search(block, match, pattern)) {
      throw std::runtime_error(path + ": <camera> has no <" + tag + ">");
    }
    // The pattern lets through text that is no number ("-", "1e", "1e999"): std::stod would
    // throw its own exceptions without the file's name (found by fuzzing).
    const std::string digits = match[1];
    char* parsed_to = nullptr;
    errno = 0;
    const double number = std::strtod(digits.c_str(), &parsed_to);
    if (parsed_to != digits.c_str() + digits.size() || errno == ERANGE || !std::isfinite(number))
      throw std::runtime_error(path + ": <camera><" + tag + "> is not a number: " + digits);
    return number;
  };
  PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = value("px");
  camera.fy = value("py");
  camera.cx = value("u0");
  camera.cy = value("v0");
  camera.depth_scale = 1.0 / VispCastleSequence::kMetresPerUnit;
  ValidateCamera(camera, path);
  return camera;
}

VispCastleSequence::VispCastleSequence(const std::string& folder, double rate_hz)
    : folder_(folder), rate_hz_(rate_hz) {
  const fs::path root(folder);
  if (!fs::is_directory(root / "Images") || !fs::is_directory(root / "Depth")) {
    throw std::runtime_error(folder + ": not a ViSP Castle-simu folder (needs Images/ and Depth/)");
  }
  while (fs::exists(root / NumberedPath("Images/Image_%04d.pgm", frames_ + 1))) ++frames_;
  if (frames_ == 0)
    throw std::runtime_error(folder + ": no Images/Image_0001.pgm");
  const cv::Mat first = cv::imread((root / "Images/Image_0001.pgm").string(), cv::IMREAD_GRAYSCALE);
  if (first.empty())
    throw std::runtime_error(folder + ": Images/Image_0001.pgm is unreadable");
  camera_ = ReadVispCameraXml((root / "Config/chateau.xml").string(), first.cols, first.rows);
  for (int i = 0; i < frames_; ++i) {
    const fs::path pose_file = root / NumberedPath("CameraPose/Camera_%03d.txt", i + 1);
    if (!fs::exists(pose_file))
      break;
    StampedPose pose;
    pose.t_ns = static_cast<int64_t>(std::llround(i * 1e9 / rate_hz_));
    pose.T_M_C = ReadHomogeneousMatrix(pose_file.string()).Inverse();  // cMo = T_C_M.
    groundtruth_.push_back(pose);
  }
}

Pose3 VispCastleSequence::T_color_depth() {
  return Pose3(Eigen::Vector3d(0.05, 0.0, 0.0), Eigen::Quaterniond::Identity());
}

std::string VispCastleSequence::description() const {
  return "ViSP Castle-simu " + folder_ + ": " + std::to_string(frames_) + " frames, " +
         std::to_string(groundtruth_.size()) + " ground-truth poses";
}

FrameResult VispCastleSequence::Next() {
  FrameResult result;
  if (next_ >= frames_)
    return result;
  const int i = next_++;
  const fs::path root(folder_);
  result.frame.index = i;
  result.frame.t_ns = static_cast<int64_t>(std::llround(i * 1e9 / rate_hz_));
  result.frame.camera = camera_;
  const std::string image = (root / NumberedPath("Images/Image_%04d.pgm", i + 1)).string();
  const cv::Mat gray = cv::imread(image, cv::IMREAD_GRAYSCALE);
  result.status = FrameStatus::kSkipped;
  if (gray.empty()) {
    result.message = image + ": missing or unreadable image";
    return result;
  }
  cv::Mat depth;
  try {
    depth = ReadVispDepthBin((root / NumberedPath("Depth/Depth_%04d.bin", i + 1)).string(),
                             kMetresPerUnit);
  } catch (const std::runtime_error& e) {
    result.message = e.what();
    return result;
  }
  if (depth.size() != gray.size()) {
    result.message = image + ": depth and image sizes differ";
    return result;
  }
  // The depth camera sits 5 cm to the side of the colour camera (measured: the raw depth
  // silhouette is 64 px off the image's; ViSP's own test uses the same depth_M_color), so register
  // it to the colour camera like a Kinect driver would.
  result.frame.depth_m = RegisterDepth(depth, camera_, T_color_depth(), camera_);
  cv::cvtColor(gray, result.frame.bgr, cv::COLOR_GRAY2BGR);
  result.status = FrameStatus::kFrame;
  return result;
}

Pose3 ReadVispPoseFile(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  double v[6];
  for (double& x : v) {
    if (!(in >> x) || !std::isfinite(x)) {
      throw std::runtime_error(path + ": expected 6 numbers (tx ty tz thetaux thetauy thetauz)");
    }
  }
  const Eigen::Vector3d theta_u(v[3], v[4], v[5]);
  const double angle = theta_u.norm();
  const Eigen::Quaterniond q = angle > 0.0
                                   ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta_u / angle))
                                   : Eigen::Quaterniond::Identity();
  return Pose3(Eigen::Vector3d(v[0], v[1], v[2]), q);
}

VispImageSequence::VispImageSequence(const std::string& pattern,
                                     int first_index,
                                     const std::string& camera_xml,
                                     double rate_hz)
    : pattern_(pattern), first_index_(first_index), rate_hz_(rate_hz) {
  while (fs::exists(NumberedPath(pattern, first_index + frames_))) ++frames_;
  if (frames_ == 0)
    throw std::runtime_error(NumberedPath(pattern, first_index) + ": no such image");
  const cv::Mat first = cv::imread(NumberedPath(pattern, first_index), cv::IMREAD_GRAYSCALE);
  if (first.empty())
    throw std::runtime_error(NumberedPath(pattern, first_index) + ": unreadable image");
  camera_ = ReadVispCameraXml(camera_xml, first.cols, first.rows);
  camera_.depth_scale = 1000.0;
}

std::string VispImageSequence::description() const {
  return "ViSP images " + pattern_ + ": " + std::to_string(frames_) + " frames, no depth";
}

FrameResult VispImageSequence::Next() {
  FrameResult result;
  if (next_ >= frames_)
    return result;
  const int i = next_++;
  const std::string path = NumberedPath(pattern_, first_index_ + i);
  result.frame.index = i;
  result.frame.t_ns = static_cast<int64_t>(std::llround(i * 1e9 / rate_hz_));
  result.frame.camera = camera_;
  const cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (gray.empty()) {
    result.status = FrameStatus::kSkipped;
    result.message = path + ": missing or unreadable image";
    return result;
  }
  cv::cvtColor(gray, result.frame.bgr, cv::COLOR_GRAY2BGR);
  result.frame.depth_m = cv::Mat::zeros(gray.size(), CV_32FC1);
  result.status = FrameStatus::kFrame;
  return result;
}

}  // namespace mbfuse
