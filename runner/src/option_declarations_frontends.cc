// SPDX-License-Identifier: BSD-3-Clause
// The frontends' options (option_declarations.cc has the run's and the fuser's): the odometry,
// the model tracker, the localizer and the relocalisation. Two lines a declaration, by hand: a
// table reads better than clang-format's one argument a line.
#include <limits>

#include "option_group.h"

// clang-format off
namespace mbfuse {
namespace {

constexpr double kInf = kUnbounded;
constexpr double kIntMax = std::numeric_limits<int>::max();
// Short names, so that a declaration fits on two lines.
using Odo = OdometryOptions;
using Trk = ModelTrackerOptions;
using Loc = LocalizerOptions;
using Planes = ScenePlaneOptions;
using Cand = CandidateOptions;
using Edges = EdgeFitOptions;
using Reloc = RelocalizationOptions;

}  // namespace

void DeclareOdometryOptions(std::vector<OptionDeclaration>* t) {
  OptionGroup<OdometryOptions>(
      "odometry", [](RunOptions& o) -> auto& { return o.pipeline.odometry; }, t)
      .Choice("features", &Odo::features, {"orb", "sift"},
           "orb | sift: the keypoints (orb as RGBDSLAM v2; sift the paper's)")
      .Add("max_features", &Odo::max_features, "", 1, kIntMax,
           "keypoints per frame")
      .Add("normalise_brightness", &Odo::normalise_brightness, "", 0, 1,
           "grey images scaled to a mean of 128 before feature detection (exposure changes)")
      .Add("ratio", &Odo::ratio, "", 0, 1,
           "Lowe's ratio test on the two nearest descriptors")
      .Add("min_depth_m", &Odo::min_depth_m, "m", 0, kInf,
           "keypoints nearer than this have no usable depth")
      .Add("max_depth_m", &Odo::max_depth_m, "m", 0, kInf,
           "keypoints farther than this have no usable depth")
      .Add("ransac_iterations", &Odo::ransac_iterations, "", 1, kIntMax,
           "RANSAC on 3D-3D matches")
      .Add("inlier_px", &Odo::inlier_px, "px", 0, kInf,
           "reprojection gate of an inlier (and 3 sigma_z in depth)")
      .Add("min_inliers", &Odo::min_inliers, "", 3, kIntMax,
           "fewer inliers: no odometry")
      .Add("seed", &Odo::seed, "", 0, 1e18,
           "RANSAC's sampling (results are deterministic for a seed)")
      .Add("pixel_sigma", &Odo::pixel_sigma, "px", 0, kInf,
           "keypoint position noise")
      .Add("depth_sigma_coefficient", &Odo::depth_sigma_coefficient, "1/m", 0, kInf,
           "sigma_z = c z^2 + floor (Kinect)")
      .Add("depth_sigma_floor_m", &Odo::depth_sigma_floor_m, "m", 0, kInf,
           "the floor of sigma_z")
      .Add("covariance_inflation", &Odo::covariance_inflation, "", 0, kInf,
           "the refinement's covariance times this")
      .Add("sigma_position_floor_m", &Odo::sigma_position_floor_m, "m", 0, kInf,
           "position sigma added to every step")
      .Add("sigma_rotation_floor_rad", &Odo::sigma_rotation_floor_rad, "rad", 0, kInf,
           "rotation sigma added to every step")
      .Add("max_sigma_position_m", &Odo::max_sigma_position_m, "m", 0, kInf,
           "degenerate above this position sigma: no odometry")
      .Add("max_sigma_rotation_deg", &Odo::max_sigma_rotation_deg, "deg", 0, 180,
           "degenerate above this rotation sigma")
      .Add("min_static_depth_agreement", &Odo::min_static_depth_agreement, "", 0, 1,
           "less of the depth moving with the features: something moves (0: not checked)")
      .Add("max_failures_in_a_row", &Odo::max_failures_in_a_row, "frames", 1, kIntMax,
           "then the chain restarts from the current frame")
      .Add("keyframes", &Odo::keyframes, "", 0, kIntMax,
           "kept for small loop closures (the paper kept 10)")
      .Add("keyframe_distance_m", &Odo::keyframe_distance_m, "m", 0, kInf,
           "a new keyframe after moving this far...")
      .Add("keyframe_angle_deg", &Odo::keyframe_angle_deg, "deg", 0, 180,
           "...or turning this much")
      .Add("loop_every_n_frames", &Odo::loop_every_n_frames, "frames", 1, kIntMax,
           "closures tried on every n-th successful frame")
      .Add("max_loop_candidates", &Odo::max_loop_candidates, "", 0, kIntMax,
           "against at most this many keyframes")
      .Add("loop_candidate_distance_m", &Odo::loop_candidate_distance_m, "m", 0, kInf,
           "that odometry says are this close")
      .Add("loop_candidate_angle_deg", &Odo::loop_candidate_angle_deg, "deg", 0, 180,
           "and turned at most this much");
}

void DeclareTrackerOptions(std::vector<OptionDeclaration>* t) {
  OptionGroup<ModelTrackerOptions>(
      "tracker", [](RunOptions& o) -> auto& { return o.pipeline.tracker; }, t)
      .Add("use_depth", &Trk::use_depth, "", 0, 1,
           "ViSP's dense depth features, whatever the model")
      .Add("dense_depth_model_size_m", &Trk::dense_depth_model_size_m, "m", 0, kInf,
           "dense depth too for a model this small (its bounding box's diagonal: an object, not "
           "a building; 0: only with use_depth)")
      .Add("use_klt", &Trk::use_klt, "", 0, 1,
           "KLT points on the model faces")
      .Add("me_mask_size", &Trk::me_mask_size, "px", 3, kIntMax,
           "moving-edge mask size")
      .Add("me_mask_number", &Trk::me_mask_number, "", 1, kIntMax,
           "moving-edge mask orientations")
      .Add("me_range_px", &Trk::me_range_px, "px", 1, kIntMax,
           "moving-edge search range along the edge normal")
      .Add("me_threshold", &Trk::me_threshold, "", 0, kInf,
           "ViSP 3.5's raw moving-edge contrast threshold")
      .Add("me_mu1", &Trk::me_mu1, "", 0, 1,
           "moving-edge contrast ratio bound (ViSP mu1)")
      .Add("me_mu2", &Trk::me_mu2, "", 0, 1,
           "moving-edge contrast ratio bound (ViSP mu2)")
      .Add("me_sample_step_px", &Trk::me_sample_step_px, "px", 0.1, kInf,
           "moving-edge sites this far apart")
      .Add("good_moving_edges_ratio", &Trk::good_moving_edges_ratio, "", 0, 1,
           "ViSP's testTracking ratio")
      .Add("clipping", &Trk::clipping, "", 0, 1,
           "near and far clipping (0 only to show the fault in tests)")
      .Add("near_clip_m", &Trk::near_clip_m, "m", 0, kInf,
           "no model part nearer is projected")
      .Add("far_clip_m", &Trk::far_clip_m, "m", 0, kInf,
           "no model part farther is projected")
      .Add("fov_clipping", &Trk::fov_clipping, "", 0, 1,
           "clip to the field of view")
      .Add("scanline_visibility", &Trk::scanline_visibility, "", 0, 1,
           "ViSP's scanline occlusion test (2-7 ms a frame)")
      .Add("drop_hidden_sites", &Trk::drop_hidden_sites, "", 0, 1,
           "remove the moving edges of model edges that the model's faces hide, before the search")
      .Add("hidden_site_margin_m", &Trk::hidden_site_margin_m, "m", 0, kInf,
           "a face nearer than a site by more than this hides it")
      .Add("angle_appear_deg", &Trk::angle_appear_deg, "deg", 0, 180,
           "a face appears below this viewing angle")
      .Add("angle_disappear_deg", &Trk::angle_disappear_deg, "deg", 0, 180,
           "and disappears above this one")
      .Add("depth_sampling_step_px", &Trk::depth_sampling_step_px, "px", 1, kIntMax,
           "dense depth: every n-th pixel")
      .Add("min_visible_model_px", &Trk::min_visible_model_px, "px", 0, kInf,
           "no measurement below this projected model length")
      .Add("min_edge_features", &Trk::min_edge_features, "", 0, kIntMax,
           "no measurement with fewer moving-edge features")
      .Add("max_projection_error_deg", &Trk::max_projection_error_deg, "deg", 0, 90,
           "ceiling of ViSP's projection error")
      .Add("projection_error_margin_deg", &Trk::projection_error_margin_deg, "deg", 0, 90,
           "allowed above the sequence's own baseline")
      .Add("baseline_frames", &Trk::baseline_frames, "frames", 1, kIntMax,
           "accepted frames the baseline is taken from")
      .Add("max_jump_m", &Trk::max_jump_m, "m", 0, kInf,
           "largest move from the fuser's prediction")
      .Add("max_jump_deg", &Trk::max_jump_deg, "deg", 0, 180,
           "largest turn from the fuser's prediction")
      .Add("max_unhinted_jump_m", &Trk::max_unhinted_jump_m, "m", 0, kInf,
           "largest move from the previous pose without a hint")
      .Add("max_unhinted_jump_deg", &Trk::max_unhinted_jump_deg, "deg", 0, 180,
           "largest turn from the previous pose without a hint")
      .Add("max_unhinted_loss_s", &Trk::max_unhinted_loss_s, "s", 0, kInf,
           "after this long without a valid pose an unhinted start is stale (0: no limit)")
      .Add("information_inflation", &Trk::information_inflation, "", 0, kInf,
           "the covariance from the matched sites times this")
      .Add("site_match_px", &Trk::site_match_px, "px", 0, kInf,
           "a site farther than this from every visible edge is not used")
      .Add("min_site_sigma_px", &Trk::min_site_sigma_px, "px", 0, kInf,
           "lower bound on the sites' robust spread")
      .Add("site_correlation", &Trk::site_correlation, "", 0, 0.999999,
           "least correlation of the sites on one edge")
      .Add("sigma_position_floor_m", &Trk::sigma_position_floor_m, "m", 0, kInf,
           "position sigma added to every pose (model accuracy)")
      .Add("sigma_rotation_floor_rad", &Trk::sigma_rotation_floor_rad, "rad", 0, kInf,
           "rotation sigma added to every pose")
      .Add("max_sigma_position_m", &Trk::max_sigma_position_m, "m", 0, kInf,
           "degenerate above this position sigma")
      .Add("max_sigma_rotation_deg", &Trk::max_sigma_rotation_deg, "deg", 0, 180,
           "degenerate above this rotation sigma");
}

void DeclareLocalizationOptions(std::vector<OptionDeclaration>* t) {
  OptionGroup<LocalizerOptions>(
      "localization", [](RunOptions& o) -> auto& { return o.pipeline.localization; }, t)
      .Add("coarse_grid_px", &Loc::coarse_grid_px, "px", 1, kIntMax,
           "the first cut: rays on this grid against each candidate")
      .Add("coarse_margin", &Loc::coarse_margin, "", 0, 1,
           "keeping those within this of the best agreement")
      .Add("refine_candidates", &Loc::refine_candidates, "", 1, kIntMax,
           "the candidates with the best edge fit refined")
      .Add("refine_per_frame", &Loc::refine_per_frame, "", 1, kIntMax,
           "refined this many a frame")
      .Add("coarse_checks_per_frame", &Loc::coarse_checks_per_frame, "", 1, kIntMax,
           "a search's coarse depth checks a frame, at most")
      .Add("edge_faces_per_frame", &Loc::edge_faces_per_frame, "", 1, kIntMax,
           "model faces its edge ranking projects a frame, at most")
      .Add("edges_within_m", &Loc::edges_within_m, "m", 0.1, kInf,
           "in a big model, the edge fit projects the faces this near")
      .Add("coarse_truncate_px", &Loc::coarse_truncate_px, "px", 0, kInf,
           "the coarse edge fit's truncation")
      .Add("distinct_m", &Loc::distinct_m, "m", 0, kInf,
           "hypotheses closer than this are one")
      .Add("distinct_deg", &Loc::distinct_deg, "deg", 0, 180,
           "...and turned less than this")
      .Add("max_hypotheses", &Loc::max_hypotheses, "", 1, kIntMax,
           "hypotheses followed at once")
      .Add("drop_margin", &Loc::drop_margin, "", 0, 1,
           "a hypothesis this far below the best is dropped")
      .Add("min_frames", &Loc::min_frames, "frames", 1, kIntMax,
           "a winner is followed this long")
      .Add("min_score", &Loc::min_score, "", 0, 1,
           "with a mean score of at least this")
      .Add("decide_margin", &Loc::decide_margin, "", 0, 1,
           "and every other this far below it")
      .Add("search_every_frames", &Loc::search_every_frames, "frames", 1, kIntMax,
           "while undecided, search again this often")
      .Add("sigma_position_m", &Loc::sigma_position_m, "m", 0, kInf,
           "the least position sigma of a winner")
      .Add("sigma_rotation_rad", &Loc::sigma_rotation_rad, "rad", 0, kInf,
           "the least rotation sigma of a winner")
      .Add("unobserved_sigma_position_m", &Loc::unobserved_sigma_position_m, "m", 0, kInf,
           "a winner's sigma along what the depth does not observe")
      .Add("unobserved_sigma_rotation_rad", &Loc::unobserved_sigma_rotation_rad, "rad", 0, kInf,
           "the same for the rotation");
  OptionGroup<ScenePlaneOptions>(
      "localization.planes",
      [](RunOptions& o) -> auto& { return o.pipeline.localization.planes; },
      t)
      .Add("grid_step_px", &Planes::grid_step_px, "px", 1, kIntMax,
           "depth pixels on this grid")
      .Add("ransac_iterations", &Planes::ransac_iterations, "", 1, kIntMax,
           "RANSAC per plane")
      .Add("max_floor_tilt_deg", &Planes::max_floor_tilt_deg, "deg", 0, 90,
           "the floor is at most this far from level")
      .Add("min_camera_height_m", &Planes::min_camera_height_m, "m", 0, kInf,
           "the camera is at least this high above it")
      .Add("inlier_sigmas", &Planes::inlier_sigmas, "sigma", 0, kInf,
           "a point is on a plane within this many depth sigmas")
      .Add("min_wall_points", &Planes::min_wall_points, "", 1, kIntMax,
           "fewer points: no wall")
      .Add("min_wall_extent_m", &Planes::min_wall_extent_m, "m", 0, kInf,
           "a wall is at least this wide")
      .Add("max_walls", &Planes::max_walls, "", 0, kIntMax,
           "walls found per frame");
  OptionGroup<CandidateOptions>(
      "localization.candidates",
      [](RunOptions& o) -> auto& { return o.pipeline.localization.candidates; },
      t)
      .Add("along_step_m", &Cand::along_step_m, "m", 0.001, kInf,
           "sampling along a wall where only one wall is seen")
      .Add("extent_tolerance_m", &Cand::extent_tolerance_m, "m", 0, kInf,
           "the seen stretch of a wall may overhang its face this much")
      .Add("parallel_tolerance_deg", &Cand::parallel_tolerance_deg, "deg", 0, 90,
           "a model wall this parallel to a seen one is a match")
      .Add("second_wall_min_angle_deg", &Cand::second_wall_min_angle_deg, "deg", 0, 90,
           "a second wall at least this far from the first")
      .Add("storey_tolerance_m", &Cand::storey_tolerance_m, "m", 0, kInf,
           "a wall is matched from floors whose eye height is this near its heights");
  OptionGroup<EdgeFitOptions>(
      "localization.edges",
      [](RunOptions& o) -> auto& { return o.pipeline.localization.edges; },
      t)
      .Add("canny_low", &Edges::canny_low, "", 0, kInf,
           "Canny's low threshold")
      .Add("canny_high", &Edges::canny_high, "", 0, kInf,
           "Canny's high threshold")
      .Add("sample_step_px", &Edges::sample_step_px, "px", 0.1, kInf,
           "samples along each projected model edge")
      .Add("near_m", &Edges::near_m, "m", 0, kInf,
           "model edges are clipped at this depth")
      .Add("match_px", &Edges::match_px, "px", 0, kInf,
           "a sample this near an image edge is matched")
      .Add("occlusion_margin_m", &Edges::occlusion_margin_m, "m", 0, kInf,
           "an edge behind the depth by more is hidden")
      .Add("min_line_px", &Edges::min_line_px, "px", 0, kInf,
           "image lines at least this long are explained")
      .Add("line_sample_step_px", &Edges::line_sample_step_px, "px", 0.1, kInf,
           "samples along each image line")
      .Add("explain_px", &Edges::explain_px, "px", 0, kInf,
           "a line sample this near a model edge is explained")
      .Add("explain_deg", &Edges::explain_deg, "deg", 0, 180,
           "...at most this far from its direction");
  DeclareLocalizerDepth(t);

}

void DeclareRelocalizationOptions(std::vector<OptionDeclaration>* t) {
  OptionGroup<RelocalizationOptions>(
      "relocalization", [](RunOptions& o) -> auto& { return o.pipeline.relocalization; }, t)
      .Add("enabled", &Reloc::enabled, "", 0, 1,
           "search after a loss (always on with init auto)")
      .Add("after_lost_s", &Reloc::after_lost_s, "s", 0, kInf,
           "search once the tracker has held no frame for this long...")
      .Add("max_position_sigma_m", &Reloc::max_position_sigma_m, "m", 0, kInf,
           "...or the fused position is this uncertain...")
      .Add("after_misfit_frames", &Reloc::after_misfit_frames, "frames", 0, kIntMax,
           "...or the depth fitted the model too little this many frames in a row (0: never)")
      .Add("region_sigmas", &Reloc::region_sigmas, "sigma", 0, kInf,
           "look this many sigmas around the estimate first")
      .Add("min_radius_m", &Reloc::min_radius_m, "m", 0, kInf,
           "at least this far")
      .Add("min_yaw_tolerance_deg", &Reloc::min_yaw_tolerance_deg, "deg", 0, 180,
           "and at least this much off its heading")
      .Add("kidnap_quantile", &Reloc::kidnap_quantile, "", 0, 1,
           "a found pose beyond this chi-squared quantile restarts the window");
}

}  // namespace mbfuse
// clang-format on
