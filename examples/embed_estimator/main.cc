// SPDX-License-Identifier: BSD-3-Clause
// Embedding the estimator in a navigation loop: odometry at 30 Hz, a model-based pose now and
// then, a fused pose with covariance back at odometry rate. Links only mbfuse::estimator.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "mbfuse/estimator/fuser.h"

int main() {
  using mbfuse::Matrix6d;
  using mbfuse::Pose3;
  auto fuser = mbfuse::MakeFuser(mbfuse::FusionMode::kSmoothing);

  // The first model-based pose initialises the estimator (camera 1.5 m up, at the origin).
  mbfuse::AbsolutePose fix{0,
                           Pose3(Eigen::Vector3d(0, 0, 1.5), Eigen::Quaterniond::Identity()),
                           1e-4 * Matrix6d::Identity()};
  fuser->AddAbsolute(fix);

  const Pose3 step(Eigen::Vector3d(0, 0, 0.033), Eigen::Quaterniond::Identity());  // 1 m/s ahead.
  for (int64_t k = 1; k <= 90; ++k) {
    const int64_t t_ns = k * 33'333'333;
    fuser->AddOdometry({t_ns - 33'333'333, t_ns, step, 1e-6 * Matrix6d::Identity()});
    if (k % 30 == 0) {  // The tracker sees the model once a second.
      fix.t_ns = t_ns;
      fix.T_M_C = Pose3(Eigen::Vector3d(0, 0, 1.5 + 0.033 * k), Eigen::Quaterniond::Identity());
      const mbfuse::Verdict verdict = fuser->AddAbsolute(fix);
      std::printf("t=%.2f s absolute pose %s\n", t_ns * 1e-9, mbfuse::ToString(verdict));
    }
  }
  const mbfuse::PoseEstimate latest = *fuser->Latest();
  std::printf("latest z = %.3f m, sigma_z = %.4f m, window = %d states\n",
              latest.T_M_C.translation().z(),
              std::sqrt(latest.covariance(2, 2)),
              fuser->diagnostics().window_size);
  return latest.status == mbfuse::EstimateStatus::kFused ? 0 : 1;
}
