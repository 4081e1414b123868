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
