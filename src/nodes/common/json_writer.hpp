// SPDX-License-Identifier: BSD-3-Clause
// One flat JSON object, written field by field: {"name": value, ...} with ", " between fields.
// Numbers as %.9g, a non-finite number as null; strings escaped (quote, backslash, control
// characters as \u00XX). The one JSON writer of the programs (dmp-monitor, dmp-rollout); header
// only, no dependencies.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace dmpfield::nodes {

class JsonWriter {
 public:
  JsonWriter() : text_("{") {}

  void field(const char* name, const std::string& value) {
    key(name);
    text_ += '"';
    for (const char c : value) {
      if (c == '"' || c == '\\') {
        text_ += '\\';
        text_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char escaped[8];
        std::snprintf(escaped, sizeof(escaped), "\\u%04x", static_cast<unsigned>(c));
        text_ += escaped;
      } else {
        text_ += c;
      }
    }
    text_ += '"';
  }

  void field(const char* name, double value) {
    key(name);
    if (!std::isfinite(value)) {
      text_ += "null";
      return;
    }
    char number[32];
    std::snprintf(number, sizeof(number), "%.9g", value);
    text_ += number;
  }

  void field(const char* name, long long value) {
    key(name);
    text_ += std::to_string(value);
  }

  // A list of numbers, null for a non-finite entry.
  void numbers(const char* name, const double* values, long long count) {
    key(name);
    text_ += '[';
    char number[32];
    for (long long i = 0; i < count; ++i) {
      if (i > 0) text_ += ", ";
      if (!std::isfinite(values[i])) {
        text_ += "null";
        continue;
      }
      std::snprintf(number, sizeof(number), "%.9g", values[i]);
      text_ += number;
    }
    text_ += ']';
  }

  // true or false (named apart so that a string literal never becomes a bool).
  void boolean(const char* name, bool value) {
    key(name);
    text_ += value ? "true" : "false";
  }

  // The object, closed.
  std::string finish() const { return text_ + "}"; }

 private:
  void key(const char* name) {
    if (text_.size() > 1) text_ += ", ";
    text_ += '"';
    text_ += name;
    text_ += "\": ";
  }

  std::string text_;
};

}  // namespace dmpfield::nodes
