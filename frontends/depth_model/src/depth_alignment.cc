// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/depth_model/depth_alignment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>

#include "mbfuse/common/stopwatch.h"

namespace mbfuse {
namespace {

struct DepthPoint {
  Eigen::Vector3d ray_C;  ///< Pixel direction with z = 1.
  double z = 0.0;
};

struct Normal {
  Matrix6d H = Matrix6d::Zero();  ///< Sum of w J^T J.
  Vector6d g = Vector6d::Zero();  ///< Sum of w J^T r.
  int points = 0;
  double squared = 0.0;
  double whitened_squared = 0.0;  ///< Sum of (r / sigma)^2.
};

/// Per face, over the rays that hit it where a fit ended: how many, how many found depth behind
/// its plane by more than the band twice and 3 sensor sigmas (neither the pose's error nor the
/// sensor's puts a point there), and how many were inliers.
struct FaceTally {
  std::vector<int> hits, beyond, inliers;

  /// The faces seen through (DepthAlignmentOptions::see_through_share); empty when none is.
  std::vector<bool> SeenThrough(double share) const {
    std::vector<bool> seen(hits.size(), false);
    bool any = false;
    for (size_t f = 0; f < hits.size(); ++f) {
      seen[f] = hits[f] >= kMinSeeThroughRays && beyond[f] >= share * hits[f] && inliers[f] > 0;
      any = any || seen[f];
    }
    return any ? seen : std::vector<bool>();
  }
};

/// A depth point's sigma along the face normal, from its depth and how squarely its ray meets it.
double SigmaAlongNormal(const DepthAlignmentOptions& o, double z, double along_normal) {
  return std::max(o.noise.min_sigma_m, o.noise.SensorSigma(z) * along_normal);
}

// Point-to-plane terms at pose T: r = n . (R p_C + t) - d, J = n^T [I, -R Hat(p_C)] over the
// tangent (dp in M, dtheta in C). Each point's sigma along the face normal comes from its depth.
// Faces marked in `left_out` (empty: none) take no points; `tally`, when given, counts what each
// face saw.
Normal Linearize(const ModelSurface& surface,
                 const std::vector<DepthPoint>& points,
                 const Pose3& T,
                 const DepthAlignmentOptions& o,
                 double max_residual_m,
                 const std::vector<bool>& left_out,
                 FaceTally* tally = nullptr) {
  Normal out;
  const Eigen::Matrix3d R = T.rotation().toRotationMatrix();
  Eigen::Matrix<double, 3, 8> directions;
  RayHit hits[8];
  for (size_t begin = 0; begin < points.size(); begin += 8) {
    const int lanes = static_cast<int>(std::min<size_t>(8, points.size() - begin));
    for (int k = 0; k < lanes; ++k) directions.col(k) = R * points[begin + k].ray_C;
    surface.index().Intersect8(T.translation(), directions, lanes, 1e3, hits);
    for (int k = 0; k < lanes; ++k) {
      if (!hits[k].hit)
        continue;
      const DepthPoint& point = points[begin + k];
      const int face = surface.FaceOf(hits[k].triangle);
      const size_t f = static_cast<size_t>(face);
      const Eigen::Vector3d& n = surface.FaceNormal(face);
      if (tally != nullptr) {
        // The rays have z = 1 in the camera: the hit's distance is the model's depth there, and
        // the depth's excess over it, times the ray's slope to the face, is the point's
        // distance behind the face's plane.
        const double slope = std::abs(n.dot(directions.col(k)));
        ++tally->hits[f];
        if ((point.z - hits[k].distance) * slope >
            2.0 * o.max_residual_m + 3.0 * SigmaAlongNormal(o, point.z, slope))
          ++tally->beyond[f];
      }
      if (!left_out.empty() && left_out[f])
        continue;
      const Eigen::Vector3d p_C = point.z * point.ray_C;
      const double r = n.dot(R * p_C + T.translation()) - surface.FaceOffset(face);
      if (!(std::abs(r) <= max_residual_m))
        continue;
      if (tally != nullptr)
        ++tally->inliers[f];
      const double sigma = SigmaAlongNormal(o, point.z, std::abs(n.dot(directions.col(k))));
      const double whitened = std::abs(r) / sigma;
      const double huber = whitened <= o.huber_sigmas ? 1.0 : o.huber_sigmas / whitened;
      const double w = huber / (sigma * sigma);
      Eigen::Matrix<double, 1, 6> J;
      J << n.transpose(), -(n.transpose() * R * Hat<double>(p_C));
      out.H += w * J.transpose() * J;
      out.g += w * J.transpose() * r;
      out.squared += r * r;
      out.whitened_squared += whitened * whitened;
      ++out.points;
    }
  }
  return out;
}

// Eigen-directions of H known better than max_sigma (both units alike: a radian at 1 m).
struct Observed {
  Eigen::Matrix<double, 6, Eigen::Dynamic> basis;
  Eigen::VectorXd values;
};

Observed ObservedDirections(const Matrix6d& H, double max_sigma) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(H);
  Observed out;
  std::vector<int> kept;
  for (int i = 0; i < 6; ++i) {
    if (eigen.eigenvalues()[i] * max_sigma * max_sigma >= 1.0)
      kept.push_back(i);
  }
  out.basis.resize(6, static_cast<Eigen::Index>(kept.size()));
  out.values.resize(static_cast<Eigen::Index>(kept.size()));
  for (size_t j = 0; j < kept.size(); ++j) {
    out.basis.col(static_cast<Eigen::Index>(j)) = eigen.eigenvectors().col(kept[j]);
    out.values[static_cast<Eigen::Index>(j)] = eigen.eigenvalues()[kept[j]];
  }
  return out;
}

/// Where the Gauss-Newton steps from a prediction ended, and the terms there; `why` when they
/// did not get there.
struct Fit {
  Pose3 T;
  Normal normal;
  std::string why;
};

Fit FitFromPrediction(const ModelSurface& surface,
                      const std::vector<DepthPoint>& points,
                      const Pose3& T_M_C_predicted,
                      const DepthAlignmentOptions& options,
                      double search,
                      const std::vector<bool>& left_out,
                      FaceTally* tally) {
  Fit fit;
  fit.T = T_M_C_predicted;
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    const double gate = std::max(options.max_residual_m, search / std::pow(2.0, iteration));
    fit.normal = Linearize(surface, points, fit.T, options, gate, left_out);
    if (fit.normal.points < options.min_points) {
      fit.why = "too few depth points on the model (" + std::to_string(fit.normal.points) + ")";
      return fit;
    }
    // A Gauss-Newton step within the observed directions only: nothing moves along the others.
    const Observed observed =
        ObservedDirections(options.information_scale * fit.normal.H, options.max_sigma);
    if (observed.values.size() == 0) {
      fit.why = "the depth observes no direction of the pose";
      return fit;
    }
    const Eigen::VectorXd coordinates =
        -(options.information_scale * observed.basis.transpose() * fit.normal.g)
             .cwiseQuotient(observed.values);
    fit.T = PosePlus(fit.T, Vector6d(observed.basis * coordinates));
  }
  if (tally != nullptr) {
    const size_t faces = static_cast<size_t>(surface.faces());
    tally->hits.assign(faces, 0);
    tally->beyond.assign(faces, 0);
    tally->inliers.assign(faces, 0);
  }
  fit.normal = Linearize(surface, points, fit.T, options, options.max_residual_m, left_out, tally);
  if (fit.normal.points < options.min_points)
    fit.why = "too few depth points on the model (" + std::to_string(fit.normal.points) + ")";
  return fit;
}

}  // namespace

