// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "mbfuse/runner/run.h"

namespace mbfuse {

/// Reads a pipeline config (YAML, OpenCV FileStorage; `config/pipeline.yaml` documents every key
/// with its default) into `options`, changing only the keys present. Throws std::runtime_error
/// naming the file and the key for an unknown key or a value of the wrong type.
void ReadPipelineConfig(const std::string& path, RunOptions* options);

/// Which options a command line set explicitly; they win over the config file.
struct CommandLineSettings {
  bool mode = false;
  bool tracker_every_n_frames = false;
  bool window_size = false;
};

/// `options` holds the command line's values: reads the config file under them, keeping those
/// the command line set explicitly. Does nothing for an empty path.
void MergePipelineConfig(const std::string& path,
                         const CommandLineSettings& set,
                         RunOptions* options);

}  // namespace mbfuse
