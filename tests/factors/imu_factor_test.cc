// SPDX-License-Identifier: BSD-3-Clause
// IMU preintegration and the IMU factor: against a finely integrated known motion, numeric bias
// Jacobians, a Monte Carlo covariance and NEES, and numeric factor Jacobians.
#include "mbfuse/factors/imu_factor.h"

#include <cmath>
#include <random>
#include <vector>

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "mbfuse/factors/motion_state_factors.h"
#include "mbfuse/factors/pose3_manifold.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

using testing::RandomPose;
using testing::RandomVector;

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

/// A known motion of the IMU: position and body rates in closed form, the rotation integrated
/// in 10 us steps (its error, ~1e-10 rad, is far below what the tests resolve).
class KnownMotion {
 public:
  explicit KnownMotion(double duration_s) {
    const double h = 1e-5;
    Eigen::Quaterniond q = ExpSO3<double>(Eigen::Vector3d(0.3, -0.2, 1.0));
    for (double t = 0.0; t <= duration_s + 1e-9; t += h) {
      rotations_.push_back(q);
      q = (q * ExpSO3<double>(Rate(t + 0.5 * h) * h)).normalized();
    }
    step_s_ = h;
  }
  static Eigen::Vector3d Position(double t) {
    return {0.5 * std::sin(1.3 * t), 0.3 * std::cos(0.7 * t), 0.2 * t * t};
  }
  static Eigen::Vector3d Velocity(double t) {
    return {0.65 * std::cos(1.3 * t), -0.21 * std::sin(0.7 * t), 0.4 * t};
  }
  static Eigen::Vector3d Acceleration(double t) {
    return {-0.845 * std::sin(1.3 * t), -0.147 * std::cos(0.7 * t), 0.4};
  }
  static Eigen::Vector3d Rate(double t) {
    return {0.4 * std::sin(2.0 * t), 0.3 * std::cos(t), 0.5 + 0.2 * t};
  }
  Eigen::Quaterniond Rotation(double t) const {
    return rotations_[static_cast<std::size_t>(std::lround(t / step_s_))];
  }
  Pose3 Pose(double t) const { return Pose3(Position(t), Rotation(t)); }
  /// Noise-free readings at `rate_hz` from 0 to the end.
  std::vector<ImuSample> Readings(double rate_hz, double duration_s) const {
    std::vector<ImuSample> samples;
    const int n = static_cast<int>(std::floor(duration_s * rate_hz));
    for (int k = 0; k <= n; ++k) {
      const double t = k / rate_hz;
      ImuSample sample;
      sample.t_ns = std::llround(t * 1e9);
      sample.gyro = Rate(t);
      sample.accel = Rotation(t).conjugate() * (Acceleration(t) - kGravity);
      samples.push_back(sample);
    }
    return samples;
  }

 private:
  std::vector<Eigen::Quaterniond> rotations_;
  double step_s_ = 1e-5;
};

struct DeltaErrors {
  double rotation_rad = 0.0;
  double velocity_mps = 0.0;
  double position_m = 0.0;
};

DeltaErrors PredictionErrors(const KnownMotion& motion, double rate_hz, double t0, double t1) {
  const ImuPreintegration pre = PreintegrateBetween(motion.Readings(rate_hz, t1 + 0.1),
                                                    std::llround(t0 * 1e9),
                                                    std::llround(t1 * 1e9),
                                                    Eigen::Vector3d::Zero(),
                                                    Eigen::Vector3d::Zero(),
                                                    ImuNoise());
  Pose3 T_j;
  Eigen::Vector3d v_j;
  pre.Predict(motion.Pose(t0), KnownMotion::Velocity(t0), kGravity, &T_j, &v_j);
  DeltaErrors errors;
  errors.rotation_rad = LogSO3<double>(T_j.rotation().conjugate() * motion.Rotation(t1)).norm();
  errors.velocity_mps = (v_j - KnownMotion::Velocity(t1)).norm();
  errors.position_m = (T_j.translation() - KnownMotion::Position(t1)).norm();
  return errors;
}

TEST(ImuPreintegration, PredictsAKnownMotionToSecondOrder) {
  const KnownMotion motion(2.3);
  // Over 1.5 s, between stamps that fall between readings.
  const DeltaErrors at_200 = PredictionErrors(motion, 200.0, 0.1234, 1.6234);
  const DeltaErrors at_800 = PredictionErrors(motion, 800.0, 0.1234, 1.6234);
  EXPECT_LT(at_200.rotation_rad, 1e-5);
  EXPECT_LT(at_200.velocity_mps, 1e-4);
  EXPECT_LT(at_200.position_m, 1e-4);
  // Four times the rate, a sixteenth of the error (second order; at least 10x less here).
  EXPECT_LT(at_800.rotation_rad, at_200.rotation_rad / 10.0);
  EXPECT_LT(at_800.velocity_mps, at_200.velocity_mps / 10.0);
  EXPECT_LT(at_800.position_m, at_200.position_m / 10.0);
}

