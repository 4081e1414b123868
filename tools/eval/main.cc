// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_eval: ATE / RPE of a TUM trajectory against ground truth (docs/executables.md).
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>

#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/evaluation/tum_trajectory.h"

int main(int argc, char** argv) {
  std::string estimate_path, truth_path, align = "none";
  double max_difference_s = 0.01;
  CLI::App app{
      "ATE and RPE of a TUM trajectory against ground truth (stamps matched within a tolerance)."};
  app.add_option("--estimate", estimate_path, "Estimated trajectory (TUM)")->required();
  app.add_option("--groundtruth", truth_path, "Ground truth (TUM)")->required();
  app.add_option("--align", align, "none (both in the model frame) or se3 (Horn/Umeyama, no scale)")
      ->check(CLI::IsMember({"none", "se3"}));
  app.add_option(
      "--max-difference", max_difference_s, "Largest stamp difference of a matched pair, s");
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<mbfuse::StampedPose> estimate = mbfuse::ReadTumTrajectory(estimate_path);
    const std::vector<mbfuse::StampedPose> truth = mbfuse::ReadTumTrajectory(truth_path);
    // Pair every estimate with the nearest ground truth within the tolerance, re-stamped to it.
    std::vector<mbfuse::StampedPose> matched_estimate, matched_truth;
    size_t j = 0;
    for (const mbfuse::StampedPose& e : estimate) {
      while (j + 1 < truth.size() &&
             std::llabs(truth[j + 1].t_ns - e.t_ns) <= std::llabs(truth[j].t_ns - e.t_ns))
        ++j;
      if (truth.empty() || std::llabs(truth[j].t_ns - e.t_ns) > max_difference_s * 1e9)
        continue;
      matched_estimate.push_back(e);
      mbfuse::StampedPose t = truth[j];
      t.t_ns = e.t_ns;
      matched_truth.push_back(t);
    }
    if (matched_estimate.size() < 2)
      throw std::runtime_error("fewer than 2 estimates match a ground-truth stamp");
    if (align == "se3") {
      Eigen::Matrix3Xd a(3, matched_estimate.size()), b(3, matched_truth.size());
      for (size_t i = 0; i < matched_estimate.size(); ++i) {
        a.col(static_cast<Eigen::Index>(i)) = matched_estimate[i].T_M_C.translation();
        b.col(static_cast<Eigen::Index>(i)) = matched_truth[i].T_M_C.translation();
      }
      const Eigen::Matrix4d S = Eigen::umeyama(a, b, false);
      const mbfuse::Pose3 T(S.topRightCorner<3, 1>(),
                            Eigen::Quaterniond(Eigen::Matrix3d(S.topLeftCorner<3, 3>())));
      for (mbfuse::StampedPose& e : matched_estimate) e.T_M_C = T * e.T_M_C;
    }
    const mbfuse::TrajectoryErrors errors =
        mbfuse::CompareTrajectories(matched_estimate, matched_truth);
    std::printf(
        "matched %d of %zu poses (align %s)\nate_rmse_m %.6f\nate_max_m %.6f\nrotation_rmse_deg "
        "%.4f\n"
        "rpe_trans_rmse_m %.6f (consecutive poses)\nrpe_rot_rmse_deg %.4f\nmax_jump_m %.6f\n",
        errors.matched,
        estimate.size(),
        align.c_str(),
        errors.ate_rmse_m,
        errors.ate_max_m,
        errors.rotation_rmse_deg,
        errors.rpe_trans_rmse_m,
        errors.rpe_rot_rmse_deg,
        errors.max_jump_m);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_eval: %s\n", e.what());
    return 1;
  }
  return 0;
}
