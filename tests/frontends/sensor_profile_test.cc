// SPDX-License-Identifier: BSD-3-Clause
// The sensor's realism options each change what they say and nothing else: vignetting darkens by
// its exact factor, shot noise grows with brightness, flying pixels sit between the two sides of
// a depth edge and nowhere else, dark surfaces lose their depth, the depth-colour time offset
// renders the depth from later on, and the defaults render what they rendered before.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "mbfuse/io/frame_source.h"
#include "mbfuse/runner/config.h"
#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"
#include "mbfuse/sim/sequence_generator.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

// Looking along the south corridor past its doors: walls at many depths, door recesses as edges.
const Pose3 kAlongTheCorridor(Eigen::Vector3d(3.0, 1.5, 1.4), LookRotation(-35.0, -5.0));

/// mbfuse_gen's first frame of the hallway, rendered exactly.
GeneratorOptions OneExactHallwayFrame() {
  GeneratorOptions options;
  options.scenario = "hallway";
  options.frames = 1;
  options.render.noise = false;
  return options;
}

TEST(SensorProfileTest, KinectIsTheDefaultAndOtherNamesAreRefused) {
  const RenderOptions kinect = SensorProfile("kinect"), defaults;
  EXPECT_EQ(kinect.depth.axial_sigma_coefficient, defaults.depth.axial_sigma_coefficient);
  EXPECT_EQ(kinect.shot_noise, 0.0);
  EXPECT_EQ(kinect.vignetting, 0.0);
  EXPECT_EQ(kinect.depth.flying_pixel_fraction, 0.0);
  const RenderOptions d435 = SensorProfile("d435");
  EXPECT_GT(d435.depth.axial_sigma_coefficient, defaults.depth.axial_sigma_coefficient);
  EXPECT_LT(d435.depth.min_depth_m, defaults.depth.min_depth_m);
  MBFUSE_EXPECT_THROW_WITH(SensorProfile("kinect2"), std::invalid_argument, "kinect2", "d435");
}

TEST(SensorProfileTest, VignettingDarkensByItsFactorFromTheCentre) {
  const Building building = MakeBuilding();
  const PinholeCamera camera = KinectCamera();
  RenderOptions flat;
  flat.noise = false;
  RenderOptions vignetted = flat;
  vignetted.vignetting = 0.35;
  const cv::Mat a = Renderer(building, camera, flat).Render(kAlongTheCorridor, 1).bgr;
  const cv::Mat b = Renderer(building, camera, vignetted).Render(kAlongTheCorridor, 1).bgr;
  const double corner_r2 = camera.cx * camera.cx + camera.cy * camera.cy;
  double worst = 0.0;
  for (int v = 0; v < a.rows; v += 7) {
    for (int u = 0; u < a.cols; u += 7) {
      const double r2 = (u - camera.cx) * (u - camera.cx) + (v - camera.cy) * (v - camera.cy);
      const double factor = 1.0 - 0.35 * r2 / corner_r2;
      for (int c = 0; c < 3; ++c)
        worst =
            std::max(worst, std::abs(b.at<cv::Vec3b>(v, u)[c] - factor * a.at<cv::Vec3b>(v, u)[c]));
    }
  }
  EXPECT_LT(worst, 1.01);  // Rounding to 8 bits twice.
  EXPECT_EQ(cv::norm(Renderer(building, camera, flat).Render(kAlongTheCorridor, 1).depth_m,
                     Renderer(building, camera, vignetted).Render(kAlongTheCorridor, 1).depth_m,
                     cv::NORM_INF),
            0.0);
}