DepthAlignment AlignDepthToModel(const ModelSurface& surface,
                                 const cv::Mat& depth_m,
                                 const PinholeCamera& camera,
                                 const Pose3& T_M_C_predicted,
                                 const DepthAlignmentOptions& options,
                                 double search_m) {
  const Stopwatch timer;
  if (depth_m.type() != CV_32FC1 || depth_m.cols != camera.width || depth_m.rows != camera.height)
    throw std::invalid_argument(
        "AlignDepthToModel: the depth image is not CV_32FC1 of the camera's size");
  DepthAlignment out;
  out.T_M_C = T_M_C_predicted;
  auto finish = [&](const std::string& why) {
    out.why = why;
    out.ok = why.empty();
    out.time_ms = timer.ElapsedMs();
    return out;
  };
  std::vector<DepthPoint> points;
  const int step = std::max(1, options.grid_step_px);
  for (int v = step / 2; v < camera.height; v += step) {
    const float* row = depth_m.ptr<float>(v);
    for (int u = step / 2; u < camera.width; u += step) {
      if (row[u] > 0.0f && std::isfinite(row[u])) {
        points.push_back(
            {Eigen::Vector3d((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0),
             static_cast<double>(row[u])});
      }
    }
  }
  out.depth_points = static_cast<int>(points.size());
  if (static_cast<int>(points.size()) < options.min_points)
    return finish("too few depth pixels (" + std::to_string(points.size()) + ")");
  // Coarse to fine: the first steps take points as far from their face as the prediction may be
  // off, so that a prediction some decimetres or degrees off still finds its walls.
  const double search = std::min(options.max_search_m, std::max(search_m, options.max_residual_m));
  const bool check_see_through = options.see_through_share < 1.0;
  std::vector<bool> left_out;
  FaceTally tally;
  Fit fit = FitFromPrediction(surface,
                              points,
                              T_M_C_predicted,
                              options,
                              search,
                              left_out,
                              check_see_through ? &tally : nullptr);
  if (fit.why.empty() && check_see_through) {
    // Seen from where the fit ended; then fitted again from the prediction without those faces,
    // since on the way they may have pulled the pose along directions nothing else observes.
    left_out = tally.SeenThrough(options.see_through_share);
    if (!left_out.empty())
      fit = FitFromPrediction(surface, points, T_M_C_predicted, options, search, left_out, &tally);
    out.faces_seen_through = static_cast<int>(std::count(left_out.begin(), left_out.end(), true));
  }
  out.points = fit.normal.points;
  if (!fit.why.empty())
    return finish(fit.why);
  const Pose3& T = fit.T;
  const Normal& final_normal = fit.normal;
  out.rms_m = std::sqrt(final_normal.squared / final_normal.points);
  out.rms_sigmas = std::sqrt(final_normal.whitened_squared / final_normal.points);
  // A lock onto the wrong surfaces (door leaves behind their flush model faces pulled fixes 20 cm
  // across a corridor from predictions 5 cm off) is no measurement: what it aligned does not fit
  // the model as the sensor's noise would.
  if (options.max_rms_sigmas > 0.0 && out.rms_sigmas > options.max_rms_sigmas)
    return finish("the aligned depth does not fit the model (rms " +
                  std::to_string(out.rms_sigmas) + " sigma)");
  if (out.ModelShare() < options.min_model_share)
    return finish("the model explains " +
                  std::to_string(static_cast<int>(100.0 * out.ModelShare())) + " % of the depth");
  const Observed observed =
      ObservedDirections(options.information_scale * final_normal.H, options.max_sigma);
  out.T_M_C = T;
  out.rank = static_cast<int>(observed.values.size());
  // Covariance in the observed subspace: the scaled-down pixel information, plus the floors.
  Vector6d floor;
  floor << Eigen::Vector3d::Constant(std::pow(options.sigma_position_floor_m, 2)),
      Eigen::Vector3d::Constant(std::pow(options.sigma_rotation_floor_rad, 2));
  const Eigen::MatrixXd& V = observed.basis;
  Eigen::MatrixXd covariance = V.transpose() * floor.asDiagonal() * V;
  covariance.diagonal() += observed.values.cwiseInverse();
  out.information = V * covariance.inverse() * V.transpose();
  out.information = 0.5 * (out.information + out.information.transpose()).eval();
  return finish(out.rank > 0 ? "" : "the depth observes no direction of the pose");
}

}  // namespace mbfuse
