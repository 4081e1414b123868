// SPDX-License-Identifier: BSD-3-Clause
// ReadPipelineConfig: the pipeline's YAML config.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/runner/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("pipeline.yaml", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(), [&] {
    mbfuse::RunOptions options;
    mbfuse::ReadPipelineConfig(file.path(), &options);
  });
  return 0;
}
