// SPDX-License-Identifier: BSD-3-Clause
// The viewer's building: the sequence's own mesh when it has one, else the model file's surfaces
// (an IFC building tracked from a recording that has no mesh of its own).
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "mbfuse/model_import/import_building.h"
#include "testing/temp_dir.h"
#include "viewer.h"

namespace mbfuse {
namespace {

const std::string kBuilding =
    std::string(MBFUSE_SOURCE_DIR) + "/tests/data/buildings/TallBuilding.ifc";

TEST(ViewerBuildingMesh, IsTheModelFilesSurfacesWhenTheSequenceHasNoMesh) {
  const testing::TempDir sequence;
  const TriangleMesh expected = ReadBuildingMesh(kBuilding);
  ASSERT_GT(expected.triangles.size(), 1000u);
  const TriangleMesh shown = ViewerBuildingMesh(sequence.str(), ReadViewedModel(kBuilding));
  EXPECT_EQ(shown.triangles.size(), expected.triangles.size());
  EXPECT_EQ(shown.vertices.size(), expected.vertices.size());
}

TEST(ViewerBuildingMesh, IsTheSequencesOwnMeshWhenItHasOneAndNothingWithoutEither) {
  const testing::TempDir sequence;
  std::filesystem::create_directories(sequence / "model");
  TriangleMesh own;
  own.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  own.triangles = {{0, 1, 2}};
  WriteMesh(sequence / "model/building.ply", own);
  EXPECT_EQ(ViewerBuildingMesh(sequence.str(), ReadViewedModel(kBuilding)).triangles.size(), 1u);
  // A recording with neither (a .cao model, no mesh): nothing to draw but the wireframe.
  const std::string recording = sequence / "recording";
  std::filesystem::create_directories(recording);
  PolygonModel triangle;
  triangle.points = own.vertices;
  triangle.faces = {{{0, 1, 2}, ""}};
  WriteCao(recording + "/building.cao", triangle);
  EXPECT_TRUE(ViewerBuildingMesh(recording, ReadViewedModel(recording + "/building.cao"))
                  .triangles.empty());
}

}  // namespace
}  // namespace mbfuse
