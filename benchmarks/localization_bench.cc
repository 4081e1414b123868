// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_localization_bench: --init auto against the clicked points on generated sequences (the
// first pose: when, how far off, never confidently wrong; the ATE after it), and the recovery of a
// kidnapped camera (how soon after the cut, whether the estimate before the cut bends).
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mbfuse/common/statistics.h"
#include "mbfuse/estimator/chi_squared.h"
#include "mbfuse/evaluation/association.h"
#include "mbfuse/runner/run.h"

using namespace mbfuse;  // A benchmark's main: brevity over qualification.

namespace {

constexpr double kCorrectM = 0.05;  // The "correct pose": within 5 cm and 2 degrees.
constexpr double kCorrectDeg = 2.0;

/// An online estimate against the truth at its stamp, and against its own covariance.
struct StampError {
  double m = INFINITY, deg = INFINITY;
  double nees = INFINITY;  ///< Of the estimate's own covariance.
  bool correct() const { return m <= kCorrectM && deg <= kCorrectDeg; }
  /// Wrong, and claiming otherwise: off by more than the 5 cm / 2 degrees and by more
  /// than the 0.999 quantile of its own covariance (6 dof). A recovery in a blank corridor, whose
  /// axis the frames do not pin down, is off along it but says so.
  bool confidently_wrong() const { return !correct() && nees > ChiSquaredQuantile(6, 0.999); }
};

StampError ErrorAt(const RunOutput& run, int64_t t_ns) {
  StampError e;
  for (const StampedPose& p : run.online) {
    if (p.t_ns != t_ns)
      continue;
    const std::optional<PoseError> error = ErrorAgainstTruth(p, run.truth, 10'000'000);
    if (!error)
      break;
    e.m = error->position_m;
    e.deg = error->rotation_deg;
    e.nees = error->tangent.dot(p.covariance.ldlt().solve(error->tangent));
  }
  return e;
}

RunOutput Run(const std::string& folder, InitMode init, int max_frames = 0) {
  RunOptions options;
  options.init = init;
  options.max_frames = max_frames;
  return RunSequence(folder, options);
}

/// The cut's time and the number of frames before it, from mbfuse_gen's scenario.json.
std::pair<double, int> CutOf(const std::string& folder) {
  std::ifstream file(folder + "/scenario.json");
  const nlohmann::json scenario = nlohmann::json::parse(file);
  if (!scenario.contains("cut") || scenario["cut"].is_null())
    throw std::runtime_error(folder + ": scenario.json has no cut (mbfuse_gen --cut-at)");
  const double cut_s = scenario["cut"]["at_s"].get<double>();
  const double rate = scenario["rate_hz"].get<double>();
  return {cut_s, static_cast<int>(std::ceil(cut_s * rate - 1e-6))};
}

/// --init auto against the clicked points on one sequence: its row, its results; adds the
/// confidently wrong poses declared to *wrong.
nlohmann::json BenchInit(const std::string& folder, int* wrong) {
  const RunOutput automatic = Run(folder, InitMode::kAuto);
  const RunOutput points = Run(folder, InitMode::kPoints);
  const nlohmann::json& loc = automatic.report["localization"];
  const nlohmann::json& search = loc["search_ms"];
  const double first_s = loc.value("time_to_first_pose_s", INFINITY);
  StampError first;
  first.m = loc.value("first_pose_error_m", INFINITY);
  first.deg = loc.value("first_pose_error_deg", INFINITY);
  // Every pose a search declared (the first one and each recovery) must be right.
  int declared_wrong = first_s < INFINITY && !first.correct();
  int recoveries_off = 0;
  for (const nlohmann::json& r : loc["recoveries"]) {
    const StampError e =
        ErrorAt(automatic, static_cast<int64_t>(std::llround(r["t"].get<double>() * 1e9)));
    declared_wrong += e.confidently_wrong();
    recoveries_off += !e.correct();
  }
  *wrong += declared_wrong;
  const double ate_auto = automatic.report["metrics"].value("ate_rmse_m", INFINITY);
  const double ate_points = points.report["metrics"].value("ate_rmse_m", INFINITY);
  std::printf("%-22s %8.2f %9.4f %9.3f %6d %10.4f %10.4f %7.3f %9.1f %9.1f\n",
              automatic.report["sequence"].get<std::string>().c_str(),
              first_s,
              first.m,
              first.deg,
              loc["max_hypotheses"].get<int>(),
              ate_auto,
              ate_points,
              ate_auto / ate_points,
              search["p95"].get<double>(),
              search["max"].get<double>());
  return {{"sequence", automatic.report["sequence"]},
          {"time_to_first_pose_s", first_s},
          {"first_pose_error_m", first.m},
          {"first_pose_error_deg", first.deg},
          {"declared_wrong", declared_wrong},
          {"recoveries_off_5cm_2deg", recoveries_off},
          {"localization", loc},
          {"ate_auto_m", ate_auto},
          {"ate_points_m", ate_points},
          {"ate_ratio", ate_auto / ate_points},
          {"frame_ms_auto", automatic.report["timing_ms"]["frame"]},
          {"frame_ms_points", points.report["timing_ms"]["frame"]}};
}

/// The ATE of the online estimates from 0.5 s after the recovery on.
double AteAfterRecovery(const RunOutput& run, int64_t cut_ns, double recovered_after) {
  std::vector<StampedPose> after;
  for (const StampedPose& p : run.online) {
    if (recovered_after < INFINITY &&
        p.t_ns > cut_ns + static_cast<int64_t>((recovered_after + 0.5) * 1e9))
      after.push_back(p);
  }
  const AssociatedPoses pairs = AssociateWithTruth(after, run.truth, 10'000'000);
  double sum = 0.0;
  for (size_t i = 0; i < pairs.truth.size(); ++i)
    sum +=
        (pairs.estimate[i].T_M_C.translation() - pairs.truth[i].T_M_C.translation()).squaredNorm();
  return pairs.truth.empty() ? INFINITY : std::sqrt(sum / pairs.truth.size());
}

/// The recovery of one kidnapped camera: its row, its results; adds the confidently wrong poses
/// declared to *wrong.
nlohmann::json BenchKidnap(const std::string& folder, int* wrong) {
  const auto [cut_s, frames_before] = CutOf(folder);
  const int64_t cut_ns = static_cast<int64_t>(std::llround(cut_s * 1e9));
  const RunOutput with = Run(folder, InitMode::kAuto);
  // The same run stopped at the cut: what the estimate before it was before anything after it.
  const RunOutput before = Run(folder, InitMode::kAuto, frames_before);
  double recovered_after = INFINITY;
  bool kidnap = false;
  int declared_wrong = 0, recoveries_off = 0;
  for (const nlohmann::json& r : with.report["localization"]["recoveries"]) {
    const auto t_ns = static_cast<int64_t>(std::llround(r["t"].get<double>() * 1e9));
    const StampError e = ErrorAt(with, t_ns);
    declared_wrong += e.confidently_wrong();
    recoveries_off += !e.correct();
    if (t_ns >= cut_ns && e.correct() && recovered_after == INFINITY) {
      recovered_after = (t_ns - cut_ns) * 1e-9;
      kidnap = r["kidnap"].get<bool>();
    }
  }
  *wrong += declared_wrong;
  // The estimate of every frame before the cut, at the end of the run and at the cut.
  const double bend = ChangeBetween(with.trajectory, before.trajectory, cut_ns).max_position_m;
  const double ate_after = AteAfterRecovery(with, cut_ns, recovered_after);
  std::printf("%-22s %8.2f %11.2f %8s %11.2e %10.4f\n",
              with.report["sequence"].get<std::string>().c_str(),
              cut_s,
              recovered_after,
              kidnap ? "yes" : "no",
              bend,
              ate_after);
  return {{"sequence", with.report["sequence"]},
          {"cut_s", cut_s},
          {"recovered_after_s", recovered_after},
          {"kidnap_reported", kidnap},
          {"declared_wrong", declared_wrong},
          {"recoveries_off_5cm_2deg", recoveries_off},
          {"before_cut_bend_max_m", bend},
          {"online_ate_after_recovery_m", ate_after},
          {"localization", with.report["localization"]}};
}

}  // namespace