TEST(ImuPreintegration, BiasJacobiansMatchReintegration) {
  const KnownMotion motion(1.2);
  const std::vector<ImuSample> samples = motion.Readings(200.0, 1.2);
  const Eigen::Vector3d bg(0.01, -0.02, 0.005);
  const Eigen::Vector3d ba(0.1, 0.05, -0.2);
  const auto integrate = [&](const Eigen::Vector3d& g, const Eigen::Vector3d& a) {
    return PreintegrateBetween(samples, 50'000'000, 1'050'000'000, g, a, ImuNoise());
  };
  const ImuPreintegration pre = integrate(bg, ba);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
    const ImuPreintegration g_step = integrate(bg + e, ba);
    const ImuPreintegration a_step = integrate(bg, ba + e);
    const Eigen::Vector3d dR =
        LogSO3<double>(pre.delta_rotation().conjugate() * g_step.delta_rotation()) / h;
    EXPECT_LT((dR - pre.dR_dbg().col(k)).norm(), 1e-5 * pre.dR_dbg().norm());
    EXPECT_LT(((g_step.delta_velocity() - pre.delta_velocity()) / h - pre.dv_dbg().col(k)).norm(),
              1e-5 * pre.dv_dbg().norm());
    EXPECT_LT(((g_step.delta_position() - pre.delta_position()) / h - pre.dp_dbg().col(k)).norm(),
              1e-5 * pre.dp_dbg().norm());
    EXPECT_LT(((a_step.delta_velocity() - pre.delta_velocity()) / h - pre.dv_dba().col(k)).norm(),
              1e-5 * pre.dv_dba().norm());
    EXPECT_LT(((a_step.delta_position() - pre.delta_position()) / h - pre.dp_dba().col(k)).norm(),
              1e-5 * pre.dp_dba().norm());
  }
}

// Noisy readings of the known motion, with white noise of the given densities at `rate_hz`.
std::vector<ImuSample> NoisyReadings(const std::vector<ImuSample>& clean,
                                     const ImuNoise& noise,
                                     double rate_hz,
                                     std::mt19937& rng) {
  std::vector<ImuSample> noisy = clean;
  for (ImuSample& sample : noisy) {
    sample.gyro += RandomVector(rng, noise.gyro_noise_density * std::sqrt(rate_hz));
    sample.accel += RandomVector(rng, noise.accel_noise_density * std::sqrt(rate_hz));
  }
  return noisy;
}

ImuNoise LargeNoise() {
  ImuNoise noise;
  noise.gyro_noise_density = 2e-3;
  noise.accel_noise_density = 2e-2;
  noise.gyro_random_walk = 1e-3;
  noise.accel_random_walk = 1e-2;
  return noise;
}

// The reading held over each step (Integrate directly): the covariance is the Monte Carlo one.
TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  const KnownMotion motion(0.6);
  const double rate = 200.0;
  const std::vector<ImuSample> clean = motion.Readings(rate, 0.5);
  const ImuNoise noise = LargeNoise();
  const auto integrate = [&](const std::vector<ImuSample>& samples) {
    ImuPreintegration pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
    for (const ImuSample& sample : samples) pre.Integrate(sample.gyro, sample.accel, 1.0 / rate);
    return pre;
  };
  const ImuPreintegration reference = integrate(clean);
  const Eigen::LLT<Matrix9d> llt(reference.covariance());
  std::mt19937 rng(7);
  const int trials = 2000;
  double nees_sum = 0.0;
  Matrix9d sample_covariance = Matrix9d::Zero();
  for (int trial = 0; trial < trials; ++trial) {
    const ImuPreintegration noisy = integrate(NoisyReadings(clean, noise, rate, rng));
    Vector9d e;
    e.head<3>() = LogSO3<double>(reference.delta_rotation().conjugate() * noisy.delta_rotation());
    e.segment<3>(3) = noisy.delta_velocity() - reference.delta_velocity();
    e.tail<3>() = noisy.delta_position() - reference.delta_position();
    nees_sum += e.dot(llt.solve(e));
    sample_covariance += e * e.transpose() / trials;
  }
  // NEES of 9 dof over 2000 trials: mean 9, standard error 0.095.
  EXPECT_NEAR(nees_sum / trials, 9.0, 0.4);
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(sample_covariance(i, i) / reference.covariance()(i, i), 1.0, 0.12) << "i " << i;
  }
}

