// SPDX-License-Identifier: BSD-3-Clause
// The .cao reader on sub-models: found in review, before the fuzzers could reach it (they cannot
// guess the scratch file's name): a model that loads itself recursed until the stack overflowed.
// And a model's parts: the faces near a point, a building tiled from copies, parts cut and kept by
// cell and storey.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mbfuse/model/model_parts.h"
#include "mbfuse/model/polygon_model.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;

using testing::WriteText;

constexpr const char* kTriangle = "3\n0 0 0\n1 0 0\n0 1 0\n0\n0\n1\n3 0 1 2\n";

TEST(CaoSubModelTest, SubModelsAreFlattenedAndReindexed) {
  const TempDir dir;
  WriteText(dir / "part.cao", std::string("V1\n") + kTriangle);
  WriteText(dir / "whole.cao",
            std::string("V1\nload(\"part.cao\")\nload(\"part.cao\")\n") + kTriangle);
  const PolygonModel model = ReadCao(dir / "whole.cao");
  ASSERT_EQ(model.points.size(), 9u);
  ASSERT_EQ(model.faces.size(), 3u);
  EXPECT_EQ(model.faces[1].vertices, (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(model.faces[2].vertices, (std::vector<int>{6, 7, 8}));
}

TEST(CaoSubModelTest, AModelThatLoadsItselfIsRefusedNotRecursedInto) {
  const TempDir dir;
  WriteText(dir / "self.cao", std::string("V1\nload(\"self.cao\")\n") + kTriangle);
  MBFUSE_EXPECT_THROW_WITH(
      ReadCao(dir / "self.cao"), std::runtime_error, std::string("cycle"), dir / "self.cao");
}

TEST(CaoSubModelTest, ACycleThroughAnotherFileIsRefusedNamingTheOuterFile) {
  const TempDir dir;
  WriteText(dir / "a.cao", std::string("V1\nload(\"b.cao\")\n") + kTriangle);
  WriteText(dir / "b.cao", std::string("V1\nload(\"./a.cao\")\n") + kTriangle);
  MBFUSE_EXPECT_THROW_WITH(
      ReadCao(dir / "a.cao"), std::runtime_error, std::string("cycle"), (dir / "a.cao") + ":2");
}

TEST(CaoSubModelTest, AMissingSubModelNamesTheLineThatLoadsIt) {
  const TempDir dir;
  WriteText(dir / "a.cao", std::string("V1\nload(\"missing.cao\")\n") + kTriangle);
  MBFUSE_EXPECT_THROW_WITH(ReadCao(dir / "a.cao"),
                           std::runtime_error,
                           (dir / "a.cao") + ":2",
                           std::string("missing.cao"));
}

// ViSP 3.5 places a sub-model by the load line's t=[x;y;z] and tu=[a;b;c] (theta-u, radians
// unless "deg"), in either order, and reads an absolute path as it is; ours ignored both (the
// part stayed where its file put it) and joined an absolute path to the folder. The points are
// what ViSP's own loader gave for the same files (VispModelTest.PlacesSubModelsAsOurReaderDoes).
TEST(CaoSubModelTest, ASubModelIsPlacedByItsLoadLine) {
  const TempDir dir;
  WriteText(dir / "square.cao", "V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0\n0\n1\n4 0 1 2 3\n");
  WriteText(dir / "placed.cao",
            "V1\nload(\"square.cao\", t=[1;2;3], tu=[0;0;90deg])\n0\n0\n0\n0\n");
  const PolygonModel placed = ReadCao(dir / "placed.cao");
  ASSERT_EQ(placed.points.size(), 4u);
  const std::vector<Eigen::Vector3d> expected = {{1, 2, 3}, {1, 3, 3}, {0, 3, 3}, {0, 2, 3}};
  for (size_t i = 0; i < 4; ++i) EXPECT_LT((placed.points[i] - expected[i]).norm(), 1e-12) << i;
  WriteText(
      dir / "absolute.cao",
      "V1\nload(\"" + (dir / "square.cao") + "\", tu=[0.1;0.2rad;0.3], t=[0.5;0;0])\n0\n0\n0\n0\n");
  const PolygonModel absolute = ReadCao(dir / "absolute.cao");
  ASSERT_EQ(absolute.points.size(), 4u);
  EXPECT_LT((absolute.points[1] - Eigen::Vector3d(1.43575, 0.302933, -0.18054)).norm(), 1e-5);
  EXPECT_LT((absolute.points[2] - Eigen::Vector3d(1.15259, 1.25351, -0.0532055)).norm(), 1e-5);
}

TEST(CaoSubModelTest, AMalformedPlacementIsRefusedNamingTheLine) {
  const TempDir dir;
  WriteText(dir / "part.cao", std::string("V1\n") + kTriangle);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"load(\"part.cao\", t=[1;2])", "three values"},
      {"load(\"part.cao\", tu=[0;x;0])", "not a number"},
      {"load(\"part.cao\", t=[1;2;3)", "expected t=["},
      {"load(\"part.cao\", s=[1;1;1])", "unknown placement"},
      {"load(part.cao)", "double quotes"},
  };
  for (const auto& [line, why] : cases) {
    SCOPED_TRACE(line);
    WriteText(dir / "whole.cao", "V1\n" + line + "\n" + kTriangle);
    MBFUSE_EXPECT_THROW_WITH(
        ReadCao(dir / "whole.cao"), std::runtime_error, (dir / "whole.cao") + ":2", why);
  }
}

