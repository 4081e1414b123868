// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

#include "mbfuse/geometry/triangle_index.h"
#include "mbfuse/geometry/triangle_mesh.h"

namespace mbfuse {

/// The paper's Table 1 for one maximum distance: the fraction of points within it, and the mean
/// and standard deviation of those points' distances.
struct C2MThreshold {
  double max_distance_m = 0.0;
  double fraction = 0.0;
  double mean_m = 0.0;
  double std_m = 0.0;
};

struct C2MResult {
  size_t points = 0;
  std::vector<C2MThreshold> thresholds;
  /// Per point: CloudCompare's C2M distance (to the closest point of the nearest triangle: face,
  /// edge or vertex), signed by that triangle's normal when asked; +-infinity beyond the largest
  /// threshold (not searched further).
  std::vector<double> distances;
};

/// Cloud-to-mesh distances and the Table 1 statistics for `max_distances_m` (0.1, 0.2, 0.5, 1.0 by
/// default), on `threads` threads over one BVH.
C2MResult CloudToMesh(const std::vector<Eigen::Vector3d>& points,
                      const TriangleIndex& mesh,
                      bool signed_distance = false,
                      const std::vector<double>& max_distances_m = {0.1, 0.2, 0.5, 1.0},
                      int threads = 2);

}  // namespace mbfuse
