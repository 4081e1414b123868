// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "mbfuse/model/polygon_model.h"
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
                            "max_jump_m",
                            "confidently_wrong_frames",
                            "tracker_false_valid_frames"}) {
      EXPECT_TRUE(m.contains(key)) << key;
    }
    // This short walk from the clicked door: nothing 10 cm off, the tracker's or the estimate's.
    EXPECT_EQ(m["confidently_wrong_frames"].get<int>(), 0);
    EXPECT_EQ(m["tracker_false_valid_frames"].get<int>(), 0);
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

TEST_F(PipelineTest, OdometryAcrossAFrameItCouldNotMeasureIsFusedNotRefused) {
  // Frame 20 blank: odometry fails there and the motion prior carries the estimate; frame 21's
  // odometry runs from frame 19. Before, the smoother refused it ("does not chain from the latest
  // state") and the prior was used again; now it joins frame 19's state to frame 21's.
  TempDir dir;
  const std::string copy = dir / "copy";
  std::filesystem::copy(*folder_, copy, std::filesystem::copy_options::recursive);
  std::vector<std::filesystem::path> images;
  for (const auto& e : std::filesystem::directory_iterator(copy + "/rgb"))
    images.push_back(e.path());
  std::sort(images.begin(), images.end());
  ASSERT_GT(images.size(), 22u);
  cv::imwrite(images[20].string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(128)));
  for (const FusionMode mode : {FusionMode::kSmoothing, FusionMode::kEkf}) {
    SCOPED_TRACE(ToString(mode));
    RunOptions options;
    options.pipeline.mode = mode;
    std::vector<PipelineFrame> frames;
    options.on_frame = [&](const RgbdFrame&, const PipelineFrame& f) { frames.push_back(f); };
    RunSequence(copy, options);
    ASSERT_GT(frames.size(), 22u);
    EXPECT_FALSE(frames[20].odometry_ok);
    EXPECT_TRUE(frames[20].motion_prior);
    const PipelineFrame& bridged = frames[21];
    EXPECT_EQ(bridged.odometry_failure.find("refused"), std::string::npos)
        << bridged.odometry_failure;
    if (mode == FusionMode::kSmoothing) {
      EXPECT_TRUE(bridged.odometry_ok) << bridged.odometry_failure;
    } else {
      // A filter keeps no past state to join: the prior's step, and why.
      EXPECT_FALSE(bridged.odometry_ok);
      EXPECT_NE(bridged.odometry_failure.find("ignored as a closure"), std::string::npos)
          << bridged.odometry_failure;
    }
    EXPECT_TRUE(frames[22].odometry_ok) << frames[22].odometry_failure;
  }
}

// Tried as a new user would: ViSP's own Castle-simu folder given to mbfuse_run. Before, "rgb.txt:
// cannot open"; now its reader, its model, and (no clicks come with it) a clear word about --init.
TEST(SequenceSourceTest, EveryReaderIsPickedFromWhatThePathHolds) {
  const std::string castle = "/usr/share/visp-images-data/ViSP-images/mbt-depth/Castle-simu";
  const OpenedSequence opened = OpenSequence(castle);
  EXPECT_EQ(opened.kind, "visp_castle");
  EXPECT_EQ(opened.name, "Castle-simu");
  // The castle and the logo cube beside it, as ViSP's own test places it (the images show it).
  const PolygonModel castle_only = ReadCao(castle + "/Models/chateau.cao");
  PolygonModel cube = ReadCao(castle + "/Models/cube.cao");
  const PolygonModel scene = ReadCao(opened.default_model);
  ASSERT_EQ(scene.faces.size(), castle_only.faces.size() + cube.faces.size());
  Eigen::Matrix3d R;
  R << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  for (size_t i = 0; i < cube.points.size(); ++i) {
    const Eigen::Vector3d placed = R * cube.points[i] + Eigen::Vector3d(-0.2, 0.12, -0.15);
    EXPECT_LT((scene.points[castle_only.points.size() + i] - placed).norm(), 1e-12) << i;
  }
  EXPECT_EQ(DefaultModelPath(castle), opened.default_model);  // Written once, then the same.
  EXPECT_EQ(opened.source->size(), 40);
  RunOptions options;
  MBFUSE_EXPECT_THROW_WITH(RunSequence(castle, options), std::runtime_error, "--init groundtruth");
  options.init = InitMode::kGroundTruth;
  options.max_frames = 10;
  const RunOutput run = RunSequence(castle, options);
  EXPECT_EQ(run.report["source"].get<std::string>(), "visp_castle");
  EXPECT_EQ(run.trajectory.size(), 10u);
  // Tracked, not just read: 2.1 mm with the castle's dense depth (the default for an object's
  // model), 20 mm on its edges alone; a reader that mixed up frames or poses gives decimetres.
  EXPECT_LT(run.report["metrics"]["ate_rmse_m"].get<double>(), 0.005);

  TempDir dir;
  MBFUSE_EXPECT_THROW_WITH(OpenSequence(dir.str()), std::runtime_error, "not a sequence");
  MBFUSE_EXPECT_THROW_WITH(OpenSequence(dir / "walk.oni"), std::runtime_error, "no such OpenNI2");
  EXPECT_EQ(DefaultModelPath(dir / "walk.oni"), "");
  EXPECT_EQ(DefaultModelPath("openni2://"), "");
  // No device on this machine: OpenNI2's own reason, not a missing-file error.
  MBFUSE_EXPECT_THROW_WITH(OpenSequence("openni2://"), std::runtime_error, "OpenNI2");
}

