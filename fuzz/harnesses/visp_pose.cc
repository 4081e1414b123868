// SPDX-License-Identifier: BSD-3-Clause
// ReadHomogeneousMatrix and ReadVispPoseFile: ViSP's pose text files.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/io/visp_castle_sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("pose.txt", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(), [&] {
    (void)mbfuse::ReadHomogeneousMatrix(file.path());
    (void)mbfuse::ReadVispPoseFile(file.path());
  });
  return 0;
}
