// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/localization/scene_planes.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "mbfuse/common/random.h"

namespace mbfuse {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

struct GridPoint {
  Eigen::Vector3d p_C;
  double tolerance_m;  ///< How far off a plane it may be and still be on it.
};

size_t Draw(SplitMix64* rng, size_t n) {
  return std::min(n - 1, static_cast<size_t>(rng->Uniform() * static_cast<double>(n)));
}

/// Weighted least-squares plane (weights 1 / tolerance^2: near points count more, their depth is
/// better), refitted on the points within tolerance of the last fit. Returns the normal with
/// n . x = -d towards the camera.
void RefinePlane(const std::vector<GridPoint>& points, Eigen::Vector3d* n, double* d) {
  for (int iteration = 0; iteration < 4; ++iteration) {
    double total = 0.0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const GridPoint& g : points) {
      if (std::abs(n->dot(g.p_C) + *d) >= g.tolerance_m)
        continue;
      const double w = 1.0 / (g.tolerance_m * g.tolerance_m);
      total += w;
      centroid += w * g.p_C;
    }
    if (total <= 0.0)
      return;
    centroid /= total;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const GridPoint& g : points) {
      if (std::abs(n->dot(g.p_C) + *d) >= g.tolerance_m)
        continue;
      scatter +=
          (g.p_C - centroid) * (g.p_C - centroid).transpose() / (g.tolerance_m * g.tolerance_m);
    }
    Eigen::Vector3d fitted =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
    if (fitted.dot(*n) < 0.0)
      fitted = -fitted;
    *n = fitted;
    *d = -n->dot(centroid);
  }
}

/// The floor: among planes through three drawn points whose normal is near -y_C and that pass
/// below the camera, the one with the most points on it.
bool FindFloor(const std::vector<GridPoint>& points,
               const ScenePlaneOptions& o,
               SplitMix64* rng,
               ScenePlanes* out) {
  const double cos_tilt = std::cos(o.max_floor_tilt_deg * kDegToRad);
  const Eigen::Vector3d camera_up(0, -1, 0);
  double best = 0.0;
  Eigen::Vector3d best_n = camera_up;
  double best_d = 0.0;
  auto count = [&](const Eigen::Vector3d& n, double d) {
    double support = 0.0;  // Near points weigh more: their depth is better.
    for (const GridPoint& g : points) {
      if (std::abs(n.dot(g.p_C) + d) < g.tolerance_m)
        support += 1.0 / g.tolerance_m;
    }
    return support;
  };
  // Draw from the points below the optical axis: the floor is there for a camera held roughly
  // level, and walls fill most of a corridor's image.
  std::vector<const Eigen::Vector3d*> below;
  for (const GridPoint& g : points) {
    if (g.p_C.y() > 0.1 * g.p_C.z())
      below.push_back(&g.p_C);
  }
  if (below.size() < 3)
    return false;
  for (int i = 0; i < 2 * o.ransac_iterations; ++i) {
    const Eigen::Vector3d& a = *below[Draw(rng, below.size())];
    const Eigen::Vector3d& b = *below[Draw(rng, below.size())];
    const Eigen::Vector3d& c = *below[Draw(rng, below.size())];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-6)
      continue;
    n.normalize();
    if (n.dot(a) > 0.0)
      n = -n;  // Towards the camera: n . x = -d with d > 0.
    const double d = -n.dot(a);
    if (n.dot(camera_up) < cos_tilt || d < o.min_camera_height_m)
      continue;
    const double support = count(n, d);
    if (support > best) {
      best = support;
      best_n = n;
      best_d = d;
    }
  }
  if (best <= 0.0)
    return false;
  Eigen::Vector3d n = best_n;
  double d = best_d;
  RefinePlane(points, &n, &d);
  int on_floor = 0;
  for (const GridPoint& g : points) on_floor += std::abs(n.dot(g.p_C) + d) < g.tolerance_m;
  if (on_floor < o.min_wall_points || d < o.min_camera_height_m)
    return false;
  out->floor = true;
  out->up_C = n;
  out->height_m = d;
  return true;
}

/// The ceiling's height above the camera: the most common height among points above it, if a
/// tenth of the points share it. NaN if none.
double CeilingHeight(const std::vector<GridPoint>& points, const Eigen::Vector3d& up) {
  constexpr double kBin = 0.04;
  std::vector<int> bins(200, 0);
  for (const GridPoint& g : points) {
    const double h = up.dot(g.p_C);
    if (h > 0.2 && h < 200 * kBin)
      ++bins[static_cast<size_t>(h / kBin)];
  }
  const auto peak = std::max_element(bins.begin(), bins.end());
  if (*peak * 10 < static_cast<int>(points.size()))
    return NAN;
  return (static_cast<double>(peak - bins.begin()) + 0.5) * kBin;
}

