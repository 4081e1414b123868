// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/consistency.h"

#include <cmath>
#include <map>

#include <Eigen/Cholesky>

#include "mbfuse/common/statistics.h"
#include "mbfuse/evaluation/association.h"
#include "mbfuse/evaluation/trajectory_metrics.h"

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
    double sum = 0.0;
    for (double n : nees) sum += n;
    nlohmann::json out = {{"frames", matched}, {"confidently_wrong_frames", confidently_wrong}};
    if (!nees.empty()) {
      out["nees_mean"] = sum / nees.size();
      out["nees_median"] = Percentile(nees, 50.0);
    }
    return out;
  }
};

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
  nlohmann::json by_lag = nlohmann::json::object();
  for (const int lag : {1, 2, 5, 10, 30}) {
    double lagged = 0.0, now_sq = 0.0, before_sq = 0.0;
    int pairs = 0;
    for (const auto& [frame, w] : whitened) {
      const auto before = whitened.find(frame - lag);
      if (before == whitened.end())
        continue;
      lagged += w.dot(before->second);
      now_sq += w.squaredNorm();
      before_sq += before->second.squaredNorm();
      ++pairs;
    }
    if (lag == 1)
      out["consecutive_pairs"] = pairs;
    if (pairs == 0 || now_sq <= 0.0 || before_sq <= 0.0)
      continue;
    const double correlation = lagged / std::sqrt(now_sq * before_sq);
    by_lag[std::to_string(lag)] = correlation;
    if (lag == 1)
      out["lag1_correlation"] = correlation;
  }
  out["correlation_by_lag"] = by_lag;
  return out;
}

}  // namespace mbfuse
