// SPDX-License-Identifier: BSD-3-Clause
#include "fuzz_input.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace mbfuse::fuzz {

namespace {

std::filesystem::path ProcessFolder() {
  const char* tmp = std::getenv("TMPDIR");
  std::filesystem::path folder =
      std::filesystem::path(tmp ? tmp : "/tmp") / ("mbfuse_fuzz_" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  return folder;
}

}  // namespace

ScratchFile::ScratchFile(const std::string& name, const uint8_t* data, size_t size)
    : path_((ProcessFolder() / name).string()) {
  std::ofstream out(path_, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write %s\n", path_.c_str());
    std::abort();
  }
}

ScratchFile::~ScratchFile() {
  std::error_code ignored;
  std::filesystem::remove(path_, ignored);
}

void ReportUncleanError(const std::string& path, const char* kind, const char* what) {
  std::fprintf(stderr, "fuzz harness: reading %s: %s: %s\n", path.c_str(), kind, what);
  std::abort();
}

}  // namespace mbfuse::fuzz
