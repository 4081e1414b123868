// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "mbfuse/common/random.h"

namespace mbfuse {

Renderer::Renderer(const Building& building,
                   const PinholeCamera& camera,
                   const RenderOptions& options)
    : camera_(camera),
      options_(options),
      index_(std::make_unique<TriangleIndex>(building.mesh)),
      texture_(options.texture_seed) {
  ValidateCamera(camera, "Renderer");
  for (size_t i = 0; i < building.mesh.triangles.size(); ++i) {
    normals_.push_back(building.mesh.Normal(i));
    materials_.push_back(static_cast<Material>(building.mesh.labels[i]));
  }
  if (camera.HasDistortion())
    distorted_rays_ = DistortedRays(camera);
}

std::vector<Eigen::Vector2d> Renderer::DistortedRays(const PinholeCamera& camera) {
  std::vector<cv::Point2d> pixels;
  pixels.reserve(static_cast<size_t>(camera.width) * camera.height);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) pixels.emplace_back(u, v);
  }
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::array<double, 5>& d = camera.distortion;
  const cv::Vec<double, 5> coefficients(d[0], d[1], d[2], d[3], d[4]);
  // OpenCV's default five fixed-point iterations leave pixels of error in a Kinect's corners;
  // iterate until the ray reprojects to its pixel.
  std::vector<cv::Point2d> normalised;
  cv::undistortPoints(
      pixels,
      normalised,
      K,
      coefficients,
      cv::noArray(),
      cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
  // A lens that folds the image over (a distortion no real lens has over this field of view)
  // has pixels no ray reaches: refused rather than rendered wrong.
  std::vector<cv::Point3d> points;
  points.reserve(normalised.size());
  for (const cv::Point2d& p : normalised) points.emplace_back(p.x, p.y, 1.0);
  std::vector<cv::Point2d> reprojected;
  cv::projectPoints(points, cv::Vec3d::all(0), cv::Vec3d::all(0), K, coefficients, reprojected);
  constexpr double kMaxReprojectionPx = 1e-3;
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (!(cv::norm(reprojected[i] - pixels[i]) < kMaxReprojectionPx)) {
      throw std::invalid_argument(
          "Renderer: the lens distortion cannot be inverted at pixel (" +
          std::to_string(pixels[i].x) + ", " + std::to_string(pixels[i].y) +
          "): no ray reaches it (coefficients too strong for this field of view)");
    }
  }
  std::vector<Eigen::Vector2d> rays;
  rays.reserve(normalised.size());
  for (const cv::Point2d& p : normalised) rays.emplace_back(p.x, p.y);
  return rays;
}

Eigen::Vector3d Renderer::Ray(int u, int v) const {
  if (distorted_rays_.empty())
    return camera_.Ray(u, v);
  const Eigen::Vector2d& xy = distorted_rays_[static_cast<size_t>(v) * camera_.width + u];
  return {xy.x(), xy.y(), 1.0};
}

