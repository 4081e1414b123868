// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/consistency.h"

#include <cmath>
#include <map>

#include <Eigen/Cholesky>

#include "mbfuse/common/statistics.h"
#include "mbfuse/estimator/chi_squared.h"
#include "mbfuse/evaluation/association.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/factors/partial_absolute_pose_factor.h"

namespace mbfuse {
namespace {

struct ClassErrors {
  std::vector<double> nees;
  int matched = 0;
  int confidently_wrong = 0;

  void Add(double nees_value, double position_error_m) {
    ++matched;
    if (nees_value >= 0.0)
      nees.push_back(nees_value);
    confidently_wrong += position_error_m > kConfidentlyWrongM &&
                         (nees_value < 0.0 || nees_value > kChiSquared6Quantile999);
  }

  nlohmann::json Json() const {
    nlohmann::json out = {{"frames", matched}, {"confidently_wrong_frames", confidently_wrong}};
    if (!nees.empty()) {
      const SampleSummary summary = Summarize(nees);
      out["nees_mean"] = summary.mean;
      out["nees_median"] = summary.median;
    }
    return out;
  }
};

/// The correlation of whitened errors pooled over the pairs `lag` frames apart that `pair` gives
/// (the newer's and the older's error, seen along the same directions); nullopt without a pair.
template <typename Pair>
std::optional<double> LaggedCorrelation(const std::vector<int>& frames,
                                        int lag,
                                        Pair pair,
                                        int* pairs_out) {
  double lagged = 0.0, now_sq = 0.0, before_sq = 0.0;
  int pairs = 0;
  for (const int frame : frames) {
    Eigen::VectorXd now, before;
    if (!pair(frame, frame - lag, &now, &before))
      continue;
    lagged += now.dot(before);
    now_sq += now.squaredNorm();
    before_sq += before.squaredNorm();
    ++pairs;
  }
  if (pairs_out)
    *pairs_out = pairs;
  if (pairs == 0 || now_sq <= 0.0 || before_sq <= 0.0)
    return std::nullopt;
  return lagged / std::sqrt(now_sq * before_sq);
}

/// `consecutive_pairs`, `correlation_by_lag` (lags 1, 2, 5, 10 and 30 frames) and
/// `lag1_correlation` of the pairs `pair` gives, into `out`.
template <typename Pair>
void AddCorrelationsByLag(const std::vector<int>& frames, Pair pair, nlohmann::json* out) {
  nlohmann::json by_lag = nlohmann::json::object();
  for (const int lag : {1, 2, 5, 10, 30}) {
    int pairs = 0;
    const std::optional<double> correlation = LaggedCorrelation(frames, lag, pair, &pairs);
    if (lag == 1)
      (*out)["consecutive_pairs"] = pairs;
    if (!correlation)
      continue;
    by_lag[std::to_string(lag)] = *correlation;
    if (lag == 1)
      (*out)["lag1_correlation"] = *correlation;
  }
  (*out)["correlation_by_lag"] = by_lag;
}

}  // namespace

std::string ConsistencyClass(const PipelineFrame& f) {
  const std::string held_by = f.HeldBy();
  if (held_by == "depth" && f.alignment)
    return "depth_rank" + std::to_string(f.alignment->rank);
  return held_by;
}

nlohmann::json ConsistencyReport(const std::vector<HeldEstimate>& online,
                                 const std::vector<StampedPose>& truth,
                                 int64_t max_difference_ns) {
  if (truth.empty())
    return nlohmann::json::object();
  ClassErrors all;
  std::map<std::string, ClassErrors> by_class;
  for (const HeldEstimate& held : online) {
    const std::optional<PoseError> error =
        ErrorAgainstTruth(held.estimate, truth, max_difference_ns);
    if (!error)
      continue;
    const double nees = Nees(error->tangent, held.estimate.covariance);
    all.Add(nees, error->position_m);
    by_class[held.held_by].Add(nees, error->position_m);
  }
  nlohmann::json classes = nlohmann::json::object();
  for (const auto& [name, errors] : by_class) classes[name] = errors.Json();
  return {{"all", all.Json()}, {"by_held_by", classes}};
}

nlohmann::json TrackerErrorReport(const std::vector<TrackedPose>& tracked,
                                  const std::vector<StampedPose>& truth,
                                  int64_t max_difference_ns) {
  if (truth.empty())
    return nlohmann::json::object();
  ClassErrors errors;
  std::map<int, Vector6d> whitened;  // By frame.
  Vector6d sum = Vector6d::Zero();
  for (const TrackedPose& t : tracked) {
    const std::optional<PoseError> error = ErrorAgainstTruth(t.pose, truth, max_difference_ns);
    const Eigen::LLT<Matrix6d> llt(t.pose.covariance);
    if (!error || llt.info() != Eigen::Success)
      continue;
    const Vector6d w = llt.matrixL().solve(error->tangent);
    errors.Add(w.squaredNorm(), error->position_m);
    whitened[t.frame] = w;
    sum += w;
  }
  nlohmann::json out = errors.Json();
  if (whitened.empty())
    return out;
  // The whitened errors' mean, per axis of the tangent (position, rotation): a bias the tracker
  // keeps over the run shows here and in correlations that do not fall off with the lag.
  const Vector6d mean = sum / static_cast<double>(whitened.size());
  out["whitened_mean"] = std::vector<double>(mean.data(), mean.data() + 6);
  std::vector<int> frames;
  for (const auto& [frame, w] : whitened) frames.push_back(frame);
  const auto pair = [&](int now, int before, Eigen::VectorXd* w_now, Eigen::VectorXd* w_before) {
    const auto a = whitened.find(now), b = whitened.find(before);
    if (a == whitened.end() || b == whitened.end())
      return false;
    *w_now = a->second;
    *w_before = b->second;
    return true;
  };
  AddCorrelationsByLag(frames, pair, &out);
  return out;
}

nlohmann::json DepthFixErrorReport(const std::vector<DepthFix>& fixes,
                                   const std::vector<StampedPose>& truth,
                                   int64_t max_difference_ns) {
  if (truth.empty())
    return nlohmann::json::object();
  struct Seen {
    Vector6d error;  ///< PoseMinus(truth, fix): the factor's e at the true state.
    Eigen::Matrix<double, Eigen::Dynamic, 6> S;
  };
  std::map<int, Seen> seen;  // By frame.
  std::vector<double> nees_per_rank;
  std::map<std::string, int> by_rank;
  int outside_999 = 0;
  for (const DepthFix& fix : fixes) {
    const std::optional<PoseError> error =
        ErrorAgainstTruth({fix.t_ns, fix.T_M_C, Matrix6d::Identity()}, truth, max_difference_ns);
    if (!error || fix.rank < 1)
      continue;
    const double nees = error->tangent.dot(fix.information * error->tangent);
    nees_per_rank.push_back(nees / fix.rank);
    outside_999 += nees > ChiSquaredQuantile(fix.rank, 0.999);
    ++by_rank[std::to_string(fix.rank)];
    seen[fix.frame] = {error->tangent, SqrtOfSingularInformation(fix.information)};
  }
  nlohmann::json out = {
      {"fixes", nees_per_rank.size()}, {"by_rank", by_rank}, {"outside_999_frames", outside_999}};
  if (nees_per_rank.empty())
    return out;
  const SampleSummary summary = Summarize(nees_per_rank);
  out["nees_per_rank_mean"] = summary.mean;
  out["nees_per_rank_median"] = summary.median;
  std::vector<int> frames;
  for (const auto& [frame, s] : seen) frames.push_back(frame);
  const auto pair = [&](int now, int before, Eigen::VectorXd* w_now, Eigen::VectorXd* w_before) {
    const auto a = seen.find(now), b = seen.find(before);
    if (a == seen.end() || b == seen.end() || a->second.S.rows() != b->second.S.rows())
      return false;
    *w_now = a->second.S * a->second.error;
    *w_before = a->second.S * b->second.error;
    return true;
  };
  AddCorrelationsByLag(frames, pair, &out);
  return out;
}

}  // namespace mbfuse
