// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mbfuse/depth_model/depth_alignment.h"
#include "mbfuse/depth_model/depth_check.h"
#include "mbfuse/io/frame_source.h"
#include "mbfuse/localization/edge_fit.h"
#include "mbfuse/localization/pose_candidates.h"
#include "mbfuse/localization/scene_planes.h"
#include "mbfuse/model/model_parts.h"

namespace mbfuse {

/// The depth check and alignment defaults on a coarser grid (24 and 20 px), the check along the
/// faces' normals.
DepthCheckOptions CoarseDepthCheck();
DepthAlignmentOptions CoarseDepthAlignment();

struct LocalizerOptions {
  ScenePlaneOptions planes;
  CandidateOptions candidates;
  EdgeFitOptions edges;
  /// In a model of more than ModelParts::kMinFaces faces, the edge fit projects only the faces
  /// within this of the camera, on its storey: its cost then stays that of one storey's corner.
  double edges_within_m = 25.0;
  /// The first, cheap cut: rays on a grid this coarse (192 at 640 x 480) against each candidate...
  int coarse_grid_px = 40;
  /// ...keeping those within this of the best agreement (seeing through a wall counts against).
  double coarse_margin = 0.15;
  /// Then the candidates with the best edge fit (blurred: truncated far) go on to be refined.
  int refine_candidates = 32;
  /// Refined this many a frame (the rest wait, followed with the camera), to bound a frame's cost.
  int refine_per_frame = 6;
  /// A search's cuts are spread over frames in a big building, to bound a frame's cost: at most
  /// this many coarse depth checks a frame...
  int coarse_checks_per_frame = 2000;
  /// ...and this many model faces projected by the edge ranking (each candidate costs the faces
  /// of its part of the model). One of the project's corridors searches within one frame.
  int edge_faces_per_frame = 30000;
  double coarse_truncate_px = 30.0;
  /// Hypotheses are poses this far apart (else one is a duplicate of the other).
  double distinct_m = 0.4;
  double distinct_deg = 10.0;
  int max_hypotheses = 8;
  /// A hypothesis is dropped when its mean score falls this far below the best one's.
  double drop_margin = 0.2;
  /// A frame's score is the mean of the depth agreement, the edge fit's matched fraction and the
  /// fraction of the image's straight edges the model explains; a
  /// hypothesis wins when followed for min_frames, with a mean score of min_score or more, and
  /// every other one's mean is decide_margin below it. Until then the state is "ambiguous".
  int min_frames = 10;
  double min_score = 0.6;
  double decide_margin = 0.05;
  /// While undecided, search again every this many frames (the view changes; the true pose may
  /// not have been among the first candidates).
  int search_every_frames = 15;
  /// Coarser than the tracker's and the pipeline's: the localizer checks many poses a frame.
  DepthCheckOptions depth = CoarseDepthCheck();
  DepthAlignmentOptions alignment = CoarseDepthAlignment();
  /// The search's resolution, the least a winner's covariance is (metres, radians)...
  double sigma_position_m = 0.03;
  double sigma_rotation_rad = 0.015;
  /// ...and its sigma along directions the depth does not observe (the edges may, but that is not
  /// counted: the tracker, started from the winner, measures them).
  double unobserved_sigma_position_m = 1.0;
  double unobserved_sigma_rotation_rad = 0.2;
};

/// Whether a found pose contradicts an estimate beyond what both covariances allow: the squared
/// Mahalanobis distance of found [-] estimate (the manifold's minus, docs/conventions.md) over the
/// sum of the covariances, against the chi-squared quantile with 6 degrees of freedom. A kidnap
/// when true.
bool Contradicts(const Pose3& estimate,
                 const Matrix6d& estimate_covariance,
                 const Pose3& found,
                 const Matrix6d& found_covariance,
                 double quantile);

/// One pose the localizer follows.
struct Hypothesis {
  Pose3 T_M_C;
  Eigen::Vector3d along_M = Eigen::Vector3d::UnitX();
  int frames = 0;  ///< Scored so far.
  double score_sum = 0.0;
  /// The last frame's depth agreement, model edges on image edges, image lines explained.
  double depth = 0.0, edges = 0.0, explained = 0.0;

