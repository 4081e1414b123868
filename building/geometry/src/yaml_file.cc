// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/geometry/yaml_file.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mbfuse {

YAML::Node ReadYamlFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(path + ": cannot open the " + what);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  // OpenCV writes "%YAML:1.0"; YAML spells its directive "%YAML 1.0", and yaml-cpp refuses the
  // other. The line is blanked, not removed, so that yaml-cpp's line numbers stay the file's.
  if (yaml.rfind("%YAML:", 0) == 0)
    yaml.replace(0, yaml.find('\n') == std::string::npos ? yaml.size() : yaml.find('\n'), "");
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    // yaml-cpp counts lines and columns from 0; editors from 1.
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": the " + what +
                             " is not valid YAML (" + e.msg + ")");
  }
  if (!root.IsMap() && !root.IsNull())
    throw std::runtime_error(path + ": the " + what + " must hold 'key: value' lines");
  return root;
}

namespace {

/// The scalar read as a T, if the whole of it is one (std::stod would take "3abc" and "0x1p3").
template <typename T>
std::optional<T> ReadWholeScalar(const YAML::Node& node) {
  if (!node.IsScalar())
    return std::nullopt;
  std::istringstream in(node.Scalar());
  in.imbue(std::locale::classic());
  T value{};
  if (!(in >> value) || !(in >> std::ws).eof())
    return std::nullopt;
  return value;
}

}  // namespace

std::optional<double> YamlNumber(const YAML::Node& node) {
  const std::optional<double> value = ReadWholeScalar<double>(node);
  return value && std::isfinite(*value) ? value : std::nullopt;
}

std::optional<int> YamlInteger(const YAML::Node& node) {
  const std::optional<long long> value = ReadWholeScalar<long long>(node);
  if (!value || *value < std::numeric_limits<int>::min() ||
      *value > std::numeric_limits<int>::max())
    return std::nullopt;
  return static_cast<int>(*value);
}

}  // namespace mbfuse
