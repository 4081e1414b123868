// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/partial_absolute_pose_factor.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace mbfuse {

Eigen::Matrix<double, Eigen::Dynamic, 6> SqrtOfSingularInformation(const Matrix6d& information,
                                                                   double relative_threshold) {
  if (!information.allFinite())
    throw std::invalid_argument("SqrtOfSingularInformation: the information is not finite");
  const double scale = information.cwiseAbs().maxCoeff();
  if ((information - information.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * std::max(scale, 1e-300))
    throw std::invalid_argument("SqrtOfSingularInformation: the information is not symmetric");
  Eigen::Matrix<double, Eigen::Dynamic, 6> S(0, 6);
  if (scale == 0.0)
    return S;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(information);
  const Eigen::Matrix<double, 6, 1>& values = eigen.eigenvalues();
  const double largest = values.maxCoeff();
  if (values.minCoeff() < -1e-9 * largest)
    throw std::invalid_argument(
        "SqrtOfSingularInformation: the information has a negative eigenvalue");
  int rank = 0;
  for (int i = 0; i < 6; ++i) rank += values[i] > relative_threshold * largest;
  S.resize(rank, 6);
  int row = 0;
  for (int i = 0; i < 6; ++i) {
    if (values[i] > relative_threshold * largest)
      S.row(row++) = std::sqrt(values[i]) * eigen.eigenvectors().col(i).transpose();
  }
  return S;
}

std::unique_ptr<ceres::CostFunction> PartialAbsolutePoseFactor::Create(
    const Pose3& T_meas, const Eigen::Matrix<double, Eigen::Dynamic, 6>& S) {
  if (S.rows() == 0)
    throw std::invalid_argument("PartialAbsolutePoseFactor: the measurement observes nothing");
  auto cost = std::make_unique<ceres::DynamicAutoDiffCostFunction<PartialAbsolutePoseFactor, 7>>(
      new PartialAbsolutePoseFactor(T_meas, S));
  cost->AddParameterBlock(kPoseSize);
  cost->SetNumResiduals(static_cast<int>(S.rows()));
  return cost;
}

std::unique_ptr<ceres::CostFunction> CorrelatedPartialAbsolutePoseFactor::Create(
    const Pose3& T_prev_meas,
    const Pose3& T_now_meas,
    double rho,
    const Eigen::Matrix<double, Eigen::Dynamic, 6>& S_now) {
  if (S_now.rows() == 0)
    throw std::invalid_argument(
        "CorrelatedPartialAbsolutePoseFactor: the measurement observes nothing");
  if (!(rho >= 0.0 && rho < 1.0))
    throw std::invalid_argument("CorrelatedPartialAbsolutePoseFactor: rho must be in [0, 1)");
  auto cost =
      std::make_unique<ceres::DynamicAutoDiffCostFunction<CorrelatedPartialAbsolutePoseFactor, 7>>(
          new CorrelatedPartialAbsolutePoseFactor(
              T_prev_meas, T_now_meas, rho, S_now / std::sqrt(1.0 - rho * rho)));
  cost->AddParameterBlock(kPoseSize);
  cost->AddParameterBlock(kPoseSize);
  cost->SetNumResiduals(static_cast<int>(S_now.rows()));
  return cost;
}

bool ObservesWithin(const Eigen::Matrix<double, Eigen::Dynamic, 6>& S_now,
                    const Eigen::Matrix<double, Eigen::Dynamic, 6>& S_earlier,
                    double max_sine) {
  if (S_earlier.rows() == 0)
    return S_now.rows() == 0;
  // An orthonormal basis of what S_earlier observes (its rows' span), then each of S_now's
  // directions' part outside it.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(S_earlier.transpose(), Eigen::ComputeThinU);
  const Eigen::MatrixXd basis = svd.matrixU().leftCols(svd.rank());
  for (Eigen::Index i = 0; i < S_now.rows(); ++i) {
    const Eigen::VectorXd direction = S_now.row(i).transpose().normalized();
    if ((direction - basis * (basis.transpose() * direction)).norm() > max_sine)
      return false;
  }
  return true;
}

}  // namespace mbfuse
