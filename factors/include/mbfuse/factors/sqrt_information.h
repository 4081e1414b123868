// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include <Eigen/Core>

namespace mbfuse {

/// Checks that a covariance is finite, symmetric (to a relative 1e-9) and positive definite.
/// @param[out] why reason when it is not (may be nullptr).
[[nodiscard]] bool IsValidCovariance(const Eigen::Ref<const Eigen::MatrixXd>& covariance,
                                     std::string* why);

/// Square-root information S (lower triangular) with S^T S = Sigma^-1, built from the Cholesky
/// factor Sigma = L L^T as S = L^-1 by a triangular solve (never Sigma.inverse()).
/// @throws std::invalid_argument if Sigma is not finite, symmetric and positive definite.
Eigen::MatrixXd SqrtInformationFromCovariance(const Eigen::Ref<const Eigen::MatrixXd>& covariance);

/// Fixed-size convenience overload.
template <int N>
Eigen::Matrix<double, N, N> SqrtInformationFromCovariance(
    const Eigen::Matrix<double, N, N>& covariance) {
  return SqrtInformationFromCovariance(Eigen::Ref<const Eigen::MatrixXd>(covariance));
}

}  // namespace mbfuse