/// Vertical planes: lines in the horizontal plane through the points that are neither floor nor
/// ceiling, found one after the other.
void FindWalls(std::vector<GridPoint> points,
               const ScenePlaneOptions& o,
               SplitMix64* rng,
               ScenePlanes* out) {
  const Eigen::Vector3d up = out->up_C;
  Eigen::Vector3d e1 = up.unitOrthogonal();
  const Eigen::Vector3d e2 = up.cross(e1);
  auto flat = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(e1.dot(p), e2.dot(p)); };
  while (static_cast<int>(out->walls.size()) < o.max_walls &&
         static_cast<int>(points.size()) >= o.min_wall_points) {
    double best = 0.0;
    int best_points = 0;
    Eigen::Vector2d best_n = Eigen::Vector2d::UnitX();
    double best_d = 0.0;
    for (int i = 0; i < o.ransac_iterations; ++i) {
      const Eigen::Vector2d a = flat(points[Draw(rng, points.size())].p_C);
      const Eigen::Vector2d b = flat(points[Draw(rng, points.size())].p_C);
      if ((b - a).norm() < 0.2)
        continue;
      Eigen::Vector2d n(-(b - a).y(), (b - a).x());
      n.normalize();
      if (n.dot(a) > 0.0)
        n = -n;
      const double d = -n.dot(a);
      if (d < 0.1)
        continue;
      double support = 0.0;
      int inliers = 0;
      for (const GridPoint& g : points) {
        if (std::abs(n.dot(flat(g.p_C)) + d) < g.tolerance_m) {
          support += 1.0 / g.tolerance_m;
          ++inliers;
        }
      }
      if (support > best) {
        best = support;
        best_points = inliers;
        best_n = n;
        best_d = d;
      }
    }
    if (best_points < o.min_wall_points)
      return;
    // Refit in 2D (the wall is vertical by construction: its normal stays horizontal), weighted as
    // the floor is, choosing the points on it again after each fit.
    Eigen::Vector2d n = best_n;
    double d = best_d;
    std::vector<GridPoint> on_wall;
    for (int iteration = 0; iteration < 4; ++iteration) {
      on_wall.clear();
      for (const GridPoint& g : points) {
        if (std::abs(n.dot(flat(g.p_C)) + d) < g.tolerance_m)
          on_wall.push_back(g);
      }
      Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
      double total = 0.0;
      for (const GridPoint& g : on_wall) {
        const double w = 1.0 / (g.tolerance_m * g.tolerance_m);
        centroid += w * flat(g.p_C);
        total += w;
      }
      if (total <= 0.0)
        break;
      centroid /= total;
      Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
      for (const GridPoint& g : on_wall) {
        scatter += (flat(g.p_C) - centroid) * (flat(g.p_C) - centroid).transpose() /
                   (g.tolerance_m * g.tolerance_m);
      }
      Eigen::Vector2d fitted =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter).eigenvectors().col(0);
      if (fitted.dot(n) < 0.0)
        fitted = -fitted;
      n = fitted;
      d = -n.dot(centroid);
    }
    std::vector<GridPoint> rest;
    for (const GridPoint& g : points) {
      if (!(std::abs(n.dot(flat(g.p_C)) + d) < g.tolerance_m))
        rest.push_back(g);
    }
    points = std::move(rest);
    if (static_cast<int>(on_wall.size()) < o.min_wall_points)
      continue;
    const Eigen::Vector2d along(-n.y(), n.x());
    double first = INFINITY, last = -INFINITY;
    for (const GridPoint& g : on_wall) {
      first = std::min(first, along.dot(flat(g.p_C)));
      last = std::max(last, along.dot(flat(g.p_C)));
    }
    if (last - first < o.min_wall_extent_m || d < 0.1)
      continue;
    WallPlane wall;
    wall.normal_C = n.x() * e1 + n.y() * e2;
    wall.distance_m = d;
    wall.points = static_cast<int>(on_wall.size());
    auto at = [&](double t) {
      const Eigen::Vector2d q = -d * n + t * along;
      return Eigen::Vector3d(q.x() * e1 + q.y() * e2);
    };
    wall.first_C = at(first);
    wall.last_C = at(last);
    out->walls.push_back(wall);
  }
}

}  // namespace

ScenePlanes FindScenePlanes(const cv::Mat& depth_m,
                            const PinholeCamera& camera,
                            const ScenePlaneOptions& o) {
  if (depth_m.type() != CV_32FC1 || depth_m.cols != camera.width || depth_m.rows != camera.height)
    throw std::invalid_argument(
        "FindScenePlanes: the depth image is not CV_32FC1 of the camera's size");
  ScenePlanes out;
  std::vector<GridPoint> points;
  const int step = std::max(1, o.grid_step_px);
  for (int v = step / 2; v < camera.height; v += step) {
    for (int u = step / 2; u < camera.width; u += step) {
      const float z = depth_m.at<float>(v, u);
      if (!(z > 0.0f) || !std::isfinite(z))
        continue;
      points.push_back({z * camera.Ray(u, v), o.inlier_sigmas * o.noise.SensorSigma(z) + 0.01});
    }
  }
  out.points = static_cast<int>(points.size());
  if (out.points < 3 * o.min_wall_points)
    return out;
  SplitMix64 rng(MixBits(o.seed));
  if (!FindFloor(points, o, &rng, &out))
    return out;
  const double ceiling = CeilingHeight(points, out.up_C);
  std::vector<GridPoint> rest;
  for (const GridPoint& g : points) {
    const double h = out.up_C.dot(g.p_C);
    if (h > -out.height_m + 0.1 && !(std::abs(h - ceiling) < g.tolerance_m + 0.05))
      rest.push_back(g);
  }
  FindWalls(std::move(rest), o, &rng, &out);
  return out;
}

}  // namespace mbfuse
