// SPDX-License-Identifier: BSD-3-Clause
// The tracker's covariance from matched moving-edge sites (frontends/model_tracker/src/
// model_edges.h): its information against numeric derivatives of the point-to-line distances,
// occlusion by the model's own faces, degeneracy in a corridor, and the correlation of sites on
// one edge.
#include "model_edges.h"

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/model/polygon_model.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

// Adds a planar face, wound so that its normal points towards `inside` (the camera's side).
void AddFace(const std::vector<Eigen::Vector3d>& corners,
             const Eigen::Vector3d& inside,
             PolygonModel* model) {
  PolygonFace face;
  for (const Eigen::Vector3d& corner : corners) {
    face.vertices.push_back(static_cast<int>(model->points.size()));
    model->points.push_back(corner);
  }
  model->faces.push_back(face);
  if (model->Normal(model->faces.size() - 1).dot(inside - corners[0]) < 0.0) {
    std::reverse(model->faces.back().vertices.begin(), model->faces.back().vertices.end());
  }
}

// A rectangle in the plane z = z0, facing the origin.
void AddRectangle(double half_width, double half_height, double z0, PolygonModel* model) {
  AddFace({{-half_width, -half_height, z0},
           {-half_width, half_height, z0},
           {half_width, half_height, z0},
           {half_width, -half_height, z0}},
          Eigen::Vector3d::Zero(),
          model);
}

struct Segment {
  Eigen::Vector3d a_M;
  Eigen::Vector3d b_M;
};

// The signed distance of pixel `site` to the image line of a 3D segment seen from T_M_C.
double Distance(const PinholeCamera& camera,
                const Pose3& T_M_C,
                const Segment& segment,
                const Eigen::Vector2d& site) {
  const Pose3 T_C_M = T_M_C.Inverse();
  const Eigen::Vector2d a = camera.Project(T_C_M * segment.a_M);
  const Eigen::Vector2d b = camera.Project(T_C_M * segment.b_M);
  const Eigen::Vector2d n = Eigen::Vector2d(-(b - a).y(), (b - a).x()).normalized();
  return n.dot(site - a);
}

// Sites every 8 px along the segment's image between 10 % and 90 % of it, offset along its normal
// by offset(i) px.
template <typename Offset>
std::vector<Eigen::Vector2d> SitesAlong(const PinholeCamera& camera,
                                        const Pose3& T_M_C,
                                        const Segment& segment,
                                        Offset offset) {
  const Pose3 T_C_M = T_M_C.Inverse();
  const Eigen::Vector2d a = camera.Project(T_C_M * segment.a_M);
  const Eigen::Vector2d b = camera.Project(T_C_M * segment.b_M);
  const Eigen::Vector2d n = Eigen::Vector2d(-(b - a).y(), (b - a).x()).normalized();
  std::vector<Eigen::Vector2d> sites;
  const int count = static_cast<int>(0.8 * (b - a).norm() / 8.0);
  for (int i = 0; i < count; ++i) {
    const double s = 0.1 + 0.8 * (i + 0.5) / count;
    sites.push_back(a + s * (b - a) + offset(i) * n);
  }
  return sites;
}

std::vector<Segment> RectangleEdges(double half_width, double half_height, double z0) {
  const Eigen::Vector3d c[4] = {{-half_width, -half_height, z0},
                                {-half_width, half_height, z0},
                                {half_width, half_height, z0},
                                {half_width, -half_height, z0}};
  return {{c[0], c[1]}, {c[1], c[2]}, {c[2], c[3]}, {c[3], c[0]}};
}

internal::SiteInformation Information(const PolygonModel& model,
                                      const std::vector<Eigen::Vector2d>& sites,
                                      const Pose3& T_M_C,
                                      double site_correlation = 0.0) {
  const internal::FaceOcclusion occlusion(model);
  ModelTrackerOptions options;  // Near 0.1 m, sites within 4 px, spread at least 0.5 px.
  options.site_correlation = site_correlation;
  return internal::EdgeInformation(model, occlusion, KinectCamera(), options, sites, T_M_C);
}

