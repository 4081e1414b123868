// SPDX-License-Identifier: BSD-3-Clause
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "mbfuse/runner/run.h"
#include "mbfuse/runner/sequence_source.h"
#include "mbfuse/sim/sequence_generator.h"
#include "testing/generated_sequence.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;

// 45 frames of hallway (1.5 s) rendered once for the suite.
class PipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new std::string(testing::GenerateSuiteSequence("hallway", 45, "pipeline_test"));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*folder_);
    delete folder_;
  }
  static std::string* folder_;
};
std::string* PipelineTest::folder_ = nullptr;

TEST_F(PipelineTest, EveryModeRunsAndFusionKeepsAPoseOnEveryFrame) {
  for (const FusionMode mode : AllFusionModes()) {
    SCOPED_TRACE(ToString(mode));
    RunOptions options;
    options.pipeline.mode = mode;
    const RunOutput run = RunSequence(*folder_, options);
    const auto& m = run.report["metrics"];
    EXPECT_EQ(run.report["frames"].get<int>(), 45);
    EXPECT_EQ(run.report["mode"].get<std::string>(), ToString(mode));
    for (const char* key : {"ate_rmse_m",
                            "ate_max_m",
                            "rpe_trans_rmse_m",
                            "rpe_rot_rmse_deg",
                            "availability",
                            "longest_gap_s",
                            "max_jump_m"}) {
      EXPECT_TRUE(m.contains(key)) << key;
    }
    for (const char* stage : {"odometry", "tracker", "fuser", "frame"}) {
      EXPECT_TRUE(run.report["timing_ms"][stage].contains("p95")) << stage;
    }
    EXPECT_GT(run.report["peak_rss_mb"].get<double>(), 0.0);
    if (mode != FusionMode::kModel) {
      EXPECT_EQ(m["availability"].get<double>(), 1.0);
      EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.05);  // Initialised from the clicked door.
    }
  }
}

TEST_F(PipelineTest, SmoothingBeatsResetOnTheSameFrames) {
  RunOptions options;
  options.pipeline.mode = FusionMode::kReset;
  const double reset = RunSequence(*folder_, options).report["metrics"]["ate_rmse_m"].get<double>();
  options.pipeline.mode = FusionMode::kSmoothing;
  const double smoothing =
      RunSequence(*folder_, options).report["metrics"]["ate_rmse_m"].get<double>();
  EXPECT_LT(smoothing, reset);
}

TEST_F(PipelineTest, BadInputGivesOneClearErrorOrASkippedFrame) {
  TempDir dir;
  RunOptions options;
  MBFUSE_EXPECT_THROW_WITH(RunSequence(dir / "nothing", options), std::runtime_error, "nothing");
  // A copy of the sequence with one colour image missing and one depth image truncated.
  const std::string copy = dir / "copy";
  std::filesystem::copy(*folder_, copy, std::filesystem::copy_options::recursive);
  std::vector<std::filesystem::path> rgb, depth;
  for (const auto& e : std::filesystem::directory_iterator(copy + "/rgb")) rgb.push_back(e.path());
  for (const auto& e : std::filesystem::directory_iterator(copy + "/depth"))
    depth.push_back(e.path());
  std::sort(rgb.begin(), rgb.end());
  std::sort(depth.begin(), depth.end());
  std::filesystem::remove(rgb[10]);
  std::filesystem::resize_file(depth[20], 100);
  const RunOutput run = RunSequence(copy, options);
  EXPECT_EQ(run.report["skipped_frames"].get<int>(), 2);
  EXPECT_EQ(run.report["frames"].get<int>(), 45);
  // No model: one error naming it.
  std::filesystem::remove(copy + "/model/building.cao");
  MBFUSE_EXPECT_THROW_WITH(RunSequence(copy, options), std::runtime_error, "building.cao");
  // No frames at all.
  const std::string empty = dir / "empty";
  std::filesystem::create_directories(empty + "/model");
  testing::WriteText(empty + "/rgb.txt", "# nothing\n");
  testing::WriteText(empty + "/depth.txt", "# nothing\n");
  MBFUSE_EXPECT_THROW_WITH(RunSequence(empty, options), std::runtime_error, "empty");
}

