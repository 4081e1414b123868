// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_sim_bench: every fusion mode on identical simulated measurements (no images), many seeds.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mbfuse/common/imu_simulator.h"
#include "mbfuse/common/statistics.h"
#include "mbfuse/common/tum_trajectory.h"
#include "mbfuse/estimator/fuser.h"
#include "sim_bench_runner.h"

namespace {

using mbfuse::FusionMode;
using mbfuse::ModeSummary;

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> items;
  std::stringstream stream(list);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (!item.empty()) {
      items.push_back(item);
    }
  }
  return items;
}

// Parses a comma-separated list with `parse`; prints one clear line and returns nullopt on an
// unknown name.
template <typename Parse>
auto ParseList(const std::string& list, Parse parse, const char* what, const std::string& expected)
    -> std::optional<std::vector<typename decltype(parse(std::string_view()))::value_type>> {
  std::vector<typename decltype(parse(std::string_view()))::value_type> items;
  for (const std::string& name : Split(list)) {
    const auto item = parse(name);
    if (!item) {
      std::cerr << "mbfuse_sim_bench: unknown " << what << " '" << name << "' (expected "
                << expected << ")\n";
      return std::nullopt;
    }
    items.push_back(*item);
  }
  return items;
}

nlohmann::json ToJson(const ModeSummary& s) {
  return {{"ate_rmse_m", s.ate_rmse_m},
          {"ate_max_m", s.ate_max_m},
          {"online_ate_rmse_m", s.online_ate_rmse_m},
          {"rpe_trans_rmse_m", s.rpe_trans_rmse_m},
          {"rpe_rot_rmse_deg", s.rpe_rot_rmse_deg},
          {"max_jump_m", s.max_jump_m},
          {"online_max_jump_m", s.online_max_jump_m},
          {"nees_mean", s.nees_mean},
          {"update_ms_median", s.update_ms_median},
          {"update_ms_p95", s.update_ms_p95},
          {"update_ms_max", s.update_ms_max},
          {"absolute_accepted_per_run", s.accepted},
          {"absolute_gated_per_run", s.gated}};
}

// One row of the table: a mode, with or without the simulated IMU.
struct Variant {
  FusionMode mode;
  bool with_imu;
  [[nodiscard]] std::string Label() const {
    return std::string(mbfuse::ToString(mode)) + (with_imu ? "+imu" : "");
  }
};

// Every mode as given; with an IMU, each mode that uses one again with it, after the mode.
std::vector<Variant> Variants(const std::vector<FusionMode>& modes, bool imu) {
  std::vector<Variant> variants;
  for (const FusionMode mode : modes) {
    variants.push_back({mode, false});
    if (imu && mbfuse::UsesImu(mode)) {
      variants.push_back({mode, true});
    }
  }
  return variants;
}

