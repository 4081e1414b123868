// SPDX-License-Identifier: BSD-3-Clause
#include "motion_estimation.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <ceres/autodiff_cost_function.h>
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "mbfuse/factors/pose3_manifold.h"

namespace mbfuse::internal {
namespace {

double DepthSigma(double z, const OdometryOptions& o) {
  return o.depth_sigma_coefficient * z * z + o.depth_sigma_floor_m;
}

/// Reprojection and depth error of a current-frame point seen in the reference frame:
///   q = T_ref_cur * p_cur,  r = [(pi(q) - uv_ref) / sigma_px ; (q_z - z_ref) / sigma_z]
/// Block: T_ref_cur [tx ty tz qx qy qz qw] on Pose3Manifold.
struct ReprojectionDepthError {
  ReprojectionDepthError(const FeatureMatch& m,
                         const PinholeCamera& c,
                         double sigma_px,
                         double sigma_z)
      : match(m), camera(c), inverse_sigma_px(1.0 / sigma_px), inverse_sigma_z(1.0 / sigma_z) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const Pose3T<T> T_ref_cur = Pose3T<T>::Map(pose);
    const Vector3T<T> q = T_ref_cur.rotation() * match.p_cur.cast<T>() + T_ref_cur.translation();
    if (q.z() <= T(1e-6))
      return false;
    residual[0] =
        (T(camera.fx) * q.x() / q.z() + T(camera.cx) - T(match.uv_ref.x())) * T(inverse_sigma_px);
    residual[1] =
        (T(camera.fy) * q.y() / q.z() + T(camera.cy) - T(match.uv_ref.y())) * T(inverse_sigma_px);
    residual[2] = (q.z() - T(match.z_ref)) * T(inverse_sigma_z);
    return true;
  }

  FeatureMatch match;
  PinholeCamera camera;
  double inverse_sigma_px;
  double inverse_sigma_z;
};

bool IsInlier(const FeatureMatch& m,
              const Pose3& T,
              const PinholeCamera& camera,
              const OdometryOptions& o) {
  const Eigen::Vector3d q = T.rotation() * m.p_cur + T.translation();
  if (q.z() <= 0.0)
    return false;
  return (camera.Project(q) - m.uv_ref).norm() < o.inlier_px &&
         std::abs(q.z() - m.z_ref) < 3.0 * DepthSigma(m.z_ref, o) + 0.01;
}

std::vector<int> Inliers(const std::vector<FeatureMatch>& matches,
                         const Pose3& T,
                         const PinholeCamera& camera,
                         const OdometryOptions& o) {
  std::vector<int> inliers;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (IsInlier(matches[i], T, camera, o))
      inliers.push_back(static_cast<int>(i));
  }
  return inliers;
}

Pose3 FitSubset(const std::vector<FeatureMatch>& matches, const std::vector<int>& subset) {
  std::vector<Eigen::Vector3d> src, dst;
  for (int i : subset) {
    src.push_back(matches[i].p_cur);
    dst.push_back(matches[i].p_ref);
  }
  return AlignPoints(src, dst);
}

}  // namespace

