// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/tum_sequence.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <opencv2/imgcodecs.hpp>

#include "mbfuse/common/tum_trajectory.h"

namespace mbfuse {
namespace fs = std::filesystem;

std::vector<TumIndexEntry> ReadTumIndex(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::vector<TumIndexEntry> entries;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#')
      continue;
    std::istringstream words(line);
    std::string stamp;
    TumIndexEntry entry;
    entry.line = line_number;
    std::string extra;
    if (!(words >> stamp >> entry.file) || (words >> extra)) {
      throw std::runtime_error(path + ":" + std::to_string(line_number) +
                               ": expected 'timestamp filename'");
    }
    if (!ParseSecondsToNs(stamp, &entry.t_ns)) {
      throw std::runtime_error(path + ":" + std::to_string(line_number) + ": bad timestamp '" +
                               stamp + "' (seconds >= 0, at most 9223372036.854775807)");
    }
    entries.push_back(entry);
  }
  return entries;
}

PinholeCamera GuessTumCamera(const std::string& folder, std::string* how) {
  const std::string name = fs::path(folder).lexically_normal().filename().string() + " " + folder;
  auto has = [&](const char* s) { return name.find(s) != std::string::npos; };
  PinholeCamera camera;  // Kinect default, TUM depth scale 5000.
  // TUM's published calibration (vision.in.tum.de "file formats"; ORB-SLAM2's TUM1/2/3.yaml).
  if (has("freiburg1") || has("fr1")) {
    camera.fx = 517.306408, camera.fy = 516.469215, camera.cx = 318.643040, camera.cy = 255.313989;
    camera.distortion = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};
    *how = "TUM freiburg1 calibration (from the folder name)";
  } else if (has("freiburg2") || has("fr2")) {
    camera.fx = 520.908620, camera.fy = 521.007327, camera.cx = 325.141442, camera.cy = 249.701764;
    camera.distortion = {0.231222, -0.784899, -0.003257, -0.000105, 0.917205};
    *how = "TUM freiburg2 calibration (from the folder name; depth scale kept at 5000)";
  } else if (has("freiburg3") || has("fr3")) {
    camera.fx = 535.4, camera.fy = 539.2, camera.cx = 320.1, camera.cy = 247.6;
    *how = "TUM freiburg3 calibration (from the folder name)";
  } else {
    *how = "no camera.yaml: Kinect default intrinsics (fx = fy = 525, cx 319.5, cy 239.5)";
  }
  return camera;
}

TumSequence::TumSequence(const std::string& folder, const TumSequenceOptions& options)
    : folder_(folder) {
  if (!fs::is_directory(folder))
    throw std::runtime_error(folder + ": not a sequence folder");
  rgb_ = ReadTumIndex((fs::path(folder) / "rgb.txt").string());
  depth_ = ReadTumIndex((fs::path(folder) / "depth.txt").string());
  std::string how;
  const fs::path yaml = fs::path(folder) / "camera.yaml";
  if (options.camera) {
    camera_ = *options.camera;
    how = "camera given by the caller";
  } else if (fs::exists(yaml)) {
    camera_ = ReadCameraYaml(yaml.string());
    how = "camera.yaml";
  } else {
    camera_ = GuessTumCamera(folder, &how);
  }
  std::vector<int64_t> rgb_stamps;
  std::vector<int64_t> depth_stamps;
  for (const auto& e : rgb_) rgb_stamps.push_back(e.t_ns);
  for (const auto& e : depth_) depth_stamps.push_back(e.t_ns);
  for (size_t i = 1; i < rgb_stamps.size(); ++i) {
    if (rgb_stamps[i] <= rgb_stamps[i - 1]) {
      throw std::runtime_error((fs::path(folder) / "rgb.txt").string() + ":" +
                               std::to_string(rgb_[i].line) +
                               ": timestamp not after the previous one");
    }
  }
  pairs_ = AssociateStamps(
      rgb_stamps, depth_stamps, static_cast<int64_t>(options.max_difference_s * 1e9));
  if (pairs_.empty()) {
    throw std::runtime_error(folder + ": no colour image has a depth image within " +
                             std::to_string(options.max_difference_s) + " s (" +
                             std::to_string(rgb_.size()) + " rgb, " +
                             std::to_string(depth_.size()) + " depth entries)");
  }
  const fs::path gt = fs::path(folder) / "groundtruth.txt";
  if (fs::exists(gt))
    groundtruth_ = ReadTumTrajectory(gt.string());
  description_ = "TUM folder " + folder + ": " + std::to_string(pairs_.size()) + " frames, " + how;
}

