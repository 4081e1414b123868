// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

namespace mbfuse {

/// Summary of a sample, as every benchmark reports it.
struct SampleSummary {
  int count = 0;
  double mean = 0.0;
  double median = 0.0;
  double p95 = 0.0;
  double max = 0.0;
  double rmse = 0.0;  ///< sqrt(mean(x^2)).
};

/// Percentile p in [0, 100] with linear interpolation between order statistics (numpy's default).
/// 0 for an empty sample.
double Percentile(std::vector<double> values, double p);
SampleSummary Summarize(const std::vector<double>& values);

}  // namespace mbfuse
