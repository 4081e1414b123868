// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/depth_model/depth_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mbfuse/common/stopwatch.h"

namespace mbfuse {

double DepthNoiseModel::SensorSigma(double z_m) const {
  return std::max(min_sigma_m, axial_coefficient * z_m * z_m);
}

double DepthNoiseModel::Sigma(double z_m) const {
  const double sensor = SensorSigma(z_m);
  return std::sqrt(sensor * sensor + model_tolerance_m * model_tolerance_m);
}

DepthAgreement CheckDepth(const ModelSurface& surface,
                          const cv::Mat& depth_m,
                          const PinholeCamera& camera,
                          const Pose3& T_M_C,
                          const DepthCheckOptions& options) {
  const Stopwatch timer;
  if (depth_m.type() != CV_32FC1 || depth_m.cols != camera.width || depth_m.rows != camera.height)
    throw std::invalid_argument("CheckDepth: the depth image is not CV_32FC1 of the camera's size");
  DepthAgreement out;
  const Eigen::Matrix3d R_M_C = T_M_C.rotation().toRotationMatrix();
  const int step = std::max(1, options.grid_step_px);
  // Directions with z = 1 in C, so that a hit's ray parameter is the depth the sensor reports.
  Eigen::Matrix<double, 3, 8> directions;
  int us[8], vs[8];
  RayHit hits[8];
  int lanes = 0;
  auto flush = [&] {
    if (lanes == 0)
      return;
    surface.index().Intersect8(T_M_C.translation(), directions, lanes, 1e3, hits);
    for (int k = 0; k < lanes; ++k) {
      ++out.rays;
      const float z = depth_m.at<float>(vs[k], us[k]);
      if (!hits[k].hit || !(z > 0.0f) || !std::isfinite(z))
        continue;
      ++out.compared;
      // Positive: the measured point is nearer than the model (in front of its face).
      double nearer_by = hits[k].distance - z;
      double sigma = options.noise.Sigma(hits[k].distance);
      if (options.along_face_normal) {
        const int face = surface.FaceOf(hits[k].triangle);
        const Eigen::Vector3d& n = surface.FaceNormal(face);
        nearer_by = n.dot(T_M_C.translation() + z * directions.col(k)) - surface.FaceOffset(face);
        const double squarely = std::abs(n.dot(directions.col(k).normalized()));
        sigma =
            std::hypot(options.noise.SensorSigma(z) * squarely, options.noise.model_tolerance_m);
      }
      if (std::abs(nearer_by) <= options.agree_sigmas * sigma)
        ++out.agree;
      else if (nearer_by > 0.0)
        ++out.nearer;
      else
        ++out.farther;
    }
    lanes = 0;
  };
  for (int v = step / 2; v < camera.height; v += step) {
    for (int u = step / 2; u < camera.width; u += step) {
      const Eigen::Vector3d ray_C((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      directions.col(lanes) = R_M_C * ray_C;
      us[lanes] = u;
      vs[lanes] = v;
      if (++lanes == 8)
        flush();
    }
  }
  flush();
  out.time_ms = timer.ElapsedMs();
  return out;
}

}  // namespace mbfuse
