// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/internal/linearization.h"

#include <algorithm>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <ceres/crs_matrix.h>

#include "mbfuse/factors/pose3_manifold.h"

namespace mbfuse::internal {

ceres::Problem::Options NonOwningProblemOptions() {
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

std::optional<Linearization> Linearize(const std::vector<ResidualTerm>& terms,
                                       const std::vector<PoseBlock>& poses,
                                       const std::vector<MotionBlock>& motions) {
  ceres::Problem problem(NonOwningProblemOptions());
  Pose3Manifold manifold;
  // Ceres wants mutable blocks; Evaluate does not change them, but work on a copy regardless.
  std::vector<PoseBlock> values = poses;
  ceres::Problem::EvaluateOptions evaluate_options;
  std::vector<MotionBlock> motion_values = motions;
  for (PoseBlock& block : values) {
    problem.AddParameterBlock(block.data(), kPoseSize, &manifold);
    evaluate_options.parameter_blocks.push_back(block.data());
  }
  for (MotionBlock& block : motion_values) {
    problem.AddParameterBlock(block.data(), kMotionSize);
    evaluate_options.parameter_blocks.push_back(block.data());
  }
  for (const ResidualTerm& term : terms) {
    std::vector<double*> blocks;
    for (const int index : term.poses) {
      blocks.push_back(values[index].data());
    }
    for (const int index : term.motions) {
      blocks.push_back(motion_values[index].data());
    }
    evaluate_options.residual_blocks.push_back(
        problem.AddResidualBlock(term.cost, term.loss, blocks));
  }
  evaluate_options.apply_loss_function = true;
  evaluate_options.num_threads = 1;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(evaluate_options, nullptr, &residuals, nullptr, &crs)) {
    return std::nullopt;
  }
  Linearization result;
  result.r = Eigen::Map<const Eigen::VectorXd>(residuals.data(),
                                               static_cast<Eigen::Index>(residuals.size()));
  const Eigen::Map<const Eigen::VectorXd> jacobian_values(
      crs.values.data(), static_cast<Eigen::Index>(crs.values.size()));
  if (!result.r.allFinite() || !jacobian_values.allFinite()) {
    return std::nullopt;
  }
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(crs.values.size());
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int i = crs.rows[row]; i < crs.rows[row + 1]; ++i) {
      triplets.emplace_back(row, crs.cols[i], crs.values[i]);
    }
  }
  result.J.resize(crs.num_rows, crs.num_cols);
  result.J.setFromTriplets(triplets.begin(), triplets.end());
  return result;
}

std::optional<Eigen::MatrixXd> MarginalCovariance(const Linearization& linearization,
                                                  const std::vector<int>& poses) {
  std::vector<ColumnRange> ranges;
  ranges.reserve(poses.size());
  for (const int pose : poses) {
    ranges.push_back({static_cast<Eigen::Index>(kPoseTangentSize) * pose, kPoseTangentSize});
  }
  return MarginalCovarianceOfColumns(linearization, ranges);
}

std::optional<Eigen::MatrixXd> MarginalCovarianceOfColumns(const Linearization& linearization,
                                                           const std::vector<ColumnRange>& ranges) {
  const Eigen::SparseMatrix<double> H =
      Eigen::SparseMatrix<double>(linearization.J.transpose()) * linearization.J;
  const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(H);
  if (llt.info() != Eigen::Success) {
    return std::nullopt;
  }
  Eigen::Index size = 0;
  for (const ColumnRange& range : ranges) {
    size += range.size;
  }
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(H.rows(), size);
  Eigen::Index column = 0;
  for (const ColumnRange& range : ranges) {
    rhs.block(range.first, column, range.size, range.size).setIdentity();
    column += range.size;
  }
  const Eigen::MatrixXd columns = llt.solve(rhs);
  if (llt.info() != Eigen::Success || !columns.allFinite()) {
    return std::nullopt;
  }
  Eigen::MatrixXd covariance(size, size);
  Eigen::Index row = 0;
  for (const ColumnRange& range : ranges) {
    covariance.middleRows(row, range.size) = columns.middleRows(range.first, range.size);
    row += range.size;
  }
  return Eigen::MatrixXd(0.5 * (covariance + covariance.transpose()));
}

SquareRootPrior MarginalizeLinearSystem(const Eigen::MatrixXd& J,
                                        const Eigen::VectorXd& r,
                                        Eigen::Index marginalized_columns,
                                        double rank_tolerance) {
  const Eigen::Index m = marginalized_columns;
  const Eigen::Index k = J.cols() - m;
  // Eliminate the marginalised columns: Q^T [J_m | J_k | r] = [R_mm R_mk r_m; 0 A a].
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J.leftCols(m));
  const Eigen::Index rank_m = qr.rank();
  Eigen::MatrixXd rest(J.rows(), k + 1);
  rest << J.rightCols(k), r;
  rest.applyOnTheLeft(qr.householderQ().transpose());
  const Eigen::MatrixXd A = rest.bottomLeftCorner(J.rows() - rank_m, k);
  const Eigen::VectorXd a = rest.bottomRightCorner(J.rows() - rank_m, 1);

  // Compress the rows of A: A^T A = V L V^T, S = sqrt(L) V^T, b = L^-1/2 V^T A^T a.
  const Eigen::MatrixXd H = A.transpose() * A;
  const Eigen::VectorXd g = A.transpose() * a;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (H + H.transpose()));
  const Eigen::VectorXd& lambda = eigen.eigenvalues();  // Ascending.
  const double threshold = std::max(rank_tolerance * lambda.maxCoeff(), 0.0);
  SquareRootPrior prior;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    prior.rank += lambda(i) > threshold && lambda(i) > 0.0 ? 1 : 0;
  }
  const Eigen::MatrixXd V = eigen.eigenvectors().rightCols(prior.rank);
  const Eigen::VectorXd sqrt_lambda = lambda.tail(prior.rank).cwiseSqrt();
  prior.S = sqrt_lambda.asDiagonal() * V.transpose();
  prior.b = sqrt_lambda.cwiseInverse().asDiagonal() * (V.transpose() * g);
  return prior;
}

}  // namespace mbfuse::internal
