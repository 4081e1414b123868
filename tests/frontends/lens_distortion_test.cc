// SPDX-License-Identifier: BSD-3-Clause
// A camera with lens distortion: rendered through its lens, and its frames undistorted where they
// are read, so that what the pipeline sees is the pinhole camera's image.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mbfuse/io/lens_undistortion.h"
#include "mbfuse/io/tum_sequence.h"
#include "mbfuse/runner/sequence_source.h"
#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

// TUM freiburg1's Kinect (its published calibration): about 20 px of distortion in the corners.
PinholeCamera Freiburg1Lens() {
  PinholeCamera camera = KinectCamera();
  camera.distortion = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};
  return camera;
}

RenderOptions NoNoise() {
  RenderOptions options;
  options.noise = false;
  return options;
}

// An oblique view along the south corridor: walls, floor, ceiling and doors at many depths.
Pose3 AlongTheCorridor() {
  return Pose3(Eigen::Vector3d(3.0, 1.5, 1.4), LookRotation(-35.0, -5.0));
}

struct ImageDifference {
  double mean_grey = 0.0;       // Mean |difference| of grey levels where both have depth.
  double depth_outliers = 0.0;  // Share of those pixels whose depths differ by > 2 cm.
  double median_depth_m = 0.0;  // Median |depth difference| there.
  int compared = 0;
};

ImageDifference Compare(const cv::Mat& bgr_a,
                        const cv::Mat& depth_a,
                        const cv::Mat& bgr_b,
                        const cv::Mat& depth_b) {
  cv::Mat grey_a;
  cv::Mat grey_b;
  cv::cvtColor(bgr_a, grey_a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr_b, grey_b, cv::COLOR_BGR2GRAY);
  ImageDifference d;
  std::vector<double> depth_errors;
  int outliers = 0;
  for (int v = 0; v < grey_a.rows; ++v) {
    for (int u = 0; u < grey_a.cols; ++u) {
      const float za = depth_a.at<float>(v, u);
      const float zb = depth_b.at<float>(v, u);
      // Within the sensor's range: beyond it, along the corridor, the floor's depth changes by
      // more than a decimetre from one pixel to the next.
      if (za <= 0.0f || zb <= 0.0f || zb > 5.0f)
        continue;
      d.mean_grey += std::abs(grey_a.at<uint8_t>(v, u) - grey_b.at<uint8_t>(v, u));
      const double dz = std::abs(static_cast<double>(za) - zb);
      depth_errors.push_back(dz);
      outliers += dz > 0.02 * zb ? 1 : 0;
    }
  }
  d.compared = static_cast<int>(depth_errors.size());
  if (d.compared == 0)
    return d;
  d.mean_grey /= d.compared;
  d.depth_outliers = static_cast<double>(outliers) / d.compared;
  std::nth_element(depth_errors.begin(), depth_errors.begin() + d.compared / 2, depth_errors.end());
  d.median_depth_m = depth_errors[d.compared / 2];
  return d;
}

TEST(LensDistortionTest, ARenderThroughTheLensUndistortedIsThePinholeRender) {
  const Building building = MakeBuilding();
  const PinholeCamera lens = Freiburg1Lens();
  PinholeCamera pinhole = lens;
  pinhole.distortion = {};
  const RenderedFrame through_lens =
      Renderer(building, lens, NoNoise()).Render(AlongTheCorridor(), 1);
  const RenderedFrame ideal = Renderer(building, pinhole, NoNoise()).Render(AlongTheCorridor(), 1);

  RgbdFrame frame;
  frame.bgr = through_lens.bgr;
  frame.depth_m = through_lens.depth_m;
  const LensUndistortion undistortion(lens);
  ASSERT_TRUE(undistortion.Apply(&frame));
  EXPECT_FALSE(frame.camera.HasDistortion());
  EXPECT_EQ(frame.camera.fx, lens.fx);

  const ImageDifference raw =
      Compare(through_lens.bgr, through_lens.depth_m, ideal.bgr, ideal.depth_m);
  const ImageDifference undistorted = Compare(frame.bgr, frame.depth_m, ideal.bgr, ideal.depth_m);
  RecordProperty("raw_grey", std::to_string(raw.mean_grey));
  RecordProperty("undistorted_grey", std::to_string(undistorted.mean_grey));
  RecordProperty("raw_depth_outliers", std::to_string(raw.depth_outliers));
  RecordProperty("undistorted_depth_outliers", std::to_string(undistorted.depth_outliers));
  RecordProperty("undistorted_median_depth_m", std::to_string(undistorted.median_depth_m));
  // The lens moves what the camera sees by up to ~20 px: the raw image is not the pinhole's...
  EXPECT_GT(raw.mean_grey, 3.0 * undistorted.mean_grey);
  EXPECT_GT(raw.depth_outliers, 5.0 * undistorted.depth_outliers);
  // ...and undistorted it is, but for the bilinear colour and nearest depth on the way back.
  EXPECT_GT(undistorted.compared, 250000);
  EXPECT_LT(undistorted.median_depth_m, 2e-3);   // Measured 1.2 mm: the nearest pixel.
  EXPECT_LT(undistorted.depth_outliers, 0.002);  // Measured 0.04 %, raw 4.7 %.
}

