// SPDX-License-Identifier: BSD-3-Clause
// The second thread (the next frame's odometry) and the reader thread change no result: every
// pose, covariance and count is the same, bit for bit, as the one-thread pipeline's.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "mbfuse/runner/run.h"
#include "mbfuse/runner/sequence_source.h"
#include "testing/generated_sequence.h"

namespace mbfuse {
namespace {

void ExpectSamePoses(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(a[i].t_ns, b[i].t_ns);
    // Exact: == on every double, not a tolerance.
    EXPECT_TRUE(a[i].T_M_C.translation() == b[i].T_M_C.translation());
    EXPECT_TRUE(a[i].T_M_C.rotation().coeffs() == b[i].T_M_C.rotation().coeffs());
    EXPECT_TRUE(a[i].covariance == b[i].covariance);
  }
}

RunOutput RunWithThreads(const std::string& folder, RunOptions options, bool threads) {
  options.read_ahead_frames = threads ? 2 : 0;
  options.pipeline.concurrent = threads;
  return RunSequence(folder, options);
}

// Everything but the timings.
nlohmann::json WithoutTimes(nlohmann::json report) {
  for (const char* key : {"timing_ms", "peak_rss_mb", "frame_ms_median_by_quarter", "threads"})
    report.erase(key);
  for (auto& row : report["per_frame"]) row.erase("search_ms");
  report["localization"].erase("search_ms");
  report["config"].erase("threads");  // The settings the runs differ in.
  return report;
}

class PipelineThreadsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ =
        new std::string(testing::GenerateSuiteSequence("hallway", 40, "pipeline_threads_test"));
    // One unreadable colour image in the middle: the reader and the look-ahead skip it in order.
    std::vector<std::filesystem::path> rgb;
    for (const auto& e : std::filesystem::directory_iterator(*folder_ + "/rgb"))
      rgb.push_back(e.path());
    std::sort(rgb.begin(), rgb.end());
    std::filesystem::remove(rgb[17]);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*folder_);
    delete folder_;
  }
  static std::string* folder_;
};
std::string* PipelineThreadsTest::folder_ = nullptr;

TEST_F(PipelineThreadsTest, ThreadsChangeNoResultInAnyMode) {
  for (const FusionMode mode : {FusionMode::kSmoothing, FusionMode::kEkf, FusionMode::kModel}) {
    SCOPED_TRACE(ToString(mode));
    RunOptions options;
    options.pipeline.mode = mode;
    const RunOutput one = RunWithThreads(*folder_, options, false);
    const RunOutput two = RunWithThreads(*folder_, options, true);
    ExpectSamePoses(one.trajectory, two.trajectory);
    ExpectSamePoses(one.online, two.online);
    EXPECT_EQ(WithoutTimes(one.report), WithoutTimes(two.report));
    EXPECT_EQ(two.report["skipped_frames"].get<int>(), 1);
    ASSERT_FALSE(two.trajectory.empty());
    // The second thread did run: every frame but the first and the one after the gap had its
    // odometry done ahead (the model mode has none).
    const int ahead = two.report["threads"]["odometry_ahead_frames"].get<int>();
    EXPECT_EQ(ahead, mode == FusionMode::kModel ? 0 : 37);
    EXPECT_EQ(one.report["threads"]["odometry_ahead_frames"].get<int>(), 0);
  }
}

TEST_F(PipelineThreadsTest, ThreadsChangeNoResultWhileSearchingForThePose) {
  RunOptions options;
  options.init = InitMode::kAuto;
  options.max_frames = 30;  // The look-ahead reads no frame past the limit.
  const RunOutput one = RunWithThreads(*folder_, options, false);
  const RunOutput two = RunWithThreads(*folder_, options, true);
  ASSERT_FALSE(one.trajectory.empty());
  ExpectSamePoses(one.trajectory, two.trajectory);
  ExpectSamePoses(one.online, two.online);
  EXPECT_EQ(WithoutTimes(one.report), WithoutTimes(two.report));
  EXPECT_EQ(two.report["frames"].get<int>(), 30);
}

TEST_F(PipelineThreadsTest, ANegativeReadAheadIsRefusedBeforeTheRun) {
  RunOptions options;
  options.read_ahead_frames = -1;
  EXPECT_THROW(RunSequence(*folder_, options), std::invalid_argument);
}

TEST_F(PipelineThreadsTest, AFrameOtherThanTheAnnouncedOneIsRefused) {
  OpenedSequence opened = OpenSequence(*folder_);
  const std::vector<StampedPose> truth = opened.source->groundtruth();
  Pipeline pipeline(opened.default_model, opened.source->camera(), PipelineOptions());
  pipeline.SetInitialization(InitMode::kPose, {}, {}, truth.front().T_M_C);
  std::vector<RgbdFrame> frames;
  while (frames.size() < 3) frames.push_back(opened.source->Next().frame);
  EXPECT_TRUE(pipeline.Process(frames[0], &frames[1]).estimate);
  EXPECT_THROW(pipeline.Process(frames[2]), std::logic_error);
}

}  // namespace
}  // namespace mbfuse
