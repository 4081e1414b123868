// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/sliding_window_smoother.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <ceres/iteration_callback.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "mbfuse/estimator/validation.h"
#include "mbfuse/factors/absolute_pose_factor.h"
#include "mbfuse/factors/imu_factor.h"
#include "mbfuse/factors/interpolated_absolute_pose_factor.h"
#include "mbfuse/factors/marginalization_prior_factor.h"
#include "mbfuse/factors/motion_state_factors.h"
#include "mbfuse/factors/partial_absolute_pose_factor.h"
#include "mbfuse/factors/pose3_manifold.h"
#include "mbfuse/factors/relative_pose_factor.h"
#include "mbfuse/factors/sqrt_information.h"

namespace mbfuse {
namespace {

Pose3 PoseOf(const internal::PoseBlock& block) { return Pose3::Map(block.data()); }

internal::PoseBlock BlockOf(const Pose3& pose) {
  internal::PoseBlock block{};
  pose.Write(block.data());
  return block;
}

Vector9d VectorOf(const internal::MotionBlock& block) { return Vector9d(block.data()); }

internal::MotionBlock BlockOf(const Vector9d& motion) {
  internal::MotionBlock block{};
  Vector9d::Map(block.data()) = motion;
  return block;
}

// Square-root information of independent per-axis sigmas for [v; b_g; b_a].
Matrix9d MotionSqrtInformation(double sigma_v, double sigma_bg, double sigma_ba) {
  Vector9d inverse;
  inverse << Eigen::Vector3d::Constant(1.0 / sigma_v), Eigen::Vector3d::Constant(1.0 / sigma_bg),
      Eigen::Vector3d::Constant(1.0 / sigma_ba);
  return inverse.asDiagonal();
}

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

Verdict SlidingWindowSmoother::AddPartialAbsolute(const PartialAbsolutePose& measurement) {
  const Eigen::Matrix<double, Eigen::Dynamic, 6> S =
      SqrtOfSingularInformation(measurement.information);  // Throws for malformed information.
  if (!measurement.T_M_C.translation().allFinite() ||
      !measurement.T_M_C.rotation().coeffs().allFinite())
    throw std::invalid_argument("AddPartialAbsolute: the pose is not finite");
  if (S.rows() == 0 || !initialized())
    return Verdict::kIgnored;
  if (StateIndex(measurement.t_ns) < 0)
    return Verdict::kTooOld;
  const Verdict verdict =
      AddFactor(measurement.t_ns, PartialAbsolutePoseFactor::Create(measurement.T_M_C, S));
  if (verdict == Verdict::kAccepted) {
    ++mutable_diagnostics().partial_accepted;
    NoteAccepted(measurement.t_ns);
  }
  return verdict;
}

Verdict SlidingWindowSmoother::AddLoopClosure(const RelativePose& closure) {
  const RelativePose valid = ValidatedRelativePose(closure);
  if (StateIndex(valid.t_from_ns) < 0 || StateIndex(valid.t_to_ns) < 0)
    return Verdict::kTooOld;
  Factor factor;
  factor.cost =
      RelativePoseFactor::Create(valid.T_from_to, SqrtInformationFromCovariance(valid.covariance));
  factor.stamps = {valid.t_from_ns, valid.t_to_ns};
  factor.robust = loss_ != nullptr;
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
  if (has_imu()) {
    const ImuOptions& imu = options().imu;
    Factor motion_prior;
    motion_prior.cost =
        MotionStatePriorFactor::Create(Vector9d::Zero(),
                                       MotionSqrtInformation(imu.initial_velocity_sigma_mps,
                                                             imu.initial_gyro_bias_sigma,
                                                             imu.initial_accel_bias_sigma));
    motion_prior.motion_stamps = {t_ns};
    factors_.push_back(std::move(motion_prior));
  }
  latest_covariance_ = covariance;
  if (has_imu()) {
    const ImuOptions& imu = options().imu;
    Vector9d motion_variance;
    motion_variance << Eigen::Vector3d::Constant(std::pow(imu.initial_velocity_sigma_mps, 2)),
        Eigen::Vector3d::Constant(std::pow(imu.initial_gyro_bias_sigma, 2)),
        Eigen::Vector3d::Constant(std::pow(imu.initial_accel_bias_sigma, 2));
    Eigen::MatrixXd state =
        Eigen::MatrixXd::Zero(kPoseTangentSize + kMotionSize, kPoseTangentSize + kMotionSize);
    state.topLeftCorner<kPoseTangentSize, kPoseTangentSize>() = covariance;
    state.bottomRightCorner<kMotionSize, kMotionSize>() = motion_variance.asDiagonal();
    latest_state_covariance_ = state;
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

void SlidingWindowSmoother::DoImu(const ImuSample& sample) {
  // Keep the last reading at or before the latest state (a step starts there) and all after it;
  // before initialisation, what the replayed odometry may need.
  const int64_t keep_from = states_.empty()
                                ? sample.t_ns - static_cast<int64_t>(options().history_s * 1e9)
                                : states_.back().t_ns;
  const auto first_after = std::upper_bound(
      imu_.begin(), imu_.end(), keep_from, [](int64_t t, const ImuSample& reading) {
        return t < reading.t_ns;
      });
  if (first_after - imu_.begin() > 1) {
    imu_.erase(imu_.begin(), first_after - 1);
  }
  imu_.push_back(sample);
}

bool SlidingWindowSmoother::DoInertialState(int64_t t_ns) {
  const auto max_gap_ns = static_cast<int64_t>(options().imu.max_gap_s * 1e9);
  if (!ImuCovers(imu_, states_.back().t_ns, t_ns, max_gap_ns)) {
    return false;
  }
  State next;
  std::vector<Factor> factors;
  factors.push_back(MotionLink(states_.back(), t_ns, &next));
  next.t_ns = t_ns;
  // The IMU factor alone joins the new state, at its prediction: nothing in the window moves, so
  // no solve; its covariance propagates (the window's, computed again, where that fails).
  const bool updated = UpdateNewestState(factors, states_.back(), &next);
  next.filtered_covariance = latest_covariance_;
  AppendState(next, std::move(factors), !updated);
  return true;
}

SlidingWindowSmoother::Factor SlidingWindowSmoother::MotionLink(const State& from,
                                                                int64_t t_to_ns,
                                                                State* next) {
  const ImuOptions& imu = options().imu;
  const Vector9d motion = VectorOf(from.motion);
  const Eigen::Vector3d gravity(0.0, 0.0, -imu.gravity_mps2);
  const double dt = static_cast<double>(t_to_ns - from.t_ns) * 1e-9;
  Factor link;
  link.motion_stamps = {from.t_ns, t_to_ns};
  next->x = from.x;
  next->motion = from.motion;
  Diagnostics& diagnostics = mutable_diagnostics();
  if (!ImuCovers(imu_, from.t_ns, t_to_ns, static_cast<int64_t>(imu.max_gap_s * 1e9))) {
    ++diagnostics.imu_gaps;
    link.cost = MotionStateChangeFactor::Create(
        MotionSqrtInformation(imu.velocity_change_sigma_mps,
                              imu.noise.gyro_random_walk * std::sqrt(dt),
                              imu.noise.accel_random_walk * std::sqrt(dt)));
    return link;
  }
  ++diagnostics.imu_steps;
  const ImuPreintegration preintegration = PreintegrateBetween(
      imu_, from.t_ns, t_to_ns, motion.segment<3>(3), motion.tail<3>(), imu.noise);
  Pose3 T_M_Ij;
  Eigen::Vector3d v_j;
  preintegration.Predict(PoseOf(from.x) * imu.T_C_I, motion.head<3>(), gravity, &T_M_Ij, &v_j);
  Pose3 T_M_Cj = T_M_Ij * imu.T_C_I.Inverse();
  T_M_Cj.Normalize();
  next->x = BlockOf(T_M_Cj);
  Vector9d predicted = motion;
  predicted.head<3>() = v_j;
  next->motion = BlockOf(predicted);
  link.stamps = {from.t_ns, t_to_ns};
  link.cost = ImuFactor::Create(preintegration, imu.T_C_I, gravity);
  return link;
}

Verdict SlidingWindowSmoother::DoAbsolute(const AbsolutePose& measurement) {
  const int64_t tolerance = smoother_.stamp_tolerance_ns;
  if (measurement.t_ns < states_.front().t_ns - tolerance) {
    return Verdict::kTooOld;
  }
  // First state not earlier than the measurement (less the tolerance).
  const auto after = std::lower_bound(states_.begin(),
                                      states_.end(),
                                      measurement.t_ns - tolerance,
                                      [](const State& state, int64_t t) { return state.t_ns < t; });
  const Matrix6d S = SqrtInformationFromCovariance(measurement.covariance);
  Factor factor;
  if (after != states_.end() && std::abs(after->t_ns - measurement.t_ns) <= tolerance) {
    factor.stamps = {after->t_ns};
    factor.cost = AbsolutePoseFactor::Create(measurement.T_M_C, S);
  } else {
    // Between two states (the base class guarantees t <= the latest stamp).
    const State& a = *(after - 1);
    const State& b = *after;
    const double alpha =
        static_cast<double>(measurement.t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    factor.stamps = {a.t_ns, b.t_ns};
    factor.cost = InterpolatedAbsolutePoseFactor::Create(measurement.T_M_C, S, alpha);
  }
  factor.robust = loss_ != nullptr;
  return GateAddAndSolve(std::move(factor));
}

void SlidingWindowSmoother::DoClear() {
  // The IMU's readings stay: they are measurements, not state, and a new start may need them.
  latest_state_covariance_.reset();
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

std::optional<Vector9d> SlidingWindowSmoother::Motion(int64_t t_ns) const {
  const int index = StateIndex(t_ns);
  if (!has_imu() || index < 0) {
    return std::nullopt;
  }
  return VectorOf(states_[index].motion);
}

std::optional<Matrix9d> SlidingWindowSmoother::MotionCovariance(int64_t t_ns) const {
  const int index = StateIndex(t_ns);
  if (!has_imu() || index < 0) {
    return std::nullopt;
  }
  const std::optional<internal::Linearization> linearization = LinearizeWindow();
  if (!linearization) {
    return std::nullopt;
  }
  const auto first = static_cast<Eigen::Index>(kPoseTangentSize * states_.size() +
                                               kMotionSize * static_cast<std::size_t>(index));
  const std::optional<Eigen::MatrixXd> covariance =
      internal::MarginalCovarianceOfColumns(*linearization, {{first, kMotionSize}});
  if (!covariance) {
    return std::nullopt;
  }
  return Matrix9d(*covariance);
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
    solver.callbacks.push_back(&stop);
  }
  ceres::Solve(solver, &problem, &summary);
  Diagnostics& diagnostics = mutable_diagnostics();
  ++diagnostics.solves;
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
      latest_state_covariance_ = *covariance;
      latest_covariance_ = covariance->topLeftCorner<kPoseTangentSize, kPoseTangentSize>();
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

bool SlidingWindowSmoother::UpdateNewestState(const std::vector<Factor>& links,
                                              const State& from,
                                              State* next) {
  // The links touch only `from` and the new state, whose Jacobian A_j over them has full rank:
  // with r0 their residual at the prediction and the older states summarised by the newest one's
  // joint covariance P_i, the new state's estimate and marginal in the linearised window are
  //   W = (A_i P_i A_i^T + I)^-1,  P_j = (A_j^T W A_j)^-1,  dx_j = -P_j A_j^T W r0.
  // (The older states would move too in a solve; the next solve moves them.)
  if (!latest_state_covariance_) {
    return false;
  }
  std::vector<internal::ResidualTerm> terms;
  for (const Factor& link : links) {
    internal::ResidualTerm term{link.cost.get(), nullptr, {}, {}};
    for (const int64_t t_ns : link.stamps) term.poses.push_back(t_ns == from.t_ns ? 0 : 1);
    for (const int64_t t_ns : link.motion_stamps) term.motions.push_back(t_ns == from.t_ns ? 0 : 1);
    terms.push_back(term);
  }
  const std::optional<internal::Linearization> linearization =
      internal::Linearize(terms, {from.x, next->x}, {from.motion, next->motion});
  if (!linearization) {
    return false;
  }
  const Eigen::MatrixXd J(linearization->J);  // Columns: pose_i, pose_j, motion_i, motion_j.
  constexpr int kState = kPoseTangentSize + kMotionSize;
  Eigen::MatrixXd A_i(J.rows(), kState);
  Eigen::MatrixXd A_j(J.rows(), kState);
  A_i << J.middleCols(0, kPoseTangentSize), J.middleCols(2 * kPoseTangentSize, kMotionSize);
  A_j << J.middleCols(kPoseTangentSize, kPoseTangentSize),
      J.middleCols(2 * kPoseTangentSize + kMotionSize, kMotionSize);
  const Eigen::MatrixXd innovation = A_i * *latest_state_covariance_ * A_i.transpose() +
                                     Eigen::MatrixXd::Identity(J.rows(), J.rows());
  const Eigen::LLT<Eigen::MatrixXd> W(innovation);
  const Eigen::MatrixXd information = A_j.transpose() * W.solve(A_j);
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (information + information.transpose()));
  if (W.info() != Eigen::Success || llt.info() != Eigen::Success) {
    return false;
  }
  Eigen::MatrixXd P = llt.solve(Eigen::MatrixXd::Identity(kState, kState));
  const Eigen::VectorXd dx = -llt.solve(A_j.transpose() * W.solve(linearization->r));
  P = 0.5 * (P + P.transpose()).eval();
  if (!P.allFinite() || !dx.allFinite()) {
    return false;
  }
  Pose3 pose = PosePlus(PoseOf(next->x), Vector6d(dx.head<kPoseTangentSize>()));
  pose.Normalize();
  next->x = BlockOf(pose);
  next->motion = BlockOf(Vector9d(VectorOf(next->motion) + dx.tail<kMotionSize>()));
  latest_state_covariance_ = P;
  latest_covariance_ = P.topLeftCorner<kPoseTangentSize, kPoseTangentSize>();
  return true;
}

Verdict SlidingWindowSmoother::Gate(const Factor& factor) {
  // The factor alone, unrobustified, at the current estimate of its states.
  std::vector<internal::PoseBlock> values;
  internal::ResidualTerm term{factor.cost.get(), nullptr, {}, {}};
  for (std::size_t i = 0; i < factor.stamps.size(); ++i) {
    values.push_back(states_[StateIndex(factor.stamps[i])].x);
    term.poses.push_back(static_cast<int>(i));
  }
  for (std::size_t i = 0; i < factor.motion_stamps.size(); ++i) {
    term.motions.push_back(static_cast<int>(i));
  }
  const std::optional<internal::Linearization> linearization =
      internal::Linearize({term}, values, MotionValues(factor.motion_stamps));
  const bool at_latest = factor.stamps.size() == 1 && factor.stamps[0] == states_.back().t_ns;
  const std::optional<Eigen::MatrixXd> P = at_latest
                                               ? std::optional<Eigen::MatrixXd>(latest_covariance_)
                                               : JointCovariance(factor.stamps);
  if (!linearization || !P) {
    return Verdict::kSolveFailed;
  }
  const Eigen::MatrixXd J(linearization->J);
  const Eigen::VectorXd& r = linearization->r;
  const Eigen::MatrixXd innovation_covariance =
      J * *P * J.transpose() + Eigen::MatrixXd::Identity(r.size(), r.size());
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
  factors_.push_back(std::move(factor));
  if (!Solve()) {
    factors_.pop_back();
    return Verdict::kSolveFailed;
  }
  UpdateLatestCovariance();
  return Verdict::kAccepted;
}

std::vector<SlidingWindowSmoother::Factor> SlidingWindowSmoother::FallbackPriors() const {
  const State& next = states_[1];
  std::vector<Factor> priors(1);
  priors[0].cost = AbsolutePoseFactor::Create(
      PoseOf(next.x), SqrtInformationFromCovariance(next.filtered_covariance));
  priors[0].stamps = {next.t_ns};
  if (has_imu()) {
    const ImuOptions& imu = options().imu;
    Factor motion_prior;
    motion_prior.cost =
        MotionStatePriorFactor::Create(VectorOf(next.motion),
                                       MotionSqrtInformation(imu.initial_velocity_sigma_mps,
                                                             imu.initial_gyro_bias_sigma,
                                                             imu.initial_accel_bias_sigma));
    motion_prior.motion_stamps = {next.t_ns};
    priors.push_back(std::move(motion_prior));
  }
  return priors;
}

namespace {

bool Touches(const std::vector<int64_t>& stamps, int64_t t_ns) {
  return std::find(stamps.begin(), stamps.end(), t_ns) != stamps.end();
}

// The oldest stamp first (its columns are eliminated), then every other stamp the factors name,
// sorted (the oldest stamp is the smallest); empty if none names any.
std::vector<int64_t> EliminationOrder(int64_t oldest,
                                      const std::vector<const std::vector<int64_t>*>& stamp_lists) {
  std::vector<int64_t> order;
  for (const std::vector<int64_t>* stamps : stamp_lists) {
    order.insert(order.end(), stamps->begin(), stamps->end());
  }
  if (order.empty()) {
    return order;
  }
  order.push_back(oldest);
  std::sort(order.begin(), order.end());
  order.erase(std::unique(order.begin(), order.end()), order.end());
  return order;
}

// Columns [pose 0, motion 0, other poses, other motions] of a system over [poses | motions].
Eigen::MatrixXd OldestColumnsFirst(const Eigen::MatrixXd& J, Eigen::Index pose_columns) {
  const Eigen::Index motion_columns = J.cols() - pose_columns;
  if (motion_columns == 0) {
    return J;
  }
  Eigen::MatrixXd reordered(J.rows(), J.cols());
  reordered << J.leftCols(kPoseTangentSize), J.middleCols(pose_columns, kMotionSize),
      J.middleCols(kPoseTangentSize, pose_columns - kPoseTangentSize),
      J.rightCols(motion_columns - kMotionSize);
  return reordered;
}

}  // namespace

void SlidingWindowSmoother::MarginalizeOldest() {
  const State oldest = states_.front();
  std::vector<const Factor*> touching;
  std::vector<const std::vector<int64_t>*> pose_lists;
  std::vector<const std::vector<int64_t>*> motion_lists;
  for (const Factor& factor : factors_) {
    if (Touches(factor.stamps, oldest.t_ns) || Touches(factor.motion_stamps, oldest.t_ns)) {
      touching.push_back(&factor);
      pose_lists.push_back(&factor.stamps);
      motion_lists.push_back(&factor.motion_stamps);
    }
  }
  std::vector<int64_t> order = EliminationOrder(oldest.t_ns, pose_lists);
  if (order.empty()) {
    order = {oldest.t_ns};
  }
  const std::vector<int64_t> motion_order =
      has_imu() ? EliminationOrder(oldest.t_ns, motion_lists) : std::vector<int64_t>();
  std::vector<internal::PoseBlock> values;
  values.reserve(order.size());
  for (const int64_t t_ns : order) {
    values.push_back(states_[StateIndex(t_ns)].x);
  }
  const std::vector<internal::MotionBlock> motion_values = MotionValues(motion_order);
  std::vector<Factor> priors;
  if (order.size() + motion_order.size() > (has_imu() ? 2U : 1U)) {
    const std::optional<internal::Linearization> linearization =
        internal::Linearize(Terms(touching, order, motion_order), values, motion_values);
    if (!linearization) {
      // Dropping the factors without a prior would leave the window without an anchor: keep what
      // the next state knew when it was the newest instead (it ignores what the leaving factors
      // said since, so it errs on the cautious side).
      ++mutable_diagnostics().marginalization_fallbacks;
      priors = FallbackPriors();
    } else {
      const auto pose_columns = static_cast<Eigen::Index>(kPoseTangentSize * order.size());
      const internal::SquareRootPrior marginal = internal::MarginalizeLinearSystem(
          OldestColumnsFirst(Eigen::MatrixXd(linearization->J), pose_columns),
          linearization->r,
          kPoseTangentSize + (motion_order.empty() ? 0 : kMotionSize),
          smoother_.marginalization_rank_tolerance);
      mutable_diagnostics().marginalization_prior_rank = marginal.rank;
      if (marginal.rank > 0) {
        std::vector<Pose3> linearization_points;
        for (std::size_t i = 1; i < order.size(); ++i) {
          linearization_points.push_back(PoseOf(values[i]));
        }
        std::vector<Vector9d> motion_points;
        for (std::size_t i = 1; i < motion_order.size(); ++i) {
          motion_points.push_back(VectorOf(motion_values[i]));
        }
        Factor prior;
        prior.cost = MarginalizationPriorFactor::Create(
            std::move(linearization_points), marginal.S, marginal.b, std::move(motion_points));
        prior.stamps.assign(order.begin() + 1, order.end());
        if (!motion_order.empty()) {
          prior.motion_stamps.assign(motion_order.begin() + 1, motion_order.end());
        }
        priors.push_back(std::move(prior));
      }
    }
  }
  std::vector<Factor> kept;
  for (Factor& factor : factors_) {
    if (std::find(touching.begin(), touching.end(), &factor) == touching.end()) {
      kept.push_back(std::move(factor));
    }
  }
  for (Factor& prior : priors) {
    kept.push_back(std::move(prior));
  }
  factors_ = std::move(kept);
  if (options().keep_trajectory) {
    history_.push_back(MakeEstimate(oldest.t_ns, PoseOf(oldest.x), oldest.filtered_covariance));
  }
  states_.pop_front();
}

}  // namespace mbfuse
