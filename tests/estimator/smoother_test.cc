// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/factors/position_factor.h"
#include "testing/fuser_helpers.h"

namespace mbfuse {
namespace {

using testing::ConsistentOptions;
using testing::RunFuser;

SimulatedStreams SmallNoiseChain(double duration_s, uint32_t seed) {
  StreamOptions options = ConsistentOptions();
  options.duration_s = duration_s;
  options.odometry_sigma_m = 1e-4;
  options.odometry_sigma_rad = 1e-4;
  options.absolute_sigma_lateral_m = 1e-3;
  options.absolute_sigma_depth_m = 2e-3;
  options.absolute_sigma_rad = 1e-3;
  return SimulateStreams(StreamScenario::kChain, options, seed);
}

// Marginalisation is exact for a linear-Gaussian system; with small noise the problem is nearly
// linear, so the fixed-lag estimate of the newest pose must match the full batch solution.
TEST(SlidingWindowSmoother, NewestPoseAndCovarianceMatchBatch) {
  const SimulatedStreams sequence = SmallNoiseChain(4.0, 42);
  SmootherOptions window;
  window.window_size = 10;
  window.solver.max_num_iterations = 50;
  window.solver.function_tolerance = 1e-16;
  window.solver.gradient_tolerance = 1e-16;
  window.solver.parameter_tolerance = 1e-16;
  auto smoothing = MakeFuser(FusionMode::kSmoothing, FuserOptions(), window);
  auto batch = MakeFuser(FusionMode::kBatch, FuserOptions(), window);
  RunFuser(*smoothing, sequence);
  RunFuser(*batch, sequence);
  const PoseEstimate s = *smoothing->Latest();
  const PoseEstimate b = *batch->Latest();
  EXPECT_EQ(s.t_ns, b.t_ns);
  EXPECT_EQ(smoothing->diagnostics().window_size, 10);
  EXPECT_GT(batch->diagnostics().window_size, 100);
  EXPECT_EQ(smoothing->diagnostics().marginalization_prior_rank, 6);
  // Every window state and its smoothed covariance, not only the newest: marginalisation keeps
  // the joint posterior of the states that stay.
  const auto& fixed_lag = dynamic_cast<const SlidingWindowSmoother&>(*smoothing);
  const auto& full = dynamic_cast<const SlidingWindowSmoother&>(*batch);
  const std::vector<PoseEstimate> a = fixed_lag.Trajectory();
  const std::vector<PoseEstimate> c = full.Trajectory();
  ASSERT_EQ(a.size(), c.size());
  const std::vector<int64_t> stamps = fixed_lag.WindowStamps();
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const std::size_t k = a.size() - stamps.size() + i;
    ASSERT_EQ(a[k].t_ns, stamps[i]);
    // Measured 3e-8 to 1.9e-7 over seeds 40-51 (the linearisation kept in the prior); a wrong
    // marginalisation is off by the order of the noise, 1e-4 and more.
    EXPECT_LT(PoseMinus(a[k].T_M_C, c[k].T_M_C).norm(), 5e-7) << "window state " << i;
    const Matrix6d Pa = *fixed_lag.Covariance(stamps[i]);
    const Matrix6d Pc = *full.Covariance(stamps[i]);
    // Relative agreement of covariances (entries ~1e-6).
    EXPECT_LT((Pa - Pc).norm(), 1e-4 * Pc.norm()) << "window state " << i;
  }
  EXPECT_LT((s.covariance - b.covariance).norm(), 1e-4 * b.covariance.norm());
}

// A cost that evaluates until the test says otherwise.
class SwitchableCost final : public ceres::SizedCostFunction<1, kPoseSize> {
 public:
  explicit SwitchableCost(const bool* fail) : fail_(fail) {}
  bool Evaluate(double const* const* /*parameters*/,
                double* residuals,
                double** jacobians) const override {
    residuals[0] = 0.0;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + kPoseSize, 0.0);
    }
    return !*fail_;
  }

 private:
  const bool* fail_;
};

