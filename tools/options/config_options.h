// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mbfuse/runner/run.h"

namespace mbfuse {

/// The configuration options mbfuse_run and mbfuse_bench share: the config file, --set for any
/// declared option (runner/include/mbfuse/runner/option_table.h), the shortcuts for the common
/// ones, and the two listings.
struct ConfigCommandLine {
  std::string config;
  std::vector<std::string> settings;  ///< --set key=value, in order.
  std::string mode, init;
  int tracker_every = 0, window_size = -1;
  bool print_config = false, list_options = false;
};

/// Adds --config, --set, --print-config, --list-options and the shortcuts (--mode when
/// `with_mode`, --init, --tracker-every, --window-size).
void AddConfigOptions(CLI::App* app, ConfigCommandLine* c, bool with_mode);

/// The config file, then what the command line set explicitly (the shortcuts, then --set).
/// Throws std::runtime_error / std::invalid_argument naming the file or the key.
void ApplyCommandLine(const CLI::App& app, const ConfigCommandLine& c, RunOptions* options);

/// --list-options (the table of every option) or --print-config (the effective configuration,
/// as a config file) on stdout. Returns whether either was asked for: the program then ends.
bool PrintIfAsked(const ConfigCommandLine& c, const RunOptions& options);

}  // namespace mbfuse
