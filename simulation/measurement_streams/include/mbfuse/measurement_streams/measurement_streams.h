// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mbfuse/common/imu_simulator.h"
#include "mbfuse/estimator/options.h"
#include "mbfuse/estimator/types.h"

namespace mbfuse {

// The measurement-stream simulator: odometry and model-based pose streams with their noise,
// drift, dropouts and outliers, without images. For the estimator's tests and mbfuse_sim_bench;
// not installed. (The image simulator, frontends/sim, renders whole RGB-D sequences.)

/// Streams scenarios (no images): a ground-truth camera trajectory in a z-up model frame and a
/// rule for when the model-based tracker can see the model. Named apart from the image
/// simulator's scenarios, which are other runs.
enum class StreamScenario {
  kCorridorWalk,  ///< Walk 30 s down a corridor at ~1 m/s past four doors; the model is seen
                  ///< while a door is 0.5-5 m ahead, so sightings alternate with 2 s gaps.
  kDoorTurns,     ///< 3 m in front of a door, turn away to +-80 deg yaw and back, twice; the
                  ///< model is seen only within 25 deg of facing the door (seconds without it).
  kLongLoop,  ///< 360 s around a 20 m x 10 m corridor loop (10,000+ updates), 4 s seen / 3 s not.
  kChain      ///< 10 s straight walk with the model always in view (for tests).
};

const char* ToString(StreamScenario scenario);
std::optional<StreamScenario> ParseStreamScenario(std::string_view name);
/// Every scenario's name joined by `separator` ("corridor_walk, door_turns, long_loop, chain").
std::string StreamScenarioNames(const std::string& separator = ", ");

/// Noise, drift and failure models of the simulated sensors.
struct StreamOptions {
  /// Duration [s]; 0 takes the scenario's own.
  double duration_s = 0.0;
  /// Odometry rate [Hz]; one state per odometry step.
  double odometry_rate_hz = 30.0;
  /// Absolute-pose rate [Hz] (poses are at odometry stamps, every rate/absolute_rate frames).
  double absolute_rate_hz = 5.0;
  /// Odometry noise per step, translation [m] and rotation [rad] standard deviations.
  double odometry_sigma_m = 0.003;
  double odometry_sigma_rad = 0.002;
  /// Odometry drift that the reported covariance does not cover: a yaw-rate bias [rad/s] about
  /// the model's vertical and a translation scale error (0.01 = 1% too long).
  double odometry_yaw_bias_rad_per_s = 0.002;
  double odometry_scale_error = 0.005;
  /// Absolute-pose noise: lateral and depth (along the optical axis) position [m], rotation [rad].
  double absolute_sigma_lateral_m = 0.02;
  double absolute_sigma_depth_m = 0.05;
  double absolute_sigma_rad = 0.01;
  /// Probability that a scheduled absolute pose is missing while the model is in view.
  double dropout_probability = 0.1;
  /// Probability that a delivered absolute pose is an outlier: 0.5-1.0 m and/or 10-20 deg off,
  /// with the nominal covariance.
  double outlier_probability = 0.1;
  /// Absolute poses are delivered this many odometry steps after their stamp (tracker latency).
  int absolute_latency_steps = 0;
  /// An IMU rigidly on the camera (none by default): its model's readings at imu_rate_hz from the
  /// trajectory's derivatives, each delivered before the first odometry step that ends after it.
  /// Not with long_loop, whose corners turn the velocity in an instant, which no IMU can measure.
  std::optional<ImuModel> imu;
  double imu_rate_hz = 200.0;
  /// Kalibr's T_cam_imu (p_C = T_C_I p_I): 2 cm beside the camera, as mbfuse_gen's.
  Pose3 T_C_I = Pose3(Eigen::Vector3d(-0.02, 0.005, 0.01), Eigen::Quaterniond::Identity());
};

/// One measurement arrival, in the order a fuser receives them.
struct StreamEvent {
  enum class Kind { kOdometry, kAbsolute, kImu };
  Kind kind = Kind::kOdometry;
  RelativePose odometry;
  AbsolutePose absolute;
  ImuSample imu;
  bool outlier = false;  ///< Ground truth about an absolute pose.
};

struct SimulatedStreams {
  std::vector<int64_t> stamps_ns;
  std::vector<Pose3> groundtruth;  ///< T_M_C at each stamp.
  std::vector<StreamEvent> events;
  /// With StreamOptions::imu: the fuser's options for the simulated IMU (its noise, extrinsic).
  std::optional<ImuOptions> imu;
};

/// Simulates a scenario; deterministic for a seed (the IMU's noise draws from its own generator:
/// a seed gives the same odometry and poses with and without it). The first event is an inlier
/// absolute pose at the first stamp, so every fuser initialises at t = 0.
/// @throws std::invalid_argument for an IMU on long_loop.
SimulatedStreams SimulateStreams(StreamScenario scenario,
                                 const StreamOptions& options,
                                 uint32_t seed);

/// The ground-truth trajectory alone (no noise), for tests that build their own measurements.
std::vector<Pose3> StreamScenarioTrajectory(StreamScenario scenario,
                                            double duration_s,
                                            double rate_hz);

}  // namespace mbfuse