// H = sum J^T J, with J the derivative of each site's distance under T [+] delta, by central
// differences, at random poses near a view of a wall and a floor.
TEST(EdgeInformation, MatchesNumericJacobiansOfThePointToLineDistances) {
  const PinholeCamera camera = KinectCamera();
  PolygonModel model;
  AddRectangle(1.0, 0.8, 3.0, &model);
  // A floor strip below the wall (y is down in the camera at the identity pose).
  AddFace({{-1.0, 0.8, 1.5}, {-1.0, 0.8, 3.0}, {1.0, 0.8, 3.0}, {1.0, 0.8, 1.5}},
          Eigen::Vector3d::Zero(),
          &model);
  std::vector<Segment> segments = RectangleEdges(1.0, 0.8, 3.0);
  segments.push_back({{-1.0, 0.8, 2.2}, {-1.0, 0.8, 2.9}});  // The floor's side edges, in view.
  segments.push_back({{1.0, 0.8, 2.2}, {1.0, 0.8, 2.9}});
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Pose3 T_M_C(Eigen::Vector3d(0.1 * n(rng), 0.1 * n(rng), 0.2 * n(rng)),
                      ExpSO3<double>(Eigen::Vector3d(0.03 * n(rng), 0.03 * n(rng), 0.1 * n(rng))));
    // Alternating +-0.4 px: every edge's mean offset is zero, so no correlation is measured.
    std::vector<Eigen::Vector2d> sites;
    std::vector<std::size_t> site_segment;
    for (std::size_t k = 0; k < segments.size(); ++k) {
      auto along =
          SitesAlong(camera, T_M_C, segments[k], [](int i) { return i % 2 == 0 ? 0.4 : -0.4; });
      if (along.size() % 2 == 1) {
        along.pop_back();
      }
      sites.insert(sites.end(), along.begin(), along.end());
      site_segment.insert(site_segment.end(), along.size(), k);
    }
    const internal::SiteInformation information = Information(model, sites, T_M_C);
    ASSERT_EQ(information.kept, static_cast<int>(sites.size())) << "trial " << trial;
    EXPECT_EQ(information.site_correlation, 0.0);
    Matrix6d H = Matrix6d::Zero();
    for (std::size_t i = 0; i < sites.size(); ++i) {
      Eigen::Matrix<double, 1, 6> J;
      for (int j = 0; j < 6; ++j) {
        const Vector6d d = 1e-6 * Vector6d::Unit(j);
        const Segment& segment = segments[site_segment[i]];
        J(j) = (Distance(camera, PosePlus(T_M_C, d), segment, sites[i]) -
                Distance(camera, PosePlus(T_M_C, Vector6d(-d)), segment, sites[i])) /
               2e-6;
      }
      H += J.transpose() * J;
    }
    EXPECT_LT((information.H - H).norm(), 1e-5 * H.norm()) << "trial " << trial;
  }
}

// A door 2 m behind a wall, inside the wall's outline as seen from the camera: sites on its edges
// add nothing; without the wall they do.
TEST(EdgeInformation, ADoorHiddenBehindAWallAddsNoInformation) {
  const PinholeCamera camera = KinectCamera();
  const Pose3 T_M_C = Pose3::Identity();
  PolygonModel door_only;
  AddRectangle(0.25, 0.5, 5.0, &door_only);
  PolygonModel wall_and_door = door_only;
  AddRectangle(1.0, 1.0, 3.0, &wall_and_door);
  std::vector<Eigen::Vector2d> sites;
  for (const Segment& segment : RectangleEdges(0.25, 0.5, 5.0)) {
    const auto along = SitesAlong(camera, T_M_C, segment, [](int i) { return 0.3 * (i % 3 - 1); });
    sites.insert(sites.end(), along.begin(), along.end());
  }
  ASSERT_GT(sites.size(), 20u);
  const internal::SiteInformation seen = Information(door_only, sites, T_M_C);
  EXPECT_EQ(seen.kept, static_cast<int>(sites.size()));
  EXPECT_GT(seen.H.trace(), 0.0);
  const internal::SiteInformation hidden = Information(wall_and_door, sites, T_M_C);
  EXPECT_EQ(hidden.hidden, static_cast<int>(sites.size()));
  EXPECT_EQ(hidden.kept, 0);
  EXPECT_EQ(hidden.H.norm(), 0.0);
}

