// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/localization/localizer.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "mbfuse/common/stopwatch.h"
#include "mbfuse/estimator/chi_squared.h"
#include "search_work.h"

namespace mbfuse {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

double AngleBetween(const Pose3& a, const Pose3& b) {
  return a.rotation().angularDistance(b.rotation());
}

}  // namespace

DepthCheckOptions CoarseDepthCheck() {
  DepthCheckOptions options;
  options.grid_step_px = 24;
  options.min_compared = 40;
  options.along_face_normal = true;
  // Reliefs the model flattens (door recesses, up to 0.15 m as mbfuse_tin2poly leaves them) are
  // within 3 sigma: a pose in front of a recessed door is not "seeing through" the model.
  options.noise.model_tolerance_m = 0.05;
  return options;
}

DepthAlignmentOptions CoarseDepthAlignment() {
  DepthAlignmentOptions options;
  options.grid_step_px = 20;
  options.min_points = 60;
  // The search scores its hypotheses by how well they fit: a misfit is a low score, not no fix.
  options.max_rms_sigmas = 0.0;  // Not checked.
  options.min_model_share = 0.0;
  return options;
}

bool Contradicts(const Pose3& estimate,
                 const Matrix6d& estimate_covariance,
                 const Pose3& found,
                 const Matrix6d& found_covariance,
                 double quantile) {
  const Vector6d difference = PoseMinus(found, estimate);
  const Eigen::LDLT<Matrix6d> both(estimate_covariance + found_covariance);
  return difference.dot(both.solve(difference)) > ChiSquaredQuantile(6, quantile);
}

const char* ToString(LocalizationState state) {
  switch (state) {
    case LocalizationState::kSearching:
      return "searching";
    case LocalizationState::kAmbiguous:
      return "ambiguous";
    case LocalizationState::kFound:
      return "found";
  }
  return "unknown";
}

Localizer::Localizer(const PolygonModel& model,
                     const ModelSurface& surface,
                     const PinholeCamera& camera,
                     const LocalizerOptions& options)
    : surface_(surface),
      camera_(camera),
      options_(options),
      layout_(AnalyseModel(model)),
      parts_(model, surface, options.edges_within_m) {
  options_.edges.skip_faces_out_of_view = parts_.cuts();  // A small model: as it always was.
}

void Localizer::Start(const std::optional<SearchRegion>& region) {
  region_ = region;
  hypotheses_.clear();
  pending_.clear();
  search_.reset();
  reference_ = Hypothesis();
  frames_since_search_ = 0;
}

Matrix6d Localizer::ResolutionCovariance() const {
  Vector6d sigmas;
  sigmas << Eigen::Vector3d::Constant(options_.sigma_position_m),
      Eigen::Vector3d::Constant(options_.sigma_rotation_rad);
  return sigmas.cwiseAbs2().asDiagonal();
}

bool Localizer::Duplicate(const Pose3& a, const Pose3& b) const {
  return (a.translation() - b.translation()).norm() < options_.distinct_m &&
         AngleBetween(a, b) < options_.distinct_deg * kDegToRad;
}

double Localizer::SlideToEdges(const EdgeDistanceImage& edges,
                               const PolygonModel& part,
                               Pose3* T,
                               const Eigen::Vector3d& along,
                               double half_range_m,
                               double step_m,
                               double truncate_px) const {
  const int n = static_cast<int>(std::lround(half_range_m / step_m));
  double best_cost = INFINITY;
  int best_k = 0;
  // From the centre out, so that equal costs keep the smallest move.
  for (int i = 0; i <= 2 * n; ++i) {
    const int k = (i % 2 == 0 ? 1 : -1) * ((i + 1) / 2);
    const Pose3 moved(T->translation() + k * step_m * along, T->rotation());
    const EdgeFit fit =
        FitEdges(edges, part, surface_, camera_, moved, truncate_px, options_.edges);
    if (fit.samples > 0 && fit.mean_distance_px < best_cost) {
      best_cost = fit.mean_distance_px;
      best_k = k;
    }
  }
  *T = Pose3(T->translation() + best_k * step_m * along, T->rotation());
  return best_cost;
}