// If a factor on the leaving state cannot be linearised, the others are marginalised: the window
// keeps its anchor and every window covariance stays defined.
TEST(SlidingWindowSmoother, KeepsAnAnchorWhenTheLeavingStateCannotBeLinearised) {
  SmootherOptions options;
  options.window_size = 10;
  SlidingWindowSmoother smoother(FuserOptions(), options);
  const SimulatedStreams sequence = SmallNoiseChain(2.0, 11);
  smoother.AddAbsolute(sequence.events[0].absolute);
  bool fail = false;
  std::size_t odometry = 0;
  for (const StreamEvent& event : sequence.events) {
    if (event.kind != StreamEvent::Kind::kOdometry) {
      continue;  // Odometry only: nothing but the prior anchors the window.
    }
    smoother.AddOdometry(event.odometry);
    if (++odometry == 5) {
      ASSERT_EQ(smoother.AddFactor(event.odometry.t_to_ns, std::make_unique<SwitchableCost>(&fail)),
                Verdict::kAccepted);
      fail = true;
    }
  }
  EXPECT_EQ(smoother.diagnostics().marginalization_dropped_factors, 1);
  for (const int64_t t_ns : smoother.WindowStamps()) {
    const std::optional<Matrix6d> covariance = smoother.Covariance(t_ns);
    ASSERT_TRUE(covariance.has_value()) << t_ns;
    EXPECT_TRUE(covariance->allFinite());
  }
  EXPECT_LT(smoother.Covariance(smoother.WindowStamps().front())->trace(),
            smoother.Latest()->covariance.trace());
}

// The window a failing factor leaves, with absolute poses on the states after it, against the
// window that never failed: the factor has no information (zero Jacobian), so the two must agree
// to rounding. Keeping the next state's filtered covariance instead (the fallback before
// 2026-12) dropped the earlier prior and counted that state's own absolute pose twice: measured
// 3 % apart in covariance (the bound is 1e-6).
TEST(SlidingWindowSmoother, MarginalisesTheOthersWhenALeavingFactorCannotBeEvaluated) {
  const SimulatedStreams sequence = SmallNoiseChain(2.0, 12);
  SmootherOptions options;
  options.window_size = 10;
  const auto run = [&](bool fail_when_leaving, bool* fail) {
    auto smoother = std::make_unique<SlidingWindowSmoother>(FuserOptions(), options);
    std::size_t odometry = 0;
    int64_t failing_stamp = -1;
    for (const StreamEvent& event : sequence.events) {
      if (event.kind == StreamEvent::Kind::kAbsolute) {
        smoother->AddAbsolute(event.absolute);
        continue;
      }
      if (event.kind != StreamEvent::Kind::kOdometry) {
        continue;
      }
      // Odometry does not solve: the factor fails only where the oldest state leaves.
      *fail = fail_when_leaving && smoother->WindowStamps().front() == failing_stamp;
      smoother->AddOdometry(event.odometry);
      *fail = false;
      if (++odometry == 5) {
        failing_stamp = event.odometry.t_to_ns;
        EXPECT_EQ(smoother->AddFactor(failing_stamp, std::make_unique<SwitchableCost>(fail)),
                  Verdict::kAccepted);
      }
    }
    return smoother;
  };
  bool fail_a = false;
  bool fail_b = false;
  const std::unique_ptr<SlidingWindowSmoother> failed = run(true, &fail_a);
  const std::unique_ptr<SlidingWindowSmoother> reference = run(false, &fail_b);
  EXPECT_EQ(failed->diagnostics().marginalization_dropped_factors, 1);
  EXPECT_EQ(reference->diagnostics().marginalization_dropped_factors, 0);
  ASSERT_EQ(failed->WindowStamps(), reference->WindowStamps());
  double largest = 0.0;
  for (const int64_t t_ns : failed->WindowStamps()) {
    const Matrix6d Pa = *failed->Covariance(t_ns);
    const Matrix6d Pb = *reference->Covariance(t_ns);
    EXPECT_LT((Pa - Pb).norm(), 1e-6 * Pb.norm()) << t_ns;
    largest = std::max(largest, (Pa - Pb).norm() / Pb.norm());
  }
  std::printf("window covariances apart by at most %.1e (relative)\n", largest);
  EXPECT_LT(PoseMinus(failed->Latest()->T_M_C, reference->Latest()->T_M_C).norm(), 1e-9);
}

TEST(SlidingWindowSmoother, WindowIsBoundedByCountAndByDuration) {
  const SimulatedStreams sequence = SmallNoiseChain(3.0, 1);
  SmootherOptions by_duration;
  by_duration.window_size = 0;
  by_duration.window_duration_s = 0.5;
  SlidingWindowSmoother smoother(FuserOptions(), by_duration);
  RunFuser(smoother, sequence);
  const std::vector<int64_t> stamps = smoother.WindowStamps();
  EXPECT_LE(stamps.back() - stamps.front(), 500'000'000);
  EXPECT_GE(stamps.size(), 15u);
  EXPECT_EQ(smoother.Trajectory().size(), sequence.stamps_ns.size());
}

