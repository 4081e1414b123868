// SPDX-License-Identifier: BSD-3-Clause
// The measurement-stream simulator's IMU (what mbfuse_sim_bench --imu runs on): readings that
// cover every odometry step, the same odometry and poses as without it, and a smoother that
// drifts less in rotation with it.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "mbfuse/common/imu_simulator.h"
#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/measurement_streams/measurement_streams.h"
#include "testing/fuser_helpers.h"

namespace mbfuse {
namespace {

StreamOptions WithImu() {
  StreamOptions options;
  options.imu = ImuModelNamed("bmi055");
  return options;
}

TEST(StreamsWithAnImu, DeliverReadingsThatCoverEachStepAndChangeNothingElse) {
  const SimulatedStreams with = SimulateStreams(StreamScenario::kCorridorWalk, WithImu(), 3);
  const SimulatedStreams without =
      SimulateStreams(StreamScenario::kCorridorWalk, StreamOptions(), 3);
  ASSERT_TRUE(with.imu.has_value());
  EXPECT_FALSE(without.imu.has_value());
  EXPECT_EQ(with.imu->T_C_I.ToVector(), StreamOptions().T_C_I.ToVector());
  std::vector<const StreamEvent*> others;
  int64_t last_reading_ns = -1;
  int readings = 0;
  for (const StreamEvent& event : with.events) {
    if (event.kind == StreamEvent::Kind::kImu) {
      EXPECT_GT(event.imu.t_ns, last_reading_ns);
      last_reading_ns = event.imu.t_ns;
      ++readings;
      continue;
    }
    if (event.kind == StreamEvent::Kind::kOdometry) {
      EXPECT_GE(last_reading_ns, event.odometry.t_to_ns);  // The step is covered.
    }
    others.push_back(&event);
  }
  const double duration_s = static_cast<double>(with.stamps_ns.back()) * 1e-9;
  EXPECT_NEAR(readings, 200.0 * duration_s, 3.0);
  ASSERT_EQ(others.size(), without.events.size());
  for (std::size_t i = 0; i < others.size(); ++i) {
    const StreamEvent& a = *others[i];
    const StreamEvent& b = without.events[i];
    ASSERT_EQ(a.kind, b.kind) << i;
    EXPECT_EQ(a.odometry.T_from_to.ToVector(), b.odometry.T_from_to.ToVector()) << i;
    EXPECT_EQ(a.absolute.T_M_C.ToVector(), b.absolute.T_M_C.ToVector()) << i;
  }
  EXPECT_THROW(SimulateStreams(StreamScenario::kLongLoop, WithImu(), 1), std::invalid_argument);
}

// Odometry's rotation drifts (a yaw-rate bias the covariance does not cover); the gyroscope does
// not: frame-to-frame rotation errors fall several times (0.20 to 0.02 deg in mbfuse_sim_bench).
TEST(StreamsWithAnImu, TheSmootherDriftsLessInRotationWithIt) {
  const SimulatedStreams sequence = SimulateStreams(StreamScenario::kCorridorWalk, WithImu(), 5);
  FuserOptions with_imu;
  with_imu.imu = *sequence.imu;
  SlidingWindowSmoother plain{FuserOptions(), SmootherOptions()};
  SlidingWindowSmoother inertial{with_imu, SmootherOptions()};
  testing::RunFuser(plain, sequence);  // Without IMU, which ignores the readings.
  testing::RunFuser(inertial, sequence);
  EXPECT_EQ(plain.diagnostics().imu_steps, 0);
  EXPECT_GT(inertial.diagnostics().imu_steps, 800);
  const auto rotation_step_error = [&](const SlidingWindowSmoother& smoother) {
    const std::vector<PoseEstimate> trajectory = smoother.Trajectory();
    double sum_sq = 0.0;
    for (std::size_t i = 1; i < trajectory.size(); ++i) {
      const std::size_t a = testing::FrameAt(sequence, trajectory[i - 1].t_ns);
      const std::size_t b = testing::FrameAt(sequence, trajectory[i].t_ns);
      const Pose3 estimated = trajectory[i - 1].T_M_C.Inverse() * trajectory[i].T_M_C;
      const Pose3 truth = sequence.groundtruth[a].Inverse() * sequence.groundtruth[b];
      sum_sq += LogSO3<double>(estimated.rotation().conjugate() * truth.rotation()).squaredNorm();
    }
    return std::sqrt(sum_sq / static_cast<double>(trajectory.size() - 1));
  };
  EXPECT_LT(rotation_step_error(inertial), 0.3 * rotation_step_error(plain));
}

}  // namespace
}  // namespace mbfuse