void Localizer::Refine(const RgbdFrame& frame,
                       const EdgeDistanceImage& edges,
                       Hypothesis* h) const {
  const DepthAlignment aligned =
      AlignDepthToModel(surface_, frame.depth_m, camera_, h->T_M_C, options_.alignment, 0.3);
  Eigen::Vector3d along = h->along_M;
  bool slide = true;
  if (aligned.ok) {
    h->T_M_C = aligned.T_M_C;
    // The planes leave the weakest position direction to the edges (along a corridor).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(
        aligned.information.topLeftCorner<3, 3>());
    along = eigen.eigenvectors().col(0);
    slide = aligned.rank < 6;
  }
  // The slides move it centimetres: the faces around the aligned pose serve them all.
  const std::shared_ptr<const PolygonModel> part = parts_.Around(h->T_M_C.translation());
  if (slide) {
    // A new candidate may be a few centimetres off along it; a followed one only what the
    // odometry drifted since the last frame.
    if (h->frames == 0)
      SlideToEdges(edges, *part, &h->T_M_C, along, 0.06, 0.02, 10.0);
    SlideToEdges(edges, *part, &h->T_M_C, along, 0.015, 0.005, 4.0);
    h->along_M = along;
  }
  const DepthAgreement depth =
      CheckDepth(surface_, frame.depth_m, camera_, h->T_M_C, options_.depth);
  const EdgeFit fit =
      FitEdges(edges, *part, surface_, camera_, h->T_M_C, 4.0, options_.edges, true);
  h->depth = depth.checked(options_.depth) ? depth.score() : 0.0;
  h->edges = fit.fraction();
  h->explained = fit.explained_fraction();
  h->score_sum += (h->depth + h->edges + h->explained) / 3.0;
  ++h->frames;
}

void Localizer::RefinePending(const RgbdFrame& frame, const EdgeDistanceImage& edges) {
  const size_t count = std::min(pending_.size(), static_cast<size_t>(options_.refine_per_frame));
  for (size_t k = 0; k < count; ++k) {
    Hypothesis h = pending_.front();
    pending_.pop_front();
    SlideToEdges(
        edges, *parts_.Around(h.T_M_C.translation()), &h.T_M_C, h.along_M, 0.12, 0.04, 15.0);
    Refine(frame, edges, &h);
    const bool known =
        std::any_of(hypotheses_.begin(), hypotheses_.end(), [&](const Hypothesis& o) {
          return Duplicate(o.T_M_C, h.T_M_C) && o.mean() >= h.mean();
        });
    if (known)
      continue;
    // A better refinement of a known pose replaces it.
    hypotheses_.erase(
        std::remove_if(hypotheses_.begin(),
                       hypotheses_.end(),
                       [&](const Hypothesis& o) { return Duplicate(o.T_M_C, h.T_M_C); }),
        hypotheses_.end());
    hypotheses_.push_back(h);
  }
}

Matrix6d Localizer::WeakCovariance() const {
  Vector6d weak;
  weak << Eigen::Vector3d::Constant(options_.unobserved_sigma_position_m),
      Eigen::Vector3d::Constant(options_.unobserved_sigma_rotation_rad);
  return weak.cwiseAbs2().asDiagonal();
}

Matrix6d Localizer::WinnerCovariance(const RgbdFrame& frame, const Pose3& T_M_C) const {
  Matrix6d information = WeakCovariance().inverse();
  // What the depth observes at the winner. The pose stays as it was followed: aligned again on a
  // finer grid it came out worse on door_sweep (first-pose errors 0.6 -> 1.5 cm, measured).
  try {
    const DepthAlignment aligned =
        AlignDepthToModel(surface_, frame.depth_m, camera_, T_M_C, options_.alignment, 0.05);
    if (aligned.ok)
      information += aligned.information;
  } catch (const std::exception&) {
    // Then only the weak covariance.
  }
  const Matrix6d covariance = information.inverse() + ResolutionCovariance();
  return 0.5 * (covariance + covariance.transpose());
}

