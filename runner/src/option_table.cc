// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/option_table.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "option_group.h"

namespace mbfuse {
namespace option_text {

std::string Format(double value) {
  // The shortest text that reads back as the same double: 0.3, not 0.29999999999999999.
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(text, sizeof(text), "%.*g", digits, value);
    if (std::strtod(text, nullptr) == value)
      break;
  }
  return text;
}
std::string Format(int64_t value) { return std::to_string(value); }
std::string Format(uint64_t value) { return std::to_string(value); }

double ParseNumber(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value))
    throw std::invalid_argument("expected a finite number, not '" + text + "'");
  return value;
}

int64_t ParseInteger(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    throw std::invalid_argument("expected an integer, not '" + text + "'");
  return value;
}

bool ParseFlag(const std::string& text) {
  if (text == "1" || text == "true")
    return true;
  if (text == "0" || text == "false")
    return false;
  throw std::invalid_argument("expected 0 or 1, not '" + text + "'");
}

}  // namespace option_text

std::string RangeText(double min, double max) {
  const auto bound = [](double v) {
    return std::isinf(v) ? std::string(v < 0 ? "-inf" : "inf") : option_text::Format(v);
  };
  return "[" + bound(min) + ", " + bound(max) + "]";
}

std::string ChoicesText(const std::vector<std::string>& choices) {
  std::string text;
  for (const std::string& c : choices) text += (text.empty() ? "" : " | ") + c;
  return text;
}

std::string OptionDeclaration::Range() const {
  if (type == "flag")
    return "0 or 1";
  if (type == "choice")
    return ChoicesText(choices);
  if (type == "text")
    return "text";
  return RangeText(min, max);
}

const std::vector<OptionDeclaration>& OptionTable() {
  // Built once, never changed: a constant, like the declarations it holds.
  static const std::vector<OptionDeclaration> table = [] {
    std::vector<OptionDeclaration> declared;
    DeclareOptions(&declared);
    return declared;
  }();
  return table;
}

const OptionDeclaration* FindOption(const std::string& key) {
  for (const OptionDeclaration& d : OptionTable()) {
    if (d.key == key)
      return &d;
  }
  return nullptr;
}

void SetOption(const std::string& key, const std::string& text, RunOptions* options) {
  const OptionDeclaration* d = FindOption(key);
  if (!d)
    throw std::invalid_argument("unknown option '" + key +
                                "' (mbfuse_run --list-options lists them)");
  try {
    d->set(text, options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("'" + key + "': " + e.what());
  }
}

void SetOptions(const std::vector<std::string>& settings, RunOptions* options) {
  for (const std::string& setting : settings) {
    const size_t equals = setting.find('=');
    if (equals == std::string::npos)
      throw std::invalid_argument("--set '" + setting + "': expected key=value");
    SetOption(setting.substr(0, equals), setting.substr(equals + 1), options);
  }
}

bool OptionsInRange(const RunOptions& options, std::string* why) {
  for (const OptionDeclaration& d : OptionTable()) {
    RunOptions copy = options;
    try {
      d.set(d.get(options), &copy);
    } catch (const std::invalid_argument& e) {
      if (why)
        *why = "'" + d.key + "': " + e.what();
      return false;
    }
  }
  return true;
}

namespace {

std::vector<std::string> Parts(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream in(key);
  for (std::string part; std::getline(in, part, '.');) parts.push_back(part);
  return parts;
}

bool Quoted(const OptionDeclaration& d) { return d.type == "text" || d.type == "choice"; }

}  // namespace

std::string ConfigAsYaml(const RunOptions& options) {
  std::string out =
      "# mbfuse effective configuration: every option's value in this run (--config reads it "
      "back).\n";
  std::vector<std::string> open;  // The sections the previous key was in.
  for (const OptionDeclaration& d : OptionTable()) {
    const std::vector<std::string> parts = Parts(d.key);
    size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common])
      ++common;
    open.resize(common);
    for (size_t i = common; i + 1 < parts.size(); ++i) {
      out += std::string(2 * i, ' ') + parts[i] + ":\n";
      open.push_back(parts[i]);
    }
    const std::string value = d.get(options);
    out += std::string(2 * (parts.size() - 1), ' ') + parts.back() + ": " +
           (Quoted(d) ? "\"" + value + "\"" : value) + "\n";
  }
  return out;
}

nlohmann::json ConfigAsJson(const RunOptions& options) {
  nlohmann::json out = nlohmann::json::object();
  for (const OptionDeclaration& d : OptionTable()) {
    nlohmann::json* node = &out;
    const std::vector<std::string> parts = Parts(d.key);
    for (size_t i = 0; i + 1 < parts.size(); ++i) node = &(*node)[parts[i]];
    const std::string value = d.get(options);
    if (Quoted(d))
      (*node)[parts.back()] = value;
    else if (d.type == "number")
      (*node)[parts.back()] = option_text::ParseNumber(value);
    else
      (*node)[parts.back()] = option_text::ParseInteger(value);
  }
  return out;
}

std::string OptionReferenceMarkdown() {
  const RunOptions defaults;
  std::string out = "| key | default | unit | range | what it is |\n|---|---|---|---|---|\n";
  for (const OptionDeclaration& d : OptionTable()) {
    std::string range = d.Range();
    for (size_t at = range.find('|'); at != std::string::npos; at = range.find('|', at + 2))
      range.replace(at, 1, "\\|");  // A bar inside a table cell.
    out += "| `" + d.key + "` | " + d.get(defaults) + " | " + d.unit + " | " + range + " | " +
           d.doc + " |\n";
  }
  return out;
}

}  // namespace mbfuse
