// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_odometry_bench: RGB-D odometry alone on a sequence with ground truth: drift (RPE over 1 s
// as % of distance and deg/m), ATE after SE(3) alignment, failures, NEES of the reported relative
// pose covariances, time per frame.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "mbfuse/common/statistics.h"
#include "mbfuse/evaluation/alignment.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/io/tum_sequence.h"
#include "mbfuse/io/visp_castle_sequence.h"
#include "mbfuse/odometry/rgbd_odometry.h"

using namespace mbfuse;  // A benchmark's main: brevity over qualification.

namespace {

/// Odometry chained over a sequence, and what went wrong on the way.
struct OdometryRun {
  std::map<int64_t, Pose3> estimate;  ///< Chained odometry, anchored at the first frame's truth.
  std::vector<double> times, nees, closure_nees;
  int frames = 0, failures = 0, closures = 0, restarts = 0;
  std::map<std::string, int> reasons;
};

OdometryRun Chain(FrameSource* source,
                  RgbdOdometry* odometry,
                  const std::map<int64_t, Pose3>& truth) {
  OdometryRun run;
  for (FrameResult r = source->Next(); r.status != FrameStatus::kEnd; r = source->Next()) {
    if (r.status != FrameStatus::kFrame)
      continue;
    const OdometryResult result = odometry->Process(r.frame);
    ++run.frames;
    if (run.frames == 1) {
      run.estimate[r.frame.t_ns] = truth.at(r.frame.t_ns);
      continue;
    }
    run.times.push_back(result.time_ms);
    run.restarts += result.restarted;
    if (!result.odometry) {
      ++run.failures;
      ++run.reasons[result.failure.substr(0, result.failure.find(" ("))];
      continue;
    }
    const RelativePose& o = *result.odometry;
    if (!run.estimate.count(o.t_from_ns))
      continue;  // After a restart the chain has no anchor.
    run.estimate[o.t_to_ns] = run.estimate[o.t_from_ns] * o.T_from_to;
    run.nees.push_back(
        Nees(truth.at(o.t_from_ns).Inverse() * truth.at(o.t_to_ns), o.T_from_to, o.covariance));
    for (const RelativePose& c : result.loop_closures) {
      ++run.closures;
      run.closure_nees.push_back(
          Nees(truth.at(c.t_from_ns).Inverse() * truth.at(c.t_to_ns), c.T_from_to, c.covariance));
    }
  }
  return run;
}

struct Drift {
  double percent = 0.0, deg_per_m = 0.0, ate_m = 0.0;
};

/// Relative errors over 1 s (all overlapping pairs of estimated frames), and the ATE after rigid
/// alignment (Horn/Umeyama, no scale) of positions.
Drift MeasureDrift(const std::map<int64_t, Pose3>& estimate,
                   const std::map<int64_t, Pose3>& truth) {
  std::vector<int64_t> stamps;
  stamps.reserve(estimate.size());
  for (const auto& [t, pose] : estimate) stamps.push_back(t);
  double err_t = 0, err_r = 0, dist = 0;
  for (size_t i = 0, j = 0; i < stamps.size(); ++i) {
    while (j < stamps.size() && stamps[j] < stamps[i] + 1'000'000'000) ++j;
    if (j >= stamps.size())
      break;
    const Pose3 gt = truth.at(stamps[i]).Inverse() * truth.at(stamps[j]);
    const Pose3 es = estimate.at(stamps[i]).Inverse() * estimate.at(stamps[j]);
    const Pose3 e = gt.Inverse() * es;
    err_t += e.translation().norm();
    err_r += e.rotation().angularDistance(Eigen::Quaterniond::Identity()) * 180.0 / M_PI;
    dist += gt.translation().norm();
  }
  std::vector<StampedPose> estimated, truth_at;
  for (const int64_t t : stamps) {
    estimated.push_back({t, estimate.at(t), Matrix6d::Zero()});
    truth_at.push_back({t, truth.at(t), Matrix6d::Zero()});
  }
  Drift drift;
  drift.ate_m =
      stamps.size() >= 3
          ? CompareTrajectories(Transformed(AlignRigid(estimated, truth_at), estimated), truth_at)
                .ate_rmse_m
          : 0.0;
  drift.percent = dist > 0 ? 100.0 * err_t / dist : 0.0;
  drift.deg_per_m = dist > 0 ? err_r / dist : 0.0;
  return drift;
}

void Report(const std::string& name,
            const std::string& method,
            const OdometryRun& run,
            const Drift& drift,
            const std::string& json_path) {
  const SampleSummary t = Summarize(run.times);
  const SampleSummary n = Summarize(run.nees);
  const SampleSummary cn = Summarize(run.closure_nees);
  const double failure_rate = run.frames > 1 ? run.failures / double(run.frames - 1) : 0.0;
  std::printf(
      "%s %s: %d frames, failures %.3f, restarts %d; drift %.2f %% of distance, %.3f deg/m; ATE "
      "(SE3) %.4f m; "
      "NEES mean %.2f median %.2f; closures %d (NEES mean %.2f); time median %.1f ms p95 %.1f "
      "ms\n",
      name.c_str(),
      method.c_str(),
      run.frames,
      failure_rate,
      run.restarts,
      drift.percent,
      drift.deg_per_m,
      drift.ate_m,
      n.mean,
      n.median,
      run.closures,
      cn.mean,
      t.median,
      t.p95);
  std::string why;
  for (const auto& [reason, count] : run.reasons)
    why += " [" + reason + "]=" + std::to_string(count);
  if (!why.empty())
    std::printf("  failures:%s\n", why.c_str());
  if (json_path.empty())
    return;
  std::ofstream(json_path)
      << nlohmann::json{{"sequence", name},
                        {"method", method},
                        {"frames", run.frames},
                        {"failure_rate", failure_rate},
                        {"restarts", run.restarts},
                        {"drift_percent", drift.percent},
                        {"drift_deg_per_m", drift.deg_per_m},
                        {"ate_se3_m", drift.ate_m},
                        {"nees_mean", n.mean},
                        {"nees_median", n.median},
                        {"loop_closures", run.closures},
                        {"loop_closure_nees_mean", cn.mean},
                        {"time_ms", {{"median", t.median}, {"p95", t.p95}, {"max", t.max}}},
                        {"failures", run.reasons}}
             .dump(2)
      << '\n';
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  std::string sequence_arg;
  std::string method = "orb";
  std::string json_path;
  OdometryOptions options;
  CLI::App app{"Run RGB-D odometry alone on a sequence with ground truth and measure it."};
  app.add_option("--sequence", sequence_arg, "A TUM folder with groundtruth.txt, or castle-simu")
      ->required();
  app.add_option("--method", method, "orb, sift (features) or rgbd, icp, rgbd_icp (OpenCV dense)")
      ->check(CLI::IsMember({"orb", "sift", "rgbd", "icp", "rgbd_icp"}));
  app.add_option(
      "--inflation", options.covariance_inflation, "Covariance inflation (feature methods)");
  app.add_option("--max-features", options.max_features, "Features per frame");
  app.add_option("--json", json_path, "Write the numbers as JSON");
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(1);
  try {
    std::unique_ptr<FrameSource> source;
    std::string name = sequence_arg;
    if (sequence_arg == "castle-simu") {
      source = std::make_unique<VispCastleSequence>(VispImagesRoot() + "/mbt-depth/Castle-simu");
    } else {
      source = std::make_unique<TumSequence>(sequence_arg);
      name = std::filesystem::path(sequence_arg).lexically_normal().filename().string();
    }
    std::map<int64_t, Pose3> truth;
    for (const StampedPose& p : source->groundtruth()) truth[p.t_ns] = p.T_M_C;
    if (truth.empty())
      throw std::runtime_error("the sequence has no ground truth");
    std::unique_ptr<RgbdOdometry> odometry;
    if (method == "orb" || method == "sift") {
      options.features = method;
      odometry = MakeFeatureOdometry(source->camera(), options);
    } else {
      odometry = MakeDenseOdometry(source->camera(), method);
    }
    const OdometryRun run = Chain(source.get(), odometry.get(), truth);
    Report(name, method, run, MeasureDrift(run.estimate, truth), json_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_odometry_bench: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
