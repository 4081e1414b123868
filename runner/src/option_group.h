// SPDX-License-Identifier: BSD-3-Clause
// How option_declarations.cc declares the options of one options struct: a Group is the struct's
// section of the table, and Add() one of its members.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "mbfuse/runner/option_table.h"

namespace mbfuse::option_text {

/// Exact text of a value (numbers round-trip: 17 significant digits).
std::string Format(double value);
std::string Format(int64_t value);
std::string Format(uint64_t value);
/// Parses the whole of `text`; throws std::invalid_argument saying what was expected.
double ParseNumber(const std::string& text);
int64_t ParseInteger(const std::string& text);
bool ParseFlag(const std::string& text);

}  // namespace mbfuse::option_text

namespace mbfuse {

constexpr double kUnbounded = std::numeric_limits<double>::infinity();

/// "[min, max]" and "a | b | c", for errors and the table (option_table.cc).
std::string RangeText(double min, double max);
std::string ChoicesText(const std::vector<std::string>& choices);

/// The options of one struct S, reached from RunOptions by `at`, under a key prefix.
template <typename S>
class OptionGroup {
 public:
  using Access = std::function<S&(RunOptions&)>;

  OptionGroup(std::string prefix, Access at, std::vector<OptionDeclaration>* table)
      : prefix_(std::move(prefix)), at_(std::move(at)), table_(table) {}

  /// A member that is a number, an integer or a flag, in [min, max] (flags ignore the range).
  template <typename T>
  OptionGroup& Add(
      const char* name, T S::*member, const char* unit, double min, double max, const char* doc) {
    OptionDeclaration d = Declaration(name, unit, doc);
    d.min = min;
    d.max = max;
    const Access at = at_;
    if constexpr (std::is_same_v<T, bool>) {
      d.type = "flag";
      d.get = [at, member](const RunOptions& o) {
        return std::string(Field(at, member, o) ? "1" : "0");
      };
      d.set = [at, member](const std::string& text, RunOptions* o) {
        at(*o).*member = option_text::ParseFlag(text);
      };
    } else if constexpr (std::is_floating_point_v<T>) {
      d.type = "number";
      d.get = [at, member](const RunOptions& o) {
        return option_text::Format(static_cast<double>(Field(at, member, o)));
      };
      d.set = [at, member, min, max](const std::string& text, RunOptions* o) {
        const double value = option_text::ParseNumber(text);
        if (!(value >= min && value <= max))
          throw std::invalid_argument(text + " is outside " + RangeText(min, max));
        at(*o).*member = static_cast<T>(value);
      };
    } else {
      static_assert(std::is_integral_v<T>, "numbers, integers and flags only");
      d.type = "integer";
      d.get = [at, member](const RunOptions& o) {
        if constexpr (std::is_unsigned_v<T>)
          return option_text::Format(static_cast<uint64_t>(Field(at, member, o)));
        else
          return option_text::Format(static_cast<int64_t>(Field(at, member, o)));
      };
      d.set = [at, member, min, max](const std::string& text, RunOptions* o) {
        const int64_t value = option_text::ParseInteger(text);
        if (!(static_cast<double>(value) >= min && static_cast<double>(value) <= max))
          throw std::invalid_argument(text + " is outside " + RangeText(min, max));
        at(*o).*member = static_cast<T>(value);
      };
    }
    table_->push_back(std::move(d));
    return *this;
  }

  /// A member that is one of `choices` (a string), or an enum with `parse` and `print`.
  template <typename T>
  OptionGroup& Choice(const char* name,
                      T S::*member,
                      std::vector<std::string> choices,
                      std::function<T(const std::string&)> parse,
                      std::function<std::string(const T&)> print,
                      const char* doc) {
    OptionDeclaration d = Declaration(name, "", doc);
    d.type = "choice";
    d.choices = choices;
    const Access at = at_;
    d.get = [at, member, print](const RunOptions& o) { return print(Field(at, member, o)); };
    d.set = [at, member, parse, choices](const std::string& text, RunOptions* o) {
      bool known = false;
      for (const std::string& c : choices) known = known || c == text;
      if (!known)
        throw std::invalid_argument("'" + text + "' is not one of " + ChoicesText(choices));
      at(*o).*member = parse(text);
    };
    table_->push_back(std::move(d));
    return *this;
  }

  /// A text member with one of `choices`.
  OptionGroup& Choice(const char* name,
                      std::string S::*member,
                      std::vector<std::string> choices,
                      const char* doc) {
    return Choice<std::string>(
        name,
        member,
        std::move(choices),
        [](const std::string& s) { return s; },
        [](const std::string& s) { return s; },
        doc);
  }

 private:
  template <typename T>
  static const T& Field(const Access& at, T S::*member, const RunOptions& o) {
    // The accessor is the setter's too, so it takes a non-const RunOptions; reading through it
    // changes nothing.
    return at(const_cast<RunOptions&>(o)).*member;
  }

  OptionDeclaration Declaration(const char* name, const char* unit, const char* doc) const {
    OptionDeclaration d;
    d.key = prefix_.empty() ? name : prefix_ + "." + name;
    d.unit = unit;
    d.doc = doc;
    return d;
  }

  std::string prefix_;
  Access at_;
  std::vector<OptionDeclaration>* table_;
};

/// Adds every declared option to `table` (option_declarations.cc).
void DeclareOptions(std::vector<OptionDeclaration>* table);
// The parts, in the order of the file's sections (option_declarations.cc,
// option_declarations_frontends.cc).
void DeclareOdometryOptions(std::vector<OptionDeclaration>* table);
void DeclareTrackerOptions(std::vector<OptionDeclaration>* table);
void DeclareTrackerDepthCheck(std::vector<OptionDeclaration>* table);
void DeclareLocalizationOptions(std::vector<OptionDeclaration>* table);
void DeclareLocalizerDepth(std::vector<OptionDeclaration>* table);
void DeclareRelocalizationOptions(std::vector<OptionDeclaration>* table);

}  // namespace mbfuse
