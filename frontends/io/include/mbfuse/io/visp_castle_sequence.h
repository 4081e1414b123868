// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/io/frame_source.h"

namespace mbfuse {

/// Reads a ViSP depth `.bin` file (uint32 height, uint32 width, then height x width uint16, all
/// little-endian) into metres. Throws std::runtime_error naming the file if it is missing, short or
/// has an implausible size.
cv::Mat ReadVispDepthBin(const std::string& path, double metres_per_unit);

/// Reads a 4x4 homogeneous matrix (whitespace separated, row-major) such as ViSP's per-frame cMo;
/// throws naming the file if it is not 16 numbers with a rigid rotation.
Pose3 ReadHomogeneousMatrix(const std::string& path);

/// Reads the <camera> block (px, py, u0, v0) of a ViSP tracker XML file.
PinholeCamera ReadVispCameraXml(const std::string& path, int width, int height);

/// ViSP's `mbt-depth/Castle-simu` layout (package visp-images-data): Images/Image_%04d.pgm,
/// Depth/Depth_%04d.bin (2/65535 m per unit), CameraPose/Camera_%03d.txt (cMo, the colour camera),
/// Config/chateau.xml (intrinsics). Ground truth T_M_C = cMo^-1. The depth is rendered from a
/// camera 5 cm to the colour camera's right and is registered to the colour camera on reading. The
/// sequence has no stamps: frames are stamped at `rate_hz` from t = 0.
class VispCastleSequence final : public FrameSource {
 public:
  explicit VispCastleSequence(const std::string& folder, double rate_hz = 30.0);

  FrameResult Next() override;
  const PinholeCamera& camera() const override { return camera_; }
  int size() const override { return frames_; }
  std::vector<StampedPose> groundtruth() const override { return groundtruth_; }
  std::string description() const override;

  static constexpr double kMetresPerUnit = 0.000030518;  ///< From ViSP's own example.
  /// The depth camera in the colour camera's frame (the inverse of ViSP's depth_M_color).
  static Pose3 T_color_depth();

 private:
  std::string folder_;
  double rate_hz_;
  PinholeCamera camera_;
  int frames_ = 0;
  int next_ = 0;
  std::vector<StampedPose> groundtruth_;
};

/// A ViSP image sequence without depth or ground truth (e.g. mbt/cube/image%04d.pgm, or the real
/// castel sequence's colour images): grey images by printf pattern from `first_index` until one is
/// missing, intrinsics from a ViSP tracker XML, stamped at rate_hz. Depth is all zero (none).
class VispImageSequence final : public FrameSource {
 public:
  VispImageSequence(const std::string& pattern,
                    int first_index,
                    const std::string& camera_xml,
                    double rate_hz = 30.0);
  FrameResult Next() override;
  const PinholeCamera& camera() const override { return camera_; }
  int size() const override { return frames_; }
  std::string description() const override;

 private:
  std::string pattern_;
  int first_index_;
  double rate_hz_;
  PinholeCamera camera_;
  int frames_ = 0;
  int next_ = 0;
};

/// Reads a ViSP `.pos` file: the pose vector of cMo, "tx ty tz thetaux thetauy thetauz" (metres,
/// radians; one number a line or all on one), as a Pose3 (= T_C_M).
Pose3 ReadVispPoseFile(const std::string& path);

/// The path of frame `i` of a printf pattern such as image_%04d.pgm (ViSP's numbering).
std::string NumberedPath(const std::string& pattern, int i);

/// Installed location of ViSP's dataset (`/usr/share/visp-images-data/ViSP-images`), or the
/// VISP_INPUT_IMAGE_PATH environment variable's ViSP-images folder when set.
std::string VispImagesRoot();

}  // namespace mbfuse
