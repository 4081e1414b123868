// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/common/stamp_association.h"

#include <algorithm>
#include <cstdlib>
#include <tuple>

namespace mbfuse {

std::vector<std::pair<size_t, size_t>> AssociateStamps(const std::vector<int64_t>& a,
                                                       const std::vector<int64_t>& b,
                                                       int64_t max_difference_ns) {
  // Candidate pairs within the window (both lists are sorted in TUM files, but do not rely on it
  // for correctness: sort b's indices by stamp and scan a window).
  std::vector<size_t> b_order(b.size());
  for (size_t j = 0; j < b.size(); ++j) b_order[j] = j;
  std::sort(b_order.begin(), b_order.end(), [&](size_t x, size_t y) { return b[x] < b[y]; });
  std::vector<std::tuple<int64_t, size_t, size_t>> candidates;
  for (size_t i = 0; i < a.size(); ++i) {
    auto it = std::lower_bound(
        b_order.begin(), b_order.end(), a[i] - max_difference_ns + 1, [&](size_t j, int64_t t) {
          return b[j] < t;
        });
    for (; it != b_order.end() && b[*it] < a[i] + max_difference_ns; ++it) {
      candidates.emplace_back(std::llabs(a[i] - b[*it]), i, *it);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> used_a(a.size(), false);
  std::vector<bool> used_b(b.size(), false);
  std::vector<std::pair<size_t, size_t>> pairs;
  for (const auto& [difference, i, j] : candidates) {
    if (used_a[i] || used_b[j])
      continue;
    used_a[i] = used_b[j] = true;
    pairs.emplace_back(i, j);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace mbfuse
