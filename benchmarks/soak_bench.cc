// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_soak_bench: an hour (or --minutes) of simulated measurements through one fuser, faster
// than real time, as a navigation stack would run it (Latest() after every update, no kept
// trajectory): resident memory, per-update time and window size, minute by minute.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "mbfuse/common/atomic_file.h"
#include "mbfuse/common/statistics.h"
#include "mbfuse/common/stopwatch.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/measurement_streams/measurement_streams.h"

namespace {

// Resident set size now [MiB] (statm's second field, in pages).
double ResidentMiB() {
  std::ifstream statm("/proc/self/statm");
  long long size = 0, resident = 0;
  statm >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

// One simulated minute: memory at its end, and the time of its updates apart by kind (an
// odometry update only extends the window; an absolute pose solves it).
struct Minute {
  int minute = 0;
  double resident_mib = 0.0;
  mbfuse::SampleSummary odometry_ms, absolute_ms;
  int window_size = 0;
};

}  // namespace

int main(int argc, char** argv) try {
  double minutes = 60.0;
  uint32_t seed = 1;
  std::string mode_name = "smoothing", json_path;
  CLI::App app{
      "Feed one fuser an hour of simulated measurements (long_loop) faster than real time "
      "and record memory, per-update time and window size each simulated minute."};
  app.add_option("--minutes", minutes, "Simulated minutes")->capture_default_str();
  app.add_option("--seed", seed, "Stream seed")->capture_default_str();
  app.add_option("--mode", mode_name, mbfuse::FusionModeNames())->capture_default_str();
  app.add_option("--json", json_path, "Also write the minutes here");
  CLI11_PARSE(app, argc, argv);
  const std::optional<mbfuse::FusionMode> mode = mbfuse::ParseFusionMode(mode_name);
  if (!mode || !(minutes >= 1.0)) {
    std::fprintf(stderr,
                 "mbfuse_soak_bench: --mode one of %s, --minutes >= 1\n",
                 mbfuse::FusionModeNames().c_str());
    return 2;
  }
  mbfuse::StreamOptions stream_options;
  stream_options.duration_s = 60.0 * minutes;
  std::fprintf(stderr, "simulating %.0f minutes of long_loop...\n", minutes);
  // Made before the first measurement, so that the streams' own memory is in every minute alike.
  const mbfuse::SimulatedStreams streams =
      mbfuse::SimulateStreams(mbfuse::StreamScenario::kLongLoop, stream_options, seed);
  mbfuse::FuserOptions options;
  options.keep_trajectory = false;  // As the ROS node runs it: Latest() only.
  const auto fuser = mbfuse::MakeFuser(*mode, options);

  std::vector<Minute> rows;
  std::vector<double> odometry_ms, absolute_ms;
  const int64_t t0 = streams.stamps_ns.front();
  const int total_minutes = static_cast<int>(minutes);
  int minute = 0;
  const auto close_minute = [&] {
    rows.push_back({minute + 1,
                    ResidentMiB(),
                    mbfuse::Summarize(odometry_ms),
                    mbfuse::Summarize(absolute_ms),
                    fuser->diagnostics().window_size});
    odometry_ms.clear();
    absolute_ms.clear();
    ++minute;
    std::fprintf(stderr,
                 "\r  minute %d: %.1f MiB, window %d   ",
                 rows.back().minute,
                 rows.back().resident_mib,
                 rows.back().window_size);
  };
  for (const mbfuse::StreamEvent& event : streams.events) {
    const bool odometry = event.kind == mbfuse::StreamEvent::Kind::kOdometry;
    const int64_t t = odometry ? event.odometry.t_to_ns : event.absolute.t_ns;
    // The last stamps (at the duration itself) belong to the last minute.
    while (minute + 1 < total_minutes && t - t0 >= (minute + 1) * 60'000'000'000LL) close_minute();
    const mbfuse::Stopwatch timer;
    if (odometry)
      fuser->AddOdometry(event.odometry);
    else
      fuser->AddAbsolute(event.absolute);
    (void)fuser->Latest();  // What a consumer asks for after every update.
    (odometry ? odometry_ms : absolute_ms).push_back(timer.ElapsedMs());
  }
  close_minute();
  std::fprintf(stderr, "\n");

  nlohmann::json out = {{"mode", mode_name}, {"seed", seed}, {"minutes", nlohmann::json::array()}};
  std::printf(
      "| minute | resident [MiB] | odometry update median / p95 [ms] | absolute update "
      "median / p95 / max [ms] | window |\n|---|---|---|---|---|\n");
  int most_states = 0;
  for (const Minute& row : rows) {
    most_states = std::max(most_states, row.window_size);
    out["minutes"].push_back({{"minute", row.minute},
                              {"resident_mib", row.resident_mib},
                              {"odometry_ms_median", row.odometry_ms.median},
                              {"odometry_ms_p95", row.odometry_ms.p95},
                              {"absolute_ms_median", row.absolute_ms.median},
                              {"absolute_ms_p95", row.absolute_ms.p95},
                              {"absolute_ms_max", row.absolute_ms.max},
                              {"window_size", row.window_size}});
    if (row.minute <= 5 || row.minute % 10 == 0 || &row == &rows.back()) {
      std::printf("| %d | %.1f | %.4f / %.4f | %.3f / %.3f / %.2f | %d |\n",
                  row.minute,
                  row.resident_mib,
                  row.odometry_ms.median,
                  row.odometry_ms.p95,
                  row.absolute_ms.median,
                  row.absolute_ms.p95,
                  row.absolute_ms.max,
                  row.window_size);
    }
  }
  if (rows.size() >= 5) {
    // Minute 5 against the last: the targets' "after 5 minutes" and "at the end".
    const Minute& fifth = rows[4];
    const Minute& last = rows.back();
    std::printf(
        "end / minute 5: resident %.3f (%+.2f MiB); absolute update median %.3f, odometry "
        "update median %.3f; window at most %d states\n",
        last.resident_mib / fifth.resident_mib,
        last.resident_mib - fifth.resident_mib,
        last.absolute_ms.median / fifth.absolute_ms.median,
        last.odometry_ms.median / fifth.odometry_ms.median,
        most_states);
  }
  if (!json_path.empty())
    mbfuse::WriteFileAtomically(json_path, out.dump(2) + "\n");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "mbfuse_soak_bench: %s\n", e.what());
  return 1;
}
