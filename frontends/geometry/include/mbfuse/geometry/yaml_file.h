// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include <opencv2/core/persistence.hpp>

namespace mbfuse {

/// Opens a YAML file with OpenCV's FileStorage, accepting hand-written files that lack OpenCV's
/// "%YAML:1.0" directive. Throws std::runtime_error naming the file (and `what` it was meant to
/// be) if it cannot be read or parsed, or if its top level is not a map of keys. An empty file is
/// accepted: its root is none (no key is found in it; FileNode::keys() must not be called on it).
cv::FileStorage OpenYamlFile(const std::string& path, const std::string& what);

}  // namespace mbfuse
