// SPDX-License-Identifier: BSD-3-Clause
// Every option of a run, declared once: key, unit, range and one line of doc (the default is the
// options struct's own). The config file's sections mirror the structs: `tracker.*` is
// ModelTrackerOptions, `localization.planes.*` is LocalizerOptions::planes, and so on. Two lines a
// declaration, by hand: a table reads better than clang-format's one argument a line.
#include <limits>

#include "option_group.h"

// clang-format off
namespace mbfuse {
namespace {

constexpr double kInf = kUnbounded;
constexpr double kIntMax = std::numeric_limits<int>::max();
// Short names, so that a declaration fits on two lines.
using Run = RunOptions;
using Pipe = PipelineOptions;
using Prior = MotionPriorOptions;
using Check = DepthCheckOptions;
using Align = DepthAlignmentOptions;
using FuserOpts = FuserOptions;
using Smoother = SmootherOptions;
using Solver = ceres::Solver::Options;

template <typename S>
OptionGroup<S> Group(const std::string& prefix,
                     std::function<S&(RunOptions&)> at,
                     std::vector<OptionDeclaration>* table) {
  return OptionGroup<S>(prefix, std::move(at), table);
}

void DeclareRun(std::vector<OptionDeclaration>* t) {
  Group<RunOptions>(
      "", [](RunOptions& o) -> RunOptions& { return o; }, t)
      .Choice<InitMode>(
          "init",
          &Run::init,
          {"points", "pose", "groundtruth", "auto"},
          [](const std::string& s) { return ParseInitMode(s); },
          [](const InitMode& m) {
            return std::string(m == InitMode::kAuto          ? "auto"
                               : m == InitMode::kGroundTruth ? "groundtruth"
                               : m == InitMode::kPose        ? "pose"
                                                             : "points");
          },
          "the first pose: clicked points beside the model, <model>.0.pos, the first "
          "ground-truth pose, or searched from the frames");
  Group<PipelineOptions>(
      "", [](RunOptions& o) -> PipelineOptions& { return o.pipeline; }, t)
      .Choice<FusionMode>(
          "mode",
          &Pipe::mode,
          {"model", "odometry", "reset", "reset_gated", "ekf", "smoothing", "batch"},
          [](const std::string& s) { return *ParseFusionMode(s); },
          [](const FusionMode& m) { return std::string(ToString(m)); },
          "the fusion mode (docs/estimator.md)")
      .Add("tracker_every_n_frames", &Pipe::tracker_every_n_frames, "frames", 1, kIntMax,
           "the model tracker on every n-th frame only");
  Group<MotionPriorOptions>(
      "motion_prior", [](RunOptions & o) -> auto& { return o.pipeline.motion_prior; }, t)
      .Add("sigma_m_per_s", &Prior::sigma_m_per_s, "m/s", 0, kInf,
           "where odometry fails: constant velocity, position sigma growing this much a second")
      .Add("sigma_rad_per_s", &Prior::sigma_rad_per_s, "rad/s", 0, kInf,
           "the same for the rotation")
      .Add("baseline_s", &Prior::baseline_s, "s", 0, kInf,
           "the velocity is the estimate's over this long before the gap");
  Group<PipelineOptions>(
      "threads", [](RunOptions & o) -> auto& { return o.pipeline; }, t)
      .Add("concurrent", &Pipe::concurrent, "", 0, 1,
           "the next frame's odometry on a second thread (the same results)");
  Group<RunOptions>(
      "threads", [](RunOptions& o) -> RunOptions& { return o; }, t)
      .Add("read_ahead_frames", &Run::read_ahead_frames, "frames", 0, 64,
           "frames read and decoded ahead on a reader thread (0: none; the same results)");
  Group<RunOptions>(
      "imu", [](RunOptions& o) -> RunOptions& { return o; }, t)
      .Add("use", &Run::use_imu, "", 0, 1,
           "fuse imu.txt and imu.yaml beside the sequence, if there (ekf, smoothing, batch)");
}

void DeclareDepthCheck(OptionGroup<DepthCheckOptions> g) {
  g.Add("enabled", &Check::enabled, "", 0, 1, "check poses against the depth")
      .Add("grid_step_px", &Check::grid_step_px, "px", 1, 1000,
           "rays on this grid")
      .Add("agree_sigmas", &Check::agree_sigmas, "sigma", 0, kInf,
           "a ray agrees within this many depth sigmas")
      .Add("min_compared", &Check::min_compared, "rays", 0, kIntMax,
           "fewer rays with both depths: no verdict")
      .Add("min_agreement", &Check::min_agreement, "", 0, 1,
           "below this fraction of agreeing rays: a wrong pose")
      .Add("unhinted_max_correction_m", &Check::unhinted_max_correction_m, "m", 0, kInf,
           "largest depth correction of a pose tracked without a hint")
      .Add("unhinted_max_correction_deg", &Check::unhinted_max_correction_deg, "deg", 0, 180,
           "the same for the rotation")
      .Add("along_face_normal", &Check::along_face_normal, "", 0, 1,
           "compare along the face normal instead of the ray");
}

void DeclareDepthAlignment(OptionGroup<DepthAlignmentOptions> g) {
  g.Add("enabled", &Align::enabled, "", 0, 1, "align the depth to the model")
      .Add("grid_step_px", &Align::grid_step_px, "px", 1, 1000,
           "depth grid step")
      .Add("iterations", &Align::iterations, "", 1, 1000,
           "Gauss-Newton steps from the prediction")
      .Add("max_residual_m", &Align::max_residual_m, "m", 0, kInf,
           "points farther than this from a model face are not used")
      .Add("max_search_m", &Align::max_search_m, "m", 0, kInf,
           "largest search radius around the prediction")
      .Add("huber_sigmas", &Align::huber_sigmas, "sigma", 0, kInf,
           "points beyond this many sigmas get Huber weights")
      .Add("max_sigma", &Align::max_sigma, "m", 0, kInf,
           "a direction known worse than this (m; rad at 1 m) is not observed")
      .Add("information_scale", &Align::information_scale, "", 0, kInf,
           "the pixels' errors are correlated: their information times this")
      .Add("sigma_position_floor_m", &Align::sigma_position_floor_m, "m", 0, kInf,
           "position sigma added to every fix")
      .Add("sigma_rotation_floor_rad", &Align::sigma_rotation_floor_rad, "rad", 0, kInf,
           "rotation sigma added to every fix")
      .Add("min_points", &Align::min_points, "", 0, kIntMax,
           "fewer: no fix")
      .Add("max_rms_sigmas", &Align::max_rms_sigmas, "sigma", 0, kInf,
           "a fit whose residuals' rms is more sensor sigmas than this: no fix (0: not checked)")
      .Add("min_model_share", &Align::min_model_share, "", 0, 1,
           "a fit with fewer of the depth points on the model's faces: no fix (0: not checked)")
      .Add("see_through_share", &Align::see_through_share, "", 0.05, 1,
           "a face with this share of its rays' depth beyond it is not there (1: not checked)");
}

void DeclareFusion(std::vector<OptionDeclaration>* t) {
  Group<PipelineOptions>(
      "depth_alignment", [](RunOptions & o) -> auto& { return o.pipeline; }, t)
      .Add("with_tracker", &Pipe::depth_alignment_with_tracker, "", 0, 1,
           "also on frames whose tracker pose was accepted");
  DeclareDepthAlignment(Group<DepthAlignmentOptions>(
      "depth_alignment", [](RunOptions & o) -> auto& { return o.pipeline.depth_alignment; }, t));
  Group<FuserOptions>(
      "fuser", [](RunOptions & o) -> auto& { return o.pipeline.fuser; }, t)
      .Add("gate_quantile", &FuserOpts::gate_quantile, "", 0, 1,
           "chi-squared gate of absolute poses (1: no gate)")
      .Add("fused_timeout_s", &FuserOpts::fused_timeout_s, "s", 0, kInf,
           "estimates this long after an accepted absolute pose are dead reckoning")
      .Add("max_deferred_absolute", &FuserOpts::max_deferred_absolute, "", 0, kIntMax,
           "absolute poses held until odometry reaches them")
      .Add("history_s", &FuserOpts::history_s, "s", 0, kInf,
           "odometry kept to replay a late absolute pose")
      .Add("absolute_correlation_time_s", &FuserOpts::absolute_correlation_time_s, "s", 0, kInf,
           "the tracker's errors of frames dt apart correlate at exp(-dt / this); 0: independent")
      .Add("partial_correlation_time_s", &FuserOpts::partial_correlation_time_s, "s", 0, kInf,
           "the depth fixes' errors dt apart correlate at exp(-dt / this); 0: independent")
      .Add("keep_trajectory", &FuserOpts::keep_trajectory, "", 0, 1,
           "keep every estimate for the trajectory (0: memory stays bounded)");
  Group<SmootherOptions>(
      "smoother", [](RunOptions & o) -> auto& { return o.pipeline.smoother; }, t)
      .Add("window_size", &Smoother::window_size, "states", 0, kIntMax,
           "states in the fixed-lag window (0: no bound)")
      .Add("window_duration_s", &Smoother::window_duration_s, "s", 0, kInf,
           "time span of the window (0: no bound)")
      .Add("huber_threshold", &Smoother::huber_threshold, "sigma", 0, kInf,
           "Huber loss on absolute poses (0: none)")
      .Add("marginalization_rank_tolerance", &Smoother::marginalization_rank_tolerance, "", 0, 1,
           "marginal information eigenvalues below this fraction of the largest are dropped")
      .Add("solve_on_odometry", &Smoother::solve_on_odometry, "", 0, 1,
           "also solve after each odometry")
      .Add("stamp_tolerance_ns", &Smoother::stamp_tolerance_ns, "ns", 0, 1e15,
           "an absolute stamp this close to a state is attached to it");
  Group<ceres::Solver::Options>(
      "smoother.solver", [](RunOptions & o) -> auto& { return o.pipeline.smoother.solver; }, t)
      .Add("max_num_iterations", &Solver::max_num_iterations, "", 1, kIntMax,
           "Levenberg-Marquardt iterations per solve");
}

}  // namespace

void DeclareOptions(std::vector<OptionDeclaration>* table) {
  DeclareRun(table);
  DeclareFusion(table);
  DeclareOdometryOptions(table);
  DeclareTrackerOptions(table);
  DeclareTrackerDepthCheck(table);
  DeclareLocalizationOptions(table);
  DeclareRelocalizationOptions(table);
}

void DeclareTrackerDepthCheck(std::vector<OptionDeclaration>* table) {
  DeclareDepthCheck(Group<DepthCheckOptions>(
      "tracker.depth_check",
      [](RunOptions & o) -> auto& { return o.pipeline.tracker.depth_check; },
      table));
}

void DeclareLocalizerDepth(std::vector<OptionDeclaration>* table) {
  DeclareDepthCheck(Group<DepthCheckOptions>(
      "localization.depth",
      [](RunOptions & o) -> auto& { return o.pipeline.localization.depth; },
      table));
  DeclareDepthAlignment(Group<DepthAlignmentOptions>(
      "localization.alignment",
      [](RunOptions & o) -> auto& { return o.pipeline.localization.alignment; },
      table));
}

}  // namespace mbfuse
// clang-format on
