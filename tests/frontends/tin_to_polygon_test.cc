// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/tin_to_polygon.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Geometry>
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

// A face as its corners' coordinates (rounded to 0.1 mm), starting at the smallest, in order:
// two faces are the same polygon with the same orientation iff their keys are equal.
using FaceKey = std::vector<std::array<long, 3>>;
FaceKey Key(const PolygonModel& model, const PolygonFace& face) {
  FaceKey key;
  for (int v : face.vertices) {
    const Eigen::Vector3d& p = model.points[v];
    key.push_back({std::lround(p.x() * 1e4), std::lround(p.y() * 1e4), std::lround(p.z() * 1e4)});
  }
  std::rotate(key.begin(), std::min_element(key.begin(), key.end()), key.end());
  return key;
}

std::multiset<FaceKey> Faces(const PolygonModel& model) {
  std::multiset<FaceKey> faces;
  for (const PolygonFace& face : model.faces) faces.insert(Key(model, face));
  return faces;
}

std::set<std::array<std::array<long, 3>, 2>> EdgeSet(const PolygonModel& model) {
  std::set<std::array<std::array<long, 3>, 2>> edges;
  for (const PolygonFace& face : model.faces) {
    const FaceKey key = Key(model, face);
    for (size_t k = 0; k < key.size(); ++k) {
      edges.insert({std::min(key[k], key[(k + 1) % key.size()]),
                    std::max(key[k], key[(k + 1) % key.size()])});
    }
  }
  return edges;
}

TEST(TinToPolygonTest, TheGeneratorsMeshGivesBackItsWireframeWithRecessesFlattened) {
  const Building building = MakeBuilding();
  TinToPolygonOptions options;
  options.flatten_relief_m = 0.15;
  TinToPolygonReport report;
  const PolygonModel model = TinToPolygon(building.mesh, options, &report);
  const int doors = static_cast<int>(building.doors.size());
  EXPECT_EQ(report.flattened_reliefs, doors);            // Each door leaf onto its wall.
  EXPECT_EQ(report.collapsed_triangles, 4 * 2 * doors);  // Jambs, head and sill.
  EXPECT_EQ(report.regions, 8 + 4 + doors);
  // The same polygons, corner for corner, wound the same way, and so the same edges.
  EXPECT_EQ(Faces(model), Faces(building.wireframe));
  EXPECT_EQ(EdgeSet(model), EdgeSet(building.wireframe));

  // A relief deeper than the limit stays: 0.1 m keeps every 0.12 m recess.
  options.flatten_relief_m = 0.1;
  TinToPolygon(building.mesh, options, &report);
  EXPECT_EQ(report.flattened_reliefs, 0);
  EXPECT_EQ(report.regions, 8 + 4 + 5 * doors);
}

TEST(TinToPolygonTest, TheExactConversionKeepsTheRecessesAndPlanarOrientedFaces) {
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
  // Every edge of the wireframe (walls, door openings) is an edge of the conversion.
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

// Appends the quad a, b, c, d (in order) as two triangles wound so their normal is along `normal`.
void AddQuad(const std::array<Eigen::Vector3d, 4>& q,
             const Eigen::Vector3d& normal,
             TriangleMesh* m) {
  const int base = static_cast<int>(m->vertices.size());
  m->vertices.insert(m->vertices.end(), q.begin(), q.end());
  const bool flip = (q[1] - q[0]).cross(q[2] - q[0]).dot(normal) < 0.0;
  m->triangles.push_back(flip ? std::array<int, 3>{base, base + 2, base + 1}
                              : std::array<int, 3>{base, base + 1, base + 2});
  m->triangles.push_back(flip ? std::array<int, 3>{base, base + 3, base + 2}
                              : std::array<int, 3>{base, base + 2, base + 3});
}

// A 3 x 3 m floor with a 1 x 1 m pit `depth` deep in its middle; `slope` moves the pit bottom's
// x = 2 side outwards by that much, so the side at x = 2 leans.
TriangleMesh FloorWithPit(double depth, double slope = 0.0) {
  using V = Eigen::Vector3d;
  const V up = V::UnitZ();
  TriangleMesh m;
  AddQuad({V(0, 0, 0), V(3, 0, 0), V(3, 1, 0), V(0, 1, 0)}, up, &m);
  AddQuad({V(0, 2, 0), V(3, 2, 0), V(3, 3, 0), V(0, 3, 0)}, up, &m);
  AddQuad({V(0, 1, 0), V(1, 1, 0), V(1, 2, 0), V(0, 2, 0)}, up, &m);
  AddQuad({V(2, 1, 0), V(3, 1, 0), V(3, 2, 0), V(2, 2, 0)}, up, &m);
  const double z = -depth, x = 2 + slope;
  AddQuad({V(1, 1, z), V(x, 1, z), V(x, 2, z), V(1, 2, z)}, up, &m);  // The bottom.
  AddQuad({V(1, 1, z), V(x, 1, z), V(2, 1, 0), V(1, 1, 0)}, V::UnitY(), &m);
  AddQuad({V(1, 2, z), V(x, 2, z), V(2, 2, 0), V(1, 2, 0)}, -V::UnitY(), &m);
  AddQuad({V(1, 1, z), V(1, 2, z), V(1, 2, 0), V(1, 1, 0)}, V::UnitX(), &m);
  AddQuad({V(x, 1, z), V(x, 2, z), V(2, 2, 0), V(2, 1, 0)}, -V::UnitX(), &m);
  return m;
}

TEST(TinToPolygonTest, FlattensShallowReliefsOnlyWhereNoOtherFaceBends) {
  TinToPolygonOptions options;
  options.flatten_relief_m = 0.15;
  TinToPolygonReport report;
  // A 5 cm pit: its bottom moves up into the floor, the sides collapse; the floor keeps the
  // outline of its hole, and the bottom fills it as a face of its own (one face, not two).
  PolygonModel model = TinToPolygon(FloorWithPit(0.05), options, &report);
  EXPECT_EQ(report.flattened_reliefs, 1);
  EXPECT_EQ(report.collapsed_triangles, 8);
  ASSERT_EQ(model.faces.size(), 2u);
  for (const Eigen::Vector3d& p : model.points) EXPECT_NEAR(p.z(), 0.0, 1e-12);
  EXPECT_EQ(Faces(model).size(), 2u);
  EXPECT_EQ(Key(model, model.faces[1]).size(), 4u);  // The pit's square.

  // Deeper than the limit: all six faces stay.
  model = TinToPolygon(FloorWithPit(0.2), options, &report);
  EXPECT_EQ(report.flattened_reliefs, 0);
  EXPECT_EQ(model.faces.size(), 6u + 1u);  // Floor, its hole, bottom and four sides.

  // A leaning side would bend if the bottom moved: nothing is flattened.
  model = TinToPolygon(FloorWithPit(0.05, 0.1), options, &report);
  EXPECT_EQ(report.flattened_reliefs, 0);
  EXPECT_EQ(model.faces.size(), 7u);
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
