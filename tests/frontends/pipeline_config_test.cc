// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "mbfuse/runner/config.h"
#include "mbfuse/runner/option_table.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

TEST(PipelineConfigTest, TheDocumentedFileHoldsTheDefaults) {
  RunOptions options;
  options.pipeline.mode = FusionMode::kReset;  // Changed, so the file must set it back.
  options.pipeline.smoother.window_size = 3;
  options.pipeline.concurrent = false;
  options.read_ahead_frames = 7;
  ReadPipelineConfig(MBFUSE_SOURCE_DIR "/config/pipeline.yaml", &options);
  const PipelineOptions defaults;
  EXPECT_EQ(options.pipeline.concurrent, defaults.concurrent);
  EXPECT_EQ(options.read_ahead_frames, RunOptions().read_ahead_frames);
  EXPECT_EQ(options.pipeline.mode, defaults.mode);
  EXPECT_EQ(options.pipeline.smoother.window_size, defaults.smoother.window_size);
  EXPECT_EQ(options.pipeline.tracker_every_n_frames, defaults.tracker_every_n_frames);
  EXPECT_EQ(options.pipeline.odometry.features, defaults.odometry.features);
  EXPECT_EQ(options.pipeline.odometry.max_features, defaults.odometry.max_features);
  EXPECT_EQ(options.pipeline.tracker.max_jump_m, defaults.tracker.max_jump_m);
  EXPECT_EQ(options.pipeline.tracker.information_inflation, defaults.tracker.information_inflation);
  EXPECT_EQ(options.pipeline.tracker.me_threshold, defaults.tracker.me_threshold);
  EXPECT_EQ(options.pipeline.tracker.use_depth, defaults.tracker.use_depth);
  EXPECT_EQ(options.pipeline.fuser.gate_quantile, defaults.fuser.gate_quantile);
  EXPECT_EQ(options.pipeline.motion_prior.sigma_m_per_s, defaults.motion_prior.sigma_m_per_s);
  EXPECT_EQ(options.pipeline.motion_prior.sigma_rad_per_s, defaults.motion_prior.sigma_rad_per_s);
  EXPECT_EQ(options.pipeline.motion_prior.baseline_s, defaults.motion_prior.baseline_s);
  EXPECT_EQ(options.pipeline.depth_alignment.enabled, defaults.depth_alignment.enabled);
  EXPECT_EQ(options.pipeline.depth_alignment_with_tracker, defaults.depth_alignment_with_tracker);
  EXPECT_EQ(options.pipeline.depth_alignment.information_scale,
            defaults.depth_alignment.information_scale);
  EXPECT_EQ(options.pipeline.depth_alignment.max_sigma, defaults.depth_alignment.max_sigma);
  EXPECT_EQ(options.pipeline.depth_alignment.sigma_position_floor_m,
            defaults.depth_alignment.sigma_position_floor_m);
  EXPECT_EQ(options.pipeline.depth_alignment.sigma_rotation_floor_rad,
            defaults.depth_alignment.sigma_rotation_floor_rad);
  EXPECT_EQ(options.pipeline.relocalization.enabled, defaults.relocalization.enabled);
  EXPECT_EQ(options.pipeline.relocalization.after_lost_s, defaults.relocalization.after_lost_s);
  EXPECT_EQ(options.pipeline.relocalization.max_position_sigma_m,
            defaults.relocalization.max_position_sigma_m);
  EXPECT_EQ(options.pipeline.relocalization.region_sigmas, defaults.relocalization.region_sigmas);
  EXPECT_EQ(options.pipeline.relocalization.kidnap_quantile,
            defaults.relocalization.kidnap_quantile);
  EXPECT_EQ(options.init, InitMode::kPoints);
  EXPECT_EQ(ParseInitMode("auto"), InitMode::kAuto);
  EXPECT_THROW(ParseInitMode("clicks"), std::invalid_argument);
  EXPECT_EQ(options.pipeline.tracker.depth_check.enabled, defaults.tracker.depth_check.enabled);
  EXPECT_EQ(options.pipeline.tracker.depth_check.min_agreement,
            defaults.tracker.depth_check.min_agreement);
  EXPECT_EQ(options.init, InitMode::kPoints);
}

TEST(PipelineConfigTest, UnknownKeysAndWrongTypesNameTheFileAndKey) {
  testing::TempDir dir;
  RunOptions options;
  testing::WriteText(dir / "a.yaml",
                     "mode: \"ekf\"\nsmoother:\n  window_size: 30\n"
                     "threads:\n  concurrent: 0\n  read_ahead_frames: 0\n");
  ReadPipelineConfig(dir / "a.yaml", &options);
  EXPECT_EQ(options.pipeline.mode, FusionMode::kEkf);
  EXPECT_EQ(options.pipeline.smoother.window_size, 30);
  EXPECT_FALSE(options.pipeline.concurrent);
  EXPECT_EQ(options.read_ahead_frames, 0);
  testing::WriteText(dir / "b.yaml", "tracker:\n  max_jump: 0.1\n");
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "b.yaml", &options),
                           std::runtime_error,
                           "b.yaml",
                           "tracker.max_jump");
  testing::WriteText(dir / "c.yaml", "smoother:\n  window_size: \"big\"\n");
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "c.yaml", &options),
                           std::runtime_error,
                           "c.yaml",
                           "smoother.window_size",
                           "integer");
  // Found by fuzzing: a document that is a list, or a section that is a number, threw OpenCV's
  // own exception (cv::Exception, not a runtime_error naming the file).
  testing::WriteText(dir / "list.yaml", "- 1\n- 2\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadPipelineConfig(dir / "list.yaml", &options), std::runtime_error, "list.yaml", "key");
  testing::WriteText(dir / "section.yaml", "fuser: 3\n");
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "section.yaml", &options),
                           std::runtime_error,
                           "section.yaml",
                           "'fuser'");
  testing::WriteText(dir / "m.yaml", "mode: \"kalman\"\n");
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "m.yaml", &options),
                           std::runtime_error,
                           "m.yaml",
                           "mode",
                           "smoothing");
  testing::WriteText(dir / "d.yaml", "init: \"clicks\"\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadPipelineConfig(dir / "d.yaml", &options), std::runtime_error, "d.yaml", "clicks");
  MBFUSE_EXPECT_THROW_WITH(
      ReadPipelineConfig(dir / "none.yaml", &options), std::runtime_error, "none.yaml");
}

