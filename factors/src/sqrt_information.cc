// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/sqrt_information.h"

#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace mbfuse {
namespace {

// The checks of IsValidCovariance; on success *llt holds the Cholesky factor, for reuse.
bool CheckCovariance(const Eigen::Ref<const Eigen::MatrixXd>& covariance,
                     std::string* why,
                     Eigen::LLT<Eigen::MatrixXd>* llt) {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) {
      *why = reason;
    }
    return false;
  };
  if (covariance.rows() != covariance.cols() || covariance.rows() == 0) {
    return fail("covariance is not a non-empty square matrix");
  }
  if (!covariance.allFinite()) {
    return fail("covariance has NaN or infinite entries");
  }
  const double scale = covariance.cwiseAbs().maxCoeff();
  const double asymmetry = (covariance - covariance.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > 1e-9 * scale) {
    std::ostringstream s;
    s << "covariance is not symmetric (max |S - S^T| = " << asymmetry << ")";
    return fail(s.str());
  }
  llt->compute(covariance);
  if (llt->info() != Eigen::Success ||
      !(llt->matrixL().toDenseMatrix().diagonal().array() > 0).all()) {
    return fail("covariance is not positive definite");
  }
  return true;
}

}  // namespace

bool IsValidCovariance(const Eigen::Ref<const Eigen::MatrixXd>& covariance, std::string* why) {
  Eigen::LLT<Eigen::MatrixXd> llt;
  return CheckCovariance(covariance, why, &llt);
}

Eigen::MatrixXd SqrtInformationFromCovariance(const Eigen::Ref<const Eigen::MatrixXd>& covariance) {
  std::string why;
  Eigen::LLT<Eigen::MatrixXd> llt;
  if (!CheckCovariance(covariance, &why, &llt)) {
    throw std::invalid_argument("SqrtInformationFromCovariance: " + why);
  }
  // Sigma = L L^T  =>  Sigma^-1 = L^-T L^-1, so S = L^-1 satisfies S^T S = Sigma^-1.
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(covariance.rows(), covariance.cols());
  llt.matrixL().solveInPlace(S);
  return S;
}

}  // namespace mbfuse
