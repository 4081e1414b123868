// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/openni2_source.h"

#include <cmath>
#include <stdexcept>

#include <OpenNI.h>
#include <opencv2/imgproc.hpp>

namespace mbfuse {
namespace {

bool EndsWithOni(const std::string& uri) {
  return uri.size() > 4 && (uri.compare(uri.size() - 4, 4, ".oni") == 0 ||
                            uri.compare(uri.size() - 4, 4, ".ONI") == 0);
}

void Check(openni::Status status, const std::string& what) {
  if (status != openni::STATUS_OK) {
    throw std::runtime_error("OpenNI2: " + what + ": " + openni::OpenNI::getExtendedError());
  }
}

}  // namespace

struct OpenNI2Source::Impl {
  OpenNI2Options options;
  openni::Device device;
  openni::VideoStream depth;
  openni::VideoStream color;
  bool has_color = false;
  PinholeCamera camera;
  int frames = -1;  // Known for recordings.
  int next = 0;
  std::string description;

  ~Impl() {
    if (depth.isValid()) {
      depth.stop();
      depth.destroy();
    }
    if (color.isValid()) {
      color.stop();
      color.destroy();
    }
    if (device.isValid())
      device.close();
    // No OpenNI::shutdown(): it unloads every driver, and OpenNI2's Dummy driver never joins its
    // stream threads, so any shutdown after a Dummy device was opened crashes the process
    // (measured: SIGSEGV, even from a later source). Closing the device frees the sensor; the
    // library itself stays loaded until exit, and initialize() is safe to call again.
  }
};

OpenNI2Source::OpenNI2Source(const OpenNI2Options& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = options;
  Check(openni::OpenNI::initialize(), "initialize");
  if (options.uri.empty()) {
    openni::Array<openni::DeviceInfo> devices;
    openni::OpenNI::enumerateDevices(&devices);
    if (devices.getSize() == 0) {
      throw std::runtime_error(
          "OpenNI2: no device connected (plug in a Kinect, Xtion or "
          "Structure sensor, or give a .oni recording)");
    }
  }
  const bool file = EndsWithOni(options.uri);
  Check(s.device.open(options.uri.empty() ? openni::ANY_DEVICE : options.uri.c_str()),
        "cannot open '" + (options.uri.empty() ? std::string("any device") : options.uri) + "'");
  Check(s.depth.create(s.device, openni::SENSOR_DEPTH), "no depth stream");
  if (s.device.hasSensor(openni::SENSOR_COLOR)) {
    s.has_color = s.color.create(s.device, openni::SENSOR_COLOR) == openni::STATUS_OK;
  }
  if (!s.has_color)
    throw std::runtime_error("OpenNI2: '" + options.uri + "' has no colour stream");
  if (!file) {
    // Ask the driver to register depth to colour; devices that cannot are used as they are.
    if (s.device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
      s.device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
    }
    s.device.setDepthColorSyncEnabled(true);
  } else {
    openni::PlaybackControl* playback = s.device.getPlaybackControl();
    playback->setSpeed(-1.0f);  // Manual: one frame per readFrame.
    playback->setRepeatEnabled(false);
    s.frames = playback->getNumberOfFrames(s.depth);
    // OpenNI2's player drops every frame of a stream whose recording lacks the cropping property
    // (recordings of its Dummy device are like that), and readFrame then blocks forever: refuse.
    OniCropping cropping;
    if (s.depth.getProperty(ONI_STREAM_PROPERTY_CROPPING, &cropping) != openni::STATUS_OK ||
        s.color.getProperty(ONI_STREAM_PROPERTY_CROPPING, &cropping) != openni::STATUS_OK) {
      throw std::runtime_error("OpenNI2: " + options.uri +
                               ": the recording lacks the stream cropping property, so OpenNI2 "
                               "cannot play its frames back (recorded from a Dummy device?)");
    }
  }
  Check(s.depth.start(), "cannot start the depth stream");
  Check(s.color.start(), "cannot start the colour stream");
  const openni::VideoMode mode = s.color.getVideoMode();
  s.camera.width = mode.getResolutionX();
  s.camera.height = mode.getResolutionY();
  // OpenNI2 reports fields of view, not focal lengths.
  const float hfov = s.color.getHorizontalFieldOfView();
  const float vfov = s.color.getVerticalFieldOfView();
  std::string intrinsics = "focal length from the driver's field of view";
  if (hfov > 0.1f && hfov < 3.0f && vfov > 0.1f && vfov < 3.0f) {
    s.camera.fx = 0.5 * s.camera.width / std::tan(0.5 * hfov);
    s.camera.fy = 0.5 * s.camera.height / std::tan(0.5 * vfov);
  } else {
    // Drivers without a field of view (the Dummy device): a Kinect's 525 px at 640 wide, scaled.
    s.camera.fx = s.camera.fy = 525.0 * s.camera.width / 640.0;
    intrinsics = "no field of view from the driver: Kinect focal length assumed";
  }
  s.camera.cx = 0.5 * (s.camera.width - 1);
  s.camera.cy = 0.5 * (s.camera.height - 1);
  const openni::PixelFormat depth_format = s.depth.getVideoMode().getPixelFormat();
  s.camera.depth_scale = depth_format == openni::PIXEL_FORMAT_DEPTH_100_UM ? 10000.0 : 1000.0;
  ValidateCamera(s.camera, "OpenNI2 '" + options.uri + "'");
  s.description = std::string("OpenNI2 ") + (file ? "recording " : "device ") +
                  (options.uri.empty() ? s.device.getDeviceInfo().getName() : options.uri) + ", " +
                  std::to_string(s.camera.width) + "x" + std::to_string(s.camera.height) +
                  (s.frames >= 0 ? ", " + std::to_string(s.frames) + " frames" : "") + ", " +
                  intrinsics;
}

OpenNI2Source::~OpenNI2Source() = default;

const PinholeCamera& OpenNI2Source::camera() const { return impl_->camera; }
int OpenNI2Source::size() const { return impl_->frames; }
std::string OpenNI2Source::description() const { return impl_->description; }

FrameResult OpenNI2Source::Next() {
  Impl& s = *impl_;
  FrameResult result;
  if (s.frames >= 0 && s.next >= s.frames)
    return result;  // Reading past EOF would block.
  if (s.frames < 0) {
    // Live: wait with a timeout instead of blocking forever on an unplugged sensor.
    openni::VideoStream* streams[] = {&s.depth};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, s.options.timeout_ms) !=
        openni::STATUS_OK) {
      result.message = "OpenNI2: no depth frame within " + std::to_string(s.options.timeout_ms) +
                       " ms; treating the stream as ended";
      return result;
    }
  }
  openni::VideoFrameRef depth_frame;
  openni::VideoFrameRef color_frame;
  result.frame.index = s.next++;
  result.status = FrameStatus::kSkipped;
  if (s.depth.readFrame(&depth_frame) != openni::STATUS_OK ||
      s.color.readFrame(&color_frame) != openni::STATUS_OK) {
    result.message =
        std::string("OpenNI2: cannot read a frame: ") + openni::OpenNI::getExtendedError();
    return result;
  }
  const cv::Mat raw(depth_frame.getHeight(),
                    depth_frame.getWidth(),
                    CV_16UC1,
                    const_cast<void*>(depth_frame.getData()),
                    static_cast<size_t>(depth_frame.getStrideInBytes()));
  const cv::Mat rgb(color_frame.getHeight(),
                    color_frame.getWidth(),
                    CV_8UC3,
                    const_cast<void*>(color_frame.getData()),
                    static_cast<size_t>(color_frame.getStrideInBytes()));
  if (color_frame.getVideoMode().getPixelFormat() != openni::PIXEL_FORMAT_RGB888) {
    result.message = "OpenNI2: colour stream is not RGB888";
    return result;
  }
  cv::cvtColor(rgb, result.frame.bgr, cv::COLOR_RGB2BGR);
  cv::Mat depth = DepthToMetres(raw, s.camera.depth_scale);
  if (depth.size() != result.frame.bgr.size()) {
    // Unregistered streams of different resolution: bring depth to the colour grid.
    cv::resize(depth, depth, result.frame.bgr.size(), 0, 0, cv::INTER_NEAREST);
  }
  result.frame.depth_m = depth;
  result.frame.t_ns = static_cast<int64_t>(depth_frame.getTimestamp()) * 1000;  // Microseconds.
  result.frame.camera = s.camera;
  result.status = FrameStatus::kFrame;
  return result;
}

}  // namespace mbfuse
