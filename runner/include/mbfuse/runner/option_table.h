// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbfuse/runner/run.h"

namespace mbfuse {

/// One setting of a run, declared once (runner/src/option_declarations.cc): the config file, the
/// command line's --set, the ROS node's parameters, --list-options, the range check and the
/// generated table in docs/executables.md all read this declaration.
struct OptionDeclaration {
  std::string key;   ///< Dotted: section.name, mirroring the options structs (tracker.me_range_px).
  std::string type;  ///< "number", "integer", "flag" (0/1), "text" or "choice".
  std::string unit;  ///< "m", "s", "px", "deg", "rad", ... or "" (none).
  double min = 0.0, max = 0.0;       ///< Inclusive range of a number or integer.
  std::vector<std::string> choices;  ///< The values a choice takes.
  std::string doc;                   ///< One line.
  /// The value in `options`, as text that Set() reads back exactly.
  std::function<std::string(const RunOptions&)> get;
  /// Parses `text` into `options`. Throws std::invalid_argument saying what was expected.
  std::function<void(const std::string& text, RunOptions*)> set;

  /// The accepted values, for errors and listings: "[0, 1]", "0 or 1", "orb | sift".
  std::string Range() const;
};

/// Every declared option, in the order of the config file's sections.
const std::vector<OptionDeclaration>& OptionTable();

/// The declaration of `key`, or nullptr.
const OptionDeclaration* FindOption(const std::string& key);

/// Sets `key` to `text` in `options`. Throws std::invalid_argument naming the key for an unknown
/// key or a value of the wrong type or out of its range.
void SetOption(const std::string& key, const std::string& text, RunOptions* options);

/// Applies "key=value" settings in order (the command line's --set). Throws as SetOption, or
/// for a setting without '='.
void SetOptions(const std::vector<std::string>& settings, RunOptions* options);

/// Whether every declared option of `options` is within its range; else the first one that is
/// not, with its value and range, in *why.
bool OptionsInRange(const RunOptions& options, std::string* why);

/// The effective configuration as a config file (YAML) that ReadPipelineConfig reads back into
/// the same options: what --print-config writes, so that a run can be repeated exactly.
std::string ConfigAsYaml(const RunOptions& options);

/// The same as JSON, one object per section (report.json's "config").
nlohmann::json ConfigAsJson(const RunOptions& options);

/// The table of every option (key, default, unit, range, doc) as Markdown: --list-options, and
/// the generated section of docs/executables.md.
std::string OptionReferenceMarkdown();

}  // namespace mbfuse
