// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/sliding_window_smoother.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <ceres/iteration_callback.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "mbfuse/estimator/validation.h"
#include "mbfuse/factors/absolute_pose_factor.h"
#include "mbfuse/factors/pose3_manifold.h"
#include "mbfuse/factors/relative_pose_factor.h"
#include "mbfuse/factors/sqrt_information.h"
#include "smoother_blocks.h"

namespace mbfuse {

using smoother_blocks::BlockOf;
using smoother_blocks::PoseOf;
using smoother_blocks::VectorOf;

namespace {

// Ends a solve once a successful iteration lowers the cost (half the whitened chi-squared) by less
// than an absolute amount: an absolute criterion, unlike Ceres's relative function tolerance,
// which a large window's cost would loosen.
class StopOnSmallCostChange final : public ceres::IterationCallback {
 public:
  explicit StopOnSmallCostChange(double min_cost_change) : min_cost_change_(min_cost_change) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    return summary.iteration > 0 && summary.step_is_successful &&
                   summary.cost_change < min_cost_change_
               ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
               : ceres::SOLVER_CONTINUE;
  }

 private:
  double min_cost_change_;
};

SmootherOptions Validated(const SmootherOptions& smoother) {
  std::string why;
  if (!smoother.IsValid(&why)) {
    throw std::invalid_argument("SmootherOptions: " + why);
  }
  return smoother;
}

}  // namespace

SlidingWindowSmoother::SlidingWindowSmoother(const FuserOptions& options,
                                             const SmootherOptions& smoother)
    : FuserBase(options), smoother_(Validated(smoother)) {
  if (smoother_.huber_threshold > 0.0) {
    loss_ = std::make_unique<ceres::HuberLoss>(smoother_.huber_threshold);
  }
}

std::optional<PoseEstimate> SlidingWindowSmoother::Latest() const {
  if (states_.empty()) {
    return std::nullopt;
  }
  return MakeEstimate(states_.back().t_ns, PoseOf(states_.back().x), latest_covariance_);
}

std::vector<PoseEstimate> SlidingWindowSmoother::Trajectory() const {
  std::vector<PoseEstimate> trajectory = history_;
  for (const State& state : states_) {
    trajectory.push_back(MakeEstimate(state.t_ns, PoseOf(state.x), state.filtered_covariance));
  }
  return trajectory;
}

std::optional<Matrix6d> SlidingWindowSmoother::Covariance(int64_t t_ns) const {
  if (StateIndex(t_ns) < 0) {
    return std::nullopt;
  }
  const std::optional<Eigen::MatrixXd> covariance = JointCovariance({t_ns});
  if (!covariance) {
    return std::nullopt;
  }
  return Matrix6d(*covariance);
}

Verdict SlidingWindowSmoother::AddFactor(int64_t t_ns, std::unique_ptr<ceres::CostFunction> cost) {
  const int index = StateIndex(t_ns);
  if (index < 0) {
    throw std::invalid_argument("AddFactor: no window state at t=" + std::to_string(t_ns) + " ns");
  }
  if (cost == nullptr || cost->parameter_block_sizes() != std::vector<int32_t>{kPoseSize}) {
    throw std::invalid_argument("AddFactor: the factor must have exactly one Pose3 block (7)");
  }
  Factor factor;
  factor.cost = std::move(cost);
  factor.stamps = {states_[index].t_ns};
  const Verdict verdict = GateAddAndSolve(std::move(factor));
  mutable_diagnostics().factors_gated += verdict == Verdict::kGated ? 1 : 0;
  return verdict;
}

std::vector<int64_t> SlidingWindowSmoother::WindowStamps() const {
  std::vector<int64_t> stamps;
  for (const State& state : states_) {
    stamps.push_back(state.t_ns);
  }
  return stamps;
}

void SlidingWindowSmoother::DoInitialize(int64_t t_ns,
                                         const Pose3& T_M_C,
                                         const Matrix6d& covariance) {
  State first;
  first.t_ns = t_ns;
  first.x = BlockOf(T_M_C);
  first.filtered_covariance = covariance;
  states_.push_back(first);
  Factor prior;
  prior.cost = AbsolutePoseFactor::Create(T_M_C, SqrtInformationFromCovariance(covariance));
  prior.stamps = {t_ns};
  factors_.push_back(std::move(prior));
  latest_covariance_ = covariance;
  if (has_imu()) {
    // Zero velocity and biases, as sure as ImuOptions's initial sigmas.
    factors_.push_back(InitialMotionPrior(t_ns, Vector9d::Zero()));
    SetNewestStateCovariance(smoother_blocks::InitialStateCovariance(covariance, options().imu));
  }
  mutable_diagnostics().window_size = 1;
}