// Found by fuzzing: an empty file threw OpenCV's assertion; every key is optional, so it sets
// nothing.
TEST(PipelineConfigTest, AnEmptyFileChangesNothing) {
  testing::TempDir dir;
  testing::WriteText(dir / "empty.yaml", "");
  RunOptions options;
  options.pipeline.mode = FusionMode::kEkf;
  ReadPipelineConfig(dir / "empty.yaml", &options);
  EXPECT_EQ(options.pipeline.mode, FusionMode::kEkf);
  EXPECT_EQ(options.pipeline.smoother.window_size, RunOptions().pipeline.smoother.window_size);
}

// Found by fuzzing: OpenCV's parser never returned on "---t:0\nx: -\n." (no final newline). A
// reader takes the simple YAML these files are written in; the rest is refused by line, and a
// missing final newline is added.
// Inputs on which OpenCV 4.6's YAML parser looped forever (found by fuzzing): refused at once, with
// the file and the line where the YAML breaks or the key that is wrong.
TEST(PipelineConfigTest, InputThatHangsOpenCvIsRefusedOrRepaired) {
  testing::TempDir dir;
  RunOptions options;
  testing::WriteText(dir / "hang.yaml", "---t:0\nx: -\n.");
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "hang.yaml", &options),
                           std::runtime_error,
                           "hang.yaml:2",
                           "not valid YAML");
  testing::WriteText(
      dir / "loop.yaml",
      "      A:\n             -      9   \n   A:\n                  -      9 #\n#Z\n#\n ");
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "loop.yaml", &options),
                           std::runtime_error,
                           "loop.yaml",
                           "unknown key 'A'");
  testing::WriteText(dir / "marker.yaml", "---\nmode: \"ekf\"");  // No final newline.
  ReadPipelineConfig(dir / "marker.yaml", &options);
  EXPECT_EQ(options.pipeline.mode, FusionMode::kEkf);
}

TEST(PipelineConfigTest, TheCommandLineWinsWhereItWasGiven) {
  testing::TempDir dir;
  testing::WriteText(dir / "e.yaml", "mode: \"ekf\"\ntracker_every_n_frames: 5\n");
  RunOptions options;
  ApplyConfig(dir / "e.yaml", {"mode=reset"}, &options);  // As given on the command line.
  EXPECT_EQ(options.pipeline.mode, FusionMode::kReset);
  EXPECT_EQ(options.pipeline.tracker_every_n_frames, 5);
  ApplyConfig(dir / "e.yaml", {}, &options);
  EXPECT_EQ(options.pipeline.mode, FusionMode::kEkf);
  ApplyConfig("", {}, &options);  // No file: nothing changes.
  EXPECT_EQ(options.pipeline.mode, FusionMode::kEkf);
  MBFUSE_EXPECT_THROW_WITH(
      ApplyConfig("", {"tracker.me_range_px"}, &options), std::invalid_argument, "key=value");
}

// Keys of earlier files that moved to the struct's section say where to.
TEST(PipelineConfigTest, AMovedKeySaysWhereItWent) {
  testing::TempDir dir;
  testing::WriteText(dir / "old.yaml", "motion_prior_sigma_m_per_s: 0.2\n");
  RunOptions options;
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "old.yaml", &options),
                           std::runtime_error,
                           "old.yaml",
                           "motion_prior_sigma_m_per_s",
                           "motion_prior.sigma_m_per_s");
  testing::WriteText(dir / "flag.yaml", "tracker:\n  depth_check: 1\n");
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "flag.yaml", &options),
                           std::runtime_error,
                           "flag.yaml",
                           "tracker.depth_check.enabled");
}

TEST(PipelineConfigTest, AValueOutOfItsRangeNamesTheKeyTheFileAndTheRange) {
  testing::TempDir dir;
  testing::WriteText(dir / "r.yaml", "fuser:\n  gate_quantile: 1.5\n");
  RunOptions options;
  MBFUSE_EXPECT_THROW_WITH(ReadPipelineConfig(dir / "r.yaml", &options),
                           std::runtime_error,
                           "r.yaml",
                           "fuser.gate_quantile",
                           "[0, 1]");
  EXPECT_EQ(options.pipeline.fuser.gate_quantile, RunOptions().pipeline.fuser.gate_quantile);
}

}  // namespace
}  // namespace mbfuse
