// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/io/depth_registration.h"
#include "mbfuse/io/frame_source.h"

namespace mbfuse {

/// ViSP's RGB-D tutorial layout, as its real recording `mbt-depth/castel` (visp-images-data):
///  - `<folder>/<name>.cao` the model, `<name>.xml` the colour camera, `<name>_depth.xml` the depth
///    camera (ViSP tracker XML `<camera>` blocks), `depth_M_color.txt` (4x4: p_depth =
///    depth_M_color p_color);
///  - the frames in `<folder>` or one sub-folder: `image_%04d` or `color_image_%04d` (.pgm, .ppm,
///    .png or .jpg; grey or colour) and `depth_image_%04d.bin` (ViSP raw depth, uint16);
///  - the depth unit: `depth_scale.txt` beside depth_M_color.txt (metres per unit), else
///    0.000124986647 m (the Intel SR300 castel was recorded with).
/// Depth is registered to the colour camera on reading (holes stay holes). The recording has no
/// stamps: frames are stamped at `rate_hz` from t = 0. No ground truth.
class VispRgbdSequence final : public FrameSource {
 public:
  explicit VispRgbdSequence(const std::string& folder, double rate_hz = 30.0);

  /// Whether `folder` is this layout (depth_M_color.txt and one .cao with its .xml).
  static bool Holds(const std::string& folder);
  /// The model it comes with: <folder>/<name>.cao.
  static std::string ModelOf(const std::string& folder);

  FrameResult Next() override;
  const PinholeCamera& camera() const override { return camera_; }
  int size() const override { return frames_; }
  std::string description() const override;

  /// What the recording holds, unregistered (for a reference run that gives ViSP the depth camera
  /// itself): the printf patterns of its colour images and depth files, the depth camera, and
  /// the depth unit.
  const std::string& image_pattern() const { return images_; }
  const std::string& depth_pattern() const { return depths_; }
  const PinholeCamera& depth_camera() const { return depth_camera_; }
  double metres_per_unit() const { return metres_per_unit_; }
  const InverseBrownConrady& depth_lift() const { return depth_lift_; }

  static constexpr double kSr300MetresPerUnit = 0.000124986647;

 private:
  std::string images_;  // printf pattern of the colour images
  std::string depths_;  // printf pattern of the depth files
  double rate_hz_;
  double metres_per_unit_ = kSr300MetresPerUnit;
  PinholeCamera camera_, depth_camera_;
  Pose3 T_color_depth_;
  InverseBrownConrady depth_lift_;
  int frames_ = 0;
  int next_ = 0;
};

}  // namespace mbfuse