/// Blocks of a two-state IMU factor, kept alive with the pointers to them.
struct ImuBlocks {
  ImuBlocks(const Pose3& T_i, const Vector9d& m_i_in, const Pose3& T_j, const Vector9d& m_j_in)
      : x_i(T_i.ToVector()), m_i(m_i_in), x_j(T_j.ToVector()), m_j(m_j_in) {
    pointers = {x_i.data(), x_j.data(), m_i.data(), m_j.data()};
  }
  Eigen::Matrix<double, kPoseSize, 1> x_i;
  Vector9d m_i;
  Eigen::Matrix<double, kPoseSize, 1> x_j;
  Vector9d m_j;
  std::vector<const double*> pointers;
};

Vector9d Motion(const Eigen::Vector3d& v, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  Vector9d m;
  m << v, bg, ba;
  return m;
}

Eigen::VectorXd FactorResiduals(const ceres::CostFunction& cost, const ImuBlocks& blocks) {
  Eigen::VectorXd r(cost.num_residuals());
  EXPECT_TRUE(cost.Evaluate(blocks.pointers.data(), r.data(), nullptr));
  return r;
}

// The factor at the true states, from noisy readings with true biases and a true bias walk:
// its squared whitened residual averages 15 (9 for the deltas, 6 for the biases' walk).
TEST(ImuFactor, NeesOfTheTrueStatesIsItsDimension) {
  const KnownMotion motion(0.5);
  const double rate = 200.0;
  const ImuNoise noise = LargeNoise();
  const Eigen::Vector3d bg(0.02, -0.01, 0.03);
  const Eigen::Vector3d ba(0.2, -0.1, 0.15);
  std::vector<ImuSample> clean = motion.Readings(rate, 0.5);
  for (ImuSample& sample : clean) {
    sample.gyro += bg;
    sample.accel += ba;
  }
  const int64_t t0 = 30'000'000;
  const int64_t t1 = 430'000'000;
  const double dt = 0.4;
  const Pose3 T_C_I(Eigen::Vector3d(0.02, -0.01, 0.005),
                    ExpSO3<double>(Eigen::Vector3d(0, 0.1, 0)));
  const Pose3 T_I_C = T_C_I.Inverse();
  std::mt19937 rng(11);
  const int trials = 1000;
  double nees_sum = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const ImuPreintegration pre =
        PreintegrateBetween(NoisyReadings(clean, noise, rate, rng), t0, t1, bg, ba, noise);
    const auto cost = ImuFactor::Create(pre, T_C_I, kGravity);
    const Eigen::Vector3d bg_j = bg + RandomVector(rng, noise.gyro_random_walk * std::sqrt(dt));
    const Eigen::Vector3d ba_j = ba + RandomVector(rng, noise.accel_random_walk * std::sqrt(dt));
    const ImuBlocks blocks(motion.Pose(t0 * 1e-9) * T_I_C,
                           Motion(KnownMotion::Velocity(t0 * 1e-9), bg, ba),
                           motion.Pose(t1 * 1e-9) * T_I_C,
                           Motion(KnownMotion::Velocity(t1 * 1e-9), bg_j, ba_j));
    nees_sum += FactorResiduals(*cost, blocks).squaredNorm();
  }
  // Standard error of the mean: sqrt(2 * 15 / 1000) = 0.17.
  EXPECT_NEAR(nees_sum / trials, 15.0, 0.8);
}

void ExpectImuJacobiansMatchNumeric(const ceres::CostFunction& cost, const ImuBlocks& blocks) {
  const Pose3Manifold pose_manifold;
  const std::vector<const ceres::Manifold*> manifolds = {
      &pose_manifold, &pose_manifold, nullptr, nullptr};
  ceres::NumericDiffOptions numeric_options;
  numeric_options.ridders_relative_initial_step_size = 1e-3;
  const ceres::GradientChecker checker(&cost, &manifolds, numeric_options);
  ceres::GradientChecker::ProbeResults results;
  if (checker.Probe(blocks.pointers.data(), 1e-7, &results)) {
    return;
  }
  // As testing::ExpectJacobiansMatchNumeric: tolerance relative to each block's scale.
  for (std::size_t i = 0; i < results.local_jacobians.size(); ++i) {
    const Eigen::MatrixXd& analytic = results.local_jacobians[i];
    const double scale = std::max(1.0, analytic.cwiseAbs().maxCoeff());
    EXPECT_LE((analytic - results.local_numeric_jacobians[i]).cwiseAbs().maxCoeff(), 1e-6 * scale)
        << "block " << i << "\n"
        << results.error_log;
  }
}