void SlidingWindowSmoother::DoOdometry(const RelativePose& odometry) {
  const State& last = states_.back();
  const Pose3 T_M_last = PoseOf(last.x);
  Pose3 T_M_next = T_M_last * odometry.T_from_to;
  T_M_next.Normalize();
  const Matrix6d F = ComposeJacobianLeft(T_M_last, odometry.T_from_to);
  const Matrix6d G = ComposeJacobianRight(T_M_last, odometry.T_from_to);
  latest_covariance_ =
      F * latest_covariance_ * F.transpose() + G * odometry.covariance * G.transpose();
  latest_covariance_ = 0.5 * (latest_covariance_ + latest_covariance_.transpose()).eval();

  std::vector<Factor> factors(1);
  factors[0].cost = RelativePoseFactor::Create(odometry.T_from_to,
                                               SqrtInformationFromCovariance(odometry.covariance));
  factors[0].stamps = {last.t_ns, odometry.t_to_ns};
  State next;
  if (has_imu()) {
    // The IMU predicts the velocity and biases; odometry, the pose.
    factors.push_back(MotionLink(last, odometry.t_to_ns, &next));
  }
  next.t_ns = odometry.t_to_ns;
  next.x = BlockOf(T_M_next);
  // With an IMU, odometry and the IMU both join the new state: it is fused with them alone (an
  // exact linear update of the newest state; the next solve moves the older ones), not solved.
  const bool updated =
      has_imu() && !smoother_.solve_on_odometry && UpdateNewestState(factors, last, &next);
  next.filtered_covariance = latest_covariance_;
  AppendState(next, std::move(factors), smoother_.solve_on_odometry || (has_imu() && !updated));
}

void SlidingWindowSmoother::AppendState(State next, std::vector<Factor> factors, bool solve) {
  states_.push_back(next);
  for (Factor& factor : factors) {
    factors_.push_back(std::move(factor));
  }
  if (solve && (Solve() || has_imu())) {
    // With an IMU the covariance must come from the window even after a failed solve: no
    // propagation stands in for the IMU factor.
    UpdateLatestCovariance();
  }
  while (OverWindowBounds()) {
    MarginalizeOldest();
  }
  mutable_diagnostics().window_size = static_cast<int>(states_.size());
}

void SlidingWindowSmoother::DoClear() {
  // The IMU's readings stay: they are measurements, not state, and a new start may need them.
  last_absolute_.reset();
  last_partial_.reset();
  latest_state_covariance_.reset();
  newest_pair_covariance_.reset();
  states_.clear();
  factors_.clear();
  history_.clear();
  latest_covariance_.setZero();
  mutable_diagnostics().window_size = 0;
}

int SlidingWindowSmoother::StateIndex(int64_t t_ns) const {
  const auto it =
      std::lower_bound(states_.begin(), states_.end(), t_ns, [](const State& state, int64_t t) {
        return state.t_ns < t;
      });
  return it != states_.end() && it->t_ns == t_ns ? static_cast<int>(it - states_.begin()) : -1;
}

bool SlidingWindowSmoother::OverWindowBounds() const {
  if (states_.size() <= 2) {
    return false;
  }
  if (smoother_.window_size > 0 && static_cast<int>(states_.size()) > smoother_.window_size) {
    return true;
  }
  const auto duration_ns = static_cast<int64_t>(smoother_.window_duration_s * 1e9);
  return duration_ns > 0 && states_.back().t_ns - states_.front().t_ns > duration_ns;
}

std::vector<internal::ResidualTerm> SlidingWindowSmoother::Terms(
    const std::vector<const Factor*>& factors,
    const std::vector<int64_t>& order,
    const std::vector<int64_t>& motion_order) const {
  std::vector<internal::ResidualTerm> terms;
  terms.reserve(factors.size());
  for (const Factor* factor : factors) {
    internal::ResidualTerm term;
    term.cost = factor->cost.get();
    term.loss = factor->robust ? loss_.get() : nullptr;
    for (const int64_t t_ns : factor->stamps) {
      term.poses.push_back(
          static_cast<int>(std::lower_bound(order.begin(), order.end(), t_ns) - order.begin()));
    }
    for (const int64_t t_ns : factor->motion_stamps) {
      term.motions.push_back(static_cast<int>(
          std::lower_bound(motion_order.begin(), motion_order.end(), t_ns) - motion_order.begin()));
    }
    terms.push_back(std::move(term));
  }
  return terms;
}

