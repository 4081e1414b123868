// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/depth_registration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace mbfuse {

bool InverseBrownConrady::IsPinhole() const {
  for (double c : k) {
    if (c != 0.0)
      return false;
  }
  return true;
}

Eigen::Vector3d InverseBrownConrady::Ray(const PinholeCamera& camera, double u, double v) const {
  const double x = (u - camera.cx) / camera.fx, y = (v - camera.cy) / camera.fy;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
  return {x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x),
          y * radial + 2.0 * k[3] * x * y + k[2] * (r2 + 2.0 * y * y),
          1.0};
}

namespace {

/// A depth pixel seen from the colour camera: where it lands (pixels) and its depth there; z <= 0
/// for no depth.
struct Landed {
  double u = 0.0, v = 0.0, z = 0.0;
};

/// Two neighbours of one surface, not the two sides of a depth edge: within 5 % of the nearer depth
/// (a wall seen at 80 degrees steps ~1 % a pixel at 525 px).
bool Continuous(double za, double zb, double zc) {
  const double lo = std::min({za, zb, zc}), hi = std::max({za, zb, zc});
  return lo > 0.0 && hi - lo <= 0.05 * lo;
}

/// Fills the colour pixels whose centres the triangle covers, nearest surface winning. 1/z is
/// affine in the image for a plane, so interpolating it is exact on every planar surface.
void Rasterize(const Landed& a, const Landed& b, const Landed& c, cv::Mat* depth) {
  const double area = (b.u - a.u) * (c.v - a.v) - (c.u - a.u) * (b.v - a.v);
  if (std::abs(area) < 1e-12)
    return;
  const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({a.u, b.u, c.u}))));
  const int u1 = std::min(depth->cols - 1, static_cast<int>(std::floor(std::max({a.u, b.u, c.u}))));
  const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({a.v, b.v, c.v}))));
  const int v1 = std::min(depth->rows - 1, static_cast<int>(std::floor(std::max({a.v, b.v, c.v}))));
  constexpr double kOnEdge = -1e-9;  // Pixels on a shared edge belong to both triangles.
  for (int v = v0; v <= v1; ++v) {
    float* row = depth->ptr<float>(v);
    for (int u = u0; u <= u1; ++u) {
      const double wa = ((b.u - u) * (c.v - v) - (c.u - u) * (b.v - v)) / area;
      const double wb = ((c.u - u) * (a.v - v) - (a.u - u) * (c.v - v)) / area;
      const double wc = 1.0 - wa - wb;
      if (wa < kOnEdge || wb < kOnEdge || wc < kOnEdge)
        continue;
      const float z = static_cast<float>(1.0 / (wa / a.z + wb / b.z + wc / c.z));
      if (row[u] == 0.0f || z < row[u])
        row[u] = z;
    }
  }
}

}  // namespace

cv::Mat RegisterDepth(const cv::Mat& depth_m,
                      const PinholeCamera& depth_camera,
                      const Pose3& T_color_depth,
                      const PinholeCamera& color_camera,
                      const InverseBrownConrady& depth_lift) {
  if (depth_m.type() != CV_32FC1 || depth_m.cols != depth_camera.width ||
      depth_m.rows != depth_camera.height) {
    throw std::invalid_argument("RegisterDepth: depth must be CV_32FC1 of the depth camera's size");
  }
  const Eigen::Matrix3d R = T_color_depth.rotation().toRotationMatrix();
  const Eigen::Vector3d& t = T_color_depth.translation();
  const bool pinhole = depth_lift.IsPinhole();
  const int w = depth_m.cols, h = depth_m.rows;
  std::vector<Landed> landed(static_cast<size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    const float* row = depth_m.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      const double z = row[u];
      if (!(z > 0.0))
        continue;
      const Eigen::Vector3d ray =
          pinhole ? depth_camera.Ray(u, v) : depth_lift.Ray(depth_camera, u, v);
      const Eigen::Vector3d p = R * (z * ray) + t;
      if (p.z() <= 0.0)
        continue;
      const Eigen::Vector2d uv = color_camera.Project(p);
      landed[static_cast<size_t>(v) * w + u] = {uv.x(), uv.y(), p.z()};
    }
  }
  // Each square of four depth pixels on one surface is two triangles in the colour image: no
  // holes where the depth camera is coarser than the colour one, depth exact on planes.
  cv::Mat registered = cv::Mat::zeros(color_camera.height, color_camera.width, CV_32FC1);
  for (int v = 0; v + 1 < h; ++v) {
    for (int u = 0; u + 1 < w; ++u) {
      const Landed& a = landed[static_cast<size_t>(v) * w + u];
      const Landed& b = landed[static_cast<size_t>(v) * w + u + 1];
      const Landed& c = landed[static_cast<size_t>(v + 1) * w + u];
      const Landed& d = landed[static_cast<size_t>(v + 1) * w + u + 1];
      if (Continuous(a.z, b.z, c.z))
        Rasterize(a, b, c, &registered);
      if (Continuous(b.z, d.z, c.z))
        Rasterize(b, d, c, &registered);
    }
  }
  // What no triangle covered (depth edges, lone pixels): each depth pixel at its nearest colour
  // pixel, where that is still empty.
  cv::Mat splatted = cv::Mat::zeros(registered.size(), CV_32FC1);
  for (const Landed& p : landed) {
    if (!(p.z > 0.0))
      continue;
    const long cu = std::lround(p.u);
    const long cv_ = std::lround(p.v);
    if (cu < 0 || cv_ < 0 || cu >= color_camera.width || cv_ >= color_camera.height)
      continue;
    float& target = splatted.at<float>(static_cast<int>(cv_), static_cast<int>(cu));
    if (target == 0.0f || p.z < target)
      target = static_cast<float>(p.z);
  }
  splatted.copyTo(registered, registered == 0.0f);
  return registered;
}

}  // namespace mbfuse