TEST(LensDistortionTest, AFoldingLensIsRefusedByTheRenderer) {
  PinholeCamera camera = KinectCamera();
  camera.distortion = {-2.0, 0.0, 0.0, 0.0, 0.0};  // 1 + k1 r^2 reaches 0 inside the image.
  try {
    const Renderer renderer(MakeBuilding(), camera, NoNoise());
    ADD_FAILURE() << "a lens no ray reaches every pixel of was rendered";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be inverted"), std::string::npos) << e.what();
  }
}

// camera.yaml may hold any finite coefficients: a lens no camera has gives frames with nothing
// in them (which the pipeline then reports), not a crash or NaN depth.
TEST(LensDistortionTest, AnAbsurdLensGivesEmptyFramesNotACrash) {
  for (double k : {1e300, -1e300, 50.0}) {
    PinholeCamera camera = KinectCamera();
    camera.distortion = {k, k, k, k, k};
    RgbdFrame frame;
    frame.bgr = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar::all(100));
    frame.depth_m = cv::Mat(camera.height, camera.width, CV_32FC1, cv::Scalar(2.0f));
    ASSERT_TRUE(LensUndistortion(camera).Apply(&frame)) << k;
    EXPECT_TRUE(cv::checkRange(frame.depth_m)) << k;  // No NaN, no infinity.
    EXPECT_LT(cv::countNonZero(frame.depth_m), camera.width * camera.height / 10) << k;
  }
}

TEST(LensDistortionTest, ARecordingWithDistortionIsReadAsThePinholeCamera) {
  const testing::TempDir dir;
  const Building building = MakeBuilding();
  const PinholeCamera lens = Freiburg1Lens();
  const RenderedFrame through_lens =
      Renderer(building, lens, NoNoise()).Render(AlongTheCorridor(), 1);
  {
    TumSequenceWriter writer(dir.str(), lens);  // camera.yaml carries the distortion.
    writer.Write(1000000, through_lens.bgr, through_lens.depth_m);
  }
  const OpenedSequence opened = OpenSequence(dir.str());
  EXPECT_FALSE(opened.source->camera().HasDistortion());
  EXPECT_NE(opened.source->description().find("lens distortion"), std::string::npos);
  FrameResult read = opened.source->Next();
  ASSERT_EQ(read.status, FrameStatus::kFrame) << read.message;
  EXPECT_FALSE(read.frame.camera.HasDistortion());

  // The frame is the recorded one (as 16-bit depth stores it) undistorted.
  RgbdFrame expected;
  expected.bgr = through_lens.bgr;
  expected.depth_m =
      DepthToMetres(DepthToUnits(through_lens.depth_m, lens.depth_scale), lens.depth_scale);
  ASSERT_TRUE(LensUndistortion(lens).Apply(&expected));
  EXPECT_EQ(cv::norm(read.frame.bgr, expected.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(read.frame.depth_m, expected.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(opened.source->Next().status, FrameStatus::kEnd);
}

TEST(LensDistortionTest, ARecordingWithoutDistortionIsReadAsRecorded) {
  const testing::TempDir dir;
  const PinholeCamera camera = KinectCamera();
  const RenderedFrame frame =
      Renderer(MakeBuilding(), camera, NoNoise()).Render(AlongTheCorridor(), 1);
  {
    TumSequenceWriter writer(dir.str(), camera);
    writer.Write(1000000, frame.bgr, frame.depth_m);
  }
  const OpenedSequence opened = OpenSequence(dir.str());
  EXPECT_EQ(opened.source->description().find("lens distortion"), std::string::npos);
  FrameResult read = opened.source->Next();
  ASSERT_EQ(read.status, FrameStatus::kFrame) << read.message;
  EXPECT_EQ(cv::norm(read.frame.bgr, frame.bgr, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace mbfuse
