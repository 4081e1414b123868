// SPDX-License-Identifier: BSD-3-Clause
// A value other than the default for any declared option (runner/option_table.h), for tests that
// walk the table through the config file, the command line and the ROS node.
#pragma once

#include <cmath>
#include <string>

#include "mbfuse/runner/option_table.h"

namespace mbfuse::testing {

/// Within the option's range, and different from its value in `defaults`.
inline std::string NonDefaultValue(const OptionDeclaration& d, const RunOptions& defaults) {
  const std::string now = d.get(defaults);
  if (d.type == "flag")
    return now == "1" ? "0" : "1";
  if (d.type == "choice") {
    for (const std::string& c : d.choices) {
      if (c != now)
        return c;
    }
  }
  if (d.type == "integer") {
    const long long v = std::stoll(now);
    return std::to_string(static_cast<double>(v) + 1 <= d.max ? v + 1 : v - 1);
  }
  const double v = std::stod(now);
  double changed = std::isinf(d.max) ? (v == 0 ? 0.25 : v * 1.5) : (v + d.max) / 2;
  if (changed == v || changed > d.max)
    changed = (v + d.min) / 2;
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", changed);
  // As the table writes it (the shortest text of the same double).
  RunOptions written = defaults;
  d.set(text, &written);
  return d.get(written);
}

}  // namespace mbfuse::testing
