// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/geometry/yaml_file.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>

namespace mbfuse {
namespace {

bool IsPlainChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '+' ||
         c == '-' || c == '/';
}

/// Consumes one scalar at `i`: a quoted string or a plain word. False if there is none.
bool SkipScalar(const std::string& line, size_t* i) {
  if (*i < line.size() && (line[*i] == '"' || line[*i] == '\'')) {
    const char quote = line[*i];
    const size_t close = line.find(quote, *i + 1);
    if (close == std::string::npos || line.find('\\', *i + 1) < close)
      return false;
    *i = close + 1;
    return true;
  }
  const size_t begin = *i;
  while (*i < line.size() && IsPlainChar(line[*i])) ++*i;
  return *i > begin;
}

void SkipSpaces(const std::string& line, size_t* i) {
  while (*i < line.size() && (line[*i] == ' ' || line[*i] == '\t')) ++*i;
}

/// What a line of the subset is: blank or a comment, "key:" that opens a section or list (a tag
/// such as !!opencv-matrix may follow), "key: scalar" or "key: [scalar, ...]", or "- scalar", each
/// with an optional comment.
enum class YamlLine { kInvalid, kNothing, kOpenKey, kKeyValue, kListItem };

YamlLine ClassifyYamlLine(const std::string& line) {
  size_t i = 0;
  SkipSpaces(line, &i);
  YamlLine kind = YamlLine::kNothing;
  if (i + 1 < line.size() && line[i] == '-' && line[i + 1] == ' ') {
    i += 2;
    SkipSpaces(line, &i);
    if (!SkipScalar(line, &i))
      return YamlLine::kInvalid;
    kind = YamlLine::kListItem;
  } else if (i < line.size() && line[i] != '#') {
    if (!std::isalpha(static_cast<unsigned char>(line[i])) && line[i] != '_')
      return YamlLine::kInvalid;
    while (i < line.size() && (IsPlainChar(line[i]) && line[i] != '/')) ++i;
    if (i >= line.size() || line[i] != ':')
      return YamlLine::kInvalid;
    ++i;
    SkipSpaces(line, &i);
    kind = YamlLine::kKeyValue;
    if (i < line.size() && line[i] == '[') {
      ++i;
      SkipSpaces(line, &i);
      while (i < line.size() && line[i] != ']') {
        if (!SkipScalar(line, &i))
          return YamlLine::kInvalid;
        SkipSpaces(line, &i);
        if (i < line.size() && line[i] == ',') {
          ++i;
          SkipSpaces(line, &i);
        } else if (i >= line.size() || line[i] != ']') {
          return YamlLine::kInvalid;
        }
      }
      if (i >= line.size())
        return YamlLine::kInvalid;
      ++i;
    } else if (line.compare(i, 2, "!!") == 0) {
      i += 2;
      if (!SkipScalar(line, &i))
        return YamlLine::kInvalid;
      kind = YamlLine::kOpenKey;
    } else if (i == line.size() || line[i] == '#') {
      kind = YamlLine::kOpenKey;
    } else if (!SkipScalar(line, &i)) {
      return YamlLine::kInvalid;
    }
  }
  SkipSpaces(line, &i);
  return i == line.size() || line[i] == '#' ? kind : YamlLine::kInvalid;
}

/// The subset of YAML these files use (what OpenCV writes and people type): an optional %YAML
/// directive first, "---" alone, and ClassifyYamlLine lines in printable ASCII, indented with
/// spaces. A "- value" item must sit under a "key:" line, indented deeper, and in line with the
/// items before it: OpenCV 4.6 hangs on lists indented otherwise (found by fuzzing).
void CheckSimpleYaml(const std::string& yaml, const std::string& path, const std::string& what) {
  std::istringstream lines(yaml);
  std::string line;
  int open_key_indent = -1;  // Of the last "key:" line that a list may follow.
  int item_indent = -1;      // Of the current list's items.
  for (int number = 1; std::getline(lines, line); ++number) {
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    const bool printable = std::all_of(
        line.begin(), line.end(), [](char c) { return c == '\t' || (c >= ' ' && c <= '~'); });
    const bool directive =
        number == 1 && (line.rfind("%YAML:1.", 0) == 0 || line.rfind("%YAML 1.", 0) == 0);
    const bool marker =
        line.rfind("---", 0) == 0 && line.find_first_not_of(" \t", 3) == std::string::npos;
    const int indent = static_cast<int>(std::min(line.find_first_not_of(' '), line.size()));
    const YamlLine kind = printable && !directive && !marker && line[indent] != '\t'
                              ? ClassifyYamlLine(line)
                              : YamlLine::kNothing;
    bool valid = printable && kind != YamlLine::kInvalid;
    if (kind == YamlLine::kListItem) {
      valid = valid && open_key_indent >= 0 && indent > open_key_indent &&
              (item_indent < 0 || indent == item_indent);
      item_indent = indent;
    } else if (kind == YamlLine::kOpenKey || kind == YamlLine::kKeyValue) {
      open_key_indent = kind == YamlLine::kOpenKey ? indent : -1;
      item_indent = -1;
    } else if (printable && !directive && !marker && line[indent] == '\t') {
      valid = false;
    }
    if (!valid) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": the " + what +
                               " line is not 'key: value', 'key: [a, b]', 'key:' or a '- value' "
                               "under its key");
    }
  }
}

}  // namespace

cv::FileStorage OpenYamlFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open the " + what);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  // OpenCV 4.6's parser loops forever on some malformed documents (found by fuzzing; the smallest:
  // "---t:0\nx: -\n." with no final newline), so it is handed only the simple YAML these files
  // are written in, and a last line gets its newline.
  CheckSimpleYaml(yaml, path, what);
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
