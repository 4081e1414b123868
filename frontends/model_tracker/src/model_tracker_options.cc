// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <string>

#include "mbfuse/model_tracker/model_tracker.h"

namespace mbfuse {
namespace {

// One range check: sets `why` to "name must be ..." and returns false when the value is out.
struct Checker {
  std::string* why;
  bool ok = true;

  void Check(bool in_range, const char* name, const char* range) {
    if (ok && !in_range) {
      ok = false;
      if (why != nullptr) {
        *why = std::string(name) + " must be " + range;
      }
    }
  }
};

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

bool ModelTrackerOptions::IsValid(std::string* why) const {
  Checker c{why};
  c.Check(me_mask_size >= 3, "me_mask_size", ">= 3");
  c.Check(me_mask_number >= 1, "me_mask_number", ">= 1");
  c.Check(me_range_px >= 1, "me_range_px", ">= 1");
  c.Check(Positive(me_threshold), "me_threshold", "> 0");
  c.Check(me_mu1 >= 0.0 && me_mu1 <= 1.0, "me_mu1", "in [0, 1]");
  c.Check(me_mu2 >= 0.0 && me_mu2 <= 1.0, "me_mu2", "in [0, 1]");
  c.Check(Positive(me_sample_step_px), "me_sample_step_px", "> 0");
  c.Check(good_moving_edges_ratio > 0.0 && good_moving_edges_ratio <= 1.0,
          "good_moving_edges_ratio",
          "in (0, 1]");
  c.Check(Positive(near_clip_m), "near_clip_m", "> 0");
  c.Check(std::isfinite(far_clip_m) && far_clip_m > near_clip_m, "far_clip_m", "> near_clip_m");
  c.Check(angle_appear_deg > 0.0 && angle_appear_deg < 90.0, "angle_appear_deg", "in (0, 90)");
  c.Check(angle_disappear_deg >= angle_appear_deg && angle_disappear_deg < 90.0,
          "angle_disappear_deg",
          "in [angle_appear_deg, 90)");
  c.Check(depth_sampling_step_px >= 1, "depth_sampling_step_px", ">= 1");
  c.Check(dense_depth_model_size_m >= 0.0, "dense_depth_model_size_m", ">= 0");  // inf: always.
  c.Check(NonNegative(min_visible_model_px), "min_visible_model_px", ">= 0");
  c.Check(min_edge_features >= 0, "min_edge_features", ">= 0");
  c.Check(max_projection_error_deg > 0.0 && max_projection_error_deg <= 90.0,
          "max_projection_error_deg",
          "in (0, 90]");
  c.Check(NonNegative(projection_error_margin_deg), "projection_error_margin_deg", ">= 0");
  c.Check(baseline_frames >= 1, "baseline_frames", ">= 1");
  c.Check(Positive(max_jump_m), "max_jump_m", "> 0");
  c.Check(Positive(max_jump_deg), "max_jump_deg", "> 0");
  c.Check(Positive(max_unhinted_jump_m), "max_unhinted_jump_m", "> 0");
  c.Check(Positive(max_unhinted_jump_deg), "max_unhinted_jump_deg", "> 0");
  c.Check(NonNegative(max_unhinted_loss_s), "max_unhinted_loss_s", ">= 0");
  c.Check(Positive(information_inflation), "information_inflation", "> 0");
  c.Check(Positive(site_match_px), "site_match_px", "> 0");
  c.Check(Positive(min_site_sigma_px), "min_site_sigma_px", "> 0");
  c.Check(site_correlation >= 0.0 && site_correlation < 1.0, "site_correlation", "in [0, 1)");
  c.Check(NonNegative(sigma_position_floor_m), "sigma_position_floor_m", ">= 0");
  c.Check(NonNegative(sigma_rotation_floor_rad), "sigma_rotation_floor_rad", ">= 0");
  c.Check(Positive(max_sigma_position_m), "max_sigma_position_m", "> 0");
  c.Check(Positive(max_sigma_rotation_deg), "max_sigma_rotation_deg", "> 0");
  const DepthCheckOptions& d = depth_check;
  c.Check(d.grid_step_px >= 1, "depth_check.grid_step_px", ">= 1");
  c.Check(Positive(d.agree_sigmas), "depth_check.agree_sigmas", "> 0");
  c.Check(d.min_compared >= 1, "depth_check.min_compared", ">= 1");
  c.Check(
      d.min_agreement >= 0.0 && d.min_agreement <= 1.0, "depth_check.min_agreement", "in [0, 1]");
  c.Check(
      NonNegative(d.unhinted_max_correction_m), "depth_check.unhinted_max_correction_m", ">= 0");
  c.Check(
      Positive(d.unhinted_max_correction_deg), "depth_check.unhinted_max_correction_deg", "> 0");
  c.Check(NonNegative(d.noise.axial_coefficient), "depth_check.noise.axial_coefficient", ">= 0");
  c.Check(Positive(d.noise.min_sigma_m), "depth_check.noise.min_sigma_m", "> 0");
  c.Check(NonNegative(d.noise.model_tolerance_m), "depth_check.noise.model_tolerance_m", ">= 0");
  return c.ok;
}

}  // namespace mbfuse
