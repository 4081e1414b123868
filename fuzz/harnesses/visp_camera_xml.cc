// SPDX-License-Identifier: BSD-3-Clause
// ReadVispCameraXml: ViSP's camera parameter XML.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/io/visp_castle_sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("camera.xml", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(),
                                   [&] { (void)mbfuse::ReadVispCameraXml(file.path(), 640, 480); });
  return 0;
}
