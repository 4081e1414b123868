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

double LargestStandardDeviation(const Eigen::Matrix3d& covariance) {
  return std::sqrt(
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues().maxCoeff());
}

}  // namespace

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
                                double near,
                                double max_distance_px,
                                double min_sigma_px,
                                double site_correlation,
                                const std::vector<Eigen::Vector2d>& sites_px,
                                const Pose3& T_M_C) {
  constexpr double kOcclusionMarginM = 0.02;
  constexpr double kMaxCorrelation = 0.95;
  SiteInformation information;
  const std::vector<VisibleEdge> edges = VisibleEdges(model, camera, near, T_M_C);
  struct Match {
    double distance_px;
    Eigen::Matrix<double, 1, 6> J;
    std::size_t edge;
  };
  std::vector<Match> matches;
  const Eigen::Matrix3d R_C_M = T_M_C.rotation().toRotationMatrix().transpose();
  for (const Eigen::Vector2d& site : sites_px) {
    // The nearest visible edge, measured to the segment (a site beyond an end is not on it).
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
      ++information.unmatched;
      continue;
    }
    const Eigen::Vector2d d = nearest->b_px - nearest->a_px;
    const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()).normalized();
    const double signed_distance = n.dot(site - nearest->a_px);
    const Eigen::Vector2d foot = site - signed_distance * n;
    // Lift the foot to the 3D edge: a + s (b - a) closest to the foot's ray.
    const Eigen::Vector3d line = nearest->b_C - nearest->a_C;
    const Eigen::Vector3d ray = camera.Ray(foot.x(), foot.y());
    const Eigen::Matrix<double, 3, 2> A = (Eigen::Matrix<double, 3, 2>() << line, -ray).finished();
    const Eigen::Vector2d st = A.colPivHouseholderQr().solve(-nearest->a_C);
    const Eigen::Vector3d P = nearest->a_C + std::clamp(st.x(), 0.0, 1.0) * line;
    if (P.z() <= 1e-3) {
      ++information.unmatched;
      continue;
    }
    const Eigen::Vector3d P_M = T_M_C * P;
    if (occlusion.Hidden(T_M_C.translation(), P_M, kOcclusionMarginM)) {
      ++information.hidden;
      continue;
    }
    matches.push_back({signed_distance,
                       DistanceJacobian(camera, P, n, R_C_M),
                       static_cast<std::size_t>(nearest - edges.data())});
  }
  if (matches.empty()) {
    information.sigma_px = min_sigma_px;
    return information;
  }
  std::vector<double> magnitudes;
  magnitudes.reserve(matches.size());
  for (const Match& match : matches) {
    magnitudes.push_back(std::abs(match.distance_px));
  }
  std::nth_element(
      magnitudes.begin(), magnitudes.begin() + magnitudes.size() / 2, magnitudes.end());
  information.sigma_px = std::max(min_sigma_px, 1.4826 * magnitudes[magnitudes.size() / 2]);
  // Per edge: sum J_i^T J_i and sum J_i over its kept sites, for the equicorrelated model, and
  // the sum and sum of squares of their distances, for the correlation.
  std::vector<Matrix6d> sum_outer(edges.size(), Matrix6d::Zero());
  std::vector<Eigen::Matrix<double, 1, 6>> sum_rows(edges.size(),
                                                    Eigen::Matrix<double, 1, 6>::Zero());
  std::vector<int> count(edges.size(), 0);
  std::vector<double> sum_d(edges.size(), 0.0);
  std::vector<double> sum_d_sq(edges.size(), 0.0);
  for (const Match& match : matches) {
    if (std::abs(match.distance_px) > 3.0 * information.sigma_px) {
      ++information.outliers;
      continue;
    }
    sum_outer[match.edge] += match.J.transpose() * match.J;
    sum_rows[match.edge] += match.J;
    sum_d[match.edge] += match.distance_px;
    sum_d_sq[match.edge] += match.distance_px * match.distance_px;
    ++count[match.edge];
    ++information.kept;
  }
  // The intraclass correlation of the distances grouped by edge (one-way random effects): edges
  // that sit off their sites as a whole (a model that does not quite match the scene, a partly
  // wrong lock) share an offset among their sites. rho = s_b^2 / (s_b^2 + s_w^2), with s_w^2 the
  // pooled within-edge variance and s_b^2 the variance of the edge means less what s_w^2 explains.
  double within = 0.0;
  int within_dof = 0;
  std::vector<double> means;
  std::vector<int> sizes;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (count[e] < 3) {
      continue;
    }
    const double mean = sum_d[e] / count[e];
    within += sum_d_sq[e] - count[e] * mean * mean;
    within_dof += count[e] - 1;
    means.push_back(mean);
    sizes.push_back(count[e]);
  }
  double rho = site_correlation;
  if (means.size() >= 3 && within_dof > 0) {
    const double s_w_sq = within / within_dof;
    double grand = 0.0;
    for (const double m : means) {
      grand += m / static_cast<double>(means.size());
    }
    double between = 0.0;
    double explained = 0.0;
    for (std::size_t i = 0; i < means.size(); ++i) {
      between += (means[i] - grand) * (means[i] - grand) / static_cast<double>(means.size() - 1);
      explained += s_w_sq / sizes[i] / static_cast<double>(means.size());
    }
    const double s_b_sq = std::max(0.0, between - explained);
    rho = std::max(rho, s_b_sq / (s_b_sq + s_w_sq + 1e-12));
  }
  information.site_correlation = std::min(rho, kMaxCorrelation);
  rho = information.site_correlation;
  // Errors of the n sites on one edge with unit variance and correlation rho between any two:
  // Sigma = (1 - rho) I + rho 1 1^T, Sigma^-1 = [I - rho / (1 + (n - 1) rho) 1 1^T] / (1 - rho),
  // so the edge contributes [sum J_i^T J_i - rho / (1 + (n - 1) rho) (sum J_i)^T (sum J_i)] /
  // (1 - rho): what the sites agree on (the line shifting as a whole) saturates, what they
  // differ on (its turn and length) does not.
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (count[e] == 0) {
      continue;
    }
    const double shrink = rho / (1.0 + (count[e] - 1) * rho);
    information.H += (sum_outer[e] - shrink * sum_rows[e].transpose() * sum_rows[e]) / (1.0 - rho);
  }
  return information;
}

std::optional<Matrix6d> EdgeCovariance(const SiteInformation& information,
                                       const CovarianceLimits& limits,
                                       std::string* why) {
  const Matrix6d H = 0.5 * (information.H + information.H.transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(H);
  constexpr double kFloor = 1e-12;
  Vector6d inverse;
  for (int i = 0; i < 6; ++i) {
    inverse[i] = 1.0 / std::max(eigen.eigenvalues()[i], kFloor);
  }
  Matrix6d sigma = eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose();
  sigma *= limits.inflation * information.sigma_px * information.sigma_px;
  sigma.topLeftCorner<3, 3>() +=
      limits.sigma_position_floor_m * limits.sigma_position_floor_m * Eigen::Matrix3d::Identity();
  sigma.bottomRightCorner<3, 3>() += limits.sigma_rotation_floor_rad *
                                     limits.sigma_rotation_floor_rad * Eigen::Matrix3d::Identity();
  sigma = 0.5 * (sigma + sigma.transpose()).eval();
  const double worst_position = LargestStandardDeviation(sigma.topLeftCorner<3, 3>());
  const double worst_rotation = LargestStandardDeviation(sigma.bottomRightCorner<3, 3>());
  if (worst_position > limits.max_sigma_position_m ||
      worst_rotation > limits.max_sigma_rotation_rad) {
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
