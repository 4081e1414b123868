// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/measurement_streams/measurement_streams.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "mbfuse/common/random.h"

namespace mbfuse {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

double DefaultDuration(StreamScenario scenario) {
  switch (scenario) {
    case StreamScenario::kCorridorWalk:
      return 30.0;
    case StreamScenario::kDoorTurns:
      return 20.0;
    case StreamScenario::kLongLoop:
      return 360.0;
    case StreamScenario::kChain:
      return 10.0;
  }
  return 10.0;
}

// A level camera at p looking along heading yaw (optical z forward, x right, y down in a z-up
// model frame), with small pitch and roll.
Pose3 CameraPose(const Eigen::Vector3d& p, double yaw, double pitch, double roll) {
  const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d right(std::sin(yaw), -std::cos(yaw), 0.0);
  Eigen::Matrix3d R_M_level;
  R_M_level.col(0) = right;
  R_M_level.col(1) = Eigen::Vector3d(0, 0, -1);
  R_M_level.col(2) = forward;
  // Pitch about the camera's x axis, roll about its optical axis.
  const Eigen::Quaterniond q(R_M_level * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()));
  return Pose3(p, q.normalized());
}

Pose3 TruthAt(StreamScenario scenario, double t) {
  const double sway = 0.03 * std::sin(2.0 * M_PI * 1.8 * t);  // Walking gait.
  const double pitch = 2.0 * kDegToRad * std::sin(2.0 * M_PI * 0.9 * t);
  const double roll = 1.5 * kDegToRad * std::sin(2.0 * M_PI * 0.5 * t + 0.3);
  switch (scenario) {
    case StreamScenario::kCorridorWalk:
    case StreamScenario::kChain: {
      const double yaw = 10.0 * kDegToRad * std::sin(2.0 * M_PI * 0.1 * t);
      return CameraPose(Eigen::Vector3d(1.0 * t, sway, 1.5 + 0.5 * sway), yaw, pitch, roll);
    }
    case StreamScenario::kDoorTurns: {
      // The door is at +x; the camera turns away to +80 deg and -80 deg, with a 10 s period.
      const double yaw = 80.0 * kDegToRad * std::sin(2.0 * M_PI * t / 10.0);
      return CameraPose(
          Eigen::Vector3d(0.1 * std::sin(0.3 * t), 0.1 * sway, 1.5), yaw, pitch, roll);
    }
    case StreamScenario::kLongLoop: {
      // Around a 20 x 10 m rectangle at 1 m/s (60 m per lap), turning smoothly at the corners.
      constexpr double kLap = 60.0;
      const double s = std::fmod(t, kLap);
      Eigen::Vector3d p;
      double yaw = 0.0;
      if (s < 20.0) {
        p = {s, 0, 0};
        yaw = 0.0;
      } else if (s < 30.0) {
        p = {20, s - 20.0, 0};
        yaw = M_PI / 2;
      } else if (s < 50.0) {
        p = {50.0 - s, 10, 0};
        yaw = M_PI;
      } else {
        p = {0, 60.0 - s, 0};
        yaw = 3 * M_PI / 2;
      }
      // Blend the heading over the last metre of each side so the turn is smooth.
      const double side_end = s < 20 ? 20 : s < 30 ? 30 : s < 50 ? 50 : 60;
      const double blend = std::clamp(1.0 - (side_end - s), 0.0, 1.0);
      yaw += blend * blend * (3.0 - 2.0 * blend) * (M_PI / 2);
      p.z() = 1.5;
      p += Eigen::Vector3d(0, 0, 0.5 * sway);
      return CameraPose(p, yaw, pitch, roll);
    }
  }
  return Pose3::Identity();
}

bool ModelVisible(StreamScenario scenario, double t, const Pose3& truth) {
  switch (scenario) {
    case StreamScenario::kChain:
      return true;
    case StreamScenario::kCorridorWalk: {
      const double x = truth.translation().x();
      for (const double door_x : {5.0, 12.0, 19.0, 26.0, 33.0}) {
        const double ahead = door_x - x;
        if (ahead > 0.5 && ahead < 5.0) {
          return true;
        }
      }
      return false;
    }
    case StreamScenario::kDoorTurns: {
      const Eigen::Vector3d forward = truth.rotation() * Eigen::Vector3d::UnitZ();
      return std::atan2(std::abs(forward.y()), forward.x()) < 25.0 * kDegToRad;
    }
    case StreamScenario::kLongLoop:
      return std::fmod(t, 7.0) < 4.0;
  }
  return false;
}

