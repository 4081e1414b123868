// SPDX-License-Identifier: BSD-3-Clause
// The smoother with an IMU: nothing changes without one, bad readings, the window with
// marginalised motion blocks against batch, a still IMU and what an IMU cannot observe.
// (imu_consistency_test.cc: blind stretches and the biases, over seeds.)
#include <cmath>
#include <functional>
#include <memory>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "mbfuse/common/imu_simulator.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/estimator/sliding_window_smoother.h"
#include "testing/imu_walk.h"

namespace mbfuse {
namespace {

using testing::CameraFromImu;
using testing::Diagonal;
using testing::Drive;
using testing::ImuFuserOptions;
using testing::kFrameRate;
using testing::kImuRate;
using testing::Ns;
using testing::RunWalk;
using testing::SimulateWalkImu;
using testing::WalkingCamera;

TEST(SmootherWithImu, ReadingsChangeNothingWithoutAnImu) {
  const SimulatedImu imu = SimulateWalkImu(*ImuModelNamed("bmi055"), 4.0, 1);
  Drive drive;
  drive.duration_s = 4.0;
  SlidingWindowSmoother with_readings{FuserOptions(), SmootherOptions()};
  SlidingWindowSmoother without{FuserOptions(), SmootherOptions()};
  RunWalk(with_readings, imu, drive, 5);
  drive.feed_imu = false;
  RunWalk(without, imu, drive, 5);
  const std::vector<PoseEstimate> a = with_readings.Trajectory();
  const std::vector<PoseEstimate> b = without.Trajectory();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].T_M_C.ToVector(), b[i].T_M_C.ToVector());
    EXPECT_EQ(a[i].covariance, b[i].covariance);
  }
  EXPECT_FALSE(without.AddInertialState(Ns(5.0)));
  EXPECT_EQ(with_readings.diagnostics().imu_steps, 0);
}

TEST(SmootherWithImu, RejectsReadingsThatAreNotFiniteOrGoBack) {
  SlidingWindowSmoother smoother{ImuFuserOptions(*ImuModelNamed("bmi055")), SmootherOptions()};
  ImuSample sample;
  sample.t_ns = 10;
  smoother.AddImu(sample);
  EXPECT_THROW(smoother.AddImu(sample), std::invalid_argument);  // Same stamp.
  sample.t_ns = 20;
  sample.accel.x() = std::nan("");
  EXPECT_THROW(smoother.AddImu(sample), std::invalid_argument);
  EXPECT_FALSE(smoother.AddInertialState(30));  // Not initialised.
  FuserOptions bad = ImuFuserOptions(*ImuModelNamed("bmi055"));
  bad.imu.noise.accel_noise_density = -1.0;
  EXPECT_THROW((SlidingWindowSmoother{bad, SmootherOptions()}), std::invalid_argument);
}

// The most that `other` differs from `reference` in any direction, as a ratio of variances:
// max |eig(L^-1 other L^-T) - 1| with reference = L L^T.
double CovarianceRatioError(const Eigen::MatrixXd& reference, const Eigen::MatrixXd& other) {
  const Eigen::LLT<Eigen::MatrixXd> llt(reference);
  const Eigen::MatrixXd L_inv =
      llt.matrixL().solve(Eigen::MatrixXd::Identity(reference.rows(), reference.cols()));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(L_inv * other * L_inv.transpose());
  return (eigen.eigenvalues().array() - 1.0).abs().maxCoeff();
}

