// SPDX-License-Identifier: BSD-3-Clause
// ReadImagePoints: a click file, one "u v" per line.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/model/polygon_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("clicks.txt", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(),
                                   [&] { (void)mbfuse::ReadImagePoints(file.path()); });
  return 0;
}
