// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// What the recursive filters (FilterFuser, InertialFilterFuser) do alike with their history of
// steps: find a late pose's step and keep each step's poses in stamp order.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "mbfuse/estimator/types.h"

namespace mbfuse::filter_history {

/// The index of the step nearest t_ns (steps sorted by time, at least one; the earlier on a tie).
template <typename Steps>
std::size_t NearestStep(const Steps& steps, int64_t t_ns) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < steps.size(); ++i) {
    if (std::abs(steps[i].t_ns - t_ns) < std::abs(steps[k].t_ns - t_ns)) {
      k = i;
    }
  }
  return k;
}

/// Inserts a pose in stamp order; among equal stamps, in arrival order.
inline void InsertByStamp(const AbsolutePose& measurement, std::vector<AbsolutePose>* applied) {
  const auto position =
      std::upper_bound(applied->begin(),
                       applied->end(),
                       measurement.t_ns,
                       [](int64_t t_ns, const AbsolutePose& other) { return t_ns < other.t_ns; });
  applied->insert(position, measurement);
}

}  // namespace mbfuse::filter_history
