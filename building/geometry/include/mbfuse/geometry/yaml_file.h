// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

namespace mbfuse {

/// Reads a YAML file with yaml-cpp: what people type, and what OpenCV's FileStorage writes (its
/// "%YAML:1.0" first line, which is not YAML's own spelling, is accepted). yaml-cpp parses in one
/// pass with a bounded nesting depth, so no input can make it loop (OpenCV 4.6's parser, used
/// before, looped forever on some malformed files that fuzzing found).
/// @returns the document's top-level map, or a null node for an empty file (no key is found in it).
/// @throws std::runtime_error naming the file (and `what` it was meant to be), with the line
/// where yaml-cpp stopped, if it cannot be read or parsed, or if its top level is not a map.
YAML::Node ReadYamlFile(const std::string& path, const std::string& what);

/// A scalar as a finite number (integers too); nullopt for anything else (a list, a word, NaN).
std::optional<double> YamlNumber(const YAML::Node& node);
/// A scalar as a whole number within int; nullopt for anything else (3.5, 1e3, a word).
std::optional<int> YamlInteger(const YAML::Node& node);

}  // namespace mbfuse