TEST(ImuFactor, JacobiansMatchNumericAtRandomAndEdgeStates) {
  const KnownMotion motion(0.5);
  const std::vector<ImuSample> samples = motion.Readings(200.0, 0.5);
  std::mt19937 rng(3);
  struct Case {
    Eigen::Vector3d bg_lin;
    Eigen::Vector3d ba_lin;
    double bias_scale;
    double rotation_scale;
  };
  const std::vector<Case> cases = {
      {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.01, 1.0},  // Random states.
      {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0, 1e-9},  // Near-zero rotations.
      {Eigen::Vector3d(0.5, -0.4, 0.3), Eigen::Vector3d(1, -1, 2), 0.5, 1.0}};  // Large biases.
  for (const Case& c : cases) {
    const ImuPreintegration pre =
        PreintegrateBetween(samples, 10'000'000, 43'333'333, c.bg_lin, c.ba_lin, ImuNoise());
    const Pose3 T_C_I(RandomVector(rng, 0.05), ExpSO3<double>(RandomVector(rng, 0.5)));
    const auto cost = ImuFactor::Create(pre, T_C_I, kGravity);
    for (int trial = 0; trial < 10; ++trial) {
      const Pose3 T_i(RandomVector(rng, 3.0), ExpSO3<double>(RandomVector(rng, c.rotation_scale)));
      const Pose3 T_j(RandomVector(rng, 3.0), ExpSO3<double>(RandomVector(rng, c.rotation_scale)));
      const ImuBlocks blocks(
          T_i,
          Motion(RandomVector(rng, 1.0),
                 c.bg_lin + RandomVector(rng, c.bias_scale),
                 c.ba_lin + RandomVector(rng, c.bias_scale)),
          T_j,
          Motion(RandomVector(rng, 1.0), RandomVector(rng, 0.1), RandomVector(rng, 0.1)));
      ExpectImuJacobiansMatchNumeric(*cost, blocks);
    }
  }
}

TEST(ImuFactor, IsZeroAtTheTrueStatesOfNoiseFreeReadings) {
  const KnownMotion motion(1.0);
  const Pose3 T_C_I(Eigen::Vector3d(0.03, 0.0, -0.01), ExpSO3<double>(Eigen::Vector3d(0.1, 0, 0)));
  const ImuPreintegration pre = PreintegrateBetween(motion.Readings(200.0, 1.0),
                                                    100'000'000,
                                                    133'333'333,
                                                    Eigen::Vector3d::Zero(),
                                                    Eigen::Vector3d::Zero(),
                                                    ImuNoise());
  const auto cost = ImuFactor::Create(pre, T_C_I, kGravity);
  const ImuBlocks blocks(motion.Pose(0.1) * T_C_I.Inverse(),
                         Motion(KnownMotion::Velocity(0.1), Eigen::Vector3d::Zero(), {0, 0, 0}),
                         motion.Pose(0.133333333) * T_C_I.Inverse(),
                         Motion(KnownMotion::Velocity(0.133333333), {0, 0, 0}, {0, 0, 0}));
  // Whitened: a small fraction of one sigma of a BMI055 over a 30 Hz frame.
  EXPECT_LT(FactorResiduals(*cost, blocks).norm(), 0.05);
  // A velocity 1 cm/s off is seen (tens of sigmas).
  ImuBlocks off = blocks;
  off.m_j(0) += 0.01;
  off.pointers = {off.x_i.data(), off.x_j.data(), off.m_i.data(), off.m_j.data()};
  EXPECT_GT(FactorResiduals(*cost, off).norm(), 10.0);
}

TEST(ImuPreintegration, AStillImuStaysPutAndATurningOneDoesNotMove) {
  const Eigen::Quaterniond tilt = ExpSO3<double>(Eigen::Vector3d(0.3, -0.5, 2.0));
  ImuPreintegration still(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise());
  for (int k = 0; k < 200; ++k) still.Integrate({0, 0, 0}, tilt.conjugate() * -kGravity, 0.005);
  Pose3 T_j;
  Eigen::Vector3d v_j;
  const Pose3 T_i(Eigen::Vector3d(1, 2, 3), tilt);
  still.Predict(T_i, Eigen::Vector3d::Zero(), kGravity, &T_j, &v_j);
  EXPECT_LT(v_j.norm(), 1e-12);
  EXPECT_LT((T_j.translation() - T_i.translation()).norm(), 1e-12);

  // Turning in place at 1 rad/s about a tilted axis: the specific force turns in the IMU's frame.
  const Eigen::Vector3d w(0.2, 0.5, 0.8);
  ImuPreintegration turning(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise());
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond q = tilt * ExpSO3<double>(w * ((k + 0.5) * 0.005));
    turning.Integrate(w, q.conjugate() * -kGravity, 0.005);
  }
  turning.Predict(T_i, Eigen::Vector3d::Zero(), kGravity, &T_j, &v_j);
  EXPECT_LT(v_j.norm(), 1e-4);
  EXPECT_LT((T_j.translation() - T_i.translation()).norm(), 1e-4);
  EXPECT_LT(LogSO3<double>(T_j.rotation().conjugate() * (tilt * ExpSO3<double>(w))).norm(), 1e-12);
}

