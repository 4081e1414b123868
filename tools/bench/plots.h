// SPDX-License-Identifier: BSD-3-Clause
// SVG plots of mbfuse_bench runs (no plotting dependency: a few polylines).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mbfuse/evaluation/trajectory_metrics.h"

namespace mbfuse {

struct PlotSeries {
  std::string name;
  std::vector<StampedPose> poses;
};

/// Round tick values within [lo, hi]: multiples of a step of 1, 2 or 5 times a power of ten, about
/// `target` intervals (0.02, 0.04, ..., not 0.028, 0.055).
std::vector<double> RoundTicks(double lo, double hi, int target);

/// Top-down (x-y in M) trajectories of every mode over the ground truth, over the model's edges
/// seen from above (the floor plan; may be empty).
void WriteTopDownSvg(const std::string& path,
                     const std::string& title,
                     const std::vector<StampedPose>& truth,
                     const std::vector<PlotSeries>& series,
                     const std::vector<std::array<Eigen::Vector3d, 2>>& floor_plan = {});
/// Position error against time for every mode (frames without an estimate leave gaps).
void WriteErrorSvg(const std::string& path,
                   const std::string& title,
                   const std::vector<StampedPose>& truth,
                   const std::vector<PlotSeries>& series);
/// One row per mode: a bar where the mode had a pose, empty where it had none.
void WriteAvailabilitySvg(const std::string& path,
                          const std::string& title,
                          int64_t t0_ns,
                          int64_t t1_ns,
                          const std::vector<PlotSeries>& series);

}  // namespace mbfuse