void Localizer::Decide(LocalizationStep* step) {
  // hypotheses_ is sorted by mean score. Within a region the prior only breaks ties: the best
  // inside must also be the best anywhere. One outside that stays better means the region is wrong
  // (a kidnap, or an estimate worse than its covariance says), and the region grows.
  const Hypothesis* best = nullptr;
  const Hypothesis* second = nullptr;
  const Hypothesis* outside = nullptr;
  for (const Hypothesis& h : hypotheses_) {
    const bool in = !region_ || region_->Contains(h.T_M_C);
    if (!in) {
      if (!outside)
        outside = &h;
    } else if (!best) {
      best = &h;
    } else if (!second) {
      second = &h;
    }
  }
  if (region_ && pending_.empty() && !search_ &&
      (!best || (best && outside && outside->frames >= options_.min_frames &&
                 best->frames >= options_.min_frames && outside->mean() > best->mean()))) {
    region_->radius_m *= 2.0;
    region_->yaw_tolerance_rad = std::min(M_PI, 2.0 * region_->yaw_tolerance_rad);
    if (region_->radius_m > layout_.diagonal_m())
      region_.reset();
    step->widened = true;
  }
  if (!best) {
    step->state =
        hypotheses_.empty() ? LocalizationState::kSearching : LocalizationState::kAmbiguous;
    return;
  }
  step->best_score = best->mean();
  step->second_score = std::max(second ? second->mean() : 0.0, outside ? outside->mean() : 0.0);
  const bool clear =
      (!second || best->mean() - second->mean() >= options_.decide_margin) &&
      (!outside || (region_ ? outside->mean() <= best->mean()
                            : best->mean() - outside->mean() >= options_.decide_margin));
  // Not while candidates wait or a search runs: the true pose may be among them.
  const bool found = pending_.empty() && !search_ && best->frames >= options_.min_frames &&
                     best->mean() >= options_.min_score && clear;
  step->state = found ? LocalizationState::kFound : LocalizationState::kAmbiguous;
  if (found)
    step->winner = best->T_M_C;
}

LocalizationStep Localizer::Step(const RgbdFrame& frame,
                                 const std::optional<Pose3>& motion,
                                 const std::optional<Pose3>& reference) {
  const Stopwatch timer;
  LocalizationStep step;
  if (frame.depth_m.type() != CV_32FC1 || frame.depth_m.cols != camera_.width ||
      frame.depth_m.rows != camera_.height || frame.bgr.empty()) {
    step.why = "no depth or image of the camera's size";
    step.hypotheses = static_cast<int>(hypotheses_.size());
    step.state =
        hypotheses_.empty() ? LocalizationState::kSearching : LocalizationState::kAmbiguous;
    return step;
  }
  try {
    const EdgeDistanceImage edges(frame.bgr, options_.edges);
    for (Hypothesis& h : hypotheses_) {
      if (motion)
        h.T_M_C = h.T_M_C * *motion;
      Refine(frame, edges, &h);
    }
    for (Hypothesis& h : pending_) {
      if (motion)
        h.T_M_C = h.T_M_C * *motion;
    }
    if (region_ && motion)
      region_->predicted_T_M_C = region_->predicted_T_M_C * *motion;
    // Followed hypotheses may run into each other: keep the better of two.
    std::sort(hypotheses_.begin(), hypotheses_.end(), [](const Hypothesis& a, const Hypothesis& b) {
      return a.mean() > b.mean();
    });
    std::vector<Hypothesis> kept;
    for (const Hypothesis& h : hypotheses_) {
      if (std::none_of(kept.begin(), kept.end(), [&](const Hypothesis& k) {
            return Duplicate(k.T_M_C, h.T_M_C);
          }))
        kept.push_back(h);
    }
    hypotheses_ = std::move(kept);
    if (search_ && motion)
      search_->MoveBy(*motion);
    if (!search_ && pending_.empty() &&
        (hypotheses_.empty() || ++frames_since_search_ >= options_.search_every_frames)) {
      step.candidates = BeginSearch(frame, edges, &step);
      step.searched = true;
      frames_since_search_ = 0;
    }
    if (search_)
      ContinueSearch(&step);
    RefinePending(frame, edges);
    if (reference) {
      // Refined from the caller's pose each frame (not followed: the caller's estimate moves on).
      Hypothesis h = reference_;
      h.T_M_C = *reference;
      Refine(frame, edges, &h);
      reference_ = h;
    }
  } catch (const std::exception& e) {
    step.why = e.what();
  }
  std::sort(hypotheses_.begin(), hypotheses_.end(), [](const Hypothesis& a, const Hypothesis& b) {
    return a.mean() > b.mean();
  });
  if (!hypotheses_.empty()) {
    const double floor = hypotheses_.front().mean() - options_.drop_margin;
    hypotheses_.erase(std::remove_if(hypotheses_.begin(),
                                     hypotheses_.end(),
                                     [&](const Hypothesis& h) { return h.mean() < floor; }),
                      hypotheses_.end());
    if (static_cast<int>(hypotheses_.size()) > options_.max_hypotheses)
      hypotheses_.resize(static_cast<size_t>(options_.max_hypotheses));
  }
  step.hypotheses = static_cast<int>(hypotheses_.size());
  if (reference_.frames > 0)
    step.reference_score = reference_.mean();
  Decide(&step);
  if (step.winner)
    step.winner_covariance = WinnerCovariance(frame, *step.winner);
  step.time_ms = timer.ElapsedMs();
  return step;
}

}  // namespace mbfuse
