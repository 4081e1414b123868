// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/model_section.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace mbfuse {
namespace {

// A face steeper than this crosses the plane along a line we can order points on; a face flatter
// than this is a floor or a ceiling, and lies in the plane or misses it.
constexpr double kMinHorizontalNormal = 1e-9;

}  // namespace

std::vector<std::array<Eigen::Vector3d, 2>> HorizontalSection(const PolygonModel& model,
                                                              double height_m) {
  std::vector<std::array<Eigen::Vector3d, 2>> segments;
  std::vector<Eigen::Vector3d> crossings;
  for (size_t f = 0; f < model.faces.size(); ++f) {
    const std::vector<int>& corners = model.faces[f].vertices;
    const Eigen::Vector3d normal = model.Normal(f);
    const Eigen::Vector3d along = Eigen::Vector3d::UnitZ().cross(normal);
    if (along.norm() < kMinHorizontalNormal)
      continue;
    crossings.clear();
    for (size_t i = 0; i < corners.size(); ++i) {
      const Eigen::Vector3d& a = model.points[corners[i]];
      const Eigen::Vector3d& b = model.points[corners[(i + 1) % corners.size()]];
      if ((a.z() < height_m) == (b.z() < height_m))
        continue;
      const double s = (height_m - a.z()) / (b.z() - a.z());
      Eigen::Vector3d p = a + s * (b - a);
      p.z() = height_m;
      crossings.push_back(p);
    }
    // Inside and outside alternate along the line: pair the crossings in their order on it.
    std::sort(crossings.begin(), crossings.end(), [&](const auto& p, const auto& q) {
      return p.dot(along) < q.dot(along);
    });
    for (size_t i = 0; i + 1 < crossings.size(); i += 2) {
      if ((crossings[i + 1] - crossings[i]).norm() > 0.0)
        segments.push_back({crossings[i], crossings[i + 1]});
    }
  }
  return segments;
}

}  // namespace mbfuse