Vector6d Sample(SplitMix64& rng, const Matrix6d& covariance) {
  Vector6d z;
  for (int i = 0; i < 6; ++i) {
    z(i) = rng.Gaussian();
  }
  return covariance.llt().matrixL() * z;
}

Eigen::Vector3d RandomUnit(SplitMix64& rng) {
  const double x = rng.Gaussian();
  const double y = rng.Gaussian();
  const double z = rng.Gaussian();
  return Eigen::Vector3d(x, y, z).normalized();
}

// The IMU's readings over the sequence (none without StreamOptions::imu); sets sequence->imu.
std::vector<ImuSample> SimulateStreamImu(StreamScenario scenario,
                                         const StreamOptions& options,
                                         uint32_t seed,
                                         SimulatedStreams* sequence) {
  if (!options.imu) {
    return {};
  }
  if (scenario == StreamScenario::kLongLoop) {
    throw std::invalid_argument(
        "long_loop has no IMU: its corners turn the velocity in an instant, which no IMU measures");
  }
  const double duration_s = static_cast<double>(sequence->stamps_ns.back()) * 1e-9;
  const Pose3 T_C_I = options.T_C_I;
  const SimulatedImu imu =
      SimulateImu([&](double t_s) { return TruthAt(scenario, t_s) * T_C_I; },
                  0.0,
                  duration_s + 2.0 / options.imu_rate_hz,  // A reading at or after the last stamp.
                  options.imu_rate_hz,
                  *options.imu,
                  seed);
  ImuOptions fuser_imu;
  fuser_imu.enabled = true;
  fuser_imu.noise = options.imu->noise;
  fuser_imu.T_C_I = T_C_I;
  sequence->imu = fuser_imu;
  return imu.samples;
}

}  // namespace

const char* ToString(StreamScenario scenario) {
  switch (scenario) {
    case StreamScenario::kCorridorWalk:
      return "corridor_walk";
    case StreamScenario::kDoorTurns:
      return "door_turns";
    case StreamScenario::kLongLoop:
      return "long_loop";
    case StreamScenario::kChain:
      return "chain";
  }
  return "unknown";
}

constexpr StreamScenario kAllStreamScenarios[] = {StreamScenario::kCorridorWalk,
                                                  StreamScenario::kDoorTurns,
                                                  StreamScenario::kLongLoop,
                                                  StreamScenario::kChain};

std::optional<StreamScenario> ParseStreamScenario(std::string_view name) {
  for (const StreamScenario s : kAllStreamScenarios) {
    if (name == ToString(s)) {
      return s;
    }
  }
  return std::nullopt;
}

std::string StreamScenarioNames(const std::string& separator) {
  std::string names;
  for (const StreamScenario s : kAllStreamScenarios)
    names += (names.empty() ? "" : separator) + std::string(ToString(s));
  return names;
}

std::vector<Pose3> StreamScenarioTrajectory(StreamScenario scenario,
                                            double duration_s,
                                            double rate_hz) {
  const double duration = duration_s > 0.0 ? duration_s : DefaultDuration(scenario);
  const int frames = static_cast<int>(std::round(duration * rate_hz)) + 1;
  std::vector<Pose3> poses;
  poses.reserve(frames);
  for (int k = 0; k < frames; ++k) {
    poses.push_back(TruthAt(scenario, k / rate_hz));
  }
  return poses;
}