Pose3 AlignPoints(const std::vector<Eigen::Vector3d>& src,
                  const std::vector<Eigen::Vector3d>& dst) {
  Eigen::Matrix3Xd a(3, src.size()), b(3, dst.size());
  for (size_t i = 0; i < src.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = src[i];
    b.col(static_cast<Eigen::Index>(i)) = dst[i];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(a, b, /*with_scaling=*/false);
  return Pose3(T.topRightCorner<3, 1>(),
               Eigen::Quaterniond(Eigen::Matrix3d(T.topLeftCorner<3, 3>())).normalized());
}

MotionEstimate EstimateMotion(const std::vector<FeatureMatch>& matches,
                              const PinholeCamera& camera,
                              const OdometryOptions& o,
                              uint64_t seed) {
  MotionEstimate estimate;
  const int n = static_cast<int>(matches.size());
  if (n < o.min_inliers) {
    estimate.failure = "too few matches with depth (" + std::to_string(n) + ")";
    return estimate;
  }
  // RANSAC over minimal 3-point samples.
  std::mt19937_64 rng(seed);  // Raw engine output: the same sequence on every platform.
  std::vector<int> best;
  for (int iteration = 0; iteration < o.ransac_iterations; ++iteration) {
    int s[3];
    s[0] = static_cast<int>(rng() % n);
    do s[1] = static_cast<int>(rng() % n);
    while (s[1] == s[0]);
    do s[2] = static_cast<int>(rng() % n);
    while (s[2] == s[0] || s[2] == s[1]);
    const Eigen::Vector3d e1 = matches[s[1]].p_cur - matches[s[0]].p_cur;
    const Eigen::Vector3d e2 = matches[s[2]].p_cur - matches[s[0]].p_cur;
    if (e1.cross(e2).norm() < 1e-4)
      continue;  // Collinear sample: no rotation from it.
    const std::vector<int> inliers =
        Inliers(matches, FitSubset(matches, {s[0], s[1], s[2]}), camera, o);
    if (inliers.size() > best.size())
      best = inliers;
    if (best.size() > 0.8 * n)
      break;
  }
  if (static_cast<int>(best.size()) < o.min_inliers) {
    estimate.failure =
        "too few RANSAC inliers (" + std::to_string(best.size()) + " of " + std::to_string(n) + ")";
    return estimate;
  }
  Pose3 T = FitSubset(matches, best);
  best = Inliers(matches, T, camera, o);
  if (static_cast<int>(best.size()) < o.min_inliers) {
    estimate.failure = "too few inliers after refitting (" + std::to_string(best.size()) + ")";
    return estimate;
  }

  // Refinement: reprojection + depth errors of the inliers, Huber-robust.
  double x[kPoseSize] = {T.translation().x(),
                         T.translation().y(),
                         T.translation().z(),
                         T.rotation().x(),
                         T.rotation().y(),
                         T.rotation().z(),
                         T.rotation().w()};
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::HuberLoss huber(2.0);
  for (int i : best) {
    const FeatureMatch& m = matches[i];
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ReprojectionDepthError, 3, kPoseSize>(
            new ReprojectionDepthError(m, camera, o.pixel_sigma, DepthSigma(m.z_ref, o))),
        &huber,
        x);
  }
  problem.SetManifold(x, new Pose3Manifold());
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = 10;
  solver.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    estimate.failure = "refinement failed";
    return estimate;
  }
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = -1;
  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{x, x}};
  Matrix6d sigma;
  if (!covariance.Compute(blocks, &problem) ||
      !covariance.GetCovarianceBlockInTangentSpace(x, x, sigma.data())) {
    estimate.failure = "degenerate geometry (singular information)";
    return estimate;
  }
  // Residuals are whitened: an a-posteriori variance factor above 1 says the noise was larger.
  const double dof = 3.0 * best.size() - 6.0;
  const double variance_factor = std::max(1.0, 2.0 * summary.final_cost / dof);
  const Matrix6d symmetric = 0.5 * (sigma + sigma.transpose());  // Not in place: Eigen aliasing.
  sigma = symmetric * (variance_factor * o.covariance_inflation);
  sigma.topLeftCorner<3, 3>().diagonal().array() +=
      o.sigma_position_floor_m * o.sigma_position_floor_m;
  sigma.bottomRightCorner<3, 3>().diagonal().array() +=
      o.sigma_rotation_floor_rad * o.sigma_rotation_floor_rad;
  const double worst_p =
      std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sigma.topLeftCorner<3, 3>())
                    .eigenvalues()
                    .maxCoeff());
  const double worst_r =
      std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sigma.bottomRightCorner<3, 3>())
                    .eigenvalues()
                    .maxCoeff());
  if (worst_p > o.max_sigma_position_m || worst_r > o.max_sigma_rotation_deg * M_PI / 180.0) {
    estimate.failure = "degenerate geometry (sigma " + std::to_string(worst_p) + " m, " +
                       std::to_string(worst_r * 180.0 / M_PI) + " deg)";
    return estimate;
  }
  estimate.ok = true;
  estimate.T_ref_cur = Pose3::Map(x);
  estimate.T_ref_cur =
      Pose3(estimate.T_ref_cur.translation(), estimate.T_ref_cur.rotation().normalized());
  estimate.covariance = sigma;
  estimate.inliers = static_cast<int>(best.size());
  return estimate;
}

}  // namespace mbfuse::internal