// Found by fuzzing: "0F" was read as a count of 0 and "-0.08x" as a coordinate, so a file ViSP's
// parser then refused (leaking its point array) passed ours. Every number stands alone now.
TEST(CaoReaderTest, TextAfterANumberIsRefusedNamingTheLine) {
  const TempDir dir;
  WriteText(dir / "count.cao", "V1\n3\n0 0 0\n1 0 0\n0 1 0\n0F\n0\n1\n3 0 1 2\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadCao(dir / "count.cao"), std::runtime_error, (dir / "count.cao") + ":6");
  WriteText(dir / "point.cao", "V1\n3\n0 0 0\n1 0 0x\n0 1 0\n0\n0\n1\n3 0 1 2\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadCao(dir / "point.cao"), std::runtime_error, (dir / "point.cao") + ":4");
  WriteText(dir / "face.cao", "V1\n3\n0 0 0\n1 0 0\n0 1 0\n0\n0\n1\n3 0 1 2 1\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadCao(dir / "face.cao"), std::runtime_error, (dir / "face.cao") + ":9");
  // Comments, trailing spaces, carriage returns and ViSP's face options stay fine.
  WriteText(
      dir / "ok.cao",
      "V1\r\n3 # points\r\n0 0 0 \r\n1 0 0\n0 1 0\n0\n0\n1\n3 0 1 2 name=tri useLod=true\n0\n0\n");
  EXPECT_EQ(ReadCao(dir / "ok.cao").faces.at(0).name, "tri");
}

// Data nobody here made: every .cao in ViSP's dataset reads, except those with cylinders, which
// are refused by name (the reader takes polygons only).
TEST(CaoReaderTest, ReadsEveryModelOfVispsDataset) {
  const std::filesystem::path root = "/usr/share/visp-images-data/ViSP-images";
  ASSERT_TRUE(std::filesystem::is_directory(root))
      << "visp-images-data is not installed (scripts/install_dependencies.sh installs it)";
  int read = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.path().extension() != ".cao")
      continue;
    SCOPED_TRACE(entry.path().string());
    try {
      EXPECT_FALSE(ReadCao(entry.path().string()).faces.empty());
      ++read;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("cylinders are not supported"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_GE(read, 10);
}

// Two unit squares 10 m apart, a free line by each.
PolygonModel TwoSquares() {
  PolygonModel model;
  for (const double x : {0.0, 10.0}) {
    const int first = static_cast<int>(model.points.size());
    for (const auto& [u, v] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}})
      model.points.emplace_back(x + u, v, 0.0);
    model.faces.push_back({{first, first + 1, first + 2, first + 3}, x == 0.0 ? "near" : "far"});
    model.lines.push_back({first, first + 2});
  }
  return model;
}

TEST(ModelPartTest, KeepsTheFacesWhoseBoxComesWithinTheRadius) {
  const PolygonModel model = TwoSquares();
  const PolygonModel part = PartNear(model, Eigen::Vector3d(9.0, 0.5, 0.0), 2.0);
  ASSERT_EQ(part.faces.size(), 1U);
  EXPECT_EQ(part.faces[0].name, "far");
  ASSERT_EQ(part.points.size(), 4U);  // Only the points it uses, re-indexed.
  EXPECT_EQ(part.points[static_cast<size_t>(part.faces[0].vertices[0])], model.points[4]);
  ASSERT_EQ(part.lines.size(), 1U);
  EXPECT_EQ(part.points[static_cast<size_t>(part.lines[0][1])], model.points[6]);
  // The box, not the corners: 0.5 m above the middle of a face is 0.5 m from it.
  EXPECT_EQ(PartNear(model, Eigen::Vector3d(0.5, 0.5, 0.5), 0.6).faces.size(), 1U);
  // From x = 5 the near square is 4 m away, the far one 5 m.
  EXPECT_EQ(PartNear(model, Eigen::Vector3d(5.0, 0.5, 0.0), 3.9).faces.size(), 0U);
  EXPECT_EQ(PartNear(model, Eigen::Vector3d(5.0, 0.5, 0.0), 4.1).faces.size(), 1U);
  EXPECT_EQ(PartNear(model, Eigen::Vector3d(5.0, 0.5, 0.0), 5.1).faces.size(), 2U);
  ValidatePolygonModel(PartNear(model, Eigen::Vector3d(5.0, 0.5, 0.0), 5.1), "the part");
}

TEST(ModelPartTest, KeepsOnlyTheFacesThatOverlapTheBandInHeight) {
  PolygonModel model = TwoSquares();
  for (int i = 4; i < 8; ++i) model.points[static_cast<size_t>(i)] += Eigen::Vector3d(-10, 0, 3);
  // The "far" square now lies 3 m above the near one.
  const Eigen::Vector3d center(0.5, 0.5, 1.5);
  EXPECT_EQ(PartNear(model, center, 5.0).faces.size(), 2U);
  const PolygonModel below = PartNear(model, center, 5.0, VerticalBand{-0.05, 2.8});
  ASSERT_EQ(below.faces.size(), 1U);
  EXPECT_EQ(below.faces[0].name, "near");
  EXPECT_EQ(below.lines.size(), 1U);
  // A face on the band's edge overlaps it.
  EXPECT_EQ(PartNear(model, center, 5.0, VerticalBand{0.0, 3.0}).faces.size(), 2U);
  EXPECT_TRUE(VerticalBand{}.Contains(1e9));
  EXPECT_FALSE((VerticalBand{0.0, 3.0}.Contains(3.1)));
}

TEST(ModelPartTest, TilesCopiesBesideAndAboveTheOriginal) {
  const PolygonModel model = TwoSquares();  // 11 x 1 x 0 m.
  const PolygonModel building = TiledModel(model, 5, 2, 1.0, 3.0);
  EXPECT_EQ(building.faces.size(), 2U * 5 * 2);
  EXPECT_EQ(building.points.size(), 8U * 5 * 2);
  for (size_t i = 0; i < model.points.size(); ++i) EXPECT_EQ(building.points[i], model.points[i]);
  // Three columns, 12 m and 2 m apart; the second storey 3 m up.
  EXPECT_EQ(building.points[8 * 1], model.points[0] + Eigen::Vector3d(12, 0, 0));
  EXPECT_EQ(building.points[8 * 3], model.points[0] + Eigen::Vector3d(0, 2, 0));
  EXPECT_EQ(building.points[8 * 5], model.points[0] + Eigen::Vector3d(0, 0, 3));
  ValidatePolygonModel(building, "the building");
  EXPECT_THROW(TiledModel(PolygonModel(), 1, 1, 1.0, 0.0), std::invalid_argument);
}

TEST(ModelPartTest, ABigModelIsCutByCellAndStoreyAndEachPartIsKept) {
  // 120 copies of the two squares on each of two storeys, 3 m apart: 480 faces.
  const PolygonModel building = TiledModel(TwoSquares(), 120, 2, 1.0, 3.0);
  const ModelSurface surface(building);
  const PolygonModel small = TwoSquares();
  const ModelParts whole(small, surface, 5.0);
  EXPECT_FALSE(whole.cuts());
  EXPECT_EQ(whole.Around(Eigen::Vector3d(100, 100, 100)).get(), &small);  // Its own part.

  const ModelParts parts(building, surface, 5.0, 4.0, 2);
  ASSERT_TRUE(parts.cuts());
  // Above the lower squares, below the upper ones: the slabs at 0 and 3 m bound the storey.
  const VerticalBand storey = StoreyAround(surface, Eigen::Vector3d(0.5, 0.5, 1.0));
  EXPECT_NEAR(storey.z_low, -0.05, 1e-9);
  EXPECT_NEAR(storey.z_high, 3.05, 1e-9);
  // Above the upper squares nothing is higher, and the lower ones are beyond the slab.
  const Eigen::Vector3d roof(0.5, 0.5, 4.0);
  EXPECT_TRUE(std::isinf(StoreyAround(surface, roof).z_high));
  const std::shared_ptr<const PolygonModel> part = parts.Around(roof);
  ASSERT_FALSE(part->faces.empty());
  const PolygonModel expected = PartNear(building,
                                         Eigen::Vector3d(2.0, 2.0, 4.0),
                                         5.0 + 4.0 * std::sqrt(0.5),
                                         VerticalBand{2.95, INFINITY});
  EXPECT_EQ(part->faces.size(), expected.faces.size());
  EXPECT_LT(part->faces.size(), building.faces.size() / 10);
  for (const Eigen::Vector3d& p : part->points) EXPECT_EQ(p.z(), 3.0);
  // Anywhere in the same cell and storey: the same part, cut once.
  EXPECT_EQ(parts.Around(Eigen::Vector3d(0.9, 0.1, 5.0)).get(), part.get());
  // The storey below, and another cell: other parts; the oldest of three goes (at most two).
  const std::shared_ptr<const PolygonModel> below = parts.Around(Eigen::Vector3d(0.5, 0.5, 1.0));
  EXPECT_NE(below.get(), part.get());
  EXPECT_LT(below->points.front().z(), 3.0 + 1e-9);
  EXPECT_NE(parts.Around(Eigen::Vector3d(40.5, 0.5, 4.0)).get(), part.get());
  const std::shared_ptr<const PolygonModel> again = parts.Around(roof);
  EXPECT_NE(again.get(), part.get());  // Cut again, the same faces.
  EXPECT_EQ(again->faces.size(), part->faces.size());
  EXPECT_THROW(ModelParts(building, surface, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace mbfuse
