// SPDX-License-Identifier: BSD-3-Clause
#include "image_input.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "ros_conversions.h"

namespace mbfuse::ros_bridge {
namespace {

PinholeCamera SmallCamera() {
  PinholeCamera camera;
  camera.width = 8;
  camera.height = 6;
  camera.fx = 10.5;
  camera.fy = 11.25;
  camera.cx = 3.5;
  camera.cy = 2.5;
  camera.distortion = {0.1, -0.02, 0.001, 0.002, 0.003};
  return camera;
}

RgbdFrame TestFrame() {
  RgbdFrame frame;
  frame.t_ns = 1'000'000'000LL * 1'000'000'000LL + 42;
  frame.camera = SmallCamera();
  frame.bgr = cv::Mat(6, 8, CV_8UC3);
  cv::randu(frame.bgr, 0, 255);
  frame.depth_m = cv::Mat(6, 8, CV_32FC1);
  cv::randu(frame.depth_m, 0.3, 5.0);
  frame.depth_m.at<float>(1, 2) = 0.0F;
  return frame;
}

bool Identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(ImageInput, CameraInfoRoundTrips) {
  std::string why;
  const auto camera = FromCameraInfo(ToCameraInfo(SmallCamera()), &why);
  ASSERT_TRUE(camera) << why;
  EXPECT_EQ(camera->width, 8);
  EXPECT_EQ(camera->height, 6);
  EXPECT_EQ(camera->fx, 10.5);
  EXPECT_EQ(camera->fy, 11.25);
  EXPECT_EQ(camera->cx, 3.5);
  EXPECT_EQ(camera->cy, 2.5);
  EXPECT_EQ(camera->distortion, SmallCamera().distortion);
}

TEST(ImageInput, UnusableCameraInfoIsRefusedWithItsReason) {
  std::string why;
  sensor_msgs::CameraInfo info = ToCameraInfo(SmallCamera());
  info.distortion_model = "equidistant";
  info.D = {0.1, 0.2, 0.3, 0.4};
  EXPECT_FALSE(FromCameraInfo(info, &why));
  EXPECT_NE(why.find("equidistant"), std::string::npos) << why;
  info = ToCameraInfo(SmallCamera());
  info.K[0] = 0.0;
  EXPECT_FALSE(FromCameraInfo(info, &why));
  info = ToCameraInfo(SmallCamera());
  info.K[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(FromCameraInfo(info, &why));
}

// What mbfuse_to_bag writes is what the node reads back, bit for bit.
TEST(ImageInput, BagImagesReadBackExactly) {
  const RgbdFrame frame = TestFrame();
  const auto back = ToRgbdFrame(ToColorImage(frame), ToDepthImage(frame), SmallCamera());
  ASSERT_TRUE(back.frame) << back.rejected;
  EXPECT_EQ(back.frame->t_ns, frame.t_ns);
  EXPECT_TRUE(Identical(back.frame->bgr, frame.bgr));
  EXPECT_TRUE(Identical(back.frame->depth_m, frame.depth_m));
}

// A camera with lens distortion: its frames come out undistorted, with the pinhole camera.
TEST(ImageInput, ADistortedCamerasFramesComeOutUndistorted) {
  const RgbdFrame frame = TestFrame();
  const LensUndistortion undistortion(SmallCamera());
  const auto back =
      ToRgbdFrame(ToColorImage(frame), ToDepthImage(frame), SmallCamera(), &undistortion);
  ASSERT_TRUE(back.frame) << back.rejected;
  EXPECT_FALSE(back.frame->camera.HasDistortion());
  RgbdFrame expected = frame;
  ASSERT_TRUE(undistortion.Apply(&expected));
  EXPECT_TRUE(Identical(back.frame->bgr, expected.bgr));
  EXPECT_TRUE(Identical(back.frame->depth_m, expected.depth_m));
  EXPECT_FALSE(Identical(back.frame->bgr, frame.bgr));  // The lens moved something.
  EXPECT_TRUE(SameCamera(SmallCamera(), SmallCamera()));
  EXPECT_FALSE(SameCamera(SmallCamera(), back.frame->camera));
}

TEST(ImageInput, ReadsRgbMonoMillimetresAndNanDepth) {
  const RgbdFrame frame = TestFrame();
  sensor_msgs::Image rgb = ToColorImage(frame);
  rgb.encoding = "rgb8";
  sensor_msgs::Image depth = ToDepthImage(frame);
  reinterpret_cast<float*>(depth.data.data())[5] = std::numeric_limits<float>::quiet_NaN();
  reinterpret_cast<float*>(depth.data.data())[6] = std::numeric_limits<float>::infinity();
  reinterpret_cast<float*>(depth.data.data())[7] = -1.0F;
  const auto swapped = ToRgbdFrame(rgb, depth, SmallCamera());
  ASSERT_TRUE(swapped.frame);
  const cv::Vec3b in = frame.bgr.at<cv::Vec3b>(2, 3), out = swapped.frame->bgr.at<cv::Vec3b>(2, 3);
  EXPECT_EQ(out[0], in[2]);
  EXPECT_EQ(out[2], in[0]);
  EXPECT_EQ(swapped.frame->depth_m.at<float>(0, 5), 0.0F);  // NaN is "no depth",
  EXPECT_EQ(swapped.frame->depth_m.at<float>(0, 6), 0.0F);  // and so are infinity
  EXPECT_EQ(swapped.frame->depth_m.at<float>(0, 7), 0.0F);  // and negative depth.
  EXPECT_EQ(swapped.frame->depth_m.at<float>(0, 4), frame.depth_m.at<float>(0, 4));

  sensor_msgs::Image mono;
  mono.width = 8;
  mono.height = 6;
  mono.encoding = "mono8";
  mono.step = 8;
  mono.data.assign(48, 77);
  sensor_msgs::Image millimetres;
  millimetres.width = 8;
  millimetres.height = 6;
  millimetres.encoding = "16UC1";
  millimetres.step = 16;
  millimetres.data.assign(96, 0);
  reinterpret_cast<uint16_t*>(millimetres.data.data())[9] = 1234;
  const auto mono_frame = ToRgbdFrame(mono, millimetres, SmallCamera());
  ASSERT_TRUE(mono_frame.frame) << mono_frame.rejected;
  EXPECT_EQ(mono_frame.frame->bgr.type(), CV_8UC3);
  EXPECT_EQ(mono_frame.frame->bgr.at<cv::Vec3b>(0, 0)[1], 77);
  EXPECT_FLOAT_EQ(mono_frame.frame->depth_m.at<float>(1, 1), 1.234F);
}

TEST(ImageInput, RefusesWrongEncodingsSizesAndTruncatedBuffers) {
  const RgbdFrame frame = TestFrame();
  const sensor_msgs::Image color = ToColorImage(frame), depth = ToDepthImage(frame);
  sensor_msgs::Image bad = color;
  bad.encoding = "bayer_rggb8";
  EXPECT_EQ(ToRgbdFrame(bad, depth, SmallCamera()).rejected, reject::kEncoding);
  bad = depth;
  bad.encoding = "64FC1";
  EXPECT_EQ(ToRgbdFrame(color, bad, SmallCamera()).rejected, reject::kEncoding);
  bad = depth;
  bad.is_bigendian = 1;
  EXPECT_EQ(ToRgbdFrame(color, bad, SmallCamera()).rejected, reject::kEncoding);
  PinholeCamera larger = SmallCamera();
  larger.width = 10;
  EXPECT_EQ(ToRgbdFrame(color, depth, larger).rejected, reject::kSizeMismatch);
  bad = color;
  bad.data.resize(bad.data.size() - 1);
  EXPECT_EQ(ToRgbdFrame(bad, depth, SmallCamera()).rejected, reject::kTruncated);
  bad = depth;
  bad.step = 3;  // Shorter than a row.
  EXPECT_EQ(ToRgbdFrame(color, bad, SmallCamera()).rejected, reject::kTruncated);
}

}  // namespace
}  // namespace mbfuse::ros_bridge
