// SPDX-License-Identifier: BSD-3-Clause
// ReadCao: ViSP .cao V1, as a tracker model.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/model/polygon_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("input.cao", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(), [&] {
    mbfuse::ValidatePolygonModel(mbfuse::ReadCao(file.path()), file.path());
  });
  return 0;
}
