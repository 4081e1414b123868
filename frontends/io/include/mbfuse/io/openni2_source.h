// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <string>

#include "mbfuse/io/frame_source.h"

namespace mbfuse {

struct OpenNI2Options {
  /// "" = the first connected device; a path ending in .oni = playback of that recording; any other
  /// URI is passed to OpenNI2 as is (e.g. "Dummy", OpenNI2's hardware-free test device).
  std::string uri;
  /// Live devices: how long to wait for a frame before reporting the stream as ended.
  int timeout_ms = 2000;
};

/// Colour and depth from OpenNI2: a live Kinect / Xtion / Structure sensor (depth registered to
/// colour by the driver when it can) or `.oni` playback, one frame per Next() in manual playback
/// mode. Opening throws std::runtime_error with OpenNI2's own reason when there is no device, the
/// file is missing, or the streams cannot start. Built only when OpenNI2 is found
/// (MBFUSE_HAVE_OPENNI2).
class OpenNI2Source final : public FrameSource {
 public:
  explicit OpenNI2Source(const OpenNI2Options& options);
  ~OpenNI2Source() override;

  FrameResult Next() override;
  const PinholeCamera& camera() const override;
  int size() const override;
  std::string description() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mbfuse
