// SPDX-License-Identifier: BSD-3-Clause
// SVG plots of mbfuse_bench runs (no plotting dependency: a few polylines).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_import/import_building.h"

namespace mbfuse {

struct PlotSeries {
  std::string name;
  std::vector<StampedPose> poses;
};

/// Round tick values within [lo, hi]: multiples of a step of 1, 2 or 5 times a power of ten, about
/// `target` intervals (0.02, 0.04, ..., not 0.028, 0.055).
std::vector<double> RoundTicks(double lo, double hi, int target);

/// One layer of the floor plan under the trajectories.
struct FloorPlanLayer {
  std::string name;  ///< For the legend: "Erdgeschoss, cut at 1.20 m".
  std::vector<std::array<Eigen::Vector3d, 2>> lines;
  bool walked = true;  ///< The ground truth is on it: drawn dark; the others light and dashed.
};

/// The floor plan of a run: the model cut 1.2 m above each storey's floor (IFC storeys), the
/// storeys the ground truth walks on marked; without storeys, the model cut at the ground truth's
/// median height. Where the cut is empty (a model below the camera: an object on a table), the
/// model's edges seen from above instead. Nothing without a ground truth.
std::vector<FloorPlanLayer> FloorPlan(const PolygonModel& model,
                                      const std::vector<Storey>& storeys,
                                      const std::vector<StampedPose>& truth);

/// Top-down (x-y in M) trajectories of every mode over the ground truth, over the floor plan.
void WriteTopDownSvg(const std::string& path,
                     const std::string& title,
                     const std::vector<StampedPose>& truth,
                     const std::vector<PlotSeries>& series,
                     const std::vector<FloorPlanLayer>& floor_plan = {});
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
