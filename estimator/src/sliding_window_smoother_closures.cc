// SPDX-License-Identifier: BSD-3-Clause
// The smoother's loop closures: one, or a frame's together with one covariance and one solve
// (docs/estimator.md, "Smoother").
#include <algorithm>

#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/estimator/validation.h"
#include "mbfuse/factors/relative_pose_factor.h"
#include "mbfuse/factors/sqrt_information.h"

namespace mbfuse {

SlidingWindowSmoother::Factor SlidingWindowSmoother::ClosureFactor(
    const RelativePose& closure) const {
  Factor factor;
  factor.cost = RelativePoseFactor::Create(closure.T_from_to,
                                           SqrtInformationFromCovariance(closure.covariance));
  factor.stamps = {closure.t_from_ns, closure.t_to_ns};
  factor.robust = loss_ != nullptr;
  return factor;
}

Verdict SlidingWindowSmoother::AddLoopClosure(const RelativePose& closure) {
  const RelativePose valid = ValidatedRelativePose(closure);
  if (StateIndex(valid.t_from_ns) < 0 || StateIndex(valid.t_to_ns) < 0)
    return Verdict::kTooOld;
  const Verdict verdict = GateAddAndSolve(ClosureFactor(valid));
  mutable_diagnostics().factors_gated += verdict == Verdict::kGated ? 1 : 0;
  return verdict;
}

std::vector<Verdict> SlidingWindowSmoother::AddLoopClosures(
    const std::vector<RelativePose>& closures) {
  std::vector<RelativePose> valid;
  for (const RelativePose& closure : closures)
    valid.push_back(ValidatedRelativePose(closure));  // Throws before anything changes.
  if (valid.size() == 1)
    return {AddLoopClosure(valid[0])};
  std::vector<Verdict> verdicts(valid.size(), Verdict::kTooOld);
  std::vector<std::size_t> in_window;
  std::vector<int64_t> stamps;  // Every state the closures join, once.
  for (std::size_t i = 0; i < valid.size(); ++i) {
    if (StateIndex(valid[i].t_from_ns) < 0 || StateIndex(valid[i].t_to_ns) < 0)
      continue;
    in_window.push_back(i);
    for (const int64_t t_ns : {valid[i].t_from_ns, valid[i].t_to_ns})
      if (std::find(stamps.begin(), stamps.end(), t_ns) == stamps.end())
        stamps.push_back(t_ns);
  }
  if (in_window.empty())
    return verdicts;
  // Each closure is gated against the window as it was before any of them (their joint
  // covariance, taken once), not against the others: a frame's closures are gated as a set.
  const std::optional<Eigen::MatrixXd> P = JointCovariance(stamps);
  std::vector<Factor> accepted;
  std::vector<std::size_t> accepted_index;
  for (const std::size_t i : in_window) {
    if (!P) {
      verdicts[i] = Verdict::kSolveFailed;
      continue;
    }
    Factor factor = ClosureFactor(valid[i]);
    std::vector<Eigen::Index> at;  // Each stamp's block in P.
    for (const int64_t t_ns : factor.stamps)
      at.push_back(6 * (std::find(stamps.begin(), stamps.end(), t_ns) - stamps.begin()));
    Eigen::MatrixXd P_pair(12, 12);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) P_pair.block<6, 6>(6 * a, 6 * b) = P->block<6, 6>(at[a], at[b]);
    verdicts[i] = GateWith(factor, P_pair);
    mutable_diagnostics().factors_gated += verdicts[i] == Verdict::kGated ? 1 : 0;
    if (verdicts[i] == Verdict::kAccepted) {
      accepted.push_back(std::move(factor));
      accepted_index.push_back(i);
    }
  }
  if (accepted.empty())
    return verdicts;
  for (Factor& factor : accepted) factors_.push_back(std::move(factor));
  if (!Solve()) {
    factors_.resize(factors_.size() - accepted_index.size());
    for (const std::size_t i : accepted_index) verdicts[i] = Verdict::kSolveFailed;
    return verdicts;
  }
  UpdateLatestCovariance();
  return verdicts;
}

}  // namespace mbfuse
