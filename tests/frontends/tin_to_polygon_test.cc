// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/tin_to_polygon.h"

#include <gtest/gtest.h>

#include "mbfuse/sim/building.h"

namespace mbfuse {
namespace {

double DistanceToSegment(const Eigen::Vector3d& p,
                         const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

TEST(TinToPolygonTest, TheGeneratorsMeshGivesBackItsWireframeEdgesAndPlanarOrientedFaces) {
  const Building building = MakeBuilding();
  TinToPolygonReport report;
  const PolygonModel model = TinToPolygon(building.mesh, {}, &report);
  // Walls (8), floor and ceiling (a plain west strip and the textured rest each), and per door
  // its jambs, head, sill and leaf.
  const int doors = static_cast<int>(building.doors.size());
  EXPECT_EQ(report.regions, 8 + 4 + 5 * doors);
  EXPECT_EQ(report.holes, 0);
  EXPECT_GT(report.t_junction_splits, 0);  // The generator's mesh is not conforming.
  EXPECT_EQ(report.flipped_triangles, 0);
  // Every edge of the hand-made wireframe (walls, door openings) is an edge of the conversion.
  const auto edges = model.Edges();
  for (const auto& e : building.wireframe.Edges()) {
    for (double s : {0.1, 0.5, 0.9}) {
      const Eigen::Vector3d p =
          (1 - s) * building.wireframe.points[e[0]] + s * building.wireframe.points[e[1]];
      double best = 1e9;
      for (const auto& f : edges)
        best = std::min(best, DistanceToSegment(p, model.points[f[0]], model.points[f[1]]));
      EXPECT_LT(best, 1e-6);
    }
  }
  // Faces are planar and wound like the mesh's triangles in their plane (ViSP's visibility
  // test depends on the winding).
  for (size_t i = 0; i < model.faces.size(); ++i) {
    const Eigen::Vector3d n = model.Normal(i);
    const Eigen::Vector3d& p0 = model.points[model.faces[i].vertices[0]];
    for (int v : model.faces[i].vertices) EXPECT_LT(std::abs((model.points[v] - p0).dot(n)), 1e-9);
    int same = 0, opposite = 0;
    for (size_t t = 0; t < building.mesh.triangles.size(); ++t) {
      // The face's own triangles: every vertex on its outline (the generator's mesh has no
      // interior vertices); other coplanar triangles elsewhere may face either way.
      bool on_outline = true;
      const auto& face = model.faces[i].vertices;
      for (int v : building.mesh.triangles[t]) {
        double best = 1e9;
        for (size_t k = 0; k < face.size(); ++k) {
          best = std::min(best,
                          DistanceToSegment(building.mesh.vertices[v],
                                            model.points[face[k]],
                                            model.points[face[(k + 1) % face.size()]]));
        }
        on_outline = on_outline && best < 1e-9;
      }
      if (!on_outline)
        continue;
      const double alignment = building.mesh.Normal(t).dot(n);
      same += alignment > 0.99;
      opposite += alignment < -0.99;
    }
    EXPECT_GT(same, 0) << model.faces[i].name;
    EXPECT_EQ(opposite, 0) << model.faces[i].name;
  }
  // No collinear vertex is left: a wall with three doors is 4 + 3 * 4 corners, not more.
  for (const PolygonFace& f : model.faces) EXPECT_LE(f.vertices.size(), 4u + 4u * 3u);

  // Without the labels, sills join the floor, and floor and ceiling are rings around the central
  // block: an outline with a hole each.
  TinToPolygonOptions geometry_only;
  geometry_only.split_by_label = false;
  TinToPolygon(building.mesh, geometry_only, &report);
  EXPECT_EQ(report.regions, 8 + 2 + 4 * doors);
  EXPECT_EQ(report.holes, 2);
}

TEST(TinToPolygonTest, RepairsWindingDropsDegeneratesAndRejectsEmptyMeshes) {
  TriangleMesh square;  // Two coplanar triangles, the second wound the wrong way, one degenerate.
  square.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
  square.triangles = {{0, 1, 2}, {0, 3, 2}, {0, 1, 4}};
  TinToPolygonReport report;
  const PolygonModel model = TinToPolygon(square, {}, &report);
  EXPECT_EQ(report.flipped_triangles, 1);
  EXPECT_EQ(report.degenerate_triangles, 1);
  ASSERT_EQ(model.faces.size(), 1u);
  EXPECT_EQ(model.faces[0].vertices.size(), 4u);
  EXPECT_GT(model.Normal(0).z(), 0.99);
  EXPECT_THROW(TinToPolygon(TriangleMesh{}), std::invalid_argument);
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_THROW(TinToPolygon(flat), std::invalid_argument);
}

TEST(TinToPolygonTest, NonManifoldEdgesStopRegionsAndAreCounted) {
  TriangleMesh fin;  // Three triangles on one edge (0-1): a floor, its continuation and a fin.
  fin.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  TinToPolygonReport report;
  const PolygonModel model = TinToPolygon(fin, {}, &report);
  EXPECT_EQ(report.non_manifold_edges, 1);
  EXPECT_EQ(report.regions, 3);
  EXPECT_EQ(model.faces.size(), 3u);
}

}  // namespace
}  // namespace mbfuse
