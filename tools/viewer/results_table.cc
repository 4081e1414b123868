// SPDX-License-Identifier: BSD-3-Clause
#include "results_table.h"

#include <cstdio>
#include <sstream>

namespace mbfuse {
namespace {

std::string Cell(const nlohmann::json& j, const char* key, const char* format) {
  if (!j.contains(key))
    return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, j[key].get<double>());
  return buffer;
}

}  // namespace

std::string ResultsTable(const nlohmann::json& reports) {
  std::ostringstream md;
  md << "| sequence | mode | frames | availability | longest gap [s] | ATE rmse [m] | ATE max "
        "[m] | max jump [m] "
        "| online jump [m] | NEES | confidently wrong | tracker false-valid | accepted / received "
        "| lost / re-acquired | frame median [ms] | p95 [ms] |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : reports) {
    const auto& m = r["metrics"];
    const auto& a = r["absolute"];
    md << "| " << r["sequence"].get<std::string>() << " | " << r["mode"].get<std::string>()
       << (r.contains("failure") ? " (no pose)" : "") << " | " << r["frames"].get<int>() << " | "
       << Cell(m, "availability", "%.3f") << " | " << Cell(m, "longest_gap_s", "%.2f") << " | "
       << Cell(m, "ate_rmse_m", "%.4f") << " | " << Cell(m, "ate_max_m", "%.4f") << " | "
       << Cell(m, "max_jump_m", "%.4f") << " | " << Cell(m, "online_max_jump_m", "%.4f") << " | "
       << Cell(m, "nees_mean", "%.1f") << " | " << Cell(m, "confidently_wrong_frames", "%.0f")
       << " | " << Cell(m, "tracker_false_valid_frames", "%.0f") << " | "
       << a["accepted"].get<int64_t>() << " / " << a["received"].get<int64_t>() << " | "
       << r["events"]["lost"].get<int>() << " / " << r["events"]["reacquired"].get<int>() << " | "
       << Cell(r["timing_ms"]["frame"], "median", "%.1f") << " | "
       << Cell(r["timing_ms"]["frame"], "p95", "%.1f") << " |\n";
  }
  return md.str();
}

}  // namespace mbfuse
