// SPDX-License-Identifier: BSD-3-Clause
// ImportBuilding on IFC (STEP): IFC++'s parser and tessellation, then our polygons.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "mbfuse/model_import/import_building.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mbfuse::fuzz::ScratchFile file("input.ifc", data, size);
  mbfuse::fuzz::ExpectCleanRefusal(file.path(), [&] {
    mbfuse::ValidatePolygonModel(mbfuse::ImportBuilding(file.path()).model, file.path());
  });
  return 0;
}
