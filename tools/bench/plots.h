// SPDX-License-Identifier: BSD-3-Clause
// SVG plots of mbfuse_bench runs (no plotting dependency: a few polylines).
#pragma once

#include <string>
#include <vector>

#include "mbfuse/evaluation/trajectory_metrics.h"

namespace mbfuse {

struct PlotSeries {
  std::string name;
  std::vector<StampedPose> poses;
};

/// Top-down (x-y in M) trajectories of every mode over the ground truth.
void WriteTopDownSvg(const std::string& path,
                     const std::string& title,
                     const std::vector<StampedPose>& truth,
                     const std::vector<PlotSeries>& series);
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
