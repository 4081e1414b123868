// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/localization/pose_candidates.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace mbfuse {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

double Heading(const Eigen::Vector3d& v) { return std::atan2(v.y(), v.x()); }

}  // namespace

double CameraYaw(const Pose3& T_M_C) {
  return Heading(T_M_C.rotation() * Eigen::Vector3d::UnitZ());
}

bool SearchRegion::Contains(const Pose3& T_M_C) const {
  const Eigen::Vector3d d = T_M_C.translation() - predicted_T_M_C.translation();
  return d.head<2>().norm() <= radius_m &&
         std::abs(WrapAngle(CameraYaw(T_M_C) - CameraYaw(predicted_T_M_C))) <= yaw_tolerance_rad;
}

ModelLayout AnalyseModel(const PolygonModel& model) {
  ValidatePolygonModel(model, "AnalyseModel");
  ModelLayout layout;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  layout.min_xy = Eigen::Vector2d::Constant(INFINITY);
  layout.max_xy = Eigen::Vector2d::Constant(-INFINITY);
  for (const Eigen::Vector3d& p : model.points) {
    layout.min_xy = layout.min_xy.cwiseMin(p.head<2>());
    layout.max_xy = layout.max_xy.cwiseMax(p.head<2>());
  }
  for (size_t i = 0; i < model.faces.size(); ++i) {
    const Eigen::Vector3d n = model.Normal(i);
    const Eigen::Vector3d& p0 = model.points[static_cast<size_t>(model.faces[i].vertices[0])];
    if (n.dot(up) > 0.99) {
      const double h = p0.z();
      if (std::none_of(layout.floor_heights.begin(), layout.floor_heights.end(), [&](double f) {
            return std::abs(f - h) < 0.05;
          }))
        layout.floor_heights.push_back(h);
    } else if (std::abs(n.dot(up)) < 0.02) {
      WallFace wall;
      wall.face = static_cast<int>(i);
      wall.normal = Eigen::Vector3d(n.x(), n.y(), 0.0).normalized();
      wall.offset = wall.normal.dot(p0);
      wall.axis = up.cross(wall.normal);
      wall.along_min = wall.z_min = INFINITY;
      wall.along_max = wall.z_max = -INFINITY;
      for (int v : model.faces[i].vertices) {
        const Eigen::Vector3d& p = model.points[static_cast<size_t>(v)];
        const double s = wall.axis.dot(p);
        wall.along_min = std::min(wall.along_min, s);
        wall.along_max = std::max(wall.along_max, s);
        wall.z_min = std::min(wall.z_min, p.z());
        wall.z_max = std::max(wall.z_max, p.z());
      }
      if (wall.along_max - wall.along_min > 0.3)  // Door openings are faces too; keep them out.
        layout.walls.push_back(wall);
    }
  }
  if (layout.floor_heights.empty())
    throw std::invalid_argument(
        "the model has no floor (no face facing +z): --init auto needs one");
  if (layout.walls.empty())
    throw std::invalid_argument("the model has no vertical face: --init auto needs walls");
  return layout;
}

std::vector<PoseCandidate> GenerateCandidates(const ScenePlanes& planes,
                                              const ModelLayout& layout,
                                              const CandidateOptions& o) {
  std::vector<PoseCandidate> out;
  if (!planes.floor || planes.walls.empty())
    return out;
  const Eigen::Quaterniond level =
      Eigen::Quaterniond::FromTwoVectors(planes.up_C, Eigen::Vector3d::UnitZ());
  const double cos_parallel = std::cos(o.parallel_tolerance_deg * kDegToRad);
  const double cos_second = std::cos(o.second_wall_min_angle_deg * kDegToRad);
  const auto reaches = [&](const WallFace& wall, double eye) {
    return eye >= wall.z_min - o.storey_tolerance_m && eye <= wall.z_max + o.storey_tolerance_m;
  };
  // Each floor's walls: those that reach the camera's eye height above it.
  std::vector<std::vector<const WallFace*>> walls_of_floor(layout.floor_heights.size());
  for (size_t f = 0; f < layout.floor_heights.size(); ++f) {
    for (const WallFace& wall : layout.walls) {
      if (reaches(wall, layout.floor_heights[f] + planes.height_m))
        walls_of_floor[f].push_back(&wall);
    }
  }
  // Each seen wall in turn: the strongest may be a blend of a wall and a door recess just behind
  // its plane, tilted by a few degrees; another seen wall is then the clean one.
  for (size_t primary = 0; primary < planes.walls.size(); ++primary) {
    const WallPlane& seen = planes.walls[primary];
    const Eigen::Vector3d seen_L = level * seen.normal_C;
    for (const WallFace& wall : layout.walls) {
      const double yaw = Heading(wall.normal) - Heading(seen_L);
      const Eigen::Quaterniond R =
          Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * level;
      // The seen stretch, relative to the camera, along the face.
      const double a = wall.axis.dot(R * seen.first_C), b = wall.axis.dot(R * seen.last_C);
      const double lo = wall.along_min - o.extent_tolerance_m - std::min(a, b);
      const double hi = wall.along_max + o.extent_tolerance_m - std::max(a, b);
      if (hi < lo)
        continue;
      const Eigen::Vector3d across = (wall.offset + seen.distance_m) * wall.normal;
      for (size_t f = 0; f < layout.floor_heights.size(); ++f) {
        const double floor = layout.floor_heights[f];
        if (!reaches(wall, floor + planes.height_m))
          continue;
        const Eigen::Vector3d base = across + (floor + planes.height_m) * Eigen::Vector3d::UnitZ();
        auto add = [&](double s) {
          out.push_back({Pose3(base + s * wall.axis, R.normalized()), wall.axis});
        };
        // A second wall at an angle fixes the position along the first.
        for (size_t k = 0; k < planes.walls.size(); ++k) {
          const WallPlane& other = planes.walls[k];
          if (std::abs(other.normal_C.dot(seen.normal_C)) > cos_second)
            continue;
          const Eigen::Vector3d other_M = R * other.normal_C;
          for (const WallFace* other_face : walls_of_floor[f]) {
            const WallFace& face = *other_face;
            if (face.normal.dot(other_M) < cos_parallel)
              continue;
            const double s = (face.offset + other.distance_m - face.normal.dot(base)) /
                             face.normal.dot(wall.axis);
            const double oa = face.axis.dot(R * other.first_C),
                         ob = face.axis.dot(R * other.last_C);
            const double along = face.axis.dot(base + s * wall.axis);
            if (s < lo || s > hi ||
                along + std::min(oa, ob) < face.along_min - o.extent_tolerance_m ||
                along + std::max(oa, ob) > face.along_max + o.extent_tolerance_m)
              continue;
            add(s);
          }
        }
        const int steps = static_cast<int>(std::floor((hi - lo) / o.along_step_m));
        const double start = lo + 0.5 * ((hi - lo) - steps * o.along_step_m);
        for (int i = 0; i <= steps; ++i) add(start + i * o.along_step_m);
      }
    }
  }
  return out;
}

}  // namespace mbfuse
