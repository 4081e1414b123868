// SPDX-License-Identifier: BSD-3-Clause
// The depth alignment's fixes against the truth over many rendered frames (seconds: labelled
// slow).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "mbfuse/common/statistics.h"
#include "mbfuse/depth_model/depth_alignment.h"
#include "mbfuse/estimator/chi_squared.h"
#include "testing/rendered_scene.h"

namespace mbfuse {
namespace {

struct FixErrors {
  std::vector<double> nees_per_rank;  ///< e^T I e / rank of each fix.
  int fixes = 0;
  int wrong = 0;         ///< Outside the fix's own 99.9 % ellipsoid (chi-squared of its rank).
  double largest_m = 0;  ///< The largest position error in an observed direction.
};

// Fixes from predictions `sigma_m` / `sigma_rad` off the truth (seeded), searched 3 sigma around,
// at 38 places around the loop (all four corridors, their doors and corners).
FixErrors FixesAroundTheLoop(const DepthAlignmentOptions& options,
                             double sigma_m,
                             double sigma_rad,
                             uint32_t seed) {
  const testing::RenderedScene scene;
  const ModelSurface surface(scene.building().wireframe);
  const Scenario loop = MakeScenario("loop", scene.building());
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  FixErrors out;
  for (int k = 0; k < 38; ++k) {
    const double t_s = 2.0 + 0.9 * k;
    const Pose3 truth = ScenarioPose(loop, t_s, 1);
    const RgbdFrame frame = scene.Frame(truth, static_cast<int64_t>(t_s * 1e9));
    Vector6d offset;
    for (int i = 0; i < 6; ++i) {
      offset[i] = (i < 3 ? sigma_m : sigma_rad) * normal(random);
    }
    const DepthAlignment a = AlignDepthToModel(
        surface, frame.depth_m, frame.camera, PosePlus(truth, offset), options, 3.0 * sigma_m);
    if (!a.ok) {
      continue;
    }
    ++out.fixes;
    const Vector6d e = PoseMinus(truth, a.T_M_C);
    const double nees = e.dot(a.information * e);
    out.nees_per_rank.push_back(nees / a.rank);
    out.wrong += nees > ChiSquaredQuantile(a.rank, 0.999) ? 1 : 0;
    // The position error where the depth sees: along the information's range.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> position(
        a.information.topLeftCorner<3, 3>());
    for (int i = 0; i < 3; ++i) {
      if (position.eigenvalues()[i] * options.max_sigma * options.max_sigma >= 1.0) {
        out.largest_m =
            std::max(out.largest_m, std::abs(position.eigenvectors().col(i).dot(e.head<3>())));
      }
    }
  }
  return out;
}

// No fix is confidently wrong, from predictions as far off as the tracker's or odometry's and
// farther. Until 2026-12 the points were taken up to 12 cm off their face, and the door leaves,
// 12 cm behind the model's flush door faces, pulled 3 fixes of 38 in the south and north
// corridors 17-21 cm across the corridor and 4 degrees in yaw, with a few mm of sigma (NEES /
// rank 66-160); from predictions 5-10 cm off, 1-4 of 38 still locked there with a 6 cm gate.
// Those locks fit their faces at 2.8-4.6 sensor sigmas (rms), the right fixes at 0.9-2.0: a fit
// above max_rms_sigmas (2.5) is no fix. The information is far too cautious where the fix is right
// (NEES / rank median 0.0015: the pixels' information is scaled down, not modelled), which this
// test prints and does not bound from below.
TEST(DepthAlignmentCalibration, NoFixAroundTheLoopIsConfidentlyWrong) {
  const DepthAlignmentOptions options;
  struct Case {
    double sigma_m, sigma_rad;
    uint32_t seed;
  };
  for (const Case c :
       {Case{0.02, 0.01, 5}, Case{0.05, 0.03, 5}, Case{0.05, 0.03, 6}, Case{0.1, 0.05, 5}}) {
    const FixErrors errors = FixesAroundTheLoop(options, c.sigma_m, c.sigma_rad, c.seed);
    SCOPED_TRACE(c.sigma_m);
    const SampleSummary summary = Summarize(errors.nees_per_rank);
    std::printf(
        "predictions %.0f cm / %.1f deg off (seed %u): %d fixes of 38, %d outside their 99.9 %% "
        "ellipsoid, largest observed position error %.1f mm; NEES / rank mean %.4f median "
        "%.4f\n",
        100 * c.sigma_m,
        c.sigma_rad / (M_PI / 180),
        c.seed,
        errors.fixes,
        errors.wrong,
        1e3 * errors.largest_m,
        summary.mean,
        summary.median);
    EXPECT_GE(errors.fixes, 32);
    EXPECT_EQ(errors.wrong, 0);
    EXPECT_LT(summary.mean, 1.0);
    if (c.sigma_m < 0.03) {
      EXPECT_GE(errors.fixes, 37);
      EXPECT_LT(errors.largest_m, 0.02);
    }
  }
}

}  // namespace
}  // namespace mbfuse
