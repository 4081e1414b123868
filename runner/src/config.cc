// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/config.h"

#include <filesystem>
#include <map>
#include <stdexcept>

#include "mbfuse/geometry/yaml_file.h"
#include "mbfuse/runner/option_table.h"

namespace mbfuse {
namespace {

/// Keys of earlier config files that moved when the sections came to mirror the structs.
const char* MovedTo(const std::string& key) {
  static const std::map<std::string, const char*> moved = {
      {"motion_prior_sigma_m_per_s", "motion_prior.sigma_m_per_s"},
      {"motion_prior_sigma_rad_per_s", "motion_prior.sigma_rad_per_s"},
      {"motion_prior_baseline_s", "motion_prior.baseline_s"},
      {"tracker.depth_min_agreement", "tracker.depth_check.min_agreement"},
      {"tracker.depth_check", "tracker.depth_check.enabled"},
      {"absolute_covariance_scale",
       "fuser.absolute_correlation_time_s, a model of the tracker's "
       "correlated errors instead of a scale"}};
  const auto it = moved.find(key);
  return it == moved.end() ? nullptr : it->second;
}

/// Whether some declared key lies under `section` (then a map there is a section, not a value).
bool IsSection(const std::string& section) {
  for (const OptionDeclaration& d : OptionTable()) {
    if (d.key.compare(0, section.size() + 1, section + ".") == 0)
      return true;
  }
  return false;
}

void Apply(const std::string& path,
           const std::string& section,
           const YAML::Node& node,
           RunOptions* options) {
  if (node.IsNull())
    return;  // An empty file or section sets nothing.
  if (!node.IsMap()) {
    throw std::runtime_error(path + ": '" + (section.empty() ? "the file" : section) +
                             "' must hold 'key: value' lines");
  }
  for (const auto& entry : node) {
    const std::string name = entry.first.IsScalar() ? entry.first.Scalar() : std::string();
    const std::string key = section.empty() ? name : section + "." + name;
    const YAML::Node& value = entry.second;
    if (IsSection(key) && (value.IsMap() || value.IsNull() || !MovedTo(key))) {
      Apply(path, key, value, options);
      continue;
    }
    if (!FindOption(key)) {
      const char* moved = MovedTo(key);
      throw std::runtime_error(path + ": unknown key '" + key + "'" +
                               (moved ? std::string(" (now '") + moved + "')" : ""));
    }
    if (!value.IsScalar())
      throw std::runtime_error(path + ": '" + key + "': expected a value, not a list or section");
    try {
      SetOption(key, value.Scalar(), options);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
  }
}

}  // namespace

void ReadPipelineConfig(const std::string& path, RunOptions* options) {
  Apply(path, "", ReadYamlFile(path, "pipeline config"), options);
}

std::string ReadSensorConfig(const std::string& sequence, RunOptions* options) {
  std::error_code error;
  const std::filesystem::path path = std::filesystem::path(sequence) / "sensor.yaml";
  if (sequence.empty() || !std::filesystem::is_regular_file(path, error))
    return "";
  ReadPipelineConfig(path.string(), options);
  return path.string();
}

void ApplyConfig(const std::string& path,
                 const std::vector<std::string>& command_line,
                 RunOptions* options) {
  if (!path.empty())
    ReadPipelineConfig(path, options);
  SetOptions(command_line, options);
}

}  // namespace mbfuse