TEST(SensorProfileTest, ShotNoiseGrowsWithBrightness) {
  const Building building = MakeBuilding();
  RenderOptions shot;
  shot.image_noise_sigma = 0.0;
  shot.shot_noise = 0.5;
  const Renderer renderer(building, KinectCamera(), shot);
  const cv::Mat a = renderer.Render(kAlongTheCorridor, 1).bgr;
  const cv::Mat b = renderer.Render(kAlongTheCorridor, 2).bgr;
  // Var(a - b) = 2 * 0.25 * value: binned by brightness, the ratio stays near 1.
  std::vector<double> sum_sq(4, 0.0), sum_value(4, 0.0), count(4, 0.0);
  for (int v = 0; v < a.rows; ++v) {
    for (int u = 0; u < a.cols; ++u) {
      const double mean = 0.5 * (a.at<cv::Vec3b>(v, u)[1] + b.at<cv::Vec3b>(v, u)[1]);
      const size_t bin = std::min<size_t>(3, static_cast<size_t>(mean / 64));
      const double d = a.at<cv::Vec3b>(v, u)[1] - b.at<cv::Vec3b>(v, u)[1];
      sum_sq[bin] += d * d;
      sum_value[bin] += mean;
      ++count[bin];
    }
  }
  int bins = 0;
  for (size_t k = 0; k < 4; ++k) {
    if (count[k] < 2000)
      continue;
    ++bins;
    EXPECT_NEAR(sum_sq[k] / count[k] / (0.5 * sum_value[k] / count[k]), 1.0, 0.15) << k;
  }
  EXPECT_GE(bins, 2);
}

TEST(SensorProfileTest, FlyingPixelsAreBetweenTheSidesOfADepthEdgeAndNowhereElse) {
  const Building building = MakeBuilding();
  const PinholeCamera camera = KinectCamera();
  RenderOptions exact;
  exact.noise = false;
  RenderOptions flying;
  flying.image_noise_sigma = 0.0;
  flying.depth.axial_sigma_coefficient = 0.0;
  flying.depth.disparity_subpixel_steps = 1e6;  // Quantisation far below a millimetre.
  flying.depth.grazing_start_deg = 89.0;
  flying.depth.grazing_end_deg = 90.0;
  flying.depth.discontinuity_dropout = 0.0;
  flying.depth.max_depth_m = 100.0;
  flying.depth.flying_pixel_fraction = 1.0;
  const cv::Mat ideal = Renderer(building, camera, exact).Render(kAlongTheCorridor, 1).depth_m;
  const cv::Mat depth = Renderer(building, camera, flying).Render(kAlongTheCorridor, 1).depth_m;
  int moved = 0;
  for (int v = 1; v + 1 < ideal.rows; ++v) {
    for (int u = 1; u + 1 < ideal.cols; ++u) {
      const float z = ideal.at<float>(v, u), got = depth.at<float>(v, u);
      if (!(z > 0.4f))
        continue;
      float lo = z, hi = z;
      for (const auto& [du, dv] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
        const float n = ideal.at<float>(v + dv, u + du);
        if (n > 0.0f && std::abs(n - z) > flying.depth.discontinuity_m) {
          lo = std::min(lo, n);
          hi = std::max(hi, n);
        }
      }
      if (lo == hi) {
        EXPECT_NEAR(got, z, 1e-3) << u << ", " << v;  // Off the edges: untouched.
        continue;
      }
      ++moved;
      EXPECT_GE(got, lo - 1e-3);
      EXPECT_LE(got, hi + 1e-3);
    }
  }
  EXPECT_GT(moved, 200);  // The door recesses' edges.
}

TEST(SensorProfileTest, DarkSurfacesLoseTheirDepth) {
  const Building building = MakeBuilding();
  RenderOptions dark;
  dark.depth.dark_level = 2.0;  // Every surface is "dark".
  dark.depth.dark_dropout = 1.0;
  EXPECT_EQ(cv::countNonZero(
                Renderer(building, KinectCamera(), dark).Render(kAlongTheCorridor, 1).depth_m),
            0);
  dark.depth.dark_level = 0.0;  // None is.
  EXPECT_GT(cv::countNonZero(
                Renderer(building, KinectCamera(), dark).Render(kAlongTheCorridor, 1).depth_m),
            200000);
}

