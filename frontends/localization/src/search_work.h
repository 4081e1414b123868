// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mbfuse/localization/localizer.h"

namespace mbfuse {

/// A search under way (localizer_search.cc).
struct Localizer::SearchWork {
  SearchWork(cv::Mat depth, EdgeDistanceImage frame_edges, std::vector<PoseCandidate> poses)
      : depth_m(std::move(depth)),
        edges(std::move(frame_edges)),
        candidates(std::move(poses)),
        coarse_score(candidates.size(), -INFINITY) {}

  cv::Mat depth_m;          // The search frame's (shared, not copied: nobody writes to it).
  EdgeDistanceImage edges;  // Its edges.
  std::vector<PoseCandidate> candidates;
  Pose3 since;         // The camera's motion from the search frame to the current one...
  bool moved = false;  // ...if any was given.
  // The coarse depth check: each candidate's score (-inf where it could not be checked).
  std::vector<double> coarse_score;
  size_t coarse_done = 0;
  double best = -INFINITY;
  // The blurred edge fit of those within the margin of the best: (mean distance, candidate).
  std::vector<std::pair<double, size_t>> by_edges;
  size_t edges_done = 0;

  void MoveBy(const Pose3& motion) {
    since = since * motion;
    moved = true;
  }
};

}  // namespace mbfuse
