// SPDX-License-Identifier: BSD-3-Clause
// ReadTumIndex: a TUM sequence's rgb.txt or depth.txt.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/io/tum_sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("rgb.txt", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(), [&] { (void)mbfuse::ReadTumIndex(file.path()); });
  return 0;
}
