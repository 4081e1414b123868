// SPDX-License-Identifier: BSD-3-Clause
// ReadMesh on Wavefront OBJ.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/geometry/triangle_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("input.obj", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(), [&] { (void)mbfuse::ReadMesh(file.path()); });
  return 0;
}
