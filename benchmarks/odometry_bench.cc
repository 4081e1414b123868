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
    std::map<int64_t, Pose3> estimate;  // Chained odometry, anchored at the first frame's truth.
    std::vector<double> times, nees, closure_nees;
    int frames = 0, failures = 0, closures = 0, restarts = 0;
    std::map<std::string, int> reasons;
    for (FrameResult r = source->Next(); r.status != FrameStatus::kEnd; r = source->Next()) {
      if (r.status != FrameStatus::kFrame)
        continue;
      const OdometryResult result = odometry->Process(r.frame);
      ++frames;
      if (frames == 1) {
        estimate[r.frame.t_ns] = truth.at(r.frame.t_ns);
        continue;
      }
      times.push_back(result.time_ms);
      restarts += result.restarted;
      if (!result.odometry) {
        ++failures;
        ++reasons[result.failure.substr(0, result.failure.find(" ("))];
        continue;
      }
      const RelativePose& o = *result.odometry;
      if (!estimate.count(o.t_from_ns))
        continue;  // After a restart the chain has no anchor.
      estimate[o.t_to_ns] = estimate[o.t_from_ns] * o.T_from_to;
      nees.push_back(
          Nees(truth.at(o.t_from_ns).Inverse() * truth.at(o.t_to_ns), o.T_from_to, o.covariance));
      for (const RelativePose& c : result.loop_closures) {
        ++closures;
        closure_nees.push_back(
            Nees(truth.at(c.t_from_ns).Inverse() * truth.at(c.t_to_ns), c.T_from_to, c.covariance));
      }
    }
    // Drift: relative errors over 1 s (all overlapping pairs of estimated frames).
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
    // ATE after rigid alignment (Horn/Umeyama, no scale) of positions.
    std::vector<StampedPose> estimated, truth_at;
    for (const int64_t t : stamps) {
      estimated.push_back({t, estimate.at(t), Matrix6d::Zero()});
      truth_at.push_back({t, truth.at(t), Matrix6d::Zero()});
    }
    const double ate =
        stamps.size() >= 3
            ? CompareTrajectories(Transformed(AlignRigid(estimated, truth_at), estimated), truth_at)
                  .ate_rmse_m
            : 0.0;
    const SampleSummary t = Summarize(times);
    const SampleSummary n = Summarize(nees);
    const SampleSummary cn = Summarize(closure_nees);
    const double drift_pct = dist > 0 ? 100.0 * err_t / dist : 0.0;
    const double drift_deg_m = dist > 0 ? err_r / dist : 0.0;
    std::printf(
        "%s %s: %d frames, failures %.3f, restarts %d; drift %.2f %% of distance, %.3f deg/m; ATE "
        "(SE3) %.4f m; "
        "NEES mean %.2f median %.2f; closures %d (NEES mean %.2f); time median %.1f ms p95 %.1f "
        "ms\n",
        name.c_str(),
        method.c_str(),
        frames,
        frames > 1 ? failures / double(frames - 1) : 0.0,
        restarts,
        drift_pct,
        drift_deg_m,
        ate,
        n.mean,
        n.median,
        closures,
        cn.mean,
        t.median,
        t.p95);
    std::string why;
    for (const auto& [reason, count] : reasons) why += " [" + reason + "]=" + std::to_string(count);
    if (!why.empty())
      std::printf("  failures:%s\n", why.c_str());
    if (!json_path.empty()) {
      std::ofstream(json_path)
          << nlohmann::json{{"sequence", name},
                            {"method", method},
                            {"frames", frames},
                            {"failure_rate", frames > 1 ? failures / double(frames - 1) : 0.0},
                            {"restarts", restarts},
                            {"drift_percent", drift_pct},
                            {"drift_deg_per_m", drift_deg_m},
                            {"ate_se3_m", ate},
                            {"nees_mean", n.mean},
                            {"nees_median", n.median},
                            {"loop_closures", closures},
                            {"loop_closure_nees_mean", cn.mean},
                            {"time_ms", {{"median", t.median}, {"p95", t.p95}, {"max", t.max}}},
                            {"failures", reasons}}
                 .dump(2)
          << '\n';
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_odometry_bench: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
