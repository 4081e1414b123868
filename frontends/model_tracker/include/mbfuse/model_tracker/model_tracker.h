// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/depth_model/depth_check.h"
#include "mbfuse/estimator/types.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/io/frame_source.h"
#include "mbfuse/model/polygon_model.h"

namespace mbfuse {

/// Settings of the model-based tracker. ViSP's own defaults are given where ours differ (ViSP 3.5,
/// vpMbTracker/vpMe constructors); docs/model_tracker.md says what the tracker relies on in ViSP.
struct ModelTrackerOptions {
  // Features. Moving edges always; dense depth (point-to-plane on the registered depth) when asked
  // or when the model is an object's.
  bool use_depth = false;
  /// Dense depth also for a model this small or smaller (its bounding box's diagonal): an object in
  /// front of the camera, where it measured 3-10x more accurate (benchmarks/README.md). Not for a
  /// building: on its large faces clipped by the image ViSP's dense depth loses the track. 0: only
  /// with use_depth. Frames without depth are then tracked on their edges alone.
  double dense_depth_model_size_m = 2.0;
  bool use_klt = false;  ///< KLT points on the model faces (ViSP: off unless asked).

  // Moving edges (vpMe). ViSP defaults: mask 5, 180 masks, range 4, threshold 10000, mu 0.5/0.5,
  // sample step 10.
  int me_mask_size = 5;
  int me_mask_number = 180;
  int me_range_px = 8;         ///< Search range along the edge normal: how far off a hint may be.
  double me_threshold = 5000;  ///< ViSP 3.5's raw contrast threshold (not 3.6's normalised one).
  double me_mu1 = 0.5;
  double me_mu2 = 0.5;
  double me_sample_step_px = 4;
  double good_moving_edges_ratio = 0.4;  ///< ViSP's testTracking ratio (default 0.4).

  // Visibility. ViSP defaults: NO clipping, near 0.001 m, far 100 m, angles 89/89 deg, no scanline
  // test. Ours clip at a near plane and to the field of view, so that model parts behind the
  // camera are never projected (the paper's fault). The scanline occlusion test is off by default
  // (ViSP's too): it costs 2-7 ms a frame here; turn it on where walls hide each other.
  bool clipping = true;  ///< false: ViSP's default NO_CLIPPING (only to show the fault in tests).
  double near_clip_m = 0.1;
  double far_clip_m = 25.0;
  bool fov_clipping = true;
  bool scanline_visibility = false;
  /// Before ViSP searches, remove the moving-edge sites of edges that the model's own faces hide
  /// at the start pose (ray casts against the model; a .cao we read, not a .wrl). In a building
  /// most projected edges are behind walls (docs/model_tracker.md).
  bool drop_hidden_sites = true;
  double hidden_site_margin_m = 0.02;  ///< A face nearer than the site by more than this hides it.
  double angle_appear_deg = 70.0;
  double angle_disappear_deg = 80.0;
  int depth_sampling_step_px = 4;  ///< Dense depth: every n-th pixel (ViSP default 2).

  // Validity: a frame is "no measurement" unless all of these hold.
  double min_visible_model_px =
      150.0;  ///< Total projected length of model edges at the start pose.
  int min_edge_features = 40;
  double max_projection_error_deg = 35.0;  ///< Absolute ceiling (45 = random alignment).
  /// Above the sequence's own baseline (25th percentile of the last accepted frames) by more.
  double projection_error_margin_deg = 5.0;
  int baseline_frames = 60;
  /// From the hint within one frame: a tracker started from a good prediction that ends farther
  /// away has locked onto the wrong edges (measured on hallway: all false-valid frames).
  double max_jump_m = 0.08;
  double max_jump_deg = 3.0;
  /// Without a hint the start is the previous pose, and the camera's own motion counts too.
  double max_unhinted_jump_m = 0.3;
  double max_unhinted_jump_deg = 15.0;
  /// Without a hint, a start pose older than this (the last valid frame) is stale: the camera may
  /// have walked half the way to a look-alike place (doors repeat every 4.5 m; at 1.5 m/s that is
  /// 1.5 s), and a fit from there could be a confident lock onto the wrong door (measured: 9 m off
  /// on hallway). Such frames are kStaleStart until a hint or a new initialisation. 0: no limit.
  double max_unhinted_loss_s = 1.5;

  // Covariance (docs/conventions.md's tangent: dp in M, dtheta in C), from the moving-edge sites
  // ViSP matched (docs/model_tracker.md): each site's distance to its model edge's image line at
  // the tracked pose, sites on edges hidden by other faces dropped, the Gauss-Newton information
  // of those distances scaled by their own robust spread (sigma_px^2), times
  // `information_inflation` (sites along one line are not independent; calibrated so that the
  // NEES against ground truth is consistent, see benchmarks/README.md), plus floors. A view whose
  // sites leave some direction weaker than the max_sigma limits (a corridor seen only as long
  // parallel lines says nothing about motion along it) is "no measurement" (kDegenerate) rather
  // than a confident wrong pose.
  double information_inflation = 1.0;
  /// A site farther than this from every visible model edge is not used [px].
  double site_match_px = 4.0;
  /// Lower bound on the sites' robust spread [px] (ViSP's sites sit on a pixel grid).
  double min_site_sigma_px = 0.5;
  /// Correlation of the errors of two sites on one model edge, in [0, 1): a model edge that is off
  /// in the image moves all of its sites together. The one measured in each frame is used when it
  /// is larger.
  double site_correlation = 0.0;
  /// Added to every covariance: how well the model matches the building [m, rad]. The defaults
  /// fit the generator's exact model; ViSP's Castle-simu, whose model ViSP tracks 0.3 deg off even
  /// from the true pose, needs about 0.002 m / 0.005 rad (benchmarks/README.md).
  double sigma_position_floor_m = 0.0005;
  double sigma_rotation_floor_rad = 0.00025;
  double max_sigma_position_m = 0.10;
  double max_sigma_rotation_deg = 3.0;

