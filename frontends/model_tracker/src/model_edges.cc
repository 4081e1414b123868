// SPDX-License-Identifier: BSD-3-Clause
#include "model_edges.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "mbfuse/model/model_projection.h"

namespace mbfuse::internal {
namespace {

// Even-odd point-in-polygon test.
bool Inside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

// Row of d(point-to-line distance)/d(delta) for the 3D point P_C whose projection is the foot of
// the site on the line with unit image normal n. The line's own rotation does not enter at the
// foot (the site-minus-foot vector is parallel to n, and dn is perpendicular to n).
Eigen::Matrix<double, 1, 6> DistanceJacobian(const PinholeCamera& camera,
                                             const Eigen::Vector3d& P,
                                             const Eigen::Vector2d& n,
                                             const Eigen::Matrix3d& R_C_M) {
  Eigen::Matrix<double, 2, 3> J_uv_P;
  J_uv_P << camera.fx / P.z(), 0, -camera.fx * P.x() / (P.z() * P.z()), 0, camera.fy / P.z(),
      -camera.fy * P.y() / (P.z() * P.z());
  Eigen::Matrix<double, 3, 6> J_P_x;  // P_C = R^T (P_M - p): d/dp = -R^T, d/dtheta = [P_C]x.
  J_P_x.leftCols<3>() = -R_C_M;
  J_P_x.rightCols<3>() = Hat<double>(P);
  return n.transpose() * J_uv_P * J_P_x;
}

// A matched site: its signed distance to its edge's image line, the row of d(distance)/d(delta),
// and which visible edge it is on.
struct SiteMatch {
  double distance_px;
  Eigen::Matrix<double, 1, 6> J;
  std::size_t edge;
};

// Sums over the kept sites of one edge: of J_i^T J_i and J_i for the equicorrelated information,
// of d_i and d_i^2 for the correlation.
struct EdgeSums {
  Matrix6d outer = Matrix6d::Zero();
  Eigen::Matrix<double, 1, 6> rows = Eigen::Matrix<double, 1, 6>::Zero();
  double d = 0.0;
  double d_sq = 0.0;
  int n = 0;
};

// Each site's nearest visible edge (measured to the segment: a site beyond an end is not on it)
// within max_distance_px, and the 3D point of that edge projecting to the site's foot; sites
// without one, or whose point another face hides, are counted in `information` and dropped.
std::vector<SiteMatch> MatchSites(const std::vector<VisibleEdge>& edges,
                                  const FaceOcclusion& occlusion,
                                  const PinholeCamera& camera,
                                  double max_distance_px,
                                  const std::vector<Eigen::Vector2d>& sites_px,
                                  const Pose3& T_M_C,
                                  SiteInformation* information) {
  constexpr double kOcclusionMarginM = 0.02;
  const Eigen::Matrix3d R_C_M = T_M_C.rotation().toRotationMatrix().transpose();
  std::vector<SiteMatch> matches;
  for (const Eigen::Vector2d& site : sites_px) {
    const VisibleEdge* nearest = nullptr;
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (const VisibleEdge& edge : edges) {
      const Eigen::Vector2d d = edge.b_px - edge.a_px;
      const double length_sq = d.squaredNorm();
      if (length_sq < 1.0) {
        continue;
      }
      const double s = std::clamp((site - edge.a_px).dot(d) / length_sq, 0.0, 1.0);
      const double distance = (site - (edge.a_px + s * d)).norm();
      if (distance < nearest_distance) {
        nearest_distance = distance;
        nearest = &edge;
      }
    }
    if (nearest == nullptr || nearest_distance > max_distance_px) {
      ++information->unmatched;
      continue;
    }
    const Eigen::Vector2d d = nearest->b_px - nearest->a_px;
    const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()).normalized();
    const double signed_distance = n.dot(site - nearest->a_px);
    const Eigen::Vector2d foot = site - signed_distance * n;
    // Lift the foot to the 3D edge.
    const Eigen::Vector3d P =
        EdgePointNearestRay(nearest->a_C, nearest->b_C, camera.Ray(foot.x(), foot.y()));
    if (P.z() <= 1e-3) {
      ++information->unmatched;
      continue;
    }
    if (occlusion.Hidden(T_M_C.translation(), T_M_C * P, kOcclusionMarginM)) {
      ++information->hidden;
      continue;
    }
    matches.push_back({signed_distance,
                       DistanceJacobian(camera, P, n, R_C_M),
                       static_cast<std::size_t>(nearest - edges.data())});
  }
  return matches;
}

// The intraclass correlation of the distances grouped by edge (one-way random effects): edges
// that sit off their sites as a whole (a model that does not quite match the scene, a partly wrong
// lock) share an offset among their sites. rho = s_b^2 / (s_b^2 + s_w^2), with s_w^2 the pooled
// within-edge variance and s_b^2 the variance of the edge means less what s_w^2 explains. Edges
// with fewer than 3 sites are left out; 0 with fewer than 3 such edges.
double IntraclassCorrelation(const std::vector<EdgeSums>& sums) {
  double within = 0.0;
  int within_dof = 0;
  std::vector<const EdgeSums*> used;
  for (const EdgeSums& edge : sums) {
    if (edge.n >= 3) {
      within += edge.d_sq - edge.d * edge.d / edge.n;
      within_dof += edge.n - 1;
      used.push_back(&edge);
    }
  }
  if (used.size() < 3 || within_dof == 0) {
    return 0.0;
  }
  const double s_w_sq = within / within_dof;
  const auto k = static_cast<double>(used.size());
  double grand = 0.0;
  for (const EdgeSums* edge : used) {
    grand += edge->d / edge->n / k;
  }
  double between = 0.0;
  double explained = 0.0;
  for (const EdgeSums* edge : used) {
    const double mean = edge->d / edge->n;
    between += (mean - grand) * (mean - grand) / (k - 1.0);
    explained += s_w_sq / edge->n / k;
  }
  const double s_b_sq = std::max(0.0, between - explained);
  return s_b_sq / (s_b_sq + s_w_sq + 1e-12);
}

double LargestStandardDeviation(const Eigen::Matrix3d& covariance) {
  return std::sqrt(
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues().maxCoeff());
}

}  // namespace