// Tried as a new user would: ViSP's own real recordings given to mbfuse_run. Before, "not a
// sequence" for both; now the RGB-D castel runs from its own <model>.0.pos with a pose on every
// frame, and the grey cube is tracked on every frame by the tracker alone.
TEST(SequenceSourceTest, ViSPsRealRecordingsRunFromTheirOwnInitialPose) {
  const std::string root = "/usr/share/visp-images-data/ViSP-images";
  const OpenedSequence castel = OpenSequence(root + "/mbt-depth/castel");
  EXPECT_EQ(castel.kind, "visp_rgbd");
  EXPECT_EQ(castel.default_model, root + "/mbt-depth/castel/chateau.cao");
  EXPECT_EQ(castel.source->size(), 30);
  const FrameResult first = OpenSequence(root + "/mbt-depth/castel").source->Next();
  ASSERT_EQ(first.status, FrameStatus::kFrame);
  // The SR300's depth, registered to the colour camera: the castle 0.18-0.82 m away, with holes.
  double nearest = 1e9, farthest = 0.0;
  int with_depth = 0;
  for (int v = 0; v < first.frame.depth_m.rows; ++v) {
    for (int u = 0; u < first.frame.depth_m.cols; ++u) {
      const float z = first.frame.depth_m.at<float>(v, u);
      if (z <= 0.0F)
        continue;
      ++with_depth;
      nearest = std::min<double>(nearest, z);
      farthest = std::max<double>(farthest, z);
    }
  }
  EXPECT_GT(with_depth, 0.3 * 640 * 480);
  EXPECT_GT(nearest, 0.15);
  EXPECT_LT(farthest, 0.9);
  RunOptions options;
  options.init = InitMode::kPose;
  const RunOutput run = RunSequence(root + "/mbt-depth/castel", options);
  EXPECT_EQ(run.report["init"].get<std::string>(), "pose (chateau.0.pos)");
  EXPECT_EQ(run.report["metrics"]["availability"].get<double>(), 1.0);
  EXPECT_GT(run.report["absolute"]["valid_frames"].get<int>(), 0);
  // The tracker alone holds every frame (before the castle's dense depth: 1 of 30, then the depth
  // check refused each pose that its edges alone had fitted 3-19 degrees from the depth).
  options.pipeline.mode = FusionMode::kModel;
  const RunOutput alone = RunSequence(root + "/mbt-depth/castel", options);
  EXPECT_EQ(alone.report["absolute"]["valid_frames"].get<int>(), 30);

  const OpenedSequence cube = OpenSequence(root + "/mbt/cube");
  EXPECT_EQ(cube.kind, "visp_images");
  EXPECT_EQ(cube.default_model, root + "/mbt/cube.cao");
  const RunOutput tracked = RunSequence(root + "/mbt/cube", options);
  EXPECT_EQ(tracked.report["frames"].get<int>(), 218);
  EXPECT_EQ(tracked.report["absolute"]["valid_frames"].get<int>(), 218);
}

