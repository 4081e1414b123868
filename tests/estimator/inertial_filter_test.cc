// SPDX-License-Identifier: BSD-3-Clause
// The ekf with an IMU (InertialFilterFuser): against batch at the newest state, late poses as if
// in order, a blind stretch on the IMU alone inside its covariance, and ekf unchanged without one.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <variant>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "mbfuse/common/imu_simulator.h"
#include "mbfuse/estimator/chi_squared.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/estimator/inertial_filter_fuser.h"
#include "mbfuse/estimator/sliding_window_smoother.h"
#include "testing/imu_walk.h"

namespace mbfuse {
namespace {

using testing::Drive;
using testing::ImuFuserOptions;
using testing::Ns;
using testing::RunWalk;
using testing::SimulateWalkImu;
using testing::WalkingCamera;

// The most that `other` differs from `reference` in any direction, as a ratio of variances.
double CovarianceRatioError(const Eigen::MatrixXd& reference, const Eigen::MatrixXd& other) {
  const Eigen::LLT<Eigen::MatrixXd> llt(reference);
  const Eigen::MatrixXd L_inv =
      llt.matrixL().solve(Eigen::MatrixXd::Identity(reference.rows(), reference.cols()));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(L_inv * other * L_inv.transpose());
  return (eigen.eigenvalues().array() - 1.0).abs().maxCoeff();
}

// Records what a driver feeds, to feed it again in another order.
class Recorder final : public Fuser {
 public:
  struct InertialState {
    int64_t t_ns;
  };
  using Event = std::variant<RelativePose, AbsolutePose, ImuSample, InertialState>;

  void AddOdometry(const RelativePose& odometry) override { events.emplace_back(odometry); }
  Verdict AddAbsolute(const AbsolutePose& measurement) override {
    events.emplace_back(measurement);
    return Verdict::kAccepted;
  }
  void AddImu(const ImuSample& sample) override { events.emplace_back(sample); }
  bool AddInertialState(int64_t t_ns) override {
    events.emplace_back(InertialState{t_ns});
    return true;
  }
  void SetPose(int64_t, const Pose3&, const Matrix6d&) override {}
  void Reset() override {}
  [[nodiscard]] std::optional<PoseEstimate> Latest() const override { return std::nullopt; }
  [[nodiscard]] std::vector<PoseEstimate> Trajectory() const override { return {}; }
  [[nodiscard]] Diagnostics diagnostics() const override { return {}; }

  std::vector<Event> events;
};

// Feeds the events to `fuser`, each absolute pose after the first held back by `delay` odometry
// steps (it arrives late, stamped in the past).
void Replay(const std::vector<Recorder::Event>& events, int delay, Fuser& fuser) {
  std::vector<std::pair<int, AbsolutePose>> held;
  int steps = 0;
  bool initialised = false;
  for (const Recorder::Event& event : events) {
    if (const auto* odometry = std::get_if<RelativePose>(&event)) {
      fuser.AddOdometry(*odometry);
      ++steps;
    } else if (const auto* absolute = std::get_if<AbsolutePose>(&event)) {
      if (initialised) {
        held.emplace_back(steps + delay, *absolute);
      } else {
        fuser.AddAbsolute(*absolute);
        initialised = true;
      }
    } else if (const auto* sample = std::get_if<ImuSample>(&event)) {
      fuser.AddImu(*sample);
    } else {
      ASSERT_TRUE(fuser.AddInertialState(std::get<Recorder::InertialState>(event).t_ns));
      ++steps;
    }
    while (!held.empty() && held.front().first <= steps) {
      fuser.AddAbsolute(held.front().second);
      held.erase(held.begin());
    }
  }
  for (const auto& [step, absolute] : held) fuser.AddAbsolute(absolute);
}

TEST(EkfWithImu, IsAnInertialFilterOnlyWithAnImu) {
  const ImuModel model = *ImuModelNamed("bmi055");
  EXPECT_NE(
      dynamic_cast<InertialFilterFuser*>(MakeFuser(FusionMode::kEkf, ImuFuserOptions(model)).get()),
      nullptr);
  EXPECT_EQ(dynamic_cast<InertialFilterFuser*>(MakeFuser(FusionMode::kEkf).get()), nullptr);
  EXPECT_THROW(InertialFilterFuser{FuserOptions()}, std::invalid_argument);
  EXPECT_TRUE(UsesImu(FusionMode::kEkf));
  EXPECT_FALSE(UsesImu(FusionMode::kResetGated));

  // Without an IMU, ekf ignores the readings: the same, digit for digit.
  const SimulatedImu imu = SimulateWalkImu(model, 3.0, 1);
  Drive drive;
  drive.duration_s = 3.0;
  const auto with_readings = MakeFuser(FusionMode::kEkf);
  const auto without = MakeFuser(FusionMode::kEkf);
  RunWalk(*with_readings, imu, drive, 4);
  drive.feed_imu = false;
  RunWalk(*without, imu, drive, 4);
  const std::vector<PoseEstimate> a = with_readings->Trajectory();
  const std::vector<PoseEstimate> b = without->Trajectory();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].T_M_C.ToVector(), b[i].T_M_C.ToVector());
    EXPECT_EQ(a[i].covariance, b[i].covariance);
  }
  EXPECT_FALSE(with_readings->LatestMotion());
}

