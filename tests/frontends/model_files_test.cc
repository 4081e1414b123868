// SPDX-License-Identifier: BSD-3-Clause
// The .cao reader on sub-models: found in review, before the fuzzers could reach it (they cannot
// guess the scratch file's name): a model that loads itself recursed until the stack overflowed.
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mbfuse/model/polygon_model.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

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
  try {
    ReadCao(dir / "self.cao");
    FAIL() << "a self-loading model was read";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cycle"));
    EXPECT_THAT(e.what(), HasSubstr(dir / "self.cao"));
  }
}

TEST(CaoSubModelTest, ACycleThroughAnotherFileIsRefusedNamingTheOuterFile) {
  const TempDir dir;
  WriteText(dir / "a.cao", std::string("V1\nload(\"b.cao\")\n") + kTriangle);
  WriteText(dir / "b.cao", std::string("V1\nload(\"./a.cao\")\n") + kTriangle);
  try {
    ReadCao(dir / "a.cao");
    FAIL() << "a cycle of sub-models was read";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cycle"));
    EXPECT_THAT(e.what(), HasSubstr((dir / "a.cao") + ":2"));
  }
}

TEST(CaoSubModelTest, AMissingSubModelNamesTheLineThatLoadsIt) {
  const TempDir dir;
  WriteText(dir / "a.cao", std::string("V1\nload(\"missing.cao\")\n") + kTriangle);
  try {
    ReadCao(dir / "a.cao");
    FAIL() << "a model with a missing part was read";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir / "a.cao") + ":2"));
    EXPECT_THAT(e.what(), HasSubstr("missing.cao"));
  }
}

}  // namespace
}  // namespace mbfuse
