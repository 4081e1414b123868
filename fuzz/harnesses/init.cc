// SPDX-License-Identifier: BSD-3-Clause
// ReadVispInitFile: the 3D points of a ViSP .init file.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/model/polygon_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("input.init", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(),
                                   [&] { (void)mbfuse::ReadVispInitFile(file.path()); });
  return 0;
}
