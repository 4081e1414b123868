// SPDX-License-Identifier: BSD-3-Clause
// The smoother with an IMU over seeds (seconds each, labelled slow): a three-second blind stretch
// crossed on the IMU alone, inside its own covariance, and the biases estimated within 3 sigma.
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "mbfuse/estimator/chi_squared.h"
#include "mbfuse/estimator/sliding_window_smoother.h"
#include "testing/imu_walk.h"

namespace mbfuse {
namespace {

using testing::Drive;
using testing::ImuFuserOptions;
using testing::kImuRate;
using testing::RunWalk;
using testing::SimulateWalkImu;
using testing::WalkingCamera;

// 6 s with the model and odometry, then 3 s with neither at ~1 m/s. The error of a BMI055 grows
// mostly with the gyroscope bias the first 6 s left (a tilt that grows, turning gravity into a
// horizontal acceleration: error ~ g b_g t^3 / 6), the velocity and the accelerometer bias: about
// 10 cm (1 sigma) after 3 s here, tens of centimetres after 6 s.
TEST(SmootherWithImu, CrossesAThreeSecondBlindStretchOnTheImuAlone) {
  const ImuModel model = *ImuModelNamed("bmi055");
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const SimulatedImu imu = SimulateWalkImu(model, 9.0, seed);
    Drive drive;
    drive.duration_s = 9.0;
    drive.odometry_until_s = 6.0;
    drive.absolute_until_s = 6.0;
    SlidingWindowSmoother smoother{ImuFuserOptions(model), SmootherOptions()};
    RunWalk(smoother, imu, drive, static_cast<uint32_t>(seed));
    const PoseEstimate latest = *smoother.Latest();
    const Eigen::Vector3d error = latest.T_M_C.translation() - WalkingCamera(9.0).translation();
    const double nees = error.dot(latest.covariance.topLeftCorner<3, 3>().ldlt().solve(error));
    std::cout << "seed " << seed << ": " << 100.0 * error.norm()
              << " cm off after 3 s blind, sigma "
              << 100.0 * std::sqrt(latest.covariance.topLeftCorner<3, 3>().trace()) << " cm, NEES "
              << nees << "\n";
    EXPECT_LT(error.norm(), 0.2) << "seed " << seed;
    // Inside its own ellipsoid: not confidently wrong.
    EXPECT_LT(nees, ChiSquaredQuantile(3, 0.999)) << "seed " << seed;
    EXPECT_EQ(smoother.diagnostics().imu_gaps, 0);
  }
}

TEST(SmootherWithImu, EstimatesTheBiasesWithinThreeSigma) {
  const ImuModel model = *ImuModelNamed("bmi055");
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const SimulatedImu imu = SimulateWalkImu(model, 10.0, seed);
    Drive drive;
    drive.duration_s = 10.0;
    SlidingWindowSmoother smoother{ImuFuserOptions(model), SmootherOptions()};
    RunWalk(smoother, imu, drive, static_cast<uint32_t>(seed));
    const int64_t t = smoother.Latest()->t_ns;
    const Vector9d motion = *smoother.Motion(t);
    const Matrix9d covariance = *smoother.MotionCovariance(t);
    const std::size_t k = static_cast<std::size_t>(std::llround(t * 1e-9 * kImuRate));
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs(motion(3 + i) - imu.gyro_bias[k](i)),
                3.0 * std::sqrt(covariance(3 + i, 3 + i)))
          << "gyro " << i << " seed " << seed;
      EXPECT_LT(std::abs(motion(6 + i) - imu.accel_bias[k](i)),
                3.0 * std::sqrt(covariance(6 + i, 6 + i)))
          << "accel " << i << " seed " << seed;
    }
    // And they are estimated, not just covered: the gyro's to better than its turn-on spread.
    EXPECT_LT(std::sqrt(covariance(3, 3)), 0.5 * model.initial_gyro_bias_sigma);
  }
}

}  // namespace
}  // namespace mbfuse
