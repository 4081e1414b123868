// SPDX-License-Identifier: BSD-3-Clause
// ModelTracker's model loading: the bytes as a .cao (ours and ViSP's parser) and as a .wrl (ViSP's
// only). ViSP is not instrumented, so this harness finds crashes there but is not guided inside it.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/model_tracker/model_tracker.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  for (const char* name : {"model.cao", "model.wrl"}) {
    const mbfuse::fuzz::ScratchFile file(name, data, size);
    mbfuse::fuzz::ExpectCleanRefusal(file.path(), [&] {
      const mbfuse::ModelTracker tracker(file.path(), mbfuse::KinectCamera());
    });
  }
  return 0;
}
