// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_eval: ATE / RPE of a TUM trajectory against ground truth (docs/executables.md).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mbfuse/common/tum_trajectory.h"
#include "mbfuse/evaluation/alignment.h"
#include "mbfuse/evaluation/association.h"
#include "mbfuse/evaluation/trajectory_metrics.h"

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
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
    // Each estimate paired with the nearest ground truth within the tolerance, re-stamped to it.
    mbfuse::AssociatedPoses pairs =
        mbfuse::AssociateWithTruth(estimate, truth, static_cast<int64_t>(max_difference_s * 1e9));
    if (pairs.estimate.size() < 2)
      throw std::runtime_error("fewer than 2 estimates match a ground-truth stamp");
    if (align == "se3")
      pairs.estimate =
          mbfuse::Transformed(mbfuse::AlignRigid(pairs.estimate, pairs.truth), pairs.estimate);
    const mbfuse::TrajectoryErrors errors =
        mbfuse::CompareTrajectories(pairs.estimate, pairs.truth);
    std::printf(
        "matched %d of %zu poses (align %s)\nate_rmse_m %.6f\nate_median_m %.6f\nate_max_m "
        "%.6f\nrotation_rmse_deg "
        "%.4f\n"
        "rpe_trans_rmse_m %.6f (consecutive poses)\nrpe_rot_rmse_deg %.4f\nmax_jump_m %.6f\n",
        errors.matched,
        estimate.size(),
        align.c_str(),
        errors.ate_rmse_m,
        errors.ate_median_m,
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
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
  return 1;
}