// The window marginalises motion blocks with their poses: its newest state agrees with batch's.
TEST(SmootherWithImu, NewestStateMatchesBatch) {
  const ImuModel model = *ImuModelNamed("bmi055");
  const SimulatedImu imu = SimulateWalkImu(model, 3.0, 2);
  Drive drive;
  drive.duration_s = 3.0;
  drive.odometry_until_s = 2.0;  // The last second on the IMU alone.
  drive.absolute_until_s = 2.0;
  SmootherOptions window;
  window.window_size = 20;
  SmootherOptions unbounded;
  unbounded.window_size = 0;
  SlidingWindowSmoother smoother{ImuFuserOptions(model), window};
  SlidingWindowSmoother batch{ImuFuserOptions(model), unbounded};
  RunWalk(smoother, imu, drive, 9);
  RunWalk(batch, imu, drive, 9);
  EXPECT_GT(smoother.diagnostics().marginalization_prior_rank, 0);
  const PoseEstimate a = *smoother.Latest();
  const PoseEstimate b = *batch.Latest();
  // Within a tenth of the estimate's sigma (~7 mm): the marginalisation prior stays linearised
  // where it was made (not first-estimate Jacobians), which batch does not have.
  EXPECT_LT((a.T_M_C.translation() - b.T_M_C.translation()).norm(), 1e-3);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(a.covariance(i, i) / b.covariance(i, i), 1.0, 0.05) << i;
  }
  // The last second's states were made by the IMU alone, their covariance propagated (from one
  // that absolute poses were folded into), not taken from the window again: it is the window's
  // all the same.
  EXPECT_LT(CovarianceRatioError(a.covariance, *smoother.Covariance(a.t_ns)), 0.01);
  const Vector9d m_a = *smoother.Motion(a.t_ns);
  const Vector9d m_b = *batch.Motion(b.t_ns);
  EXPECT_LT((m_a - m_b).norm(), 1e-3);
  // LatestMotion is the newest state's motion block, with the window's marginal covariance.
  const MotionEstimate latest = *smoother.LatestMotion();
  EXPECT_EQ(latest.t_ns, a.t_ns);
  Vector9d m_latest;
  m_latest << latest.velocity_M, latest.gyro_bias, latest.accel_bias;
  EXPECT_EQ(m_latest, m_a);
  // 2.3 % measured: the folds' second-order error is larger on the biases than on the pose.
  EXPECT_LT(CovarianceRatioError(latest.covariance, *smoother.MotionCovariance(a.t_ns)), 0.05);
  EXPECT_FALSE(MakeFuser(FusionMode::kResetGated, ImuFuserOptions(model))->LatestMotion());
  EXPECT_FALSE((SlidingWindowSmoother{FuserOptions(), window}.LatestMotion()));
}

// The velocity and bias directions are weak against their diagonal of J^T J: Levenberg-Marquardt
// from Ceres's default region (1e4) damps them and creeps; from ImuOptions' region a solve is
// about one Gauss-Newton step, and it ends no farther from the optimum.
TEST(SmootherWithImu, SolvesTakeAboutOneGaussNewtonStep) {
  const ImuModel model = *ImuModelNamed("bmi055");
  const SimulatedImu imu = SimulateWalkImu(model, 4.0, 3);
  Drive drive;
  drive.duration_s = 4.0;
  SmootherOptions window;
  window.window_size = 30;
  const auto run = [&](double radius) {
    FuserOptions options = ImuFuserOptions(model);
    options.imu.initial_trust_region_radius = radius;
    auto smoother = std::make_unique<SlidingWindowSmoother>(options, window);
    RunWalk(*smoother, imu, drive, 4);
    return smoother;
  };
  const auto per_solve = [](const SlidingWindowSmoother& smoother) {
    const Diagnostics& d = smoother.diagnostics();
    return static_cast<double>(d.solver_iterations) / static_cast<double>(d.solves);
  };
  const auto near_gauss_newton = run(FuserOptions().imu.initial_trust_region_radius);
  const auto ceres_default = run(ceres::Solver::Options().initial_trust_region_radius);
  ASSERT_GE(near_gauss_newton->diagnostics().solves, 15);
  EXPECT_LT(per_solve(*near_gauss_newton), 3.5);  // 2.7 measured.
  EXPECT_GT(per_solve(*ceres_default), 6.0);      // 9.6 of at most 10.
  const PoseEstimate a = *near_gauss_newton->Latest();
  const PoseEstimate b = *ceres_default->Latest();
  EXPECT_LT((a.T_M_C.translation() - b.T_M_C.translation()).norm(),
            0.05 * std::sqrt(a.covariance(0, 0)));
}

// An absolute pose on the newest state is folded into its covariance by a Kalman update instead
// of factorising the window: exact in the linearised window, so it differs from the window's own
// only by the solve's move of the linearisation point (0.3-3 % on the generated sequences).
// Correlated poses (FuserOptions::absolute_correlation_time_s) are on the two newest poses: they
// update the pair's joint marginal, known from the newest state's link, just as exactly.
class FoldTest : public ::testing::TestWithParam<double> {};

