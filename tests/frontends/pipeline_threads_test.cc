// SPDX-License-Identifier: BSD-3-Clause
// The second thread (the next frame's odometry) and the reader thread change no result: every
// pose, covariance and count is the same, bit for bit, as the one-thread pipeline's.
#include <algorithm>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mbfuse/model/polygon_model.h"
#include "mbfuse/runner/run.h"
#include "mbfuse/runner/sequence_source.h"
#include "odometry_ahead.h"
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
  for (auto& row : report["per_frame"]) {
    row.erase("search_ms");
    row.erase("ms");
  }
  report["localization"].erase("search_ms");
  report["config"].erase("threads");  // The settings the runs differ in.
  return report;
}

// Up to `count` frames the source gives, in order (the unreadable one is not among them).
std::vector<RgbdFrame> ReadFrames(FrameSource* source, size_t count) {
  std::vector<RgbdFrame> frames;
  for (FrameResult r = source->Next(); r.status != FrameStatus::kEnd && frames.size() < count;
       r = source->Next())
    if (r.status == FrameStatus::kFrame)
      frames.push_back(std::move(r.frame));
  return frames;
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

// Frames whose images do not fit the camera (a resolution change; depth not registered to the
// colour) are skipped frames with their reason, never an exception out of Process(), on one
// thread and two; they change nothing: the poses are those of the run without them.
TEST_F(PipelineThreadsTest, FramesThatDoNotFitTheCameraAreSkippedAndChangeNothing) {
  OpenedSequence opened = OpenSequence(*folder_);
  const std::vector<StampedPose> truth = opened.source->groundtruth();
  const std::vector<RgbdFrame> frames = ReadFrames(opened.source.get(), 12);
  ASSERT_EQ(frames.size(), 12u);
  RgbdFrame smaller = frames[6];  // Depth and colour agree with each other, not with the camera.
  cv::resize(frames[6].bgr, smaller.bgr, cv::Size(320, 240));
  cv::resize(frames[6].depth_m, smaller.depth_m, cv::Size(320, 240), 0, 0, cv::INTER_NEAREST);
  RgbdFrame unregistered = frames[7];  // Depth of another size than the colour.
  cv::resize(frames[7].depth_m, unregistered.depth_m, cv::Size(320, 240));
  for (RgbdFrame* bad : {&smaller, &unregistered}) bad->t_ns += 1;  // Between two good frames.
  std::vector<RgbdFrame> with_bad(frames.begin(), frames.begin() + 7);
  with_bad.push_back(smaller);
  with_bad.push_back(frames[7]);
  with_bad.push_back(unregistered);
  with_bad.insert(with_bad.end(), frames.begin() + 8, frames.end());
  for (const bool threads : {false, true}) {
    SCOPED_TRACE(threads ? "two threads" : "one thread");
    const auto run = [&](const std::vector<RgbdFrame>& input, int* skipped) {
      PipelineOptions options;
      options.concurrent = threads;
      Pipeline pipeline(opened.default_model, opened.source->camera(), options);
      pipeline.SetInitialization(InitMode::kPose, {}, {}, truth.front().T_M_C);
      for (size_t k = 0; k < input.size(); ++k) {
        const PipelineFrame f =
            pipeline.Process(input[k], k + 1 < input.size() ? &input[k + 1] : nullptr);
        if (!f.skipped.empty()) {
          ++*skipped;
          EXPECT_FALSE(f.estimate);
          EXPECT_NE(f.skipped.find("320 x 240"), std::string::npos) << f.skipped;
        }
      }
      std::vector<StampedPose> poses;
      for (const PoseEstimate& e : pipeline.Trajectory())
        poses.push_back({e.t_ns, e.T_M_C, e.covariance});
      return poses;
    };
    int skipped = 0, none = 0;
    const std::vector<StampedPose> with = run(with_bad, &skipped);
    const std::vector<StampedPose> without = run(frames, &none);
    EXPECT_EQ(skipped, 2);
    EXPECT_EQ(none, 0);
    ASSERT_EQ(without.size(), frames.size());
    ExpectSamePoses(with, without);
  }
}

// A live sensor's frames come one at a time: the next one is rarely there when a frame is
// processed, and then the idle second thread matches the closing frame's loop closures and fuses
// them after its pose (RgbdOdometry::TakeLoopClosures). Every pose is the one-thread pipeline's,
// bit for bit, whether the next frame is given (every third frame here) or not.
// What a run of frames that come one at a time gives (a live sensor; with `threads`, every third
// frame brings the next, as a queue behind the sensor may).
struct LiveRun {
  std::vector<StampedPose> poses;
  int closures = 0;
  std::vector<std::string> localization;  // Each frame's.
  int searched = 0;
};

LiveRun RunLive(const OpenedSequence& opened,
                const std::vector<RgbdFrame>& frames,
                bool threads,
                InitMode init) {
  PipelineOptions options;
  options.concurrent = threads;
  Pipeline pipeline(opened.default_model, opened.source->camera(), options);
  const std::filesystem::path model = std::filesystem::path(opened.default_model).parent_path();
  if (init == InitMode::kAuto)
    pipeline.SetInitialization(InitMode::kAuto);
  else
    pipeline.SetInitialization(InitMode::kPoints,
                               ReadVispInitFile((model / "door.init").string()),
                               ReadImagePoints((model / "door.2d.txt").string()));
  LiveRun run;
  for (size_t k = 0; k < frames.size(); ++k) {
    const bool next = threads && k % 3 == 2 && k + 1 < frames.size();
    const PipelineFrame out = pipeline.Process(frames[k], next ? &frames[k + 1] : nullptr);
    run.closures += out.loop_closures_accepted;
    run.localization.push_back(ToString(out.localization));
    run.searched += out.searched;
  }
  for (const PoseEstimate& e : pipeline.Trajectory())
    run.poses.push_back({e.t_ns, e.T_M_C, e.covariance});
  return run;
}

TEST_F(PipelineThreadsTest, FramesThatComeOneAtATimeGiveTheOneThreadResults) {
  OpenedSequence opened = OpenSequence(*folder_);
  const std::vector<RgbdFrame> frames = ReadFrames(opened.source.get(), SIZE_MAX);
  const LiveRun one = RunLive(opened, frames, false, InitMode::kPoints);
  const LiveRun two = RunLive(opened, frames, true, InitMode::kPoints);
  EXPECT_GT(one.closures, 3);  // Closures were matched and fused.
  EXPECT_EQ(one.closures, two.closures);
  ASSERT_EQ(one.poses.size(), frames.size());
  ExpectSamePoses(one.poses, two.poses);
}

// The search's step on each frame runs on a thread of its own beside the next frame and joins
// after it (on one thread: at the end of the frame): the same search, first pose and poses.
TEST_F(PipelineThreadsTest, FramesThatComeOneAtATimeWhileSearchingGiveTheOneThreadResults) {
  OpenedSequence opened = OpenSequence(*folder_);
  const std::vector<RgbdFrame> frames = ReadFrames(opened.source.get(), SIZE_MAX);
  const LiveRun one = RunLive(opened, frames, false, InitMode::kAuto);
  const LiveRun two = RunLive(opened, frames, true, InitMode::kAuto);
  EXPECT_GT(one.searched, 3);
  ASSERT_FALSE(one.poses.empty());
  EXPECT_EQ(one.localization, two.localization);
  EXPECT_EQ(one.searched, two.searched);
  ExpectSamePoses(one.poses, two.poses);
  // The first frame has no step before it; the first pose comes two frames after the winner's.
  EXPECT_EQ(one.localization.front(), "searching");
  EXPECT_EQ(std::count(one.localization.begin(), one.localization.end(), "relocalised"), 1);
  EXPECT_EQ(one.localization.back(), "tracking");
}

// A pipeline dropped right after a live frame, while the second thread may still be fusing that
// frame's loop closures, waits for it: no use of what is gone (ASan would say), no hang.
TEST_F(PipelineThreadsTest, APipelineDroppedWhileFusingBetweenFramesWaitsForIt) {
  OpenedSequence opened = OpenSequence(*folder_);
  const std::vector<StampedPose> truth = opened.source->groundtruth();
  const std::vector<RgbdFrame> frames = ReadFrames(opened.source.get(), 12);
  ASSERT_EQ(frames.size(), 12u);
  for (size_t last = 5; last < frames.size(); last += 3) {  // Closing frames and others.
    PipelineOptions options;
    auto pipeline =
        std::make_unique<Pipeline>(opened.default_model, opened.source->camera(), options);
    pipeline->SetInitialization(InitMode::kPose, {}, {}, truth.front().T_M_C);
    for (size_t k = 0; k <= last; ++k) EXPECT_TRUE(pipeline->Process(frames[k]).estimate) << k;
    pipeline.reset();
  }
}

// The same while searching: a pipeline dropped while its search's step runs on its own thread
// (beside what would have been the next frame) waits for it.
TEST_F(PipelineThreadsTest, APipelineDroppedWhileSearchingWaitsForTheSearch) {
  OpenedSequence opened = OpenSequence(*folder_);
  const std::vector<RgbdFrame> frames = ReadFrames(opened.source.get(), 6);
  ASSERT_EQ(frames.size(), 6u);
  for (size_t last = 0; last < frames.size(); last += 2) {
    PipelineOptions options;
    auto pipeline =
        std::make_unique<Pipeline>(opened.default_model, opened.source->camera(), options);
    pipeline->SetInitialization(InitMode::kAuto);
    for (size_t k = 0; k <= last; ++k)
      EXPECT_NE(pipeline->Process(frames[k]).localization, LocalizationStatus::kTracking) << k;
    pipeline.reset();
  }
}

// An odometry that throws on one frame, as OpenCV may on input nobody foresaw.
class ThrowingOdometry : public RgbdOdometry {
 public:
  OdometryResult Process(const RgbdFrame& frame) override {
    if (frame.index == 2)
      throw std::runtime_error("odometry broke");
    OdometryResult result;
    result.failure = "no odometry here";
    return result;
  }
};

// What the odometry threw on the second thread comes out where it would have on one thread, and
// leaves nothing running: the next frame's odometry is not refused as "another frame".
TEST(OdometryAheadTest, AThrowOnTheSecondThreadLeavesNothingRunning) {
  OdometryAhead odometry(std::make_unique<ThrowingOdometry>());
  RgbdFrame frame;
  frame.index = 2;
  odometry.Start(frame);
  double ms = 0.0;
  bool ahead = false;
  EXPECT_THROW(odometry.Take(frame, &ms, &ahead), std::runtime_error);
  EXPECT_EQ(odometry.running(), nullptr);
  frame.index = 3;
  odometry.Start(frame);
  EXPECT_EQ(odometry.Take(frame, &ms, &ahead).failure, "no odometry here");
  EXPECT_TRUE(ahead);
  EXPECT_EQ(odometry.Take(frame, &ms, &ahead).failure, "no odometry here");  // On this thread.
  EXPECT_FALSE(ahead);
}

}  // namespace
}  // namespace mbfuse
