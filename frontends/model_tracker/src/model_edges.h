// SPDX-License-Identifier: BSD-3-Clause
// Geometry of a wireframe seen from a pose, computed by us rather than by ViSP: which edges are in
// view (for "model not in view"), which points of the model its own faces hide, and what the
// moving edges that ViSP matched tell about the pose (for the covariance).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_tracker/model_tracker.h"

namespace mbfuse::internal {

/// Total length (px) of the edges of faces turned towards the camera at T_M_C, clipped at the
/// near plane and to the image; occlusion ignored.
double VisibleEdgeLength(const PolygonModel& model,
                         const PinholeCamera& camera,
                         double near_m,
                         const Pose3& T_M_C);

/// The point of the 3D edge a_C -> b_C (camera frame) that the ray through a pixel (z = 1:
/// PinholeCamera::Ray) passes nearest: where a site on the edge's image line sits on the edge.
/// Clamped to the edge's ends.
Eigen::Vector3d EdgePointNearestRay(const Eigen::Vector3d& a_C,
                                    const Eigen::Vector3d& b_C,
                                    const Eigen::Vector3d& ray);

/// Which points of a model its faces hide from a camera centre: the segment from the centre to
/// the point is cut with each face's plane and the cut tested against the polygon (even-odd rule,
/// so concave outlines such as a wall around its door openings work). Built once per model.
class FaceOcclusion {
 public:
  explicit FaceOcclusion(const PolygonModel& model);
  /// True if a face crosses the segment c_M -> p_M more than margin_m before p_M (faces through
  /// p_M itself, such as the ones its edge belongs to, never hide it).
  [[nodiscard]] bool Hidden(const Eigen::Vector3d& c_M,
                            const Eigen::Vector3d& p_M,
                            double margin_m) const;

 private:
  struct Face {
    Eigen::Vector3d normal;
    Eigen::Vector3d origin;
    Eigen::Vector3d u;  ///< In-plane basis.
    Eigen::Vector3d v;
    std::vector<Eigen::Vector2d> polygon;  ///< Corners in (u, v).
  };
  std::vector<Face> faces_;
};

/// What the matched moving-edge sites say about the pose (docs/model_tracker.md).
/// For each site: the nearest visible model edge at T_M_C (within site_match_px), its signed
/// distance d to that edge's image line, and the 3D point of the edge that projects to the foot of
/// the site. Sites on an edge hidden by another face are dropped, and so are sites beyond 3 robust
/// sigmas. H is the Gauss-Newton information of the kept sites' distances with unit variance, J =
/// d(distance)/d(delta) in the pose tangent (dp in M, dtheta in C), the errors of two sites on one
/// edge correlated by `site_correlation` below (in [0, 1); 0: independent sites, H = sum J^T J).
/// Long parallel lines say nothing about motion along themselves, and H shows it.
struct SiteInformation {
  Matrix6d H = Matrix6d::Zero();
  int kept = 0;
  int hidden = 0;     ///< On an edge another face hides at T_M_C.
  int unmatched = 0;  ///< Farther than site_match_px from every visible edge.
  int outliers = 0;   ///< Beyond 3 robust sigmas.
  double sigma_px =
      0.0;  ///< 1.4826 x the median |d| of the matched sites, at least min_site_sigma_px.
  double site_correlation = 0.0;  ///< The correlation used: measured, at least the given one.
};

/// The sites' information at T_M_C, with ModelTrackerOptions' near_clip_m, site_match_px (a site
/// farther from every visible edge is not used), min_site_sigma_px and site_correlation (the least
/// correlation; the measured one is used when larger).
SiteInformation EdgeInformation(const PolygonModel& model,
                                const FaceOcclusion& occlusion,
                                const PinholeCamera& camera,
                                const ModelTrackerOptions& options,
                                const std::vector<Eigen::Vector2d>& sites_px,
                                const Pose3& T_M_C);

/// The covariance of a tracked pose from its edge information (docs/model_tracker.md):
///   Sigma = information_inflation sigma_px^2 H^-1 + floors (sigma_*_floor_*),
/// nullopt with the reason when a direction stays weaker than max_sigma_position_m /
/// max_sigma_rotation_deg (a corridor seen as long parallel lines).
std::optional<Matrix6d> EdgeCovariance(const SiteInformation& information,
                                       const ModelTrackerOptions& options,
                                       std::string* why);

}  // namespace mbfuse::internal