SimulatedStreams SimulateStreams(StreamScenario scenario,
                                 const StreamOptions& options,
                                 uint32_t seed) {
  // The generator the image simulator uses too: a seed gives the same streams with every standard
  // library (std::normal_distribution's algorithm is the library's choice).
  SplitMix64 rng(seed);
  auto uniform = [](SplitMix64& r) { return r.Uniform(); };
  SimulatedStreams sequence;
  sequence.groundtruth =
      StreamScenarioTrajectory(scenario, options.duration_s, options.odometry_rate_hz);
  const double dt = 1.0 / options.odometry_rate_hz;
  for (std::size_t k = 0; k < sequence.groundtruth.size(); ++k) {
    sequence.stamps_ns.push_back(static_cast<int64_t>(std::llround(k * dt * 1e9)));
  }
  const int absolute_every = std::max(
      1, static_cast<int>(std::lround(options.odometry_rate_hz / options.absolute_rate_hz)));

  Matrix6d odometry_covariance = Matrix6d::Zero();
  odometry_covariance.topLeftCorner<3, 3>() =
      std::pow(options.odometry_sigma_m, 2) * Eigen::Matrix3d::Identity();
  odometry_covariance.bottomRightCorner<3, 3>() =
      std::pow(options.odometry_sigma_rad, 2) * Eigen::Matrix3d::Identity();

  auto absolute_at = [&](std::size_t k, bool outlier) {
    const Pose3& truth = sequence.groundtruth[k];
    // Position noise is larger along the optical axis (depth), expressed in M.
    const Eigen::Matrix3d R = truth.RotationMatrix();
    const Eigen::Vector3d sigma_C(options.absolute_sigma_lateral_m,
                                  options.absolute_sigma_lateral_m,
                                  options.absolute_sigma_depth_m);
    Matrix6d covariance = Matrix6d::Zero();
    covariance.topLeftCorner<3, 3>() = R * sigma_C.cwiseAbs2().asDiagonal() * R.transpose();
    covariance.bottomRightCorner<3, 3>() =
        std::pow(options.absolute_sigma_rad, 2) * Eigen::Matrix3d::Identity();
    covariance = 0.5 * (covariance + covariance.transpose()).eval();
    Vector6d noise = Sample(rng, covariance);
    if (outlier) {
      // Off by 0.5-1.0 m, or by 10-20 deg, or both.
      const double kind = uniform(rng);
      if (kind < 2.0 / 3.0) {
        noise.head<3>() = (0.5 + 0.5 * uniform(rng)) * RandomUnit(rng);
      }
      if (kind > 1.0 / 3.0) {
        noise.tail<3>() = (10.0 + 10.0 * uniform(rng)) * kDegToRad * RandomUnit(rng);
      }
    }
    StreamEvent event;
    event.kind = StreamEvent::Kind::kAbsolute;
    event.absolute.t_ns = sequence.stamps_ns[k];
    event.absolute.T_M_C = PosePlus(truth, noise);
    event.absolute.covariance = covariance;
    event.outlier = outlier;
    return event;
  };

  const std::vector<ImuSample> readings = SimulateStreamImu(scenario, options, seed, &sequence);
  std::size_t next_reading = 0;
  std::vector<std::pair<std::size_t, StreamEvent>> pending;  // (deliver at step, event)
  sequence.events.push_back(absolute_at(0, false));
  for (std::size_t k = 1; k < sequence.groundtruth.size(); ++k) {
    // The readings up to the first one at or after this step's end: they cover the step.
    while (next_reading < readings.size() &&
           (next_reading == 0 || readings[next_reading - 1].t_ns < sequence.stamps_ns[k])) {
      StreamEvent reading;
      reading.kind = StreamEvent::Kind::kImu;
      reading.imu = readings[next_reading++];
      sequence.events.push_back(reading);
    }
    const Pose3 truth_step = sequence.groundtruth[k - 1].Inverse() * sequence.groundtruth[k];
    // Drift: scale error on translation, yaw bias about the model vertical (in the camera frame).
    const Eigen::Vector3d up_C =
        sequence.groundtruth[k].rotation().conjugate() * Eigen::Vector3d::UnitZ();
    const Pose3 biased(
        truth_step.translation() * (1.0 + options.odometry_scale_error),
        truth_step.rotation() *
            ExpSO3<double>(Eigen::Vector3d(options.odometry_yaw_bias_rad_per_s * dt * up_C)));
    StreamEvent odometry;
    odometry.kind = StreamEvent::Kind::kOdometry;
    odometry.odometry.t_from_ns = sequence.stamps_ns[k - 1];
    odometry.odometry.t_to_ns = sequence.stamps_ns[k];
    odometry.odometry.T_from_to = PosePlus(biased, Sample(rng, odometry_covariance));
    odometry.odometry.covariance = odometry_covariance;
    sequence.events.push_back(odometry);

    const bool scheduled = k % absolute_every == 0;
    if (scheduled && ModelVisible(scenario, k * dt, sequence.groundtruth[k]) &&
        uniform(rng) >= options.dropout_probability) {
      const bool outlier = uniform(rng) < options.outlier_probability;
      pending.emplace_back(k + options.absolute_latency_steps, absolute_at(k, outlier));
    }
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->first <= k) {
        sequence.events.push_back(it->second);
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
  }
  return sequence;
}

}  // namespace mbfuse