  /// The last gate (.cao models, frames with depth): the model seen from the tracked pose must
  /// have the depth the sensor measured. Edges alone cannot tell a confident lock onto the wrong
  /// door or a box that is not there from a right one; the walls' depth can.
  DepthCheckOptions depth_check;

  /// False, with the offending field and its range in `why`, if any field is out of range.
  [[nodiscard]] bool IsValid(std::string* why) const;
};

/// Why a frame gave no measurement.
enum class TrackStatus {
  kValid,
  kNotInitialized,
  kModelNotInView,
  kLost,  ///< ViSP threw (too few features, rank deficiency, ...).
  kNonFinitePose,
  kTooFewFeatures,
  kProjectionError,  ///< Edges do not fit the image well enough.
  kJump,
  kDegenerate,     ///< The visible model does not pin the pose down (see max_sigma_*).
  kDepthMismatch,  ///< The measured depth disagrees with the model's at the tracked pose.
  kStaleStart,     ///< No hint, and the last valid pose is too old to start from (see above).
  kBadInput,       ///< Frame of the wrong size or type.
};
const char* ToString(TrackStatus status);

struct TrackResult {
  TrackStatus status = TrackStatus::kNotInitialized;
  std::string reason;                ///< Human-readable detail for anything but kValid.
  std::optional<AbsolutePose> pose;  ///< Set when valid: T_M_C with its covariance.
  Pose3 tracked_T_M_C;               ///< What ViSP ended at (also when rejected), for diagnostics.
  double projection_error_deg = 90.0;
  double baseline_deg = 0.0;  ///< The running baseline the error was judged against.
  int edge_features = 0;
  int depth_features = 0;
  bool reinitialized = false;  ///< Started from initFromPose (after a failure) this frame.
  int information_sites = 0;   ///< Matched sites the covariance was built from.
  int hidden_sites = 0;        ///< Matched sites dropped as on an edge hidden by another face.
  int culled_sites = 0;        ///< Sites removed before the search (drop_hidden_sites).
  double site_sigma_px = 0.0;  ///< Their robust spread about the model's edges.
  /// The depth check at the tracked pose (rays compared 0: not run, or no depth).
  DepthAgreement depth;
  /// How far the depth, aligned to the model from the tracked pose, moved it (checked without a
  /// hint only).
  double depth_correction_m = 0.0;
  double depth_correction_deg = 0.0;
  double time_ms = 0.0;

  bool valid() const { return status == TrackStatus::kValid; }
};

/// ViSP's vpMbGenericTracker behind our types: a wireframe in frame M (.cao, .wrl, or a building
/// model the importer reads: .ifc, .gltf, .glb, .obj, .ply; docs/building_models.md), frames in,
/// absolute poses T_M_C with calibrated covariances out, or "no measurement" and why. Never throws
/// from Track(); ViSP exceptions and its silent NaN poses become statuses.
class ModelTracker {
 public:
  /// Throws std::invalid_argument if the options are not valid, std::runtime_error naming the file
  /// if the model cannot be loaded.
  ModelTracker(const std::string& model_path,
               const PinholeCamera& camera,
               const ModelTrackerOptions& options = {});
  ~ModelTracker();
  ModelTracker(const ModelTracker&) = delete;
  ModelTracker& operator=(const ModelTracker&) = delete;

  /// Initialises from a known pose (e.g. ground truth, or the estimator's).
  void InitFromPose(const RgbdFrame& frame, const Pose3& T_M_C);
  /// Initialises from >= 4 2D-3D correspondences (pixels u,v of model points, coplanar or not), as
  /// a user clicking the first door does; returns the pose found. Throws what PoseFromPoints
  /// (pose_from_points.h) throws, with the reason.
  Pose3 InitFromPoints(const RgbdFrame& frame,
                       const std::vector<Eigen::Vector3d>& points_M,
                       const std::vector<Eigen::Vector2d>& pixels);

  /// Tracks one frame, starting from `hint_T_M_C` (the estimator's prediction, the paper's
  /// object_position_hint) when given, else from the last tracked pose. After a failed frame the
  /// tracker re-initialises from the hint (or the last good pose), so a model that comes back
  /// into view is re-acquired without a manual re-initialisation.
  TrackResult Track(const RgbdFrame& frame, const std::optional<Pose3>& hint_T_M_C = std::nullopt);

  bool initialized() const;
  /// Whether ViSP's dense depth is in the pose (use_depth, or an object's model).
  bool uses_depth() const;
  /// The model's edges as ViSP projects them from T_M_C (after visibility and clipping), pixels.
  /// With the scanline test on, only right at the last tracked pose.
  std::vector<std::array<Eigen::Vector2d, 2>> ProjectedModel(const Pose3& T_M_C) const;
  /// Pixels of the moving-edge sites ViSP sampled in the last Track() (for tests and overlays).
  std::vector<Eigen::Vector2d> MovingEdgeSites() const;
  /// The model's faces for ray casts (the depth check's), or nullptr for a .wrl model.
  const ModelSurface* surface() const;
  /// The model as read from its file (the one the localizer uses), or nullptr for a .wrl.
  const PolygonModel* model() const;
  /// The faces ViSP tracks: the model's, or in a building of more than 200 faces the part within
  /// far_clip_m + 5 m of the camera (docs/model_tracker.md, "A big building").
  int tracked_faces() const;
  /// How many times that part was taken (0 for a model small enough to track whole).
  int parts_taken() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mbfuse