std::vector<internal::MotionBlock> SlidingWindowSmoother::MotionValues(
    const std::vector<int64_t>& stamps) const {
  std::vector<internal::MotionBlock> values;
  values.reserve(stamps.size());
  for (const int64_t t_ns : stamps) {
    values.push_back(states_[StateIndex(t_ns)].motion);
  }
  return values;
}

std::optional<internal::Linearization> SlidingWindowSmoother::LinearizeWindow() const {
  std::vector<internal::PoseBlock> values;
  for (const State& state : states_) {
    values.push_back(state.x);
  }
  std::vector<const Factor*> all;
  all.reserve(factors_.size());
  for (const Factor& factor : factors_) {
    all.push_back(&factor);
  }
  const std::vector<int64_t> order = WindowStamps();
  const std::vector<int64_t> motion_order = has_imu() ? order : std::vector<int64_t>();
  return internal::Linearize(Terms(all, order, motion_order), values, MotionValues(motion_order));
}

std::optional<Eigen::MatrixXd> SlidingWindowSmoother::JointCovariance(
    const std::vector<int64_t>& stamps) const {
  const std::optional<internal::Linearization> linearization = LinearizeWindow();
  if (!linearization) {
    return std::nullopt;
  }
  std::vector<int> indices;
  indices.reserve(stamps.size());
  for (const int64_t t_ns : stamps) {
    indices.push_back(StateIndex(t_ns));
  }
  return internal::MarginalCovariance(*linearization, indices);
}

bool SlidingWindowSmoother::Solve() {
  ceres::Problem problem(internal::NonOwningProblemOptions());
  Pose3Manifold manifold;
  std::vector<State> before;
  for (State& state : states_) {
    before.push_back(state);
    problem.AddParameterBlock(state.x.data(), kPoseSize, &manifold);
    if (has_imu()) {
      problem.AddParameterBlock(state.motion.data(), kMotionSize);
    }
  }
  for (const Factor& factor : factors_) {
    std::vector<double*> blocks;
    for (const int64_t t_ns : factor.stamps) {
      blocks.push_back(states_[StateIndex(t_ns)].x.data());
    }
    for (const int64_t t_ns : factor.motion_stamps) {
      blocks.push_back(states_[StateIndex(t_ns)].motion.data());
    }
    problem.AddResidualBlock(factor.cost.get(), factor.robust ? loss_.get() : nullptr, blocks);
  }
  const auto start = std::chrono::steady_clock::now();
  ceres::Solver::Summary summary;
  ceres::Solver::Options solver = smoother_.solver;
  StopOnSmallCostChange stop(options().imu.min_cost_change);
  if (has_imu()) {
    solver.initial_trust_region_radius = options().imu.initial_trust_region_radius;
    solver.callbacks.push_back(&stop);
  }
  ceres::Solve(solver, &problem, &summary);
  Diagnostics& diagnostics = mutable_diagnostics();
  ++diagnostics.solves;
  diagnostics.solver_iterations +=
      std::max<int64_t>(static_cast<int64_t>(summary.iterations.size()) - 1, 0);
  diagnostics.last_solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  bool usable = summary.IsSolutionUsable();
  for (State& state : states_) {
    const auto finite = [](double v) { return std::isfinite(v); };
    usable = usable && std::all_of(state.x.begin(), state.x.end(), finite) &&
             std::all_of(state.motion.begin(), state.motion.end(), finite);
  }
  if (!usable) {
    ++diagnostics.failed_solves;
    for (std::size_t i = 0; i < states_.size(); ++i) {
      states_[i].x = before[i].x;
      states_[i].motion = before[i].motion;
    }
    return false;
  }
  for (State& state : states_) {
    Eigen::Map<Eigen::Quaterniond>(state.x.data() + 3).normalize();
  }
  return true;
}