int main(int argc, char** argv) try {
  std::vector<std::string> sequences, kidnapped;
  std::string json_path;
  CLI::App app{"--init auto against clicked points, and the recovery of a kidnapped camera."};
  app.add_option(
      "--sequences", sequences, "Generated sequence folders (hallway, door_sweep, loop)");
  app.add_option("--kidnapped", kidnapped, "Sequences made with mbfuse_gen --cut-at");
  app.add_option("--json", json_path, "Write the results here");
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // A row as soon as its runs end.
  nlohmann::json results = {{"init", nlohmann::json::array()}, {"kidnap", nlohmann::json::array()}};
  int wrong = 0;
  std::printf("%-22s %8s %9s %9s %6s %10s %10s %7s %9s %9s\n",
              "sequence",
              "first_s",
              "error_m",
              "error_deg",
              "hyp",
              "ate_auto",
              "ate_points",
              "ratio",
              "search_p95",
              "search_max");
  for (const std::string& folder : sequences) results["init"].push_back(BenchInit(folder, &wrong));
  if (!kidnapped.empty())
    std::printf("\n%-22s %8s %11s %8s %11s %10s\n",
                "kidnapped",
                "cut_s",
                "recovered_s",
                "kidnap",
                "bend_max_m",
                "ate_after");
  for (const std::string& folder : kidnapped)
    results["kidnap"].push_back(BenchKidnap(folder, &wrong));
  std::printf(
      "\nconfidently wrong poses declared (first poses beyond 5 cm / 2 deg; recoveries\n"
      "beyond that and their own covariance's 0.999 quantile): %d\n",
      wrong);
  results["declared_wrong_total"] = wrong;
  if (!json_path.empty())
    std::ofstream(json_path) << results.dump(2) << '\n';
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "mbfuse_localization_bench: %s\n", e.what());
  return 1;
}
