// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/common/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mbfuse {

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (rank - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

SampleSummary Summarize(const std::vector<double>& values) {
  SampleSummary summary;
  if (values.empty()) {
    return summary;
  }
  summary.count = static_cast<int>(values.size());
  summary.mean = std::accumulate(values.begin(), values.end(), 0.0) / summary.count;
  summary.median = Percentile(values, 50.0);
  summary.p95 = Percentile(values, 95.0);
  summary.max = *std::max_element(values.begin(), values.end());
  double sum_sq = 0.0;
  for (const double v : values) {
    sum_sq += v * v;
  }
  summary.rmse = std::sqrt(sum_sq / summary.count);
  return summary;
}

}  // namespace mbfuse
