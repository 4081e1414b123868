// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <filesystem>
#include <string>

#include <unistd.h>

#include "mbfuse/sim/sequence_generator.h"

namespace mbfuse::testing {

/// A sequence rendered once for a whole suite (SetUpTestSuite) into the temp folder, named after
/// `tag` and this process; the suite removes it in TearDownTestSuite.
inline std::string GenerateSuiteSequence(const std::string& scenario,
                                         int frames,
                                         const std::string& tag) {
  const std::string folder = (std::filesystem::temp_directory_path() /
                              ("mbfuse_" + tag + "_" + std::to_string(::getpid())))
                                 .string();
  GeneratorOptions options;
  options.scenario = scenario;
  options.frames = frames;
  GenerateSequence(options, folder);
  return folder;
}

}  // namespace mbfuse::testing
