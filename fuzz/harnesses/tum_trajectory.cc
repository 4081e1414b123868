// SPDX-License-Identifier: BSD-3-Clause
// ReadTumTrajectory: a TUM trajectory (what evo reads).
#include "mbfuse/common/tum_trajectory.h"

#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("trajectory.txt", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(),
                                   [&] { (void)mbfuse::ReadTumTrajectory(file.path()); });
  return 0;
}