void PrintTable(const std::string& scenario,
                int seeds,
                const std::vector<Variant>& variants,
                const std::map<std::string, ModeSummary>& summaries) {
  std::printf("\n## %s (%d seeds)\n\n", scenario.c_str(), seeds);
  std::printf(
      "| mode | ATE rmse [m] | ATE max [m] | online ATE [m] | RPE [m] | RPE [deg] | max jump [m] "
      "| online jump [m] | NEES | update median [ms] | p95 [ms] | accepted | gated |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Variant& variant : variants) {
    const ModeSummary& s = summaries.at(variant.Label());
    std::printf(
        "| %s | %.4f | %.4f | %.4f | %.5f | %.4f | %.4f | %.4f | %.2f | %.4f | %.4f | %.1f | %.1f "
        "|\n",
        variant.Label().c_str(),
        s.ate_rmse_m,
        s.ate_max_m,
        s.online_ate_rmse_m,
        s.rpe_trans_rmse_m,
        s.rpe_rot_rmse_deg,
        s.max_jump_m,
        s.online_max_jump_m,
        s.nees_mean,
        s.update_ms_median,
        s.update_ms_p95,
        s.accepted,
        s.gated);
  }
  std::fflush(stdout);
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  CLI::App app{
      "mbfuse_sim_bench: runs fusion modes on identical simulated odometry (30 Hz, drifting) and "
      "model-based poses (5 Hz, with dropouts and outliers) and prints ATE (model frame, no "
      "alignment), RPE, largest jump, NEES and per-update time per mode."};
  std::string scenarios = "corridor_walk,door_turns";
  std::string modes_list = mbfuse::FusionModeNames(",");
  int seeds = 10;
  uint32_t first_seed = 1;
  std::string json_path;
  std::string out_dir;
  app.add_option(
         "--scenario,--scenarios", scenarios, "comma-separated: " + mbfuse::StreamScenarioNames())
      ->capture_default_str();
  app.add_option("--modes", modes_list, "comma-separated: " + mbfuse::FusionModeNames())
      ->capture_default_str();
  app.add_option("--seeds", seeds, "number of seeds per scenario")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--first-seed", first_seed, "first seed")->capture_default_str();
  app.add_option(
      "--json", json_path, "write results as JSON (one scenario: docs/executables.md's keys)");
  app.add_option("--out", out_dir, "write groundtruth.txt and MODE.txt (TUM) for the first seed");
  mbfuse::SmootherOptions smoother;
  app.add_option(
         "--window-size", smoother.window_size, "smoothing: states in the window (0: no bound)")
      ->capture_default_str();
  app.add_option("--window-duration",
                 smoother.window_duration_s,
                 "smoothing: window span [s] (0: no bound)")
      ->capture_default_str();
  std::string imu_name;
  app.add_option("--imu",
                 imu_name,
                 "an IMU on the camera (" + mbfuse::ImuModelNames() +
                     "): the modes that use one run again with it (rows MODE+imu)");
  CLI11_PARSE(app, argc, argv);
  mbfuse::StreamOptions stream_options;
  if (!imu_name.empty()) {
    stream_options.imu = mbfuse::ImuModelNamed(imu_name);
    if (!stream_options.imu) {
      std::cerr << "mbfuse_sim_bench: unknown IMU '" << imu_name << "' (expected "
                << mbfuse::ImuModelNames() << ")\n";
      return 2;
    }
  }

  const auto parsed_modes =
      ParseList(modes_list, mbfuse::ParseFusionMode, "mode", mbfuse::FusionModeNames());
  const auto parsed_scenarios =
      ParseList(scenarios, mbfuse::ParseStreamScenario, "scenario", mbfuse::StreamScenarioNames());
  if (!parsed_modes || !parsed_scenarios) {
    return 2;
  }
  const std::vector<Variant> variants = Variants(*parsed_modes, stream_options.imu.has_value());

  nlohmann::json all = nlohmann::json::array();
  try {
    for (const mbfuse::StreamScenario scenario : *parsed_scenarios) {
      std::map<std::string, ModeSummary> summaries;
      std::map<std::string, std::vector<double>> update_ms;
      for (int i = 0; i < seeds; ++i) {
        const uint32_t seed = first_seed + static_cast<uint32_t>(i);
        std::fprintf(stderr, "\r%s: seed %d/%d", mbfuse::ToString(scenario), i + 1, seeds);
        const mbfuse::SimulatedStreams sequence =
            mbfuse::SimulateStreams(scenario, stream_options, seed);
        const std::vector<mbfuse::StampedPose> groundtruth = mbfuse::Groundtruth(sequence);
        if (i == 0 && !out_dir.empty()) {
          std::filesystem::create_directories(out_dir);
          mbfuse::WriteTumTrajectory(out_dir + "/groundtruth.txt", groundtruth);
        }
        for (const Variant& variant : variants) {
          const mbfuse::ModeRun run =
              mbfuse::RunMode(variant.mode, smoother, sequence, variant.with_imu);
          const auto best = mbfuse::CompareTrajectories(run.trajectory, groundtruth);
          const auto online = mbfuse::CompareTrajectories(run.online, groundtruth);
          ModeSummary& s = summaries[variant.Label()];
          s.ate_rmse_m += best.ate_rmse_m / seeds;
          s.ate_max_m = std::max(s.ate_max_m, best.ate_max_m);
          s.online_ate_rmse_m += online.ate_rmse_m / seeds;
          s.rpe_trans_rmse_m += best.rpe_trans_rmse_m / seeds;
          s.rpe_rot_rmse_deg += best.rpe_rot_rmse_deg / seeds;
          s.max_jump_m = std::max(s.max_jump_m, best.max_jump_m);
          s.online_max_jump_m = std::max(s.online_max_jump_m, online.max_jump_m);
          s.nees_mean += online.nees_mean / seeds;
          s.accepted += static_cast<double>(run.diagnostics.absolute_accepted) / seeds;
          s.gated += static_cast<double>(run.diagnostics.absolute_gated) / seeds;
          auto& times = update_ms[variant.Label()];
          times.insert(times.end(), run.update_ms.begin(), run.update_ms.end());
          if (i == 0 && !out_dir.empty()) {
            mbfuse::WriteTumTrajectory(out_dir + "/" + variant.Label() + ".txt", run.trajectory);
          }
        }
      }
      std::fprintf(stderr, "\n");
      nlohmann::json result = {{"scenario", mbfuse::ToString(scenario)},
                               {"seeds", seeds},
                               {"modes", nlohmann::json::object()}};
      for (const Variant& variant : variants) {
        ModeSummary& summary = summaries[variant.Label()];
        const mbfuse::SampleSummary t = mbfuse::Summarize(update_ms[variant.Label()]);
        summary.update_ms_median = t.median;
        summary.update_ms_p95 = t.p95;
        summary.update_ms_max = t.max;
        result["modes"][variant.Label()] = ToJson(summary);
      }
      PrintTable(mbfuse::ToString(scenario), seeds, variants, summaries);
      all.push_back(result);
    }
    if (!json_path.empty()) {
      std::ofstream out(json_path);
      if (!out) {
        std::cerr << "mbfuse_sim_bench: cannot write " << json_path << "\n";
        return 1;
      }
      out << (all.size() == 1 ? all[0] : all).dump(2) << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "mbfuse_sim_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
