// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbfuse/common/stamped_pose.h"
#include "mbfuse/pipeline/pipeline.h"

namespace mbfuse {

/// What held a frame's online estimate, finer than PipelineFrame::HeldBy(): a depth fix is split
/// by its rank (3: a floor, 5: a corridor, 6: a corner), since each rank observes different
/// directions and is calibrated, or not, on its own.
std::string ConsistencyClass(const PipelineFrame& f);

/// An online estimate and what held it.
struct HeldEstimate {
  StampedPose estimate;
  std::string held_by;
};

/// report.json's "consistency": for all frames and for each class, the frames matched with the
/// truth, the mean and median NEES of the online estimate (6-DoF; consistent is 6 and 5.35) and
/// its confidently wrong frames (more than 10 cm off and outside its 99.9 % ellipsoid). Empty
/// without truth.
nlohmann::json ConsistencyReport(const std::vector<HeldEstimate>& online,
                                 const std::vector<StampedPose>& truth,
                                 int64_t max_difference_ns);

/// A pose the tracker called valid, with its own covariance (before the fuser's scale), at the
/// run's frame number `frame`.
struct TrackedPose {
  int frame = 0;
  StampedPose pose;
};

/// report.json's "consistency.tracker": the tracker's own calibration in the pipeline (started
/// from the fuser's prediction): its NEES against its covariance, and the lag-1 correlation of its
/// whitened errors over consecutive frames, pooled over the six axes (0 for independent errors).
/// A fuser that takes correlated errors as independent trusts a run of them too much. Empty
/// without truth.
nlohmann::json TrackerErrorReport(const std::vector<TrackedPose>& tracked,
                                  const std::vector<StampedPose>& truth,
                                  int64_t max_difference_ns);

/// A depth fix the alignment gave (fused or not), at the run's frame number `frame`.
struct DepthFix {
  int frame = 0;
  int64_t t_ns = 0;
  Pose3 T_M_C;
  Matrix6d information = Matrix6d::Zero();
  int rank = 0;
};

/// report.json's "consistency.depth": the depth alignment's own calibration in the pipeline. Each
/// fix's NEES over its observed directions (e^T W e, chi^2 of its rank if the information is
/// right) divided by its rank, and the correlation of consecutive fixes' errors, each pair
/// whitened by the newer fix's square-root information (so that both errors are seen along the
/// same directions; pairs of different ranks are left out), pooled. Empty without truth.
nlohmann::json DepthFixErrorReport(const std::vector<DepthFix>& fixes,
                                   const std::vector<StampedPose>& truth,
                                   int64_t max_difference_ns);

}  // namespace mbfuse