TEST(SlidingWindowSmoother, AttachesLateAbsolutePosesAtTheirStampOrBetweenStates) {
  SmootherOptions options;
  options.window_size = 20;
  SlidingWindowSmoother smoother(FuserOptions(), options);
  const SimulatedStreams sequence = SmallNoiseChain(2.0, 3);
  // Initialise, then odometry only.
  smoother.AddAbsolute(sequence.events[0].absolute);
  for (const StreamEvent& event : sequence.events) {
    if (event.kind == StreamEvent::Kind::kOdometry) {
      smoother.AddOdometry(event.odometry);
    }
  }
  const std::vector<int64_t> window = smoother.WindowStamps();
  // A late measurement exactly at a window state, and one between two states.
  AbsolutePose late;
  late.t_ns = window[5];
  late.T_M_C = sequence.groundtruth[testing::FrameAt(sequence, late.t_ns)];
  late.covariance = 1e-6 * Matrix6d::Identity();
  EXPECT_EQ(smoother.AddAbsolute(late), Verdict::kAccepted);
  const auto at_state = smoother.Trajectory();
  AbsolutePose between = late;
  between.t_ns = (window[10] + window[11]) / 2;
  between.T_M_C = PoseInterpolate(sequence.groundtruth[testing::FrameAt(sequence, window[10])],
                                  sequence.groundtruth[testing::FrameAt(sequence, window[11])],
                                  0.5);
  EXPECT_EQ(smoother.AddAbsolute(between), Verdict::kAccepted);
  // The pose at window[5] moved onto the measurement (sigma 1 mm against ~mm drift).
  const auto trajectory = smoother.Trajectory();
  for (const PoseEstimate& estimate : trajectory) {
    if (estimate.t_ns == window[5]) {
      EXPECT_LT((estimate.T_M_C.translation() - late.T_M_C.translation()).norm(), 2e-3);
    }
  }
  AbsolutePose too_old = late;
  too_old.t_ns = window.front() - 1'000'000;
  EXPECT_EQ(smoother.AddAbsolute(too_old), Verdict::kTooOld);
  EXPECT_EQ(smoother.diagnostics().absolute_too_old, 1);
}

TEST(SlidingWindowSmoother, DefersAbsolutePosesNewerThanOdometry) {
  SlidingWindowSmoother smoother{FuserOptions(), SmootherOptions()};
  const SimulatedStreams sequence = SmallNoiseChain(1.0, 4);
  smoother.AddAbsolute(sequence.events[0].absolute);
  AbsolutePose early;
  early.t_ns = sequence.stamps_ns[3];
  early.T_M_C = sequence.groundtruth[3];
  early.covariance = 1e-6 * Matrix6d::Identity();
  EXPECT_EQ(smoother.AddAbsolute(early), Verdict::kDeferred);
  int odometry = 0;
  for (const StreamEvent& event : sequence.events) {
    if (event.kind == StreamEvent::Kind::kOdometry && odometry++ < 3) {
      smoother.AddOdometry(event.odometry);
    }
  }
  EXPECT_EQ(smoother.diagnostics().absolute_deferred, 1);
  EXPECT_EQ(smoother.diagnostics().absolute_accepted, 2);  // The initial one and the deferred one.
}

TEST(SlidingWindowSmoother, IsBitForBitDeterministic) {
  const SimulatedStreams sequence =
      SimulateStreams(StreamScenario::kCorridorWalk, StreamOptions(), 7);
  auto first = MakeFuser(FusionMode::kSmoothing);
  auto second = MakeFuser(FusionMode::kSmoothing);
  RunFuser(*first, sequence);
  RunFuser(*second, sequence);
  const auto a = first->Trajectory();
  const auto b = second->Trajectory();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto va = a[i].T_M_C.ToVector();
    const auto vb = b[i].T_M_C.ToVector();
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): bit identity, as below.
    EXPECT_EQ(std::memcmp(va.data(), vb.data(), sizeof(double) * kPoseSize), 0) << "state " << i;
    // Bit identity is what this test asserts (== would equate -0 and 0); hence memcmp.
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
    EXPECT_EQ(std::memcmp(a[i].covariance.data(), b[i].covariance.data(), sizeof(double) * 36), 0);
  }
}

