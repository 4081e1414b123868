// SPDX-License-Identifier: BSD-3-Clause
// Features on one thing that moves, in front of a wall with no texture: the odometry measures
// that thing's motion unless the depth of the rest, which stands still, says otherwise.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "mbfuse/odometry/rgbd_odometry.h"

namespace mbfuse {
namespace {

constexpr double kWallZ = 2.5;      // The wall's depth on the optical axis...
constexpr double kWallSlope = 0.8;  // ...growing by this per metre to the right (z = z0 + k x).
constexpr double kPatchZ = 1.5;     // A textured board (a person's coat) in front of it.
constexpr int kPatchSize = 160;

// A frame from a camera moved by `camera_x` (metres, along its x axis) from the first one, with
// the board moved by `board_x` in the world: grey wall, textured board, exact depth.
RgbdFrame Frame(const PinholeCamera& camera, int64_t t_ns, double camera_x, double board_x) {
  RgbdFrame frame;
  frame.t_ns = t_ns;
  frame.camera = camera;
  frame.bgr = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar::all(128));
  frame.depth_m = cv::Mat(camera.height, camera.width, CV_32FC1);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const double rx = (u - camera.cx) / camera.fx;
      // The wall in the first camera's frame; this camera sits at x = camera_x in it.
      frame.depth_m.at<float>(v, u) =
          static_cast<float>((kWallZ + kWallSlope * camera_x) / (1.0 - kWallSlope * rx));
    }
  }
  cv::Mat texture(kPatchSize, kPatchSize, CV_8UC3);
  cv::RNG rng(7);  // The same board in every frame.
  rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
  const double shift_px = camera.fx * (board_x - camera_x) / kPatchZ;
  const int u0 = static_cast<int>(std::lround(camera.cx - kPatchSize / 2 + shift_px));
  const int v0 = static_cast<int>(camera.cy) - kPatchSize / 2;
  const cv::Rect board(u0, v0, kPatchSize, kPatchSize);
  texture.copyTo(frame.bgr(board));
  frame.depth_m(board).setTo(kPatchZ);
  return frame;
}

OdometryResult SecondFrame(const OdometryOptions& options, double camera_x, double board_x) {
  const PinholeCamera camera = KinectCamera();
  const std::unique_ptr<RgbdOdometry> odometry = MakeFeatureOdometry(camera, options);
  odometry->Process(Frame(camera, 1'000'000'000, 0.0, 0.0));
  return odometry->Process(Frame(camera, 1'033'333'333, camera_x, board_x));
}

TEST(OdometryMovingObjectTest, TheCamerasOwnMotionPassesTheCheck) {
  // The camera moves 6 cm to the right; wall and board stand still.
  const OdometryResult result = SecondFrame(OdometryOptions{}, 0.06, 0.0);
  ASSERT_TRUE(result.odometry) << result.failure;
  EXPECT_NEAR(result.odometry->T_from_to.translation().x(), 0.06, 0.005);
}

TEST(OdometryMovingObjectTest, ABoardMovingInFrontOfABlankWallIsNoMotionOfTheCamera) {
  // The camera stands still; the board moves 6 cm to the left (a person walking by).
  OdometryOptions unchecked;
  unchecked.min_static_depth_agreement = 0.0;
  const OdometryResult fooled = SecondFrame(unchecked, 0.0, -0.06);
  ASSERT_TRUE(fooled.odometry) << fooled.failure;  // What it measured before the check:
  EXPECT_NEAR(fooled.odometry->T_from_to.translation().x(), 0.06, 0.005);  // the board's motion.

  const OdometryResult checked = SecondFrame(OdometryOptions{}, 0.0, -0.06);
  EXPECT_FALSE(checked.odometry);
  EXPECT_NE(checked.failure.find("something that moves"), std::string::npos) << checked.failure;
}

}  // namespace
}  // namespace mbfuse
