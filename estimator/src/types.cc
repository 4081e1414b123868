// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/types.h"

namespace mbfuse {

const char* ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kInitialized:
      return "initialized";
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kGated:
      return "gated";
    case Verdict::kTooOld:
      return "too_old";
    case Verdict::kDeferred:
      return "deferred";
    case Verdict::kIgnored:
      return "ignored";
    case Verdict::kSolveFailed:
      return "solve_failed";
  }
  return "unknown";
}

PoseEstimate EstimateWithBody(int64_t t_ns,
                              const Pose3& T_M_C,
                              const Matrix6d& covariance,
                              const Pose3& T_B_C,
                              EstimateStatus status) {
  PoseEstimate estimate;
  estimate.t_ns = t_ns;
  estimate.T_M_C = T_M_C;
  estimate.covariance = covariance;
  const Pose3 T_C_B = T_B_C.Inverse();
  estimate.T_M_B = T_M_C * T_C_B;
  const Matrix6d J = ComposeJacobianLeft(T_M_C, T_C_B);
  estimate.covariance_body = J * covariance * J.transpose();
  estimate.status = status;
  return estimate;
}

}  // namespace mbfuse