// A factor that cannot be evaluated is refused: the window must be kept as it was.
TEST(SlidingWindowSmoother, KeepsThePreviousWindowWhenItsFactorCannotBeEvaluated) {
  SlidingWindowSmoother smoother{FuserOptions(), SmootherOptions()};
  RunFuser(smoother, SmallNoiseChain(1.0, 5));
  const PoseEstimate before = *smoother.Latest();
  const bool always_fail = true;
  EXPECT_EQ(smoother.AddFactor(before.t_ns, std::make_unique<SwitchableCost>(&always_fail)),
            Verdict::kSolveFailed);
  const PoseEstimate after = *smoother.Latest();
  EXPECT_EQ(PoseMinus(after.T_M_C, before.T_M_C).norm(), 0.0);
  // And it keeps working: a 1 mm position fix 2 mm away moves the newest state by the Kalman
  // closed form P (P + R)^-1 (z - p) of a linear measurement of its position.
  const Eigen::Matrix3d P = smoother.Covariance(before.t_ns)->topLeftCorner<3, 3>();
  const Eigen::Matrix3d R = 1e-6 * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d offset(0.002, 0, 0);
  EXPECT_EQ(smoother.AddFactor(before.t_ns,
                               PositionFactor::Create(before.T_M_C.translation() + offset,
                                                      Eigen::Matrix3d::Identity() / 0.001)),
            Verdict::kAccepted);
  const Eigen::Vector3d expected = P * (P + R).inverse() * offset;
  const Eigen::Vector3d moved = smoother.Latest()->T_M_C.translation() - before.T_M_C.translation();
  EXPECT_GT(expected.norm(), 2e-4);
  // Within the solver's default tolerances (10 iterations, function_tolerance 1e-6).
  EXPECT_LT((moved - expected).norm(), 1e-2 * expected.norm()) << moved.transpose();
  EXPECT_THROW(smoother.AddFactor(
                   before.t_ns + 1,
                   PositionFactor::Create(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity())),
               std::invalid_argument);
}

TEST(SlidingWindowSmoother, CovarianceOfAnyWindowStateIsAvailable) {
  SlidingWindowSmoother smoother{FuserOptions(), SmootherOptions()};
  RunFuser(smoother, SmallNoiseChain(1.0, 6));
  const std::vector<int64_t> window = smoother.WindowStamps();
  const auto newest = smoother.Covariance(window.back());
  ASSERT_TRUE(newest.has_value());
  EXPECT_LT((*newest - smoother.Latest()->covariance).norm(), 1e-9 * newest->norm());
  EXPECT_TRUE(smoother.Covariance(window.front()).has_value());
  EXPECT_FALSE(smoother.Covariance(window.back() + 1).has_value());
}

TEST(Fuser, ReportsTheBodyPoseThroughTheExtrinsic) {
  FuserOptions options;
  options.T_B_C = Pose3(Eigen::Vector3d(0.1, 0.0, 0.2), ExpSO3<double>(Eigen::Vector3d(0, 0, 0.3)));
  for (const FusionMode mode : {FusionMode::kReset, FusionMode::kEkf, FusionMode::kSmoothing}) {
    auto fuser = MakeFuser(mode, options);
    RunFuser(*fuser, SmallNoiseChain(0.5, 8));
    const PoseEstimate latest = *fuser->Latest();
    const Pose3 expected = latest.T_M_C * options.T_B_C.Inverse();
    EXPECT_LT(PoseMinus(latest.T_M_B, expected).norm(), 1e-12) << ToString(mode);
    EXPECT_TRUE(latest.covariance_body.allFinite());
    // The rotation block is only re-expressed in B: its trace is unchanged.
    // Reference: the covariance pushed through a numeric Jacobian of T -> T * T_C_B.
    const Pose3 T_C_B = options.T_B_C.Inverse();
    Matrix6d J = Matrix6d::Zero();
    for (int i = 0; i < 6; ++i) {
      const Vector6d d = 1e-6 * Vector6d::Unit(i);
      J.col(i) = (PoseMinus(PosePlus(latest.T_M_C, d) * T_C_B, latest.T_M_B) -
                  PoseMinus(PosePlus(latest.T_M_C, Vector6d(-d)) * T_C_B, latest.T_M_B)) /
                 2e-6;
    }
    const Matrix6d expected_covariance = J * latest.covariance * J.transpose();
    EXPECT_LT((latest.covariance_body - expected_covariance).norm(),
              1e-6 * expected_covariance.norm());
  }
}