TEST(ImuPreintegration, CoverageNeedsReadingsAroundAndBetween) {
  std::vector<ImuSample> samples(5);
  for (int k = 0; k < 5; ++k) samples[k].t_ns = k * 5'000'000;  // 0-20 ms, 200 Hz.
  EXPECT_TRUE(ImuCovers(samples, 1'000'000, 19'000'000, 6'000'000));
  EXPECT_TRUE(ImuCovers(samples, 0, 20'000'000, 6'000'000));
  EXPECT_FALSE(ImuCovers(samples, -7'000'000, 10'000'000, 6'000'000));  // Nothing before.
  EXPECT_FALSE(ImuCovers(samples, 1'000'000, 27'000'000, 6'000'000));   // Nothing after.
  samples.erase(samples.begin() + 2);                                   // A 10 ms gap.
  EXPECT_FALSE(ImuCovers(samples, 1'000'000, 19'000'000, 6'000'000));
  EXPECT_THROW(PreintegrateBetween({}, 0, 1, {0, 0, 0}, {0, 0, 0}, ImuNoise()),
               std::invalid_argument);
  ImuNoise bad;
  bad.gyro_random_walk = 0.0;
  EXPECT_THROW(ImuPreintegration({0, 0, 0}, {0, 0, 0}, bad), std::invalid_argument);
}

// ROS stamps are nanoseconds since 1970 (~1.7e18): a double holds them to 256 ns, which is 5e-5
// of a 200 Hz interval. Interpolating the readings must not go through the absolute stamp.
TEST(ImuPreintegration, GivesTheSameDeltasAtEpochStamps) {
  std::mt19937 rng(8);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<ImuSample> samples(12);
  for (int k = 0; k < 12; ++k) {
    samples[k].t_ns = k * 5'000'000 + (k % 3) * 1'234;  // A little jitter.
    samples[k].gyro = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    samples[k].accel = Eigen::Vector3d(unit(rng), unit(rng), 9.81 + unit(rng));
  }
  const int64_t epoch = 1'700'000'000'123'456'789LL;
  std::vector<ImuSample> shifted = samples;
  for (ImuSample& sample : shifted) sample.t_ns += epoch;
  const int64_t from = 3'333'333, to = 36'666'667;  // Steps cut between readings.
  const ImuPreintegration a =
      PreintegrateBetween(samples, from, to, {0, 0, 0}, {0, 0, 0}, ImuNoise());
  const ImuPreintegration b =
      PreintegrateBetween(shifted, from + epoch, to + epoch, {0, 0, 0}, {0, 0, 0}, ImuNoise());
  EXPECT_EQ(a.dt_s(), b.dt_s());
  EXPECT_LT((a.delta_velocity() - b.delta_velocity()).norm(), 1e-15);
  EXPECT_LT((a.delta_position() - b.delta_position()).norm(), 1e-15);
  EXPECT_LT(a.delta_rotation().angularDistance(b.delta_rotation()), 1e-15);
}

TEST(MotionStateFactors, WhitenTheirDifferences) {
  const Matrix9d S = 2.0 * Matrix9d::Identity();
  Vector9d mean = Vector9d::LinSpaced(9, 0.0, 1.0);
  Vector9d m = mean;
  m(4) += 0.5;
  const auto prior = MotionStatePriorFactor::Create(mean, S);
  const double* blocks[] = {m.data()};
  Vector9d r;
  ASSERT_TRUE(prior->Evaluate(blocks, r.data(), nullptr));
  EXPECT_NEAR(r.norm(), 1.0, 1e-12);
  const auto change = MotionStateChangeFactor::Create(S);
  const double* pair[] = {mean.data(), m.data()};
  ASSERT_TRUE(change->Evaluate(pair, r.data(), nullptr));
  EXPECT_NEAR(r(4), 1.0, 1e-12);
  EXPECT_NEAR(r.norm(), 1.0, 1e-12);
}

}  // namespace
}  // namespace mbfuse
