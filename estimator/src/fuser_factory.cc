// SPDX-License-Identifier: BSD-3-Clause
#include <string>

#include "mbfuse/estimator/filter_fuser.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/estimator/inertial_filter_fuser.h"
#include "mbfuse/estimator/model_only_fuser.h"
#include "mbfuse/estimator/sliding_window_smoother.h"

namespace mbfuse {

const char* ToString(FusionMode mode) {
  switch (mode) {
    case FusionMode::kModel:
      return "model";
    case FusionMode::kOdometry:
      return "odometry";
    case FusionMode::kReset:
      return "reset";
    case FusionMode::kResetGated:
      return "reset_gated";
    case FusionMode::kEkf:
      return "ekf";
    case FusionMode::kSmoothing:
      return "smoothing";
    case FusionMode::kBatch:
      return "batch";
  }
  return "unknown";
}

const std::vector<FusionMode>& AllFusionModes() {
  static const std::vector<FusionMode> kModes = {FusionMode::kModel,
                                                 FusionMode::kOdometry,
                                                 FusionMode::kReset,
                                                 FusionMode::kResetGated,
                                                 FusionMode::kEkf,
                                                 FusionMode::kSmoothing,
                                                 FusionMode::kBatch};
  return kModes;
}

std::string FusionModeNames(const std::string& separator) {
  std::string names;
  for (const FusionMode mode : AllFusionModes()) {
    names += (names.empty() ? "" : separator) + std::string(ToString(mode));
  }
  return names;
}

bool UsesOdometry(FusionMode mode) { return mode != FusionMode::kModel; }

bool UsesImu(FusionMode mode) {
  return mode == FusionMode::kEkf || mode == FusionMode::kSmoothing || mode == FusionMode::kBatch;
}

std::optional<FusionMode> ParseFusionMode(std::string_view name) {
  for (const FusionMode mode : AllFusionModes()) {
    if (name == ToString(mode)) {
      return mode;
    }
  }
  return std::nullopt;
}

std::unique_ptr<Fuser> MakeFuser(FusionMode mode,
                                 const FuserOptions& options,
                                 const SmootherOptions& smoother) {
  switch (mode) {
    case FusionMode::kModel:
      return std::make_unique<ModelOnlyFuser>(options);
    case FusionMode::kOdometry:
      return std::make_unique<FilterFuser>(FilterFuser::Update::kNone, options);
    case FusionMode::kReset:
      return std::make_unique<FilterFuser>(
          FilterFuser::Update::kHardReset, options, FilterFuser::Gate::kNone);
    case FusionMode::kResetGated:
      return std::make_unique<FilterFuser>(FilterFuser::Update::kHardReset, options);
    case FusionMode::kEkf:
      if (options.imu.enabled) {
        return std::make_unique<InertialFilterFuser>(options);
      }
      return std::make_unique<FilterFuser>(FilterFuser::Update::kKalman, options);
    case FusionMode::kSmoothing:
      return std::make_unique<SlidingWindowSmoother>(options, smoother);
    case FusionMode::kBatch: {
      SmootherOptions batch = smoother;
      batch.window_size = 0;
      batch.window_duration_s = 0.0;
      batch.solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      return std::make_unique<SlidingWindowSmoother>(options, batch);
    }
  }
  return nullptr;
}

}  // namespace mbfuse
