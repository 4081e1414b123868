// SPDX-License-Identifier: BSD-3-Clause
#include "cao_load.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace mbfuse::internal {
namespace {

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos)
    return "";
  return s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1);
}

std::vector<std::string> Split(const std::string& s, char separator) {
  std::vector<std::string> parts;
  size_t begin = 0;
  while (true) {
    const size_t end = s.find(separator, begin);
    parts.push_back(
        Trim(s.substr(begin, end == std::string::npos ? std::string::npos : end - begin)));
    if (end == std::string::npos)
      return parts;
    begin = end + 1;
  }
}

/// One number of t=[...] or tu=[...]; an angle may end in "deg" or "rad".
double ParseValue(std::string text, bool angle, const std::string& param) {
  double scale = 1.0;
  if (angle && text.size() > 3 && text.compare(text.size() - 3, 3, "deg") == 0) {
    scale = M_PI / 180.0;
    text = Trim(text.substr(0, text.size() - 3));
  } else if (angle && text.size() > 3 && text.compare(text.size() - 3, 3, "rad") == 0) {
    text = Trim(text.substr(0, text.size() - 3));
  }
  size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value))
    throw std::invalid_argument("'" + text + "' in " + param + " is not a number");
  return scale * value;
}

Eigen::Vector3d ParseVector(const std::string& param, size_t prefix, bool angle) {
  if (param.back() != ']')
    throw std::invalid_argument("expected " + param.substr(0, prefix) + "x;y;z], found " + param);
  const std::vector<std::string> values =
      Split(param.substr(prefix, param.size() - prefix - 1), ';');
  if (values.size() != 3)
    throw std::invalid_argument("expected three values separated by ';' in " + param);
  return {ParseValue(values[0], angle, param),
          ParseValue(values[1], angle, param),
          ParseValue(values[2], angle, param)};
}

}  // namespace

CaoLoad ParseCaoLoad(const std::string& line) {
  const size_t open = line.find("load(");
  const size_t close = line.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open)
    throw std::invalid_argument("expected load(\"file.cao\")");
  const std::vector<std::string> params = Split(line.substr(open + 5, close - open - 5), ',');
  const std::string& file = params.front();
  if (file.size() < 3 || file.front() != '"' || file.back() != '"')
    throw std::invalid_argument("expected load(\"file.cao\"), the file name in double quotes");
  CaoLoad out;
  out.path = file.substr(1, file.size() - 2);
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d tu = Eigen::Vector3d::Zero();
  for (size_t i = 1; i < params.size(); ++i) {
    const std::string& param = params[i];
    if (param.rfind("t=[", 0) == 0) {
      t = ParseVector(param, 3, false);
    } else if (param.rfind("tu=[", 0) == 0) {
      tu = ParseVector(param, 4, true);
    } else {
      throw std::invalid_argument("unknown placement '" + param + "' (expected t=[x;y;z] or " +
                                  "tu=[a;b;c])");
    }
  }
  out.placement.translation() = t;
  const double angle = tu.norm();
  if (angle > 0.0)
    out.placement.linear() = Eigen::AngleAxisd(angle, tu / angle).toRotationMatrix();
  return out;
}

}  // namespace mbfuse::internal
