// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/geometry/yaml_file.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>

namespace mbfuse {

cv::FileStorage OpenYamlFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open the " + what);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  // OpenCV 4.6's parser loops forever on some malformed documents (found by fuzzing; the smallest:
  // "---t:0\nx: -\n." with no final newline). Both ingredients are refused or repaired first: a
  // line that starts with "---" glued to more text (in YAML, "---" marks a document only when a
  // space or the line's end follows), and a last line without its newline.
  std::istringstream lines(yaml);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.rfind("---", 0) == 0 && line.size() > 3 && line[3] != ' ' && line[3] != '\t' &&
        line[3] != '\r') {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": the " + what +
                               " has '---' followed by text; a YAML document marker stands alone");
    }
  }
  if (!yaml.empty() && yaml.back() != '\n')
    yaml += '\n';
  // OpenCV's reader insists on its directive; hand-written files often lack it.
  if (yaml.rfind("%YAML", 0) != 0)
    yaml = "%YAML:1.0\n" + yaml;
  cv::FileStorage fs;
  try {
    if (!fs.open(yaml,
                 cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML)) {
      throw std::runtime_error(path + ": cannot parse the " + what);
    }
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": the " + what + " is not valid YAML (" + e.msg + ")");
  } catch (const std::length_error& e) {
    // OpenCV's parser lets this out for some malformed documents (found by fuzzing).
    throw std::runtime_error(path + ": the " + what + " is not valid YAML (" + e.what() + ")");
  }
  // Looking a key up in a document that is a list or a scalar throws OpenCV's own exception (found
  // by the fuzz harnesses camera_yaml and pipeline_config); an empty document has no keys.
  if (!fs.root().isMap() && !fs.root().isNone())
    throw std::runtime_error(path + ": the " + what + " must hold 'key: value' lines");
  return fs;
}

}  // namespace mbfuse
