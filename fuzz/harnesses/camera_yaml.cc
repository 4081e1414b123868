// SPDX-License-Identifier: BSD-3-Clause
// ReadCameraYaml: a sequence's camera.yaml (OpenCV FileStorage).
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/geometry/pinhole_camera.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("camera.yaml", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(), [&] { (void)mbfuse::ReadCameraYaml(file.path()); });
  return 0;
}
