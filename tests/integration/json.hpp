// SPDX-License-Identifier: BSD-3-Clause
// A reader for the flat JSON objects that dmp-monitor and tools/launch print: one object whose
// values are numbers, strings, true, false or null (no nesting).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "test_support.hpp"

namespace dmpfield::test {

class FlatJson {
 public:
  // Parses text; fails the current test (printing the text) when it is not one flat object.
  explicit FlatJson(const std::string& text) : text_(text) {
    skip_space();
    expect('{');
    skip_space();
    if (peek() == '}') {
      ++at_;
    } else {
      while (true) {
        skip_space();
        const std::string key = string_literal();
        skip_space();
        expect(':');
        skip_space();
        read_value(key);
        skip_space();
        if (peek() == ',') {
          ++at_;
          continue;
        }
        expect('}');
        break;
      }
    }
    skip_space();
    if (at_ != text_.size()) bad("text after the object");
  }

  bool has(const std::string& key) const {
    return numbers_.count(key) + strings_.count(key) + nulls_.count(key) > 0;
  }
  bool is_null(const std::string& key) const { return nulls_.count(key) > 0; }

  // The number under key (true/false read as 1/0); fails the test when key is not a number.
  double number(const std::string& key) const {
    const auto it = numbers_.find(key);
    if (it == numbers_.end()) {
      std::fprintf(stderr, "JSON key '%s' is not a number in %s\n", key.c_str(), text_.c_str());
      fail();
    }
    return it->second;
  }

  // The string under key; fails the test when key is not a string.
  std::string text(const std::string& key) const {
    const auto it = strings_.find(key);
    if (it == strings_.end()) {
      std::fprintf(stderr, "JSON key '%s' is not a string in %s\n", key.c_str(), text_.c_str());
      fail();
    }
    return it->second;
  }

 private:
  char peek() const { return at_ < text_.size() ? text_[at_] : '\0'; }

  void skip_space() {
    while (at_ < text_.size() && (text_[at_] == ' ' || text_[at_] == '\n' || text_[at_] == '\t'))
      ++at_;
  }

  void bad(const char* what) const {
    std::fprintf(stderr, "not a flat JSON object (%s at offset %zu): %s\n", what, at_,
                 text_.c_str());
    fail();
  }

  void expect(char c) {
    if (peek() != c) bad("unexpected character");
    ++at_;
  }

  std::string string_literal() {
    expect('"');
    std::string value;
    while (peek() != '"') {
      if (peek() == '\0') bad("unterminated string");
      if (peek() == '\\') {
        ++at_;
        if (peek() == 'u') {
          value += static_cast<char>(std::strtol(text_.substr(at_ + 1, 4).c_str(), nullptr, 16));
          at_ += 5;
          continue;
        }
      }
      value += text_[at_++];
    }
    ++at_;
    return value;
  }

  void read_value(const std::string& key) {
    if (peek() == '"') {
      strings_[key] = string_literal();
    } else if (text_.compare(at_, 4, "null") == 0) {
      nulls_[key] = true;
      at_ += 4;
    } else if (text_.compare(at_, 4, "true") == 0) {
      numbers_[key] = 1.0;
      at_ += 4;
    } else if (text_.compare(at_, 5, "false") == 0) {
      numbers_[key] = 0.0;
      at_ += 5;
    } else {
      const char* start = text_.c_str() + at_;
      char* end = nullptr;
      const double value = std::strtod(start, &end);
      if (end == start || !std::isfinite(value)) bad("bad value");
      numbers_[key] = value;
      at_ += static_cast<std::size_t>(end - start);
    }
  }

  std::string text_;
  std::size_t at_ = 0;
  std::map<std::string, double> numbers_;
  std::map<std::string, std::string> strings_;
  std::map<std::string, bool> nulls_;
};

}  // namespace dmpfield::test