  double mean() const { return frames > 0 ? score_sum / frames : 0.0; }
};

enum class LocalizationState {
  kSearching,  ///< Nothing that fits yet.
  kAmbiguous,  ///< Several poses fit, or one not long enough: still looking.
  kFound,      ///< One pose won by a clear margin.
};
const char* ToString(LocalizationState state);

struct LocalizationStep {
  LocalizationState state = LocalizationState::kSearching;
  int hypotheses = 0;
  std::optional<Pose3> winner;  ///< When found.
  /// The winner's covariance (Pose3Manifold tangent): what the depth observes at the winner, no
  /// better than the search's resolution, and `unobserved_sigma_*` along what it does not (a blank
  /// corridor's axis).
  Matrix6d winner_covariance = Matrix6d::Identity();
  double best_score = 0.0, second_score = 0.0;
  /// The mean score of the reference pose (the estimate a relocalisation started from) over the
  /// frames since Start(); NaN without one.
  double reference_score = NAN;
  bool searched = false;  ///< A search for new candidates ran this frame.
  int candidates = 0;     ///< The candidates it generated.
  bool widened = false;
  std::string why;  ///< What is missing while searching (no floor, no wall, nothing fits).
  double time_ms = 0.0;
};

/// Finds the camera in the building from what it sees, with no click and no prior (or within a
/// region, for relocalisation): candidates from the depth's planes, scored by the depth check and
/// the edge fit, the survivors followed with the camera's motion until one wins by a clear margin.
/// docs/localization.md describes it.
class Localizer {
 public:
  /// The model must stay alive. Throws std::invalid_argument for a model without floor or walls.
  Localizer(const PolygonModel& model,
            const ModelSurface& surface,
            const PinholeCamera& camera,
            const LocalizerOptions& options);
  ~Localizer();

  /// Starts a new search, global or within `region` (which moves with the camera, and doubles each
  /// time nothing fits in it or a pose outside fits clearly better). Poses outside the region are
  /// followed too: the region only breaks ties.
  void Start(const std::optional<SearchRegion>& region = std::nullopt);
  /// One frame: follows the hypotheses by `motion` (T_previous_current, from odometry; none means
  /// the camera stood still), re-scores them, searches where due, and decides. `reference` (the
  /// fused estimate at this frame) is refined and scored the same way, so that a caller can tell
  /// whether a winner explains the frames better than what it already had. Never throws for a bad
  /// frame: it is a frame without a decision.
  LocalizationStep Step(const RgbdFrame& frame,
                        const std::optional<Pose3>& motion,
                        const std::optional<Pose3>& reference = std::nullopt);

  const std::vector<Hypothesis>& hypotheses() const { return hypotheses_; }
  const ModelLayout& layout() const { return layout_; }
  const std::optional<SearchRegion>& region() const { return region_; }
  /// The resolution part of a winner's covariance (sigma_position_m, sigma_rotation_rad). Also how
  /// well the search itself placed the winner, in every direction: it beat every other
  /// hypothesis, those along a corridor's axis too, by the edges' and the depth's scores. What a
  /// kidnap test compares the estimate with; winner_covariance is what the fuser gets.
  Matrix6d ResolutionCovariance() const;
  /// The unobserved_sigma_* priors: the winner's covariance where nothing observes it.
  Matrix6d WeakCovariance() const;
  /// A winner's covariance without its frame's depth (the weak priors and the resolution): what
  /// the winner adds where the same depth was already fused as a depth fix, so it counts once.
  Matrix6d WinnerCovarianceWithoutDepth() const {
    return WeakCovariance() + ResolutionCovariance();
  }

 private:
  /// A search over frames: its frame's depth and edges, its candidates, how far its cuts got.
  struct SearchWork;
  /// Candidates from this frame's planes (search_ holds them); returns how many the planes
  /// allowed.
  int BeginSearch(const RgbdFrame& frame, const EdgeDistanceImage& edges, LocalizationStep* step);
  /// The search's cuts, as far as this frame's budget goes: the coarse depth check, the blurred
  /// edge ranking, then the best candidates (moved with the camera since) wait to be refined.
  void ContinueSearch(LocalizationStep* step);
  void RefinePending(const RgbdFrame& frame, const EdgeDistanceImage& edges);
  /// Aligns to the depth, slides along the least observed direction to the best edge fit, scores.
  void Refine(const RgbdFrame& frame, const EdgeDistanceImage& edges, Hypothesis* h) const;
  /// `part`: the faces around T (ModelParts).
  double SlideToEdges(const EdgeDistanceImage& edges,
                      const PolygonModel& part,
                      Pose3* T,
                      const Eigen::Vector3d& along,
                      double half_range_m,
                      double step_m,
                      double truncate_px) const;
  bool Duplicate(const Pose3& a, const Pose3& b) const;
  void Decide(LocalizationStep* step);
  /// The winner's covariance: what the depth observes at it, the resolution, the weak rest.
  Matrix6d WinnerCovariance(const RgbdFrame& frame, const Pose3& T_M_C) const;

  const ModelSurface& surface_;
  PinholeCamera camera_;
  LocalizerOptions options_;
  ModelLayout layout_;
  ModelParts parts_;  ///< What the edge fit projects, around each pose.
  std::optional<SearchRegion> region_;
  std::vector<Hypothesis> hypotheses_;
  std::deque<Hypothesis> pending_;      ///< Candidates of the last search not yet refined.
  std::unique_ptr<SearchWork> search_;  ///< The search under way, if any.
  int frames_since_search_ = 0;
  Hypothesis reference_;  ///< Scores of the reference poses since Start().
};

}  // namespace mbfuse
