// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_run stopped in the middle: killed (SIGKILL, as a crash or the OOM killer would), it leaves
// online.txt and trajectory.txt holding every frame it finished and no report.json; interrupted
// (SIGINT, Ctrl-C), it stops at the next frame, writes every output for the frames done, and
// exits 130. The kill waits for the files to hold a number of frames, never for a time.
#include <csignal>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mbfuse/common/child_process.h"
#include "mbfuse/common/tum_trajectory.h"
#include "testing/temp_dir.h"

namespace mbfuse::testing {
namespace {

using namespace std::chrono_literals;

// Rendered by the ctest fixture tools.stop.generate (door_sweep, 60 frames).
constexpr const char* kSequence = MBFUSE_STOP_SEQUENCE;
constexpr int kFrames = 60;

// Poses in a TUM file as it stands (complete lines only: a run may be writing the next one).
int PoseLines(const std::string& path) {
  std::ifstream in(path);
  int poses = 0;
  for (std::string line; std::getline(in, line);) poses += !line.empty() && line[0] != '#';
  return poses;
}

// mbfuse_run on the sequence into `out`, once online.txt holds `poses` poses. Fails the test
// (and returns null) if the run ended first.
std::unique_ptr<ChildProcess> RunUntil(const std::string& out, int poses) {
  auto run = std::make_unique<ChildProcess>(
      std::vector<std::string>{
          MBFUSE_RUN, "--sequence", kSequence, "--mode", "smoothing", "--out", out, "--quiet"},
      out + ".log");
  const bool reached =
      WaitFor([&] { return PoseLines(out + "/online.txt") >= poses || !run->Running(); }, 300s);
  EXPECT_TRUE(reached) << "online.txt never held " << poses << " poses: " << out << ".log";
  if (!run->Running()) {
    ADD_FAILURE() << "mbfuse_run ended before online.txt held " << poses << " poses (exit "
                  << run->Wait(0s) << "): " << out << ".log";
    return nullptr;
  }
  return run;
}

TEST(RunStopTest, KilledRunLeavesEveryFrameItFinishedAndNoReport) {
  TempDir dir;
  for (const int poses : {3, 17, 31}) {
    const std::string out = dir / ("killed_at_" + std::to_string(poses));
    // An earlier run's report in the folder must not pass for this run's.
    WriteText(out + "/report.json", "{\"frames\": 1}\n");
    const std::unique_ptr<ChildProcess> run = RunUntil(out, poses);
    ASSERT_NE(run, nullptr);
    run->Signal(SIGKILL);
    ASSERT_EQ(run->Wait(60s), 128 + SIGKILL);
    // Both parse (a torn last line would throw) and hold the frames finished before the kill; the
    // frame being written when it came may be in online.txt and not yet in trajectory.txt.
    const std::vector<StampedPose> online = ReadTumTrajectory(out + "/online.txt");
    const std::vector<StampedPose> trajectory = ReadTumTrajectory(out + "/trajectory.txt");
    EXPECT_GE(static_cast<int>(online.size()), poses);
    EXPECT_LT(static_cast<int>(online.size()), kFrames);
    EXPECT_GE(trajectory.size() + 1, online.size());
    EXPECT_LE(trajectory.size(), online.size());
    EXPECT_FALSE(std::filesystem::exists(out + "/report.json"))
        << "a killed run has no report.json";
  }
}

TEST(RunStopTest, InterruptedRunWritesEveryOutputForTheFramesDoneAndExits130) {
  TempDir dir;
  const std::string out = dir / "interrupted";
  const std::unique_ptr<ChildProcess> run = RunUntil(out, 10);
  ASSERT_NE(run, nullptr);
  run->Signal(SIGINT);
  ASSERT_EQ(run->Wait(120s), 130) << out << ".log";
  std::ifstream in(out + "/report.json");
  ASSERT_TRUE(in) << "no report.json after Ctrl-C";
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_TRUE(report.value("interrupted", false));
  const int frames = report.at("frames").get<int>();
  EXPECT_GE(frames, 10);
  EXPECT_LT(frames, kFrames);
  const std::vector<StampedPose> online = ReadTumTrajectory(out + "/online.txt");
  const std::vector<StampedPose> trajectory = ReadTumTrajectory(out + "/trajectory.txt");
  EXPECT_EQ(static_cast<int>(online.size()), frames);  // Every frame of door_sweep has a pose.
  EXPECT_EQ(trajectory.size(), online.size());
  EXPECT_TRUE(report.at("metrics").contains("ate_rmse_m"));
  EXPECT_TRUE(std::filesystem::exists(out + "/viewer/index.html"));
}

// A run refused before its first frame (here: no such model) leaves an earlier run's files as they
// were: it is the first frame that replaces them.
TEST(RunStopTest, RunRefusedAtTheStartLeavesTheEarlierRunsFiles) {
  TempDir dir;
  const std::string out = dir / "earlier";
  WriteText(out + "/report.json", "{\"frames\": 60}\n");
  WriteText(out + "/online.txt", "# timestamp tx ty tz qx qy qz qw\n1.0 0 0 0 0 0 0 1\n");
  ChildProcess run({MBFUSE_RUN,
                    "--sequence",
                    kSequence,
                    "--model",
                    dir / "no_such.cao",
                    "--out",
                    out,
                    "--quiet"},
                   out + ".log");
  ASSERT_EQ(run.Wait(120s), 1) << out << ".log";
  std::ifstream report(out + "/report.json");
  EXPECT_EQ(nlohmann::json::parse(report).at("frames").get<int>(), 60);
  EXPECT_EQ(ReadTumTrajectory(out + "/online.txt").size(), 1u);
}

}  // namespace
}  // namespace mbfuse::testing