// Looking down a corridor whose only matched edges are its four long corner lines: nothing says
// where the camera is along it. The information's null direction is the corridor's axis (z here),
// closed form: a 3D line moved along itself projects to the same image line.
TEST(EdgeInformation, ACorridorOfParallelLinesIsDegenerate) {
  const PinholeCamera camera = KinectCamera();
  const Pose3 T_M_C = Pose3::Identity();
  PolygonModel corridor;
  const Eigen::Vector3d inside(0, 0, 5);
  for (const double x : {-1.0, 1.0}) {  // Walls.
    AddFace({{x, -1, 1}, {x, 1, 1}, {x, 1, 30}, {x, -1, 30}}, inside, &corridor);
  }
  for (const double y : {-1.0, 1.0}) {  // Ceiling and floor.
    AddFace({{-1, y, 1}, {1, y, 1}, {1, y, 30}, {-1, y, 30}}, inside, &corridor);
  }
  std::vector<Eigen::Vector2d> sites;
  for (const double x : {-1.0, 1.0}) {
    for (const double y : {-1.0, 1.0}) {
      const Segment line{{x, y, 2.0}, {x, y, 12.0}};
      const auto along = SitesAlong(camera, T_M_C, line, [](int i) { return 0.3 * (i % 3 - 1); });
      sites.insert(sites.end(), along.begin(), along.end());
    }
  }
  const internal::SiteInformation information = Information(corridor, sites, T_M_C);
  ASSERT_GT(information.kept, 40);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(information.H);
  EXPECT_LT(eigen.eigenvalues()[0], 1e-9 * eigen.eigenvalues()[5]);
  Vector6d axis = Vector6d::Zero();
  axis[2] = 1.0;
  EXPECT_GT(std::abs(eigen.eigenvectors().col(0).dot(axis)), 1.0 - 1e-6);
  EXPECT_GT(eigen.eigenvalues()[1], 1e-3 * eigen.eigenvalues()[5]);  // Only that one.
  std::string why;
  EXPECT_FALSE(internal::EdgeCovariance(information, ModelTrackerOptions(), &why));
  EXPECT_NE(why.find("weakly constrained"), std::string::npos) << why;
}

// Sites that sit off their edges by a common amount per edge share an error, and the measured
// correlation rho says so. Closed form: at the identity pose a move dp_x only shifts the two
// vertical edges, the same for every one of their n sites, so the equicorrelated information about
// it is that of independent sites divided by 1 + (n - 1) rho.
TEST(EdgeInformation, SitesSharingAnOffsetPerEdgeAreCountedAsCorrelated) {
  const PinholeCamera camera = KinectCamera();
  const Pose3 T_M_C = Pose3::Identity();
  PolygonModel wall;
  AddRectangle(1.0, 0.8, 3.0, &wall);
  const std::vector<Segment> edges = RectangleEdges(1.0, 0.8, 3.0);
  const double offsets[4] = {1.0, -1.2, 0.8, -0.9};
  std::vector<Eigen::Vector2d> correlated_sites;
  std::vector<Eigen::Vector2d> independent_sites;
  for (int e = 0; e < 4; ++e) {
    const auto jitter = [](int i) { return i % 2 == 0 ? 0.2 : -0.2; };
    const double offset = offsets[e];
    const auto shared =
        SitesAlong(camera, T_M_C, edges[e], [&](int i) { return offset + jitter(i); });
    const auto own = SitesAlong(camera, T_M_C, edges[e], jitter);
    correlated_sites.insert(correlated_sites.end(), shared.begin(), shared.end());
    independent_sites.insert(independent_sites.end(), own.begin(), own.end());
  }
  const auto n =
      static_cast<double>(SitesAlong(camera, T_M_C, edges[0], [](int) { return 0.0; }).size());
  const internal::SiteInformation correlated = Information(wall, correlated_sites, T_M_C);
  const internal::SiteInformation independent = Information(wall, independent_sites, T_M_C);
  EXPECT_EQ(correlated.kept, static_cast<int>(correlated_sites.size()));
  EXPECT_GT(correlated.site_correlation, 0.8);
  EXPECT_EQ(independent.site_correlation, 0.0);
  const double rho = correlated.site_correlation;
  EXPECT_NEAR(correlated.H(0, 0),
              independent.H(0, 0) / (1.0 + (n - 1.0) * rho),
              1e-9 * independent.H(0, 0));
  // A given correlation is a lower bound.
  EXPECT_NEAR(Information(wall, independent_sites, T_M_C, 0.5).site_correlation, 0.5, 1e-12);
}

}  // namespace
}  // namespace mbfuse
