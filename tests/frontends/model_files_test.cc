// SPDX-License-Identifier: BSD-3-Clause
// The .cao reader on sub-models: found in review, before the fuzzers could reach it (they cannot
// guess the scratch file's name): a model that loads itself recursed until the stack overflowed.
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
  MBFUSE_EXPECT_THROW_WITH(
      ReadCao(dir / "a.cao"), std::runtime_error, (dir / "a.cao") + ":2", std::string("missing.cao"));
}

}  // namespace
}  // namespace mbfuse