// For a linear system the filter's newest state is batch's exactly; here the filter linearises
// each step once, at its prediction, and batch at its optimum.
TEST(EkfWithImu, NewestStateMatchesBatch) {
  const ImuModel model = *ImuModelNamed("bmi055");
  const SimulatedImu imu = SimulateWalkImu(model, 3.0, 2);
  Drive drive;
  drive.duration_s = 3.0;
  drive.odometry_until_s = 2.0;  // The last second on the IMU alone.
  drive.absolute_until_s = 2.0;
  const auto ekf = MakeFuser(FusionMode::kEkf, ImuFuserOptions(model));
  const auto batch = MakeFuser(FusionMode::kBatch, ImuFuserOptions(model));
  RunWalk(*ekf, imu, drive, 9);
  RunWalk(*batch, imu, drive, 9);
  const PoseEstimate a = *ekf->Latest();
  const PoseEstimate b = *batch->Latest();
  const Eigen::Vector3d difference = a.T_M_C.translation() - b.T_M_C.translation();
  const double sigmas =
      std::sqrt(difference.dot(b.covariance.topLeftCorner<3, 3>().ldlt().solve(difference)));
  std::cout << "ekf - batch: " << 1e3 * difference.norm() << " mm, " << sigmas << " sigma\n";
  EXPECT_LT(sigmas, 0.1);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(a.covariance(i, i) / b.covariance(i, i), 1.0, 0.05) << i;
  }
  const MotionEstimate m_a = *ekf->LatestMotion();
  const MotionEstimate m_b = *batch->LatestMotion();
  EXPECT_EQ(m_a.t_ns, a.t_ns);
  EXPECT_LT((m_a.velocity_M - m_b.velocity_M).norm(), 0.1 * std::sqrt(m_b.covariance(0, 0)));
  for (int i = 0; i < kMotionSize; ++i) {
    EXPECT_NEAR(m_a.covariance(i, i) / m_b.covariance(i, i), 1.0, 0.1) << i;
  }
  EXPECT_EQ(ekf->diagnostics().imu_steps, static_cast<int>(3.0 * testing::kFrameRate));
}

TEST(EkfWithImu, LateAbsolutePosesGiveTheInOrderResult) {
  const ImuModel model = *ImuModelNamed("bmi055");
  const SimulatedImu imu = SimulateWalkImu(model, 4.0, 3);
  Drive drive;
  drive.duration_s = 4.0;
  drive.odometry_until_s = 3.0;
  Recorder recorder;
  RunWalk(recorder, imu, drive, 5);
  const auto in_order = MakeFuser(FusionMode::kEkf, ImuFuserOptions(model));
  const auto late = MakeFuser(FusionMode::kEkf, ImuFuserOptions(model));
  Replay(recorder.events, 0, *in_order);
  Replay(recorder.events, 4, *late);  // 4 frames: 0.13 s late, within history_s.
  const std::vector<PoseEstimate> a = in_order->Trajectory();
  const std::vector<PoseEstimate> b = late->Trajectory();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 100U);
  // Not to the digit, as FilterFuser's: the steps after a late pose are linked again with their
  // preintegrations as first made, at the biases before the pose, corrected to first order.
  double worst_sigmas = 0.0, worst_covariance = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d d = a[i].T_M_C.translation() - b[i].T_M_C.translation();
    worst_sigmas = std::max(
        worst_sigmas, std::sqrt(d.dot(a[i].covariance.topLeftCorner<3, 3>().ldlt().solve(d))));
    worst_covariance =
        std::max(worst_covariance, CovarianceRatioError(a[i].covariance, b[i].covariance));
  }
  std::cout << "late against in order: " << worst_sigmas << " sigma, covariance "
            << worst_covariance << "\n";
  EXPECT_LT(worst_sigmas, 0.01);      // 5e-4 measured.
  EXPECT_LT(worst_covariance, 1e-3);  // 2.5e-4 measured.
  EXPECT_EQ(in_order->diagnostics().absolute_accepted, late->diagnostics().absolute_accepted);
  EXPECT_GT(late->diagnostics().absolute_accepted, 15);
}

// As the smoother's test (imu_consistency_test.cc): 6 s with the model and odometry, then 3 s on
// the IMU alone, and the biases after the first 6 s.
TEST(EkfWithImu, CrossesABlindStretchInsideItsCovariance) {
  const ImuModel model = *ImuModelNamed("bmi055");
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const SimulatedImu imu = SimulateWalkImu(model, 9.0, seed);
    Drive drive;
    drive.duration_s = 9.0;
    drive.odometry_until_s = 6.0;
    drive.absolute_until_s = 6.0;
    const auto ekf = MakeFuser(FusionMode::kEkf, ImuFuserOptions(model));
    RunWalk(*ekf, imu, drive, static_cast<uint32_t>(seed));
    const PoseEstimate latest = *ekf->Latest();
    const Eigen::Vector3d error = latest.T_M_C.translation() - WalkingCamera(9.0).translation();
    const double nees = error.dot(latest.covariance.topLeftCorner<3, 3>().ldlt().solve(error));
    std::cout << "seed " << seed << ": " << 100.0 * error.norm() << " cm off after 3 s blind, NEES "
              << nees << "\n";
    EXPECT_LT(error.norm(), 0.2) << "seed " << seed;
    EXPECT_LT(nees, ChiSquaredQuantile(3, 0.999)) << "seed " << seed;
    EXPECT_EQ(ekf->diagnostics().imu_gaps, 0);
  }
}

}  // namespace
}  // namespace mbfuse