Eigen::Vector3d EdgePointNearestRay(const Eigen::Vector3d& a_C,
                                    const Eigen::Vector3d& b_C,
                                    const Eigen::Vector3d& ray) {
  // a + s (b - a) = t ray in the least-squares sense.
  const Eigen::Vector3d line = b_C - a_C;
  const Eigen::Matrix<double, 3, 2> A = (Eigen::Matrix<double, 3, 2>() << line, -ray).finished();
  const Eigen::Vector2d st = A.colPivHouseholderQr().solve(-a_C);
  return a_C + std::clamp(st.x(), 0.0, 1.0) * line;
}

double VisibleEdgeLength(const PolygonModel& model,
                         const PinholeCamera& camera,
                         double near,
                         const Pose3& T_M_C) {
  double length = 0.0;
  for (const VisibleEdge& e : VisibleEdges(model, camera, near, T_M_C))
    length += (e.b_px - e.a_px).norm();
  return length;
}

FaceOcclusion::FaceOcclusion(const PolygonModel& model) {
  faces_.reserve(model.faces.size());
  for (std::size_t f = 0; f < model.faces.size(); ++f) {
    Face face;
    face.normal = model.Normal(f);
    face.origin = model.points[model.faces[f].vertices[0]];
    face.u = face.normal.unitOrthogonal();
    face.v = face.normal.cross(face.u);
    for (const int index : model.faces[f].vertices) {
      const Eigen::Vector3d d = model.points[index] - face.origin;
      face.polygon.emplace_back(d.dot(face.u), d.dot(face.v));
    }
    faces_.push_back(std::move(face));
  }
}

bool FaceOcclusion::Hidden(const Eigen::Vector3d& c_M,
                           const Eigen::Vector3d& p_M,
                           double margin_m) const {
  const Eigen::Vector3d ray = p_M - c_M;
  const double length = ray.norm();
  if (length <= margin_m) {
    return false;
  }
  for (const Face& face : faces_) {
    const double denominator = face.normal.dot(ray);
    if (std::abs(denominator) < 1e-12) {
      continue;  // The segment runs along the face's plane.
    }
    const double s = face.normal.dot(face.origin - c_M) / denominator;
    if (s <= 0.0 || s * length >= length - margin_m) {
      continue;
    }
    const Eigen::Vector3d d = c_M + s * ray - face.origin;
    if (Inside(face.polygon, Eigen::Vector2d(d.dot(face.u), d.dot(face.v)))) {
      return true;
    }
  }
  return false;
}

