// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/visp_rgbd_sequence.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mbfuse/io/depth_registration.h"
#include "mbfuse/io/visp_castle_sequence.h"

namespace mbfuse {
namespace fs = std::filesystem;
namespace {

/// The one .cao in the folder that has its camera .xml beside it; "" when there is none or more.
fs::path ModelIn(const fs::path& folder) {
  fs::path found;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const fs::path& p = entry.path();
    if (p.extension() != ".cao" || !fs::exists(fs::path(p).replace_extension(".xml")))
      continue;
    if (!found.empty())
      return {};
    found = p;
  }
  return found;
}

/// The printf pattern of the colour images and of the depth files, in the folder or one
/// sub-folder; empty when there is none.
std::pair<std::string, std::string> FramePatterns(const fs::path& folder) {
  std::vector<fs::path> places = {folder};
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    if (entry.is_directory())
      places.push_back(entry.path());
  }
  for (const fs::path& place : places) {
    const std::string depth = (place / "depth_image_%04d.bin").string();
    if (!fs::exists(NumberedPath(depth, 0)))
      continue;
    for (const char* stem : {"image_%04d", "color_image_%04d"}) {
      for (const char* extension : {".pgm", ".ppm", ".png", ".jpg"}) {
        const std::string images = (place / (std::string(stem) + extension)).string();
        if (fs::exists(NumberedPath(images, 0)))
          return {images, depth};
      }
    }
  }
  return {};
}

double ReadDepthScale(const fs::path& file) {
  std::ifstream in(file);
  double scale = 0.0;
  if (!(in >> scale) || !(scale > 0.0) || !std::isfinite(scale))
    throw std::runtime_error(file.string() + ": expected one positive number (metres per unit)");
  return scale;
}

InverseBrownConrady ReadDepthDistortion(const fs::path& file) {
  std::ifstream in(file);
  InverseBrownConrady lift;
  for (double& c : lift.k) {
    if (!(in >> c) || !std::isfinite(c))
      throw std::runtime_error(file.string() + ": expected five numbers (the depth camera's " +
                               "inverse Brown-Conrady k1 k2 p1 p2 k3)");
  }
  return lift;
}

}  // namespace

bool VispRgbdSequence::Holds(const std::string& folder) {
  const fs::path p(folder);
  return fs::exists(p / "depth_M_color.txt") && !ModelIn(p).empty();
}

std::string VispRgbdSequence::ModelOf(const std::string& folder) {
  const fs::path model = ModelIn(folder);
  return model.empty() ? "" : model.string();
}

VispRgbdSequence::VispRgbdSequence(const std::string& folder, double rate_hz) : rate_hz_(rate_hz) {
  const fs::path root(folder);
  const fs::path model = ModelIn(root);
  if (model.empty() || !fs::exists(root / "depth_M_color.txt"))
    throw std::runtime_error(folder + ": not ViSP's RGB-D layout (depth_M_color.txt and one .cao " +
                             "with its .xml)");
  std::tie(images_, depths_) = FramePatterns(root);
  if (images_.empty())
    throw std::runtime_error(folder + ": no image_0000 with depth_image_0000.bin beside it");
  while (fs::exists(NumberedPath(images_, frames_)) && fs::exists(NumberedPath(depths_, frames_)))
    ++frames_;
  const cv::Mat first = cv::imread(NumberedPath(images_, 0), cv::IMREAD_UNCHANGED);
  if (first.empty())
    throw std::runtime_error(NumberedPath(images_, 0) + ": unreadable image");
  const cv::Mat depth = ReadVispDepthBin(NumberedPath(depths_, 0), 1.0);
  camera_ =
      ReadVispCameraXml(fs::path(model).replace_extension(".xml").string(), first.cols, first.rows);
  fs::path depth_xml = model;
  depth_xml.replace_filename(model.stem().string() + "_depth.xml");
  // Without a depth camera of its own, the depth is taken as the colour camera's (registered).
  depth_camera_ = fs::exists(depth_xml)
                      ? ReadVispCameraXml(depth_xml.string(), depth.cols, depth.rows)
                      : camera_;
  T_color_depth_ = ReadHomogeneousMatrix((root / "depth_M_color.txt").string()).Inverse();
  if (fs::exists(root / "depth_scale.txt"))
    metres_per_unit_ = ReadDepthScale(root / "depth_scale.txt");
  camera_.depth_scale = 1.0 / metres_per_unit_;
  if (fs::exists(root / "depth_distortion.txt"))
    depth_lift_ = ReadDepthDistortion(root / "depth_distortion.txt");
}

std::string VispRgbdSequence::description() const {
  return images_ + " + " + depths_ + " (ViSP RGB-D, " + std::to_string(frames_) + " frames)";
}

FrameResult VispRgbdSequence::Next() {
  FrameResult result;
  if (next_ >= frames_)
    return result;
  const int i = next_++;
  result.frame.index = i;
  result.frame.t_ns = static_cast<int64_t>(std::llround(i * 1e9 / rate_hz_));
  result.frame.camera = camera_;
  result.status = FrameStatus::kSkipped;
  const std::string image = NumberedPath(images_, i);
  const cv::Mat read = cv::imread(image, cv::IMREAD_COLOR);  // Grey images come as three channels.
  if (read.empty() || read.cols != camera_.width || read.rows != camera_.height) {
    result.message = image + ": missing, unreadable or of another size than the first";
    return result;
  }
  cv::Mat depth;
  try {
    depth = ReadVispDepthBin(NumberedPath(depths_, i), metres_per_unit_);
  } catch (const std::runtime_error& e) {
    result.message = e.what();
    return result;
  }
  if (depth.cols != depth_camera_.width || depth.rows != depth_camera_.height) {
    result.message = NumberedPath(depths_, i) + ": of another size than the first";
    return result;
  }
  result.frame.bgr = read;
  result.frame.depth_m = RegisterDepth(depth, depth_camera_, T_color_depth_, camera_, depth_lift_);
  result.status = FrameStatus::kFrame;
  return result;
}

}  // namespace mbfuse