// The RGB-D layout on a fixture written here: a model with its camera, two frames of known depth
// in a sub-folder, a depth unit of its own and an identity extrinsic, so that the registered depth
// is the written one, exactly, in metres.
TEST(SequenceSourceTest, TheVispRgbdLayoutReadsItsDepthInItsOwnUnit) {
  TempDir dir;
  const std::string root = "/usr/share/visp-images-data/ViSP-images";
  std::filesystem::copy_file(root + "/mbt/cube.cao", dir / "box.cao");
  testing::WriteText(dir / "box.xml",
                     "<?xml version=\"1.0\"?>\n<conf>\n  <camera>\n    <px>500</px>\n    "
                     "<py>500</py>\n    <u0>31.5</u0>\n    <v0>23.5</v0>\n  </camera>\n</conf>\n");
  testing::WriteText(dir / "depth_M_color.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  testing::WriteText(dir / "depth_scale.txt", "0.001\n");
  std::filesystem::create_directories(dir / "frames");
  for (int i = 0; i < 2; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "frames/color_image_%04d.png", i);
    cv::imwrite(dir / name, cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30)));
    std::snprintf(name, sizeof(name), "frames/depth_image_%04d.bin", i);
    std::ofstream bin(dir / name, std::ios::binary);
    const uint32_t height = 48, width = 64;
    bin.write(reinterpret_cast<const char*>(&height), 4);
    bin.write(reinterpret_cast<const char*>(&width), 4);
    for (uint32_t k = 0; k < height * width; ++k) {
      const uint16_t units = k % 7 == 0 ? 0 : static_cast<uint16_t>(500 + i * 100);  // Holes.
      bin.write(reinterpret_cast<const char*>(&units), 2);
    }
  }
  const OpenedSequence opened = OpenSequence(dir.str());
  EXPECT_EQ(opened.kind, "visp_rgbd");
  EXPECT_EQ(opened.default_model, (dir / "box.cao"));
  ASSERT_EQ(opened.source->size(), 2);
  EXPECT_DOUBLE_EQ(opened.source->camera().fx, 500.0);
  for (int i = 0; i < 2; ++i) {
    const FrameResult r = opened.source->Next();
    ASSERT_EQ(r.status, FrameStatus::kFrame);
    EXPECT_EQ(r.frame.t_ns, static_cast<int64_t>(std::llround(i * 1e9 / 30.0)));
    for (int k = 0; k < 48 * 64; ++k) {
      const float z = r.frame.depth_m.at<float>(k / 64, k % 64);
      if (k % 7 == 0)
        EXPECT_EQ(z, 0.0F) << k;  // A hole stays a hole.
      else
        EXPECT_NEAR(z, 0.5 + 0.1 * i, 1e-6) << k;
    }
  }
  EXPECT_EQ(opened.source->Next().status, FrameStatus::kEnd);
  testing::WriteText(dir / "depth_distortion.txt", "0.1 0.01\n");
  MBFUSE_EXPECT_THROW_WITH(
      OpenSequence(dir.str()), std::runtime_error, "depth_distortion.txt", "five numbers");
  testing::WriteText(dir / "depth_distortion.txt", "-50 0 0 0 0\n");
  // The depth camera's rays bent inwards (30 % at its corners): its corner pixels land inside the
  // colour image, whose corners have no depth; the centre keeps its own.
  const RgbdFrame bent = OpenSequence(dir.str()).source->Next().frame;
  EXPECT_EQ(bent.depth_m.at<float>(0, 1), 0.0F);
  EXPECT_EQ(bent.depth_m.at<float>(47, 62), 0.0F);
  EXPECT_NEAR(bent.depth_m.at<float>(24, 33), 0.5F, 1e-6);
  testing::WriteText(dir / "depth_scale.txt", "-1\n");
  MBFUSE_EXPECT_THROW_WITH(OpenSequence(dir.str()), std::runtime_error, "depth_scale.txt");
}

}  // namespace
}  // namespace mbfuse