void Renderer::TraceView(const Pose3& T_M_C, const MovingSurfaces* moving, Trace* trace) const {
  const int width = camera_.width;
  const int height = camera_.height;
  trace->color.create(height, width, CV_32FC3);
  trace->depth.create(height, width, CV_32FC1);
  trace->ids.create(height, width, CV_32SC1);
  trace->cos_incidence.create(height, width, CV_32FC1);
  const Eigen::Matrix3d R_M_C = T_M_C.rotation().toRotationMatrix();
  const Eigen::Vector3d& origin = T_M_C.translation();
  constexpr double kMaxDistance = 1e3;
  Eigen::Matrix<double, 3, 8> directions;
  RayHit hits[8];
  RayHit moving_hits[8];
  const bool with_moving = moving != nullptr && moving->index != nullptr;
  for (int v = 0; v < height; ++v) {
    auto* color_row = trace->color.ptr<cv::Vec3f>(v);
    auto* depth_row = trace->depth.ptr<float>(v);
    auto* id_row = trace->ids.ptr<int>(v);
    auto* cos_row = trace->cos_incidence.ptr<float>(v);
    for (int u0 = 0; u0 < width; u0 += 8) {
      const int count = std::min(8, width - u0);
      // Camera rays have z = 1, so the hit distance along them is the depth z.
      for (int k = 0; k < count; ++k) directions.col(k) = R_M_C * Ray(u0 + k, v);
      index_->Intersect8(origin, directions, count, kMaxDistance, hits);
      if (with_moving)
        moving->index->Intersect8(origin, directions, count, kMaxDistance, moving_hits);
      for (int k = 0; k < count; ++k) {
        const int u = u0 + k;
        const bool on_moving = with_moving && moving_hits[k].hit &&
                               (!hits[k].hit || moving_hits[k].distance < hits[k].distance);
        const RayHit& hit = on_moving ? moving_hits[k] : hits[k];
        if (!hit.hit) {
          color_row[u] = cv::Vec3f(0.0f, 0.0f, 0.0f);
          depth_row[u] = 0.0f;
          id_row[u] = -1;
          cos_row[u] = 0.0f;
          continue;
        }
        const auto t = static_cast<size_t>(hit.triangle);
        const Eigen::Vector3d& n = on_moving ? moving->normals[t] : normals_[t];
        const Eigen::Vector3d d = directions.col(k);
        const double range_per_depth = d.norm();
        const double cos_incidence = std::abs(n.dot(d)) / range_per_depth;
        // Size of one pixel on the surface: range / focal length, stretched at grazing angles.
        const double footprint =
            hit.distance * range_per_depth / camera_.fx / std::max(cos_incidence, 0.1);
        const Eigen::Vector3d p = origin + hit.distance * d;
        // A moving surface's texture is drawn where the surface was when it set off.
        const Eigen::Vector3f rgb =
            on_moving ? texture_.Albedo(
                            moving->materials[t], p - moving->texture_offsets[t], n, footprint) *
                            Shade(n)
                      : texture_.Albedo(materials_[t], p, n, footprint) * Shade(n);
        color_row[u] = cv::Vec3f(rgb.z(), rgb.y(), rgb.x());  // OpenCV's BGR order.
        depth_row[u] = static_cast<float>(hit.distance);
        id_row[u] = on_moving ? -2 : hit.triangle;
        cos_row[u] = static_cast<float>(cos_incidence);
      }
    }
  }
}

RenderOptions SensorProfile(const std::string& name) {
  RenderOptions o;
  if (name == "kinect")
    return o;
  if (name != "d435")
    throw std::invalid_argument("unknown sensor profile '" + name + "' (kinect, d435)");
  // RealSense D435-class (Intel's datasheet: RMS error under 2 % at 2 m, 0.3 m minimum range;
  // 50 mm baseline, about 1/12 pixel disparity resolution).
  o.depth.axial_sigma_coefficient = 4.0e-3;
  o.depth.baseline_m = 0.05;
  o.depth.disparity_subpixel_steps = 12.0;
  o.depth.min_depth_m = 0.3;
  o.depth.max_depth_m = 6.0;
  o.depth.grazing_start_deg = 60.0;
  o.depth.grazing_end_deg = 78.0;
  o.depth.discontinuity_dropout = 0.5;
  o.depth.flying_pixel_fraction = 0.3;
  o.depth.dark_level = 0.15;
  o.depth.dark_dropout = 0.6;
  o.image_noise_sigma = 1.5;
  o.shot_noise = 0.5;
  o.vignetting = 0.35;
  return o;
}

