// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace mbfuse {

/// Pairs of indices (i into a, j into b) with |a_i - b_j| < max_difference_ns, chosen as TUM's
/// associate.py does: closest pairs first, each stamp used once; returned in order of a. Neither
/// list needs to be sorted. The one stamp association of the project: colour with depth images,
/// and estimates with ground truth (evaluation/association.h).
std::vector<std::pair<size_t, size_t>> AssociateStamps(const std::vector<int64_t>& a,
                                                       const std::vector<int64_t>& b,
                                                       int64_t max_difference_ns);

}  // namespace mbfuse