// Tried as a new user would: clicks that no pose fits (listed in another order than door.init's
// points) and a door.2d.txt with fewer lines than door.init. Before, every frame failed silently
// and the run ended with "availability 0.000, ATE 0.0000 m".
TEST_F(PipelineTest, UnusableClicksStopTheRunAtOnceWithTheReason) {
  TempDir dir;
  const std::string copy = dir / "copy";
  std::filesystem::copy(*folder_, copy, std::filesystem::copy_options::recursive);
  const std::vector<Eigen::Vector2d> clicks = ReadImagePoints(copy + "/model/door.2d.txt");
  ASSERT_GE(clicks.size(), 4u);
  {
    std::ofstream out(copy + "/model/door.2d.txt");
    for (const int i : {2, 0, 3, 1}) out << clicks[i].x() << " " << clicks[i].y() << "\n";
  }
  RunOptions options;
  MBFUSE_EXPECT_THROW_WITH(RunSequence(copy, options), std::runtime_error, "door.2d.txt");
  {
    std::ofstream out(copy + "/model/door.2d.txt");
    for (int i = 0; i < 3; ++i) out << clicks[i].x() << " " << clicks[i].y() << "\n";
  }
  MBFUSE_EXPECT_THROW_WITH(RunSequence(copy, options), std::runtime_error, "3 pixels");
}

// A run in which no frame got a pose says so, and reports no error metrics at all.
TEST_F(PipelineTest, ARunWithoutAPoseReportsAFailureAndNoAte) {
  TempDir dir;
  const std::string copy = dir / "copy";
  std::filesystem::copy(*folder_, copy, std::filesystem::copy_options::recursive);
  // Black colour images: the tracker finds no edge, odometry no feature.
  for (const auto& e : std::filesystem::directory_iterator(copy + "/rgb"))
    cv::imwrite(e.path().string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)));
  for (const FusionMode mode : {FusionMode::kModel, FusionMode::kSmoothing}) {
    SCOPED_TRACE(ToString(mode));
    RunOptions options;
    options.pipeline.mode = mode;
    const RunOutput run = RunSequence(copy, options);
    EXPECT_TRUE(run.trajectory.empty());
    ASSERT_TRUE(run.report.contains("failure"));
    EXPECT_NE(run.report["failure"].get<std::string>().find("no frame got a pose"),
              std::string::npos);
    EXPECT_EQ(run.report["metrics"]["availability"].get<double>(), 0.0);
    // The whole run is one gap: 44 frame intervals (before, a gap without an end was not counted).
    EXPECT_NEAR(run.report["metrics"]["longest_gap_s"].get<double>(), 44 / 30.0, 0.01);
    for (const char* key : {"ate_rmse_m", "ate_max_m", "nees_mean", "online_ate_rmse_m"})
      EXPECT_FALSE(run.report["metrics"].contains(key)) << key;
  }
}

// Tried as a new user would: ViSP's own Castle-simu folder given to mbfuse_run. Before, "rgb.txt:
// cannot open"; now its reader, its model, and (no clicks come with it) a clear word about --init.
TEST(SequenceSourceTest, EveryReaderIsPickedFromWhatThePathHolds) {
  const std::string castle = "/usr/share/visp-images-data/ViSP-images/mbt-depth/Castle-simu";
  const OpenedSequence opened = OpenSequence(castle);
  EXPECT_EQ(opened.kind, "visp_castle");
  EXPECT_EQ(opened.name, "Castle-simu");
  EXPECT_EQ(opened.default_model, castle + "/Models/chateau.cao");
  EXPECT_EQ(opened.source->size(), 40);
  RunOptions options;
  MBFUSE_EXPECT_THROW_WITH(RunSequence(castle, options), std::runtime_error, "--init groundtruth");
  options.init = InitMode::kGroundTruth;
  options.max_frames = 10;
  const RunOutput run = RunSequence(castle, options);
  EXPECT_EQ(run.report["source"].get<std::string>(), "visp_castle");
  EXPECT_EQ(run.trajectory.size(), 10u);
  EXPECT_LT(run.report["metrics"]["ate_rmse_m"].get<double>(), 0.02);

  TempDir dir;
  MBFUSE_EXPECT_THROW_WITH(OpenSequence(dir.str()), std::runtime_error, "not a sequence");
  MBFUSE_EXPECT_THROW_WITH(OpenSequence(dir / "walk.oni"), std::runtime_error, "no such OpenNI2");
  EXPECT_EQ(DefaultModelPath(dir / "walk.oni"), "");
  EXPECT_EQ(DefaultModelPath("openni2://"), "");
  // No device on this machine: OpenNI2's own reason, not a missing-file error.
  MBFUSE_EXPECT_THROW_WITH(OpenSequence("openni2://"), std::runtime_error, "OpenNI2");
}

}  // namespace
}  // namespace mbfuse
