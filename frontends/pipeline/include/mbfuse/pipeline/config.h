// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "mbfuse/pipeline/run.h"

namespace mbfuse {

/// Reads a pipeline config (YAML, OpenCV FileStorage; `config/pipeline.yaml` documents every key
/// with its default) into `options`, changing only the keys present. Throws std::runtime_error
/// naming the file and the key for an unknown key or a value of the wrong type.
void ReadPipelineConfig(const std::string& path, RunOptions* options);

}  // namespace mbfuse