TEST_P(FoldTest, FoldsAbsolutePosesIntoTheNewestCovarianceAsTheWindowWould) {
  const ImuModel model = *ImuModelNamed("bmi055");
  const SimulatedImu imu = SimulateWalkImu(model, 5.0, 4);
  SmootherOptions window;
  window.window_size = 30;
  FuserOptions options = ImuFuserOptions(model);
  options.absolute_correlation_time_s = GetParam();
  for (const double duration_s : {1.0, 2.2, 3.4, 4.6}) {
    Drive drive;
    drive.duration_s = duration_s;
    // Correlated poses on every frame: each on the newest pair.
    drive.absolute_every_n_frames = GetParam() > 0.0 ? 1 : 6;
    SlidingWindowSmoother smoother{options, window};
    RunWalk(smoother, imu, drive, 5);
    const PoseEstimate latest = *smoother.Latest();
    EXPECT_GT(smoother.diagnostics().covariance_folds, 0);
    EXPECT_LT(CovarianceRatioError(latest.covariance, *smoother.Covariance(latest.t_ns)), 0.01)
        << duration_s;
  }
}

INSTANTIATE_TEST_SUITE_P(CorrelationTimes, FoldTest, ::testing::Values(0.0, 0.19));

double TiltError(const Pose3& estimate, const Pose3& truth) {
  // The angle between the two frames' idea of "down".
  const Eigen::Vector3d down_estimate = estimate.rotation().conjugate() * -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d down_truth = truth.rotation().conjugate() * -Eigen::Vector3d::UnitZ();
  return std::acos(std::min(1.0, down_estimate.dot(down_truth)));
}

// A camera that sees itself stand still: the IMU finds which way is down; nothing finds the yaw
// or the position.
TEST(SmootherWithImu, AStillImuFindsGravityAndStaysStillButNotItsYaw) {
  const ImuModel model = *ImuModelNamed("bmi055");
  const Pose3 T_C_I = CameraFromImu();
  const Pose3 truth = WalkingCamera(0.0);
  const SimulatedImu imu =
      SimulateImu([&](double) { return truth * T_C_I; }, 0.0, 5.2, kImuRate, model, 3);
  SlidingWindowSmoother smoother{ImuFuserOptions(model), SmootherOptions()};
  for (const ImuSample& sample : imu.samples) {
    if (sample.t_ns <= Ns(0.01))
      smoother.AddImu(sample);
  }
  // Started 3 deg off in roll, with 6 deg of uncertainty in rotation.
  Vector6d start_error = Vector6d::Zero();
  start_error(3) = 3.0 * M_PI / 180.0;
  const Matrix6d start_covariance = Diagonal(0.01, 0.1);
  smoother.SetPose(0, PosePlus(truth, start_error), start_covariance);
  std::size_t next = 0;
  while (next < imu.samples.size() && imu.samples[next].t_ns <= Ns(0.01)) ++next;
  for (int k = 1; k <= 150; ++k) {
    while (next < imu.samples.size() && imu.samples[next].t_ns <= Ns(k / kFrameRate + 0.005)) {
      smoother.AddImu(imu.samples[next++]);
    }
    // The camera sees that it does not move (odometry), not where it is or which way it faces.
    RelativePose still;
    still.t_from_ns = Ns((k - 1) / kFrameRate);
    still.t_to_ns = Ns(k / kFrameRate);
    still.covariance = Diagonal(0.003, 0.002);
    smoother.AddOdometry(still);
  }
  EXPECT_EQ(smoother.diagnostics().imu_steps, 150);
  const PoseEstimate latest = *smoother.Latest();
  EXPECT_LT(TiltError(latest.T_M_C, truth), 0.3 * M_PI / 180.0);
  EXPECT_LT(smoother.Motion(latest.t_ns)->head<3>().norm(), 0.02);
  // What the IMU cannot see: the heading about gravity and the position keep their uncertainty.
  const Eigen::Vector3d up_in_camera = truth.rotation().conjugate() * Eigen::Vector3d::UnitZ();
  const double yaw_variance =
      up_in_camera.dot(latest.covariance.bottomRightCorner<3, 3>() * up_in_camera);
  EXPECT_GT(yaw_variance, 0.9 * start_covariance(5, 5));
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(latest.covariance(i, i), start_covariance(i, i)) << i;
  }
}

}  // namespace
}  // namespace mbfuse
