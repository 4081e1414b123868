// SPDX-License-Identifier: BSD-3-Clause
// The localizer's search for new candidates, spread over frames where the building is big: the
// candidates from one frame's planes, cut by the coarse depth check and ranked by a blurred edge
// fit against that frame, as far as each frame's budget goes (docs/localization.md).
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "mbfuse/localization/localizer.h"
#include "search_work.h"

namespace mbfuse {

Localizer::~Localizer() = default;

int Localizer::BeginSearch(const RgbdFrame& frame,
                           const EdgeDistanceImage& edges,
                           LocalizationStep* step) {
  const ScenePlanes planes = FindScenePlanes(frame.depth_m, camera_, options_.planes);
  if (!planes.floor) {
    step->why = "no floor in view";
    return 0;
  }
  if (planes.walls.empty()) {
    step->why = "no wall in view";
    return 0;
  }
  std::vector<PoseCandidate> candidates = GenerateCandidates(planes, layout_, options_.candidates);
  const int generated = static_cast<int>(candidates.size());
  if (candidates.empty()) {
    step->why = "no candidate pose";
    return generated;
  }
  search_ = std::make_unique<SearchWork>(frame.depth_m, edges, std::move(candidates));
  return generated;
}

void Localizer::ContinueSearch(LocalizationStep* step) {
  SearchWork& s = *search_;
  // The cheap cut: the model's depth from each candidate on a coarse grid of rays.
  DepthCheckOptions coarse = options_.depth;
  coarse.grid_step_px = options_.coarse_grid_px;
  coarse.min_compared = std::max(10, options_.depth.min_compared / 8);
  const size_t coarse_end =
      std::min(s.candidates.size(),
               s.coarse_done + static_cast<size_t>(std::max(1, options_.coarse_checks_per_frame)));
  for (; s.coarse_done < coarse_end; ++s.coarse_done) {
    const size_t i = s.coarse_done;
    const DepthAgreement a =
        CheckDepth(surface_, s.depth_m, camera_, s.candidates[i].T_M_C, coarse);
    if (!a.checked(coarse))
      continue;
    s.coarse_score[i] = static_cast<double>(a.agree - 2 * a.farther) / a.compared;
    s.best = std::max(s.best, s.coarse_score[i]);
  }
  if (s.coarse_done < s.candidates.size())
    return;  // On at the next frame.
  if (s.best < options_.min_score) {
    step->why = "nothing fits the depth";
    search_.reset();
    return;
  }
  // The blurred edge fit of those that passed, each costing its part's faces of the budget.
  EdgeFitOptions sparse = options_.edges;
  sparse.sample_step_px *= 2.0;  // A blurred fit needs fewer samples.
  long faces_left = std::max(1, options_.edge_faces_per_frame);
  for (; s.edges_done < s.candidates.size() && faces_left > 0; ++s.edges_done) {
    const size_t i = s.edges_done;
    if (s.coarse_score[i] < s.best - options_.coarse_margin)
      continue;
    const Pose3& T_M_C = s.candidates[i].T_M_C;
    const std::shared_ptr<const PolygonModel> part = parts_.Around(T_M_C.translation());
    const EdgeFit fit =
        FitEdges(s.edges, *part, surface_, camera_, T_M_C, options_.coarse_truncate_px, sparse);
    s.by_edges.emplace_back(fit.mean_distance_px, i);
    faces_left -= static_cast<long>(part->faces.size());
  }
  if (s.edges_done < s.candidates.size())
    return;
  std::sort(s.by_edges.begin(), s.by_edges.end());
  // The best everywhere, and within a region the best inside it too: they compete. Refined over
  // the next frames (followed with the camera meanwhile), a few a frame, from where the camera
  // is now.
  pending_.clear();
  int inside = 0;
  for (const auto& [cost, i] : s.by_edges) {
    const Pose3 T_M_C = s.moved ? s.candidates[i].T_M_C * s.since : s.candidates[i].T_M_C;
    const bool in = region_ && region_->Contains(T_M_C);
    if (static_cast<int>(pending_.size()) < options_.refine_candidates ||
        (in && inside < options_.refine_candidates / 2)) {
      Hypothesis h;
      h.T_M_C = T_M_C;
      h.along_M = s.candidates[i].along_M;
      pending_.push_back(h);
      inside += in;
    }
  }
  search_.reset();
}

}  // namespace mbfuse
