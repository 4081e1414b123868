// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "mbfuse/runner/run.h"

namespace mbfuse {

/// Reads a pipeline config (YAML; `config/pipeline.yaml` documents the common keys, and
/// `mbfuse_run --list-options` every one) into `options`, changing only the keys present. Its
/// sections mirror the options structs (option_table.h). Throws std::runtime_error naming the file
/// and the key for an unknown key or a value of the wrong type or out of its range.
void ReadPipelineConfig(const std::string& path, RunOptions* options);

/// The sensor file a recording carries, `<sequence>/sensor.yaml`: a pipeline config (its sensor's
/// noise, e.g. `odometry.depth_sigma_coefficient`; mbfuse_gen writes it) read before --config
/// and --set, which win over it. Returns its path, or "" where the sequence has none (or is not
/// a folder).
std::string ReadSensorConfig(const std::string& sequence, RunOptions* options);

/// The config file first (none for an empty path), then the command line's "key=value"
/// settings over it, in order: what was given explicitly wins.
void ApplyConfig(const std::string& path,
                 const std::vector<std::string>& command_line,
                 RunOptions* options);

}  // namespace mbfuse
