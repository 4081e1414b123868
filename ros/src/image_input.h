// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/io/frame_source.h"
#include "mbfuse/io/lens_undistortion.h"

namespace mbfuse::ros_bridge {

/// The camera of a CameraInfo (K, and D when its model is plumb_bob with five coefficients),
/// or nullopt with `why` when it is unusable (zero focal length, NaN, another distortion model).
std::optional<PinholeCamera> FromCameraInfo(const sensor_msgs::CameraInfo& info, std::string* why);

/// The CameraInfo of a camera (plumb_bob), for mbfuse_to_bag.
sensor_msgs::CameraInfo ToCameraInfo(const PinholeCamera& camera);

/// Why an image pair was not used; the diagnostics count each reason apart.
namespace reject {
inline constexpr const char* kEncoding = "unsupported_encoding";
inline constexpr const char* kSizeMismatch = "size_mismatch";
inline constexpr const char* kTruncated = "truncated_image";
}  // namespace reject

/// A colour image (bgr8, rgb8 or mono8) and a depth image registered to it (32FC1 in metres, or
/// 16UC1 in millimetres as REP 118 says), both of the camera's size, as one RgbdFrame stamped
/// with the colour image's stamp. The pixels are copied. With `undistortion` (a camera with lens
/// distortion), the frame comes out undistorted, with the pinhole camera the pipeline assumes.
struct FrameResultOrReason {
  std::optional<RgbdFrame> frame;
  std::string rejected;
};
FrameResultOrReason ToRgbdFrame(const sensor_msgs::Image& color,
                                const sensor_msgs::Image& depth,
                                const PinholeCamera& camera,
                                const LensUndistortion* undistortion = nullptr);

/// Whether two CameraInfos describe the same camera (size, intrinsics, distortion).
bool SameCamera(const PinholeCamera& a, const PinholeCamera& b);

/// The images of a frame, for mbfuse_to_bag: bgr8 colour and 32FC1 depth in metres (exact: what
/// the sequence's reader gave, so a replay sees the same frames as mbfuse_run).
sensor_msgs::Image ToColorImage(const RgbdFrame& frame);
sensor_msgs::Image ToDepthImage(const RgbdFrame& frame);

}  // namespace mbfuse::ros_bridge
