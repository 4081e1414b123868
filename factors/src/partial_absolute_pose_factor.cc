// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/partial_absolute_pose_factor.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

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

}  // namespace mbfuse
