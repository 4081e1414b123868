// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace mbfuse::testing {

/// A fresh folder for one test (named after it), removed when the test ends.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("mbfuse_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

/// Writes text to a file (for malformed-input tests).
inline void WriteText(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr) << path;
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
}

/// Expects `statement` to throw an exception whose message contains every one of `parts`.
#define MBFUSE_EXPECT_THROW_WITH(statement, exception, ...)            \
  do {                                                                 \
    try {                                                              \
      statement;                                                       \
      ADD_FAILURE() << "no exception from " #statement;                \
    } catch (const exception& e) {                                     \
      for (const std::string& part : {__VA_ARGS__}) {                  \
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) \
            << "'" << e.what() << "' lacks '" << part << "'";          \
      }                                                                \
    }                                                                  \
  } while (false)

}  // namespace mbfuse::testing