void SlidingWindowSmoother::UpdateLatestCovariance() {
  if (has_imu()) {
    // The newest pose with its motion block: what an IMU-only state propagates from.
    latest_state_covariance_.reset();
    newest_pair_covariance_.reset();
    covariance_folds_ = 0;
    const std::optional<internal::Linearization> linearization = LinearizeWindow();
    if (!linearization) {
      return;
    }
    const auto n = static_cast<Eigen::Index>(states_.size());
    const std::optional<Eigen::MatrixXd> covariance = internal::MarginalCovarianceOfColumns(
        *linearization,
        {{kPoseTangentSize * (n - 1), kPoseTangentSize},
         {kPoseTangentSize * n + kMotionSize * (n - 1), kMotionSize}});
    if (covariance) {
      SetNewestStateCovariance(*covariance);
      states_.back().filtered_covariance = latest_covariance_;
    }
    return;
  }
  const std::optional<Eigen::MatrixXd> covariance = JointCovariance({states_.back().t_ns});
  if (covariance) {
    latest_covariance_ = *covariance;
    states_.back().filtered_covariance = latest_covariance_;
  }
}

void SlidingWindowSmoother::SetNewestStateCovariance(const Eigen::MatrixXd& covariance) {
  newest_pair_covariance_.reset();  // Known again only where the caller sets it.
  latest_state_covariance_ = covariance;
  latest_covariance_ = covariance.topLeftCorner<kPoseTangentSize, kPoseTangentSize>();
}

std::optional<internal::Linearization> SlidingWindowSmoother::LinearizeAlone(
    const Factor& factor) const {
  std::vector<internal::PoseBlock> values;
  internal::ResidualTerm term{factor.cost.get(), nullptr, {}, {}};
  for (std::size_t i = 0; i < factor.stamps.size(); ++i) {
    values.push_back(states_[StateIndex(factor.stamps[i])].x);
    term.poses.push_back(static_cast<int>(i));
  }
  for (std::size_t i = 0; i < factor.motion_stamps.size(); ++i) {
    term.motions.push_back(static_cast<int>(i));
  }
  return internal::Linearize({term}, values, MotionValues(factor.motion_stamps));
}

Verdict SlidingWindowSmoother::Gate(const Factor& factor) {
  const bool at_latest = factor.stamps.size() == 1 && factor.stamps[0] == states_.back().t_ns;
  const std::optional<Eigen::MatrixXd> P = at_latest
                                               ? std::optional<Eigen::MatrixXd>(latest_covariance_)
                                               : JointCovariance(factor.stamps);
  if (!P) {
    return Verdict::kSolveFailed;
  }
  return GateWith(factor, *P);
}

Verdict SlidingWindowSmoother::GateWith(const Factor& factor, const Eigen::MatrixXd& P) {
  const std::optional<internal::Linearization> linearization = LinearizeAlone(factor);
  if (!linearization) {
    return Verdict::kSolveFailed;
  }
  const Eigen::MatrixXd J(linearization->J);
  const Eigen::VectorXd& r = linearization->r;
  const Eigen::MatrixXd innovation_covariance =
      J * P * J.transpose() + Eigen::MatrixXd::Identity(r.size(), r.size());
  const Eigen::LLT<Eigen::MatrixXd> llt(innovation_covariance);
  if (llt.info() != Eigen::Success ||
      !PassesGate(r.dot(llt.solve(r)), static_cast<int>(r.size()))) {
    return Verdict::kGated;
  }
  return Verdict::kAccepted;
}

Verdict SlidingWindowSmoother::GateAddAndSolve(Factor factor) {
  const Verdict verdict = Gate(factor);
  if (verdict != Verdict::kAccepted) {
    return verdict;
  }
  return AddAndSolve(std::move(factor));
}

Verdict SlidingWindowSmoother::GateByAddAndSolve(const Factor& gated, Factor fused) {
  const Verdict verdict = Gate(gated);
  if (verdict != Verdict::kAccepted) {
    return verdict;
  }
  return AddAndSolve(std::move(fused));
}

Verdict SlidingWindowSmoother::AddAndSolve(Factor factor) {
  factors_.push_back(std::move(factor));
  if (!Solve()) {
    factors_.pop_back();
    return Verdict::kSolveFailed;
  }
  if (!FoldIntoNewestCovariance(factors_.back())) {
    UpdateLatestCovariance();
  }
  return Verdict::kAccepted;
}

}  // namespace mbfuse