void Renderer::AddDepthNoise(const cv::Mat& cos_incidence,
                             const cv::Mat& color,
                             uint64_t seed,
                             cv::Mat* depth) const {
  const DepthNoiseOptions& o = options_.depth;
  SplitMix64 rng(MixBits(seed ^ 0xDE9748ull));
  const cv::Mat ideal = depth->clone();
  const double k = o.disparity_subpixel_steps * camera_.fx * o.baseline_m;
  const double cos_start = std::cos(o.grazing_start_deg * M_PI / 180.0);
  const double cos_end = std::cos(o.grazing_end_deg * M_PI / 180.0);
  const int rows = depth->rows;
  const int cols = depth->cols;
  const bool flying = o.flying_pixel_fraction > 0.0;
  const bool dark = o.dark_dropout > 0.0;
  for (int v = 0; v < rows; ++v) {
    const float* z_row = ideal.ptr<float>(v);
    const float* cos_row = cos_incidence.ptr<float>(v);
    const auto* color_row = color.ptr<cv::Vec3f>(v);
    float* out = depth->ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      const double z = z_row[u];
      // Every pixel draws the same numbers whatever happens to it, so one pixel's fate never
      // shifts another's noise.
      const double gaussian = rng.Gaussian();
      const double grazing_draw = rng.Uniform();
      const double edge_draw = rng.Uniform();
      // Drawn only when asked for, so that the defaults draw what they drew before.
      const double flying_draw = flying ? rng.Uniform() : 1.0;
      const double flying_mix = flying ? rng.Uniform() : 0.0;
      const double dark_draw = dark ? rng.Uniform() : 1.0;
      if (!(z >= o.min_depth_m && z <= o.max_depth_m)) {
        out[u] = 0.0f;
        continue;
      }
      // Grazing angles: no depth with a probability rising from 0 to 1 over [start, end].
      const double grazing = std::clamp((cos_start - cos_row[u]) / (cos_start - cos_end), 0.0, 1.0);
      if (grazing_draw < grazing) {
        out[u] = 0.0f;
        continue;
      }
      const cv::Vec3f& c = color_row[u];
      if ((c[0] + c[1] + c[2]) / 3.0f < o.dark_level && dark_draw < o.dark_dropout) {
        out[u] = 0.0f;
        continue;
      }
      // The far side of a depth discontinuity is in the projector's shadow.
      bool behind_edge = false;
      double other_side = 0.0;  // The depth across the discontinuity, for a flying pixel.
      const int du[4] = {-1, 1, 0, 0};
      const int dv[4] = {0, 0, -1, 1};
      for (int n = 0; n < 4; ++n) {
        const int uu = u + du[n];
        const int vv = v + dv[n];
        if (uu < 0 || vv < 0 || uu >= cols || vv >= rows)
          continue;
        const float neighbour = ideal.ptr<float>(vv)[uu];
        if (neighbour > 0.0f && z - neighbour > o.discontinuity_m)
          behind_edge = true;
        if (neighbour > 0.0f && std::abs(z - neighbour) > o.discontinuity_m)
          other_side = neighbour;
      }
      if (other_side > 0.0 && flying_draw < o.flying_pixel_fraction) {
        out[u] = static_cast<float>(z + (other_side - z) * flying_mix);
        continue;
      }
      if (behind_edge && edge_draw < o.discontinuity_dropout) {
        out[u] = 0.0f;
        continue;
      }
      const double noisy = z + o.axial_sigma_coefficient * z * z * gaussian;
      // Disparity is measured in 1/subpixel_steps pixel steps: quantise there, not in depth.
      out[u] = static_cast<float>(k / std::max(1.0, std::round(k / noisy)));
    }
  }
}

RenderedFrame Renderer::Render(const Pose3& T_M_C,
                               uint64_t seed,
                               bool with_triangle_ids,
                               const std::vector<Pose3>& exposure_poses,
                               double gain,
                               const MovingSurfaces* moving) const {
  Trace trace;
  TraceView(T_M_C, moving, &trace);
  cv::Mat color = trace.color;
  if (!exposure_poses.empty()) {
    // Motion blur: average the views over the exposure (the depth sensor is not blurred).
    color = cv::Mat::zeros(trace.color.size(), CV_32FC3);
    Trace sub;
    for (const Pose3& pose : exposure_poses) {
      TraceView(pose, moving, &sub);
      color += sub.color;
    }
    color /= static_cast<double>(exposure_poses.size());
  }
  RenderedFrame frame;
  frame.bgr.create(color.size(), CV_8UC3);
  SplitMix64 rng(MixBits(seed ^ 0xC0102ull));
  const double sigma = options_.noise ? options_.image_noise_sigma : 0.0;
  const double shot = options_.noise ? options_.shot_noise : 0.0;
  const double corner_r2 = camera_.cx * camera_.cx + camera_.cy * camera_.cy;
  for (int v = 0; v < color.rows; ++v) {
    const auto* in = color.ptr<cv::Vec3f>(v);
    auto* out = frame.bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < color.cols; ++u) {
      const double r2 = (u - camera_.cx) * (u - camera_.cx) + (v - camera_.cy) * (v - camera_.cy);
      const double scale = 255.0 * gain * (1.0 - options_.vignetting * r2 / corner_r2);
      for (int c = 0; c < 3; ++c) {
        const double clean = scale * in[u][c];
        double value = clean + (sigma > 0.0 ? sigma * rng.FastGaussian() : 0.0);
        if (shot > 0.0)
          value += shot * std::sqrt(std::max(clean, 0.0)) * rng.FastGaussian();
        out[u][c] = static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
      }
    }
  }
  frame.depth_m = trace.depth;
  if (options_.noise)
    AddDepthNoise(trace.cos_incidence, trace.color, seed, &frame.depth_m);
  if (with_triangle_ids)
    frame.triangle_ids = trace.ids;
  return frame;
}

}  // namespace mbfuse
