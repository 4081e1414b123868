// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/mapping/cloud_to_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace mbfuse {
namespace {
constexpr double kFirstRadius = 0.05;
}  // namespace

C2MResult CloudToMesh(const std::vector<Eigen::Vector3d>& points,
                      const TriangleIndex& index,
                      bool signed_distance,
                      const std::vector<double>& max_distances_m,
                      int threads) {
  if (max_distances_m.empty() || threads < 1) {
    throw std::invalid_argument("CloudToMesh: needs at least one maximum distance and one thread");
  }
  const double search = *std::max_element(max_distances_m.begin(), max_distances_m.end());
  C2MResult result;
  result.points = points.size();
  result.distances.assign(points.size(), std::numeric_limits<double>::infinity());
  const TriangleMesh& mesh = index.mesh();
  auto work = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      // Most map points lie within centimetres: a small first radius prunes the traversal early;
      // only points with nothing that close search the full radius. Both are exact.
      ClosestPoint c = index.Closest(points[i], std::min(search, kFirstRadius));
      if (!c.found && search > kFirstRadius)
        c = index.Closest(points[i], search);
      if (!c.found)
        continue;
      double d = c.distance;
      if (signed_distance &&
          (points[i] - c.point).dot(mesh.Normal(static_cast<size_t>(c.triangle))) < 0.0)
        d = -d;
      result.distances[i] = d;
    }
  };
  std::vector<std::thread> pool;
  const size_t chunk = (points.size() + threads - 1) / threads;
  for (int t = 0; t < threads; ++t) {
    const size_t begin = std::min(points.size(), t * chunk);
    const size_t end = std::min(points.size(), begin + chunk);
    if (begin < end)
      pool.emplace_back(work, begin, end);
  }
  for (std::thread& thread : pool) thread.join();

  for (double limit : max_distances_m) {
    C2MThreshold stats;
    stats.max_distance_m = limit;
    double sum = 0.0, sum_sq = 0.0;
    size_t within = 0;
    for (double d : result.distances) {
      const double a = std::abs(d);
      if (!(a <= limit))
        continue;
      ++within;
      sum += a;
      sum_sq += a * a;
    }
    if (within > 0) {
      stats.fraction = static_cast<double>(within) / points.size();
      stats.mean_m = sum / within;
      stats.std_m = std::sqrt(std::max(0.0, sum_sq / within - stats.mean_m * stats.mean_m));
    }
    result.thresholds.push_back(stats);
  }
  return result;
}

}  // namespace mbfuse
