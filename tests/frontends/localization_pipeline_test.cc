// SPDX-License-Identifier: BSD-3-Clause
// --init auto and relocalisation through the whole pipeline, on generated sequences (slow: each
// suite renders its own).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "mbfuse/evaluation/association.h"
#include "mbfuse/runner/run.h"
#include "mbfuse/sim/sequence_generator.h"

namespace mbfuse {
namespace {

std::string Generate(const GeneratorOptions& options, const std::string& name) {
  const std::string folder =
      (std::filesystem::temp_directory_path() /
       ("mbfuse_localization_test_" + name + "_" + std::to_string(::getpid())))
          .string();
  GenerateSequence(options, folder);
  return folder;
}

// The online estimate's error at t_ns (infinite when there is none).
PoseError ErrorAt(const RunOutput& run, int64_t t_ns) {
  for (const StampedPose& p : run.online) {
    if (p.t_ns == t_ns) {
      if (const std::optional<PoseError> e = ErrorAgainstTruth(p, run.truth, 10'000'000))
        return *e;
    }
  }
  return {INFINITY, INFINITY, Vector6d::Zero()};
}

// The stamp of the first online estimate at or after t_ns; -1 if none.
int64_t FirstOnlineFrom(const RunOutput& run, int64_t t_ns) {
  for (const StampedPose& p : run.online) {
    if (p.t_ns >= t_ns)
      return p.t_ns;
  }
  return -1;
}

TEST(AutoInitTest, FindsTheFirstPoseWithoutClicksAndTracksAsWellAsFromThem) {
  GeneratorOptions gen;
  gen.scenario = "hallway";
  gen.frames = 90;
  const std::string folder = Generate(gen, "hallway");
  RunOptions options;
  const RunOutput points = RunSequence(folder, options);
  options.init = InitMode::kAuto;
  const RunOutput automatic = RunSequence(folder, options);
  std::filesystem::remove_all(folder);

  const nlohmann::json& loc = automatic.report["localization"];
  ASSERT_TRUE(loc.contains("time_to_first_pose_s")) << automatic.report.dump();
  EXPECT_LE(loc["time_to_first_pose_s"].get<double>(), 2.0);
  EXPECT_LE(loc["first_pose_error_m"].get<double>(), 0.05);
  EXPECT_LE(loc["first_pose_error_deg"].get<double>(), 2.0);
  EXPECT_GE(loc["max_hypotheses"].get<int>(), 2);  // The building repeats: it had to choose.
  // Before the first pose the frames say what the search is doing: its step on the frame two
  // before (it runs beside the next frame, and joins after it), so the first two have none yet.
  // Then they track.
  const nlohmann::json& rows = automatic.report["per_frame"];
  for (int i : {0, 1}) {
    EXPECT_EQ(rows[i]["localization"].get<std::string>(), "searching");
    EXPECT_FALSE(rows[i].contains("hypotheses"));
  }
  EXPECT_NE(rows[2]["localization"].get<std::string>(), "tracking");
  EXPECT_TRUE(rows[2].contains("hypotheses"));
  EXPECT_EQ(rows.back()["localization"].get<std::string>(), "tracking");
  EXPECT_EQ(loc["states"]["relocalised"].get<int>(), 1);
  EXPECT_EQ(loc["kidnaps"].get<int>(), 0);
  // The ATE within 10 % of the clicked start (plus 2 mm: both are a few millimetres here).
  const double ate_auto = automatic.report["metrics"]["ate_rmse_m"].get<double>();
  const double ate_points = points.report["metrics"]["ate_rmse_m"].get<double>();
  EXPECT_LE(ate_auto, 1.1 * ate_points + 0.002);
  // Without --init auto nothing searches: every frame tracks, as before.
  EXPECT_EQ(points.report["localization"]["states"].size(), 1u);
  EXPECT_EQ(points.report["localization"]["states"]["tracking"].get<int>(), 90);
  EXPECT_FALSE(points.report["per_frame"].front().contains("hypotheses"));
}

// The run's first recovery: a kidnap found after the cut and within 3 s of it. Its stamp.
int64_t KidnapFoundAfter(const RunOutput& run, int64_t cut_ns) {
  const nlohmann::json& loc = run.report["localization"];
  EXPECT_GE(loc["recoveries"].size(), 1u) << loc.dump();
  if (loc["recoveries"].empty())
    return -1;
  const nlohmann::json& recovery = loc["recoveries"][0];
  const auto t_ns = static_cast<int64_t>(std::llround(recovery["t"].get<double>() * 1e9));
  EXPECT_GT(t_ns, cut_ns);
  EXPECT_LE((t_ns - cut_ns) * 1e-9, 3.0);
  EXPECT_TRUE(recovery["kidnap"].get<bool>()) << loc.dump();
  return t_ns;
}

TEST(AutoInitTest, AKidnappedCameraIsFoundAgainAndTheEstimateBeforeTheCutIsNotBent) {
  // loop, cut at 1.5 s from the south corridor to the north one (22 s into the scenario).
  GeneratorOptions gen;
  gen.scenario = "loop";
  gen.cut_at_s = 1.5;
  gen.resume_at_s = 22.0;
  gen.frames = 165;
  const std::string folder = Generate(gen, "kidnap");
  RunOptions options;
  options.init = InitMode::kAuto;
  const RunOutput with = RunSequence(folder, options);
  options.max_frames = 45;  // The frames before the cut (1.5 s at 30 Hz).
  const RunOutput before = RunSequence(folder, options);
  std::filesystem::remove_all(folder);

  const int64_t cut_ns = 1'500'000'000;
  const int64_t t_ns = KidnapFoundAfter(with, cut_ns);
  ASSERT_GE(t_ns, 0);
  const PoseError error = ErrorAt(with, t_ns);
  EXPECT_LE(error.position_m, 0.05);
  EXPECT_LE(error.rotation_deg, 2.0);
  // The window restarted rather than bent: every estimate before the cut is (nearly) what the run
  // stopped at the cut has. What moves it at all is the second before the recovery, when odometry
  // and the depth still held the old place.
  const TrajectoryChange bend = ChangeBetween(with.trajectory, before.trajectory, cut_ns);
  EXPECT_EQ(bend.compared, static_cast<int>(before.trajectory.size()));
  EXPECT_GT(bend.compared, 20);
  EXPECT_LT(bend.max_position_m, 0.002);
  std::printf("largest change of an estimate before the cut: %.2e m\n", bend.max_position_m);
}

// A jump along a corridor: 3 m ahead in the south corridor of the loop, the same view a little
// further on. The winner's covariance for the fuser is 1 m along the axis (the depth does not see
// it), so against that one the jump looked consistent, was fused as a correction, and the
// estimate ended 17 m off. Against where the search placed the winner, it is a kidnap.
TEST(RelocalizationTest, AJumpAlongACorridorIsAKidnapAndIsRecovered) {
  GeneratorOptions gen;
  gen.scenario = "loop";
  gen.cut_at_s = 3.0;
  gen.resume_at_s = 5.07;  // 3.0 m further along the corridor.
  gen.frames = 210;
  const std::string folder = Generate(gen, "along");
  RunOptions options;
  options.init = InitMode::kGroundTruth;
  options.pipeline.relocalization.enabled = true;
  const RunOutput run = RunSequence(folder, options);
  std::filesystem::remove_all(folder);

  const int64_t cut_ns = 3'000'000'000;
  const int64_t t_ns = KidnapFoundAfter(run, cut_ns);
  ASSERT_GE(t_ns, 0);
  // Recovered, and held: a second after the recovery the estimate is where the camera is.
  const int64_t checked_ns = FirstOnlineFrom(run, t_ns + 1'000'000'000);
  ASSERT_GE(checked_ns, 0);
  const PoseError error = ErrorAt(run, checked_ns);
  EXPECT_LE(error.position_m, 0.05);
  EXPECT_LE(error.rotation_deg, 2.0);
  std::printf("kidnap along the corridor found %.2f s after the cut; 1 s later %.1f mm off\n",
              (t_ns - cut_ns) * 1e-9,
              1e3 * error.position_m);
}

// A kidnap into another room of the IFC house, 2.6 m across a wall. The depth, aligned from the
// old pose, fits the model too little (15-29 % of it, where right fixes fit 47 % or more), so the
// search starts after 5 such frames instead of after the tracker has been lost for a second.
TEST(RelocalizationTest, DepthThatDoesNotFitTheModelStartsTheSearchBeforeTheLossTimeout) {
  GeneratorOptions gen;
  gen.building_file = std::string(MBFUSE_SOURCE_DIR) + "/tests/data/buildings/AC20-FZK-Haus.ifc";
  gen.walk.duration_s = 10.0;
  gen.cut_at_s = 2.0;
  gen.resume_at_s = 6.5;
  const std::string folder = Generate(gen, "rooms");
  RunOptions options;
  options.init = InitMode::kGroundTruth;
  options.pipeline.relocalization.enabled = true;
  const RunOutput run = RunSequence(folder, options);
  options.pipeline.relocalization.after_misfit_frames = 0;
  const RunOutput timeout_only = RunSequence(folder, options);
  std::filesystem::remove_all(folder);

  const int64_t cut_ns = 2'000'000'000;
  const int64_t t_ns = KidnapFoundAfter(run, cut_ns);
  ASSERT_GE(t_ns, 0);
  EXPECT_LT((t_ns - cut_ns) * 1e-9, 1.0);
  // A third of a second later the estimate is where the camera is.
  const PoseError error = ErrorAt(run, FirstOnlineFrom(run, t_ns + 300'000'000));
  EXPECT_LE(error.position_m, 0.05);
  EXPECT_LE(error.rotation_deg, 2.0);
  // Waiting for the loss alone: a second of it, then the search.
  const int64_t late_ns = KidnapFoundAfter(timeout_only, cut_ns);
  ASSERT_GE(late_ns, 0);
  EXPECT_GE((late_ns - cut_ns) * 1e-9, 1.0);
  std::printf("kidnap into another room found %.2f s after the cut (%.2f s on the timeout alone)\n",
              (t_ns - cut_ns) * 1e-9,
              (late_ns - cut_ns) * 1e-9);
}

}  // namespace
}  // namespace mbfuse
