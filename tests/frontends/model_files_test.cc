// SPDX-License-Identifier: BSD-3-Clause
// The .cao reader on sub-models: found in review, before the fuzzers could reach it (they cannot
// guess the scratch file's name): a model that loads itself recursed until the stack overflowed.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace mbfuse
