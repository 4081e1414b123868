// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>

#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse::internal {

using PoseBlock = std::array<double, kPoseSize>;
using MotionBlock = std::array<double, kMotionSize>;

/// Problem options for a problem that borrows its cost functions, losses and manifolds: the
/// factors live in the estimator and outlive every problem built over them.
ceres::Problem::Options NonOwningProblemOptions();

/// A residual block over some of a set of poses and motion blocks, by index into those sets; its
/// cost function takes the poses first, then the motion blocks. Non-owning.
struct ResidualTerm {
  ceres::CostFunction* cost = nullptr;
  ceres::LossFunction* loss = nullptr;  ///< nullptr: squared loss.
  std::vector<int> poses;
  std::vector<int> motions;
};

/// The whitened residuals r and their Jacobian J with respect to the Pose3Manifold tangents of all
/// poses (6 columns each, in order), then the motion blocks (9 columns each, in order), at the
/// given values: the cost near them is 0.5 |J d + r|^2.
/// Robust losses are applied the way Ceres applies them (its corrector).
struct Linearization {
  Eigen::SparseMatrix<double> J;
  Eigen::VectorXd r;
};

/// Evaluates the terms at `poses`. nullopt if a cost function fails to evaluate.
std::optional<Linearization> Linearize(const std::vector<ResidualTerm>& terms,
                                       const std::vector<PoseBlock>& poses,
                                       const std::vector<MotionBlock>& motions = {});

/// Joint marginal covariance of the listed poses (6k x 6k), from H = J^T J by sparse Cholesky.
/// nullopt if H is not positive definite (an unconstrained direction).
std::optional<Eigen::MatrixXd> MarginalCovariance(const Linearization& linearization,
                                                  const std::vector<int>& poses);

/// A run of tangent columns: [first, first + size).
struct ColumnRange {
  Eigen::Index first = 0;
  Eigen::Index size = 0;
};
/// Joint marginal covariance of the listed column ranges, in that order (e.g. a state's pose and
/// its motion block). nullopt as MarginalCovariance.
std::optional<Eigen::MatrixXd> MarginalCovarianceOfColumns(const Linearization& linearization,
                                                           const std::vector<ColumnRange>& ranges);

/// A Gaussian prior in square-root form: cost 0.5 |S d + b|^2 over the tangent d of the kept
/// variables.
struct SquareRootPrior {
  Eigen::MatrixXd S;  ///< rank x (columns kept)
  Eigen::VectorXd b;  ///< rank
  int rank = 0;
};

/// Marginalises the first `marginalized_columns` columns of a linearised system onto the others.
/// Square-root form: a column-pivoted QR of the marginalised columns eliminates them (rank
/// revealing, so an unconstrained marginalised direction is handled), and the remaining rows
/// are compressed through an eigen-decomposition of their normal matrix, dropping eigenvalues
/// below rank_tolerance * the largest.
SquareRootPrior MarginalizeLinearSystem(const Eigen::MatrixXd& J,
                                        const Eigen::VectorXd& r,
                                        Eigen::Index marginalized_columns,
                                        double rank_tolerance);

}  // namespace mbfuse::internal
