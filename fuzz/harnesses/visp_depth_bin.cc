// SPDX-License-Identifier: BSD-3-Clause
// ReadVispDepthBin: ViSP's raw depth frames (Castle-simu's Depth_*.bin).
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/io/visp_castle_sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("Depth_0001.bin", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(),
                                   [&] { (void)mbfuse::ReadVispDepthBin(file.path(), 1e-4); });
  return 0;
}