TEST(Fuser, SetPoseRestartsAndResetForgets) {
  for (const FusionMode mode : {FusionMode::kOdometry,
                                FusionMode::kReset,
                                FusionMode::kEkf,
                                FusionMode::kSmoothing,
                                FusionMode::kBatch}) {
    auto fuser = MakeFuser(mode);
    const SimulatedStreams sequence = SmallNoiseChain(0.5, 9);
    RunFuser(*fuser, sequence);
    const Pose3 pose(Eigen::Vector3d(5, 6, 7), Eigen::Quaterniond::Identity());
    fuser->SetPose(sequence.stamps_ns.back(), pose, 1e-4 * Matrix6d::Identity());
    EXPECT_LT(PoseMinus(fuser->Latest()->T_M_C, pose).norm(), 1e-12) << ToString(mode);
    EXPECT_EQ(fuser->Trajectory().size(), 1u);
    fuser->Reset();
    EXPECT_FALSE(fuser->Latest().has_value());
    EXPECT_EQ(fuser->AddAbsolute(sequence.events[0].absolute), Verdict::kInitialized);
  }
}

// The same events, each absolute pose delivered right after the odometry that reaches its stamp.
SimulatedStreams OnTime(const SimulatedStreams& late) {
  SimulatedStreams on_time = late;
  on_time.events.clear();
  std::vector<StreamEvent> absolutes;
  for (const StreamEvent& event : late.events) {
    if (event.kind == StreamEvent::Kind::kAbsolute) {
      absolutes.push_back(event);
    }
  }
  std::stable_sort(
      absolutes.begin(), absolutes.end(), [](const StreamEvent& a, const StreamEvent& b) {
        return a.absolute.t_ns < b.absolute.t_ns;
      });
  auto next = absolutes.begin();
  const auto deliver_up_to = [&](int64_t t_ns) {
    for (; next != absolutes.end() && next->absolute.t_ns <= t_ns; ++next) {
      on_time.events.push_back(*next);
    }
  };
  deliver_up_to(late.stamps_ns.front());
  for (const StreamEvent& event : late.events) {
    if (event.kind == StreamEvent::Kind::kOdometry) {
      on_time.events.push_back(event);
      deliver_up_to(event.odometry.t_to_ns);
    }
  }
  return on_time;
}

// Poses delivered 8 steps late (in stamp order) give the estimates of the same poses delivered on
// time: exactly for the filters (they replay in stamp order), to solver tolerance for the smoother
// while no state leaves the window before its late pose arrives.
TEST(LatePoses, GiveTheSameEstimatesAsOnTime) {
  StreamOptions options = ConsistentOptions();
  options.duration_s = 2.0;
  options.absolute_latency_steps = 8;
  const SimulatedStreams late = SimulateStreams(StreamScenario::kChain, options, 12);
  const SimulatedStreams on_time = OnTime(late);
  SmootherOptions converged;
  converged.window_size = 90;  // More than the 60 states: nothing is marginalised.
  converged.solver.max_num_iterations = 50;
  converged.solver.function_tolerance = 1e-16;
  converged.solver.gradient_tolerance = 1e-16;
  converged.solver.parameter_tolerance = 1e-16;
  for (const FusionMode mode : {FusionMode::kReset,
                                FusionMode::kResetGated,
                                FusionMode::kEkf,
                                FusionMode::kSmoothing,
                                FusionMode::kBatch}) {
    auto a = MakeFuser(mode, FuserOptions(), converged);
    auto b = MakeFuser(mode, FuserOptions(), converged);
    RunFuser(*a, on_time);
    RunFuser(*b, late);
    EXPECT_GT(b->diagnostics().absolute_deferred + b->diagnostics().absolute_accepted, 5);
    EXPECT_EQ(a->diagnostics().absolute_accepted, b->diagnostics().absolute_accepted)
        << ToString(mode);
    const double tolerance =
        mode == FusionMode::kSmoothing || mode == FusionMode::kBatch ? 1e-7 : 1e-12;
    const std::vector<PoseEstimate> ta = a->Trajectory();
    const std::vector<PoseEstimate> tb = b->Trajectory();
    ASSERT_EQ(ta.size(), tb.size());
    for (std::size_t k = 0; k < ta.size(); ++k) {
      ASSERT_LT(PoseMinus(ta[k].T_M_C, tb[k].T_M_C).norm(), tolerance)
          << ToString(mode) << " state " << k;
    }
    EXPECT_LT((a->Latest()->covariance - b->Latest()->covariance).norm(),
              1e-6 * a->Latest()->covariance.norm())
        << ToString(mode);
  }
}

}  // namespace
}  // namespace mbfuse
