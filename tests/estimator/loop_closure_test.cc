// SPDX-License-Identifier: BSD-3-Clause
// Relative poses between non-consecutive states (small loop closures against keyframes).
#include <gtest/gtest.h>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/estimator/sliding_window_smoother.h"

namespace mbfuse {
namespace {

constexpr int64_t kStep = 33'000'000;
constexpr int kStates = 60;

Pose3 Truth(int k) {
  // A walk along x turning slowly about z.
  return Pose3(Eigen::Vector3d(0.03 * k, 0.01 * k * k * 0.01, 0.0),
               Eigen::Quaterniond(Eigen::AngleAxisd(0.004 * k, Eigen::Vector3d::UnitZ())));
}

Matrix6d Diagonal(double position, double rotation) {
  Matrix6d c = Matrix6d::Zero();
  c.diagonal() << Eigen::Vector3d::Constant(position * position),
      Eigen::Vector3d::Constant(rotation * rotation);
  return c;
}

// 60 states, an absolute pose at state 0 only, and odometry with a bias of about a third of its
// sigma per step: it drifts, and the drift stays within what its covariance allows.
void RunWalk(Fuser& fuser) {
  fuser.AddAbsolute({0, Truth(0), Diagonal(0.001, 0.001), 1.0});
  const Pose3 bias(Eigen::Vector3d(0.001, 0.0, 0.0),
                   Eigen::Quaterniond(Eigen::AngleAxisd(0.001, Eigen::Vector3d::UnitZ())));
  for (int k = 1; k < kStates; ++k) {
    RelativePose odometry;
    odometry.t_from_ns = (k - 1) * kStep;
    odometry.t_to_ns = k * kStep;
    odometry.T_from_to = Truth(k - 1).Inverse() * Truth(k) * bias;
    odometry.covariance = Diagonal(0.003, 0.003);
    fuser.AddOdometry(odometry);
  }
}

// The true relative pose from state `from` to the last state, with an optional error.
RelativePose Closure(int from, const Eigen::Vector3d& error_m = Eigen::Vector3d::Zero()) {
  RelativePose closure;
  closure.t_from_ns = from * kStep;
  closure.t_to_ns = (kStates - 1) * kStep;
  closure.T_from_to = Truth(from).Inverse() * Truth(kStates - 1);
  closure.T_from_to =
      Pose3(closure.T_from_to.translation() + error_m, closure.T_from_to.rotation());
  closure.covariance = Diagonal(0.002, 0.002);
  return closure;
}

// Error of the estimated motion from state `from` to the last one (what a closure observes).
double RelativeError(const Fuser& fuser, int from) {
  const std::vector<PoseEstimate> trajectory = fuser.Trajectory();
  const Pose3 estimated = trajectory[from].T_M_C.Inverse() * trajectory.back().T_M_C;
  return PoseMinus(estimated, Truth(from).Inverse() * Truth(kStates - 1)).norm();
}

SmootherOptions Converged(int window_size) {
  SmootherOptions options;
  options.window_size = window_size;
  options.solver.max_num_iterations = 50;
  options.solver.function_tolerance = 1e-14;
  options.solver.gradient_tolerance = 1e-14;
  options.solver.parameter_tolerance = 1e-14;
  return options;
}

// A 30-state window: states 0-29 have been marginalised, and the closure from 35 to 59 lies
// inside the window, so the smoother must give what the full batch gives, every window state.
TEST(LoopClosure, SmoothingWithAMarginalisedPastMatchesBatch) {
  auto open = MakeFuser(FusionMode::kSmoothing, FuserOptions(), Converged(30));
  SlidingWindowSmoother smoothing(FuserOptions(), Converged(30));
  SlidingWindowSmoother batch(FuserOptions(), Converged(0));
  RunWalk(*open);
  RunWalk(smoothing);
  RunWalk(batch);
  ASSERT_EQ(smoothing.WindowStamps().front(), 30 * kStep);
  EXPECT_EQ(smoothing.AddLoopClosure(Closure(35)), Verdict::kAccepted);
  EXPECT_EQ(batch.AddLoopClosure(Closure(35)), Verdict::kAccepted);
  EXPECT_LT(RelativeError(smoothing, 35), 0.3 * RelativeError(*open, 35));
  const std::vector<PoseEstimate> a = smoothing.Trajectory();
  const std::vector<PoseEstimate> b = batch.Trajectory();
  ASSERT_EQ(a.size(), b.size());
  for (const int64_t t_ns : smoothing.WindowStamps()) {
    const auto k = static_cast<std::size_t>(t_ns / kStep);
    // The linearisation point of the prior is frozen, so agreement is to the problem's
    // nonlinearity over the correction (~1 cm), not to machine precision.
    EXPECT_LT(PoseMinus(a[k].T_M_C, b[k].T_M_C).norm(), 2e-5) << k;
    const Matrix6d Pa = *smoothing.Covariance(t_ns);
    const Matrix6d Pb = *batch.Covariance(t_ns);
    EXPECT_LT((Pa - Pb).norm(), 1e-3 * Pb.norm()) << k;
  }
}

TEST(LoopClosure, AClosureOneMetreWrongIsGated) {
  SlidingWindowSmoother smoothing(FuserOptions(), Converged(30));
  RunWalk(smoothing);
  const PoseEstimate before = *smoothing.Latest();
  EXPECT_EQ(smoothing.AddLoopClosure(Closure(35, Eigen::Vector3d(1.0, 0, 0))), Verdict::kGated);
  EXPECT_EQ(smoothing.diagnostics().factors_gated, 1);
  EXPECT_EQ(smoothing.diagnostics().last_gate_dof, 6);
  EXPECT_EQ(PoseMinus(smoothing.Latest()->T_M_C, before.T_M_C).norm(), 0.0);
  // A correct one right after is taken.
  EXPECT_EQ(smoothing.AddLoopClosure(Closure(35)), Verdict::kAccepted);
}

TEST(LoopClosure, OutsideTheWindowIsTooOldAndFiltersIgnoreIt) {
  auto smoothing = MakeFuser(FusionMode::kSmoothing, FuserOptions(), Converged(20));
  RunWalk(*smoothing);
  RelativePose closure = Closure(10);  // Marginalised long ago.
  EXPECT_EQ(smoothing->AddLoopClosure(closure), Verdict::kTooOld);
  auto ekf = MakeFuser(FusionMode::kEkf);
  RunWalk(*ekf);
  EXPECT_EQ(ekf->AddLoopClosure(closure), Verdict::kIgnored);
  closure.t_from_ns = 50 * kStep;
  closure.covariance(0, 0) = -1.0;
  EXPECT_THROW(smoothing->AddLoopClosure(closure), std::invalid_argument);
}

// A frame's closures together (AddLoopClosures): the same optimum as one by one (the solve is of
// the same factors), with one covariance and one solve instead of one each.
TEST(LoopClosure, AFramesClosuresTogetherReachWhatOneByOneReaches) {
  SlidingWindowSmoother together(FuserOptions(), Converged(30));
  SlidingWindowSmoother one_by_one(FuserOptions(), Converged(30));
  RunWalk(together);
  RunWalk(one_by_one);
  const std::vector<Verdict> verdicts = together.AddLoopClosures({Closure(35), Closure(45)});
  EXPECT_EQ(verdicts, std::vector<Verdict>(2, Verdict::kAccepted));
  EXPECT_EQ(one_by_one.AddLoopClosure(Closure(35)), Verdict::kAccepted);
  EXPECT_EQ(one_by_one.AddLoopClosure(Closure(45)), Verdict::kAccepted);
  for (const int64_t t_ns : together.WindowStamps()) {
    const auto k = static_cast<std::size_t>(t_ns / kStep);
    EXPECT_LT(PoseMinus(together.Trajectory()[k].T_M_C, one_by_one.Trajectory()[k].T_M_C).norm(),
              1e-9)
        << k;
  }
  // The newest covariance is the window's after both.
  EXPECT_LT((together.Latest()->covariance - one_by_one.Latest()->covariance).norm(),
            1e-9 * one_by_one.Latest()->covariance.norm());
}

// Each is gated on its own: a wrong one is refused and the right one beside it taken; one out of
// the window is too old; a malformed one throws before anything changes.
TEST(LoopClosure, AFramesClosuresAreGatedEachOnItsOwn) {
  SlidingWindowSmoother smoothing(FuserOptions(), Converged(30));
  SlidingWindowSmoother open(FuserOptions(), Converged(30));
  RunWalk(smoothing);
  RunWalk(open);
  const PoseEstimate before = *smoothing.Latest();
  RelativePose malformed = Closure(40);
  malformed.covariance(0, 0) = -1.0;
  EXPECT_THROW(smoothing.AddLoopClosures({Closure(35), malformed}), std::invalid_argument);
  EXPECT_EQ(PoseMinus(smoothing.Latest()->T_M_C, before.T_M_C).norm(), 0.0);
  const std::vector<Verdict> verdicts = smoothing.AddLoopClosures(
      {Closure(35, Eigen::Vector3d(1.0, 0, 0)), Closure(10), Closure(40)});
  EXPECT_EQ(verdicts,
            (std::vector<Verdict>{Verdict::kGated, Verdict::kTooOld, Verdict::kAccepted}));
  EXPECT_EQ(smoothing.diagnostics().factors_gated, 1);
  EXPECT_LT(RelativeError(smoothing, 40), 0.5 * RelativeError(open, 40));
}

}  // namespace
}  // namespace mbfuse
