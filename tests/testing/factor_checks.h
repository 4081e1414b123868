// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <algorithm>
#include <memory>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "mbfuse/factors/pose3_manifold.h"

namespace mbfuse::testing {

/// Poses as Ceres parameter blocks, kept alive with the pointers to them.
class PoseBlocks {
 public:
  explicit PoseBlocks(const std::vector<Pose3>& poses) {
    blocks_.reserve(poses.size());
    for (const Pose3& pose : poses) {
      blocks_.push_back(pose.ToVector());
    }
    for (const auto& block : blocks_) {
      pointers_.push_back(block.data());
    }
  }
  const double* const* parameters() const { return pointers_.data(); }

 private:
  std::vector<Eigen::Matrix<double, kPoseSize, 1>> blocks_;
  std::vector<const double*> pointers_;
};

/// Numeric (Ridders) against automatic Jacobians, through the Pose3Manifold of every block.
inline void ExpectJacobiansMatchNumeric(const ceres::CostFunction& cost,
                                        const std::vector<Pose3>& poses,
                                        double tolerance = 1e-7) {
  const Pose3Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds(poses.size(), &manifold);
  ceres::NumericDiffOptions numeric_options;
  numeric_options.ridders_relative_initial_step_size = 1e-3;
  const ceres::GradientChecker checker(&cost, &manifolds, numeric_options);
  const PoseBlocks blocks(poses);
  const double* const* parameters = blocks.parameters();
  ceres::GradientChecker::ProbeResults results;
  if (checker.Probe(parameters, tolerance, &results)) {
    return;
  }
  // Ceres's criterion is purely relative, so an entry that is zero analytically but 1e-21 by
  // roundoff fails it. Re-judge the same probe's tangent-space Jacobians with the tolerance
  // relative to the block's scale; a real derivative error is still orders of magnitude above it.
  for (std::size_t i = 0; i < results.local_jacobians.size(); ++i) {
    const Eigen::MatrixXd& analytic = results.local_jacobians[i];
    const Eigen::MatrixXd& numeric = results.local_numeric_jacobians[i];
    const double scale = std::max(1.0, analytic.cwiseAbs().maxCoeff());
    EXPECT_LE((analytic - numeric).cwiseAbs().maxCoeff(), tolerance * scale)
        << "block " << i << "\n"
        << results.error_log;
  }
}

/// Evaluates a cost function's residuals at the given poses.
inline Eigen::VectorXd Residuals(const ceres::CostFunction& cost, const std::vector<Pose3>& poses) {
  const PoseBlocks blocks(poses);
  const double* const* parameters = blocks.parameters();
  Eigen::VectorXd r(cost.num_residuals());
  EXPECT_TRUE(cost.Evaluate(parameters, r.data(), nullptr));
  return r;
}

/// Starts from `start`, solves with the factors given (each over the single pose), returns the
/// solution.
inline Pose3 SolveSinglePose(const std::vector<const ceres::CostFunction*>& costs,
                             const Pose3& start) {
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(options);
  Pose3Manifold manifold;
  Eigen::Matrix<double, kPoseSize, 1> x = start.ToVector();
  problem.AddParameterBlock(x.data(), kPoseSize, &manifold);
  for (const ceres::CostFunction* cost : costs) {
    problem.AddResidualBlock(const_cast<ceres::CostFunction*>(cost), nullptr, x.data());
  }
  ceres::Solver::Options solver;
  solver.max_num_iterations = 100;
  solver.function_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-14;
  solver.gradient_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  return Pose3::Map(x.data());
}

/// Rotation angle between two poses [rad] and translation distance [m].
inline double RotationError(const Pose3& a, const Pose3& b) {
  return LogSO3<double>(a.rotation().conjugate() * b.rotation()).norm();
}
inline double TranslationError(const Pose3& a, const Pose3& b) {
  return (a.translation() - b.translation()).norm();
}

}  // namespace mbfuse::testing