TEST(SensorProfileTest, TheDepthTimeOffsetRendersTheDepthFromLaterOn) {
  testing::TempDir dir;
  GeneratorOptions options = OneExactHallwayFrame();
  options.depth_time_offset_s = 0.5;
  GenerateSequence(options, dir / "late");
  const cv::Mat late = cv::imread(dir / "late/depth/0.000000.png", cv::IMREAD_UNCHANGED);
  const Building building = MakeBuilding();
  const Scenario hallway = MakeScenario("hallway", building);
  const Renderer renderer(building, options.camera, options.render);
  const cv::Mat expected =
      DepthToUnits(renderer.Render(ScenarioPose(hallway, 0.5, options.seed), 1).depth_m, 5000.0);
  const cv::Mat at_zero =
      DepthToUnits(renderer.Render(ScenarioPose(hallway, 0.0, options.seed), 1).depth_m, 5000.0);
  ASSERT_EQ(late.type(), expected.type());
  EXPECT_EQ(cv::norm(late, expected, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(late, at_zero, cv::NORM_INF), 100.0);  // The camera moved in 0.5 s.
}

// An auto-exposure step scales the colour by one gain within the bound, and leaves the depth.
TEST(SensorProfileTest, AnExposureStepScalesTheColourOnly) {
  testing::TempDir dir;
  GeneratorOptions options = OneExactHallwayFrame();
  GenerateSequence(options, dir / "fixed");
  options.exposure_step = 0.3;
  GenerateSequence(options, dir / "stepped");
  const cv::Mat fixed = cv::imread(dir / "fixed/rgb/0.000000.png");
  const cv::Mat stepped = cv::imread(dir / "stepped/rgb/0.000000.png");
  const double gain = cv::mean(stepped)[1] / cv::mean(fixed)[1];
  EXPECT_GT(std::abs(gain - 1.0), 0.01);
  EXPECT_LT(std::abs(gain - 1.0), 0.3 + 0.01);
  EXPECT_EQ(cv::norm(cv::imread(dir / "fixed/depth/0.000000.png", cv::IMREAD_UNCHANGED),
                     cv::imread(dir / "stepped/depth/0.000000.png", cv::IMREAD_UNCHANGED),
                     cv::NORM_INF),
            0.0);
}

// A generated sequence carries its sensor's depth noise (sensor.yaml) as a pipeline config: read
// back, the odometry's covariance models the profile the frames were rendered with (the D435's
// 4e-3, not the Kinect's default), and the command line still wins over it.
TEST(SensorProfileTest, TheSequenceCarriesItsDepthNoiseForThePipeline) {
  for (const std::string profile : {"kinect", "d435"}) {
    SCOPED_TRACE(profile);
    GeneratorOptions options;
    options.scenario = "hallway";
    options.frames = 1;
    options.render = SensorProfile(profile);
    testing::TempDir dir;
    GenerateSequence(options, dir.str());
    RunOptions run;
    EXPECT_EQ(ReadSensorConfig(dir.str(), &run),
              (std::filesystem::path(dir.str()) / "sensor.yaml").string());
    EXPECT_EQ(run.pipeline.odometry.depth_sigma_coefficient,
              options.render.depth.axial_sigma_coefficient);
    ApplyConfig("", {"odometry.depth_sigma_coefficient=0.003"}, &run);
    EXPECT_EQ(run.pipeline.odometry.depth_sigma_coefficient, 0.003);
  }
  EXPECT_EQ(SensorProfile("d435").depth.axial_sigma_coefficient, 4.0e-3);
  // The Kinect's file sets what the default already is: earlier sequences run as they did.
  EXPECT_EQ(RunOptions().pipeline.odometry.depth_sigma_coefficient,
            SensorProfile("kinect").depth.axial_sigma_coefficient);
  RunOptions untouched;
  testing::TempDir empty;
  EXPECT_EQ(ReadSensorConfig(empty.str(), &untouched), "");
  EXPECT_EQ(ReadSensorConfig("", &untouched), "");
}

}  // namespace
}  // namespace mbfuse