FrameResult TumSequence::Next() {
  FrameResult result;
  if (next_ >= pairs_.size())
    return result;
  const TumIndexEntry& rgb = rgb_[pairs_[next_].first];
  const TumIndexEntry& depth = depth_[pairs_[next_].second];
  result.frame.index = static_cast<int>(next_);
  ++next_;
  const std::string rgb_path = (fs::path(folder_) / rgb.file).string();
  const std::string depth_path = (fs::path(folder_) / depth.file).string();
  result.status = FrameStatus::kSkipped;
  cv::Mat bgr = cv::imread(rgb_path, cv::IMREAD_COLOR);
  if (bgr.empty()) {
    result.message = rgb_path + ": missing or unreadable colour image";
    return result;
  }
  cv::Mat raw = cv::imread(depth_path, cv::IMREAD_ANYDEPTH);
  if (raw.empty()) {
    result.message = depth_path + ": missing or unreadable depth image";
    return result;
  }
  if (raw.type() != CV_16UC1) {
    result.message = depth_path + ": depth is not a 16-bit single-channel image";
    return result;
  }
  if (bgr.cols != camera_.width || bgr.rows != camera_.height || raw.size() != bgr.size()) {
    result.message = rgb_path + ": image size " + std::to_string(bgr.cols) + "x" +
                     std::to_string(bgr.rows) + ", depth " + std::to_string(raw.cols) + "x" +
                     std::to_string(raw.rows) + ", camera " + std::to_string(camera_.width) + "x" +
                     std::to_string(camera_.height);
    return result;
  }
  result.status = FrameStatus::kFrame;
  result.frame.t_ns = rgb.t_ns;
  result.frame.bgr = bgr;
  result.frame.depth_m = DepthToMetres(raw, camera_.depth_scale);
  result.frame.camera = camera_;
  return result;
}

TumSequenceWriter::TumSequenceWriter(const std::string& folder, const PinholeCamera& camera)
    : folder_(folder), camera_(camera) {
  ValidateCamera(camera, folder);
  fs::create_directories(fs::path(folder) / "rgb");
  fs::create_directories(fs::path(folder) / "depth");
  WriteCameraYaml((fs::path(folder) / "camera.yaml").string(), camera);
  rgb_index_.open(fs::path(folder) / "rgb.txt");
  depth_index_.open(fs::path(folder) / "depth.txt");
  if (!rgb_index_ || !depth_index_)
    throw std::runtime_error("cannot write into " + folder);
  rgb_index_ << "# color images\n# timestamp filename\n";
  depth_index_ << "# depth maps (16-bit PNG, " << camera.depth_scale
               << " units per metre, 0 = no depth)\n# timestamp filename\n";
}

void TumSequenceWriter::Write(int64_t t_ns, const cv::Mat& bgr, const cv::Mat& depth_m) {
  if (t_ns % 1000 != 0 || t_ns <= last_t_ns_) {
    throw std::invalid_argument("TumSequenceWriter: stamps must be increasing whole microseconds");
  }
  last_t_ns_ = t_ns;
  const std::string stamp = FormatSeconds(t_ns, 6);
  const std::string rgb_name = "rgb/" + stamp + ".png";
  const std::string depth_name = "depth/" + stamp + ".png";
  if (!cv::imwrite((fs::path(folder_) / rgb_name).string(), bgr) ||
      !cv::imwrite((fs::path(folder_) / depth_name).string(),
                   DepthToUnits(depth_m, camera_.depth_scale))) {
    throw std::runtime_error("cannot write images into " + folder_);
  }
  rgb_index_ << stamp << ' ' << rgb_name << '\n' << std::flush;
  depth_index_ << stamp << ' ' << depth_name << '\n' << std::flush;
}

void TumSequenceWriter::WriteGroundTruth(const std::vector<StampedPose>& poses) const {
  WriteTumTrajectory((fs::path(folder_) / "groundtruth.txt").string(), poses);
}

}  // namespace mbfuse