SiteInformation EdgeInformation(const PolygonModel& model,
                                const FaceOcclusion& occlusion,
                                const PinholeCamera& camera,
                                const ModelTrackerOptions& options,
                                const std::vector<Eigen::Vector2d>& sites_px,
                                const Pose3& T_M_C) {
  SiteInformation information;
  const std::vector<VisibleEdge> edges = VisibleEdges(model, camera, options.near_clip_m, T_M_C);
  const std::vector<SiteMatch> matches =
      MatchSites(edges, occlusion, camera, options.site_match_px, sites_px, T_M_C, &information);
  information.sigma_px = options.min_site_sigma_px;
  if (matches.empty()) {
    return information;
  }
  std::vector<double> magnitudes;
  magnitudes.reserve(matches.size());
  for (const SiteMatch& match : matches) {
    magnitudes.push_back(std::abs(match.distance_px));
  }
  std::nth_element(
      magnitudes.begin(), magnitudes.begin() + magnitudes.size() / 2, magnitudes.end());
  information.sigma_px =
      std::max(options.min_site_sigma_px, 1.4826 * magnitudes[magnitudes.size() / 2]);
  std::vector<EdgeSums> sums(edges.size());
  for (const SiteMatch& match : matches) {
    if (std::abs(match.distance_px) > 3.0 * information.sigma_px) {
      ++information.outliers;
      continue;
    }
    EdgeSums& edge = sums[match.edge];
    edge.outer += match.J.transpose() * match.J;
    edge.rows += match.J;
    edge.d += match.distance_px;
    edge.d_sq += match.distance_px * match.distance_px;
    ++edge.n;
    ++information.kept;
  }
  constexpr double kMaxCorrelation = 0.95;
  const double rho =
      std::min(kMaxCorrelation, std::max(options.site_correlation, IntraclassCorrelation(sums)));
  information.site_correlation = rho;
  // Errors of the n sites on one edge with unit variance and correlation rho between any two:
  // Sigma = (1 - rho) I + rho 1 1^T, Sigma^-1 = [I - rho / (1 + (n - 1) rho) 1 1^T] / (1 - rho),
  // so the edge contributes [sum J_i^T J_i - rho / (1 + (n - 1) rho) (sum J_i)^T (sum J_i)] /
  // (1 - rho): what the sites agree on (the line shifting as a whole) saturates, what they
  // differ on (its turn and length) does not.
  for (const EdgeSums& edge : sums) {
    if (edge.n == 0) {
      continue;
    }
    const double shrink = rho / (1.0 + (edge.n - 1) * rho);
    information.H += (edge.outer - shrink * edge.rows.transpose() * edge.rows) / (1.0 - rho);
  }
  return information;
}

std::optional<Matrix6d> EdgeCovariance(const SiteInformation& information,
                                       const ModelTrackerOptions& options,
                                       std::string* why) {
  const Matrix6d H = 0.5 * (information.H + information.H.transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(H);
  constexpr double kFloor = 1e-12;
  Vector6d inverse;
  for (int i = 0; i < 6; ++i) {
    inverse[i] = 1.0 / std::max(eigen.eigenvalues()[i], kFloor);
  }
  Matrix6d sigma = eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose();
  sigma *= options.information_inflation * information.sigma_px * information.sigma_px;
  sigma.topLeftCorner<3, 3>() +=
      options.sigma_position_floor_m * options.sigma_position_floor_m * Eigen::Matrix3d::Identity();
  sigma.bottomRightCorner<3, 3>() += options.sigma_rotation_floor_rad *
                                     options.sigma_rotation_floor_rad * Eigen::Matrix3d::Identity();
  sigma = 0.5 * (sigma + sigma.transpose()).eval();
  const double worst_position = LargestStandardDeviation(sigma.topLeftCorner<3, 3>());
  const double worst_rotation = LargestStandardDeviation(sigma.bottomRightCorner<3, 3>());
  if (worst_position > options.max_sigma_position_m ||
      worst_rotation > options.max_sigma_rotation_deg * M_PI / 180.0) {
    if (why != nullptr) {
      *why = "the matched edges leave the pose weakly constrained (sigma " +
             std::to_string(worst_position) + " m, " +
             std::to_string(worst_rotation * 180.0 / M_PI) + " deg, " +
             std::to_string(information.kept) + " sites)";
    }
    return std::nullopt;
  }
  return sigma;
}

}  // namespace mbfuse::internal
