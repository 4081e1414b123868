// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mbfuse/estimator/options.h"
#include "mbfuse/estimator/types.h"

namespace mbfuse {

/// The interface of every fusion mode.
///
/// Input contract (all modes):
///  - Odometry chains: each RelativePose starts at the stamp where the previous one ended
///    (t_from_ns == previous t_to_ns) and t_to_ns > t_from_ns. Right after (re)initialisation,
///    odometry ending at or before the initial stamp is dropped, and one that spans it is cut at
///    it.
///  - Absolute poses may arrive late (older stamps) or early (newer than the last odometry).
///  - Malformed input (NaN, a covariance that is not symmetric positive definite, time going
///    backwards, odometry that does not chain) throws std::invalid_argument and changes nothing.
///
/// Threading: a Fuser is single-threaded; call it from one thread, or wrap it in ThreadSafeFuser.
class Fuser {
 public:
  virtual ~Fuser() = default;

  /// Adds a relative pose; the estimate at t_to_ns is available from Latest() on return (in every
  /// mode but kModel, which has no motion model).
  virtual void AddOdometry(const RelativePose& odometry) = 0;
  /// Adds an absolute pose; the first one initialises the estimator.
  virtual Verdict AddAbsolute(const AbsolutePose& measurement) = 0;
  /// Adds a relative pose between two earlier states that odometry did not chain (a small loop
  /// closure against a keyframe: t_from_ns an older state, t_to_ns any state up to the latest).
  /// Modes that keep no past states ignore it (kIgnored); the smoother fuses it when both stamps
  /// are states of its window (kAccepted), else kTooOld.
  /// @throws std::invalid_argument for malformed input (NaN, non-SPD covariance, t_from >= t_to).
  virtual Verdict AddLoopClosure(const RelativePose& closure) {
    (void)closure;
    return Verdict::kIgnored;
  }
  /// Several closures at once (one frame's), a verdict each as AddLoopClosure's. The smoother
  /// gates them against the same window and solves once; here they are added one by one.
  virtual std::vector<Verdict> AddLoopClosures(const std::vector<RelativePose>& closures) {
    std::vector<Verdict> verdicts;
    for (const RelativePose& closure : closures) verdicts.push_back(AddLoopClosure(closure));
    return verdicts;
  }
  /// Adds an absolute pose that observes only some directions (PartialAbsolutePose), at the stamp
  /// of an existing state; it never initialises. The smoother (and batch) fuse it behind a
  /// chi-squared gate with as many degrees of freedom as the information's rank; kTooOld if no
  /// state has its stamp, kIgnored if it observes nothing or the mode does not take it (filters).
  /// @throws std::invalid_argument if the information is not finite, symmetric and PSD.
  virtual Verdict AddPartialAbsolute(const PartialAbsolutePose& measurement) {
    (void)measurement;
    return Verdict::kIgnored;
  }
  /// Adds an IMU reading, stamped on the IMU's clock (FuserOptions::imu::time_shift_s relates it
  /// to the camera's). Readings come in time order, and those up to a state's stamp before the
  /// odometry (or AddInertialState) that makes the state: a step whose readings came late is
  /// joined without them. Modes without an IMU (FuserOptions::imu.enabled false, or a mode for
  /// which UsesImu is false) ignore readings (all but model after checking them).
  /// @throws std::invalid_argument for a non-finite reading or one not after the previous one.
  virtual void AddImu(const ImuSample& sample) { (void)sample; }
  /// Adds a state at t_ns joined to the latest by the IMU alone (a frame without odometry).
  /// Returns false, changing nothing, where the mode has no IMU, before initialisation, or where
  /// the readings do not cover the step.
  /// @throws std::invalid_argument if t_ns is not after the latest state.
  virtual bool AddInertialState(int64_t t_ns) {
    (void)t_ns;
    return false;
  }
  /// Forgets everything and restarts from a known pose (e.g. a user re-initialisation).
  virtual void SetPose(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) = 0;
  /// Forgets everything; the next absolute pose initialises again.
  virtual void Reset() = 0;

  /// The estimate at the latest odometry stamp; nullopt before initialisation.
  [[nodiscard]] virtual std::optional<PoseEstimate> Latest() const = 0;
  /// With an IMU: the latest state's velocity and biases with their covariance (what a twist is
  /// made of); nullopt in modes without one or before initialisation.
  [[nodiscard]] virtual std::optional<MotionEstimate> LatestMotion() const { return std::nullopt; }
  /// The best estimate of every state so far, in time order.
  [[nodiscard]] virtual std::vector<PoseEstimate> Trajectory() const = 0;
  [[nodiscard]] virtual Diagnostics diagnostics() const = 0;
};

/// The fusion modes (docs/estimator.md); one list, used by every tool, config and report.
///  - kModel is no fusion: the absolute poses alone (the model tracker's trajectory).
///  - kOdometry is dead reckoning from the first absolute pose.
///  - kReset is the paper's hard reset: every absolute pose re-anchors the estimate, ungated.
///  - kResetGated is the same behind the chi-squared gate that ekf and smoothing use.
enum class FusionMode { kModel, kOdometry, kReset, kResetGated, kEkf, kSmoothing, kBatch };

const char* ToString(FusionMode mode);
/// Every mode, in the order the tools list them.
const std::vector<FusionMode>& AllFusionModes();
/// Their names joined by `separator` ("model, odometry, reset, reset_gated, ekf, smoothing,
/// batch").
std::string FusionModeNames(const std::string& separator = ", ");
/// Whether the mode uses relative motion (all but kModel): callers skip computing it otherwise.
bool UsesOdometry(FusionMode mode);
/// Whether the mode fuses an IMU when FuserOptions::imu is enabled (ekf, smoothing and batch;
/// odometry, reset, reset_gated and model ignore its readings).
bool UsesImu(FusionMode mode);
/// Parses a name from FusionModeNames().
std::optional<FusionMode> ParseFusionMode(std::string_view name);

/// Creates a fuser of the given mode. Filters use only `options` (ekf with an IMU is an
/// InertialFilterFuser); batch uses `smoother` with the window bounds removed and a sparse linear
/// solver.
/// @throws std::invalid_argument if the options are not valid.
std::unique_ptr<Fuser> MakeFuser(FusionMode mode,
                                 const FuserOptions& options = FuserOptions(),
                                 const SmootherOptions& smoother = SmootherOptions());

}  // namespace mbfuse
