// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// A checked reader over a YAML configuration file: every node knows the file it came from and its
/// key path from the top (`dmp.n_basis`, `obstacles[1].position`), so every error names both.
///
/// Every error is a ConfigError whose message is one line:
/// @verbatim
///   <file>: <key path> = <value>: expected <what>         a bad value
///   <file>: <key path>: missing key (expected <what>)      a required key that is absent
///   <file>: <key path>: unknown key (expected one of: a, b, c)
///   <file>:<line>: YAML syntax error at column <c>: <what>
/// @endverbatim
/// Numbers must be finite; integers are written without a fraction or exponent; booleans are
/// `true` or `false`. A null value (`key:` with nothing after it) counts as an empty map or list
/// where one is expected and as a bad value where a scalar is expected.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace YAML {
class Node;
}

namespace dmpfield {

/// The one exception type of configuration errors: its what() is the one-line message of the
/// header comment of this file (file, key path, value, expectation). The programs print it and exit
/// with code 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;  ///< from the one-line message
};

/// The accepted range of a number and its wording in messages ("a number > 0"). Bounds are
/// inclusive except above().
class Range {
 public:
  static Range any();                            ///< every finite number
  static Range positive();                       ///< > 0
  static Range non_negative();                   ///< >= 0
  static Range at_least(double min);             ///< >= min
  static Range above(double min);                ///< > min
  static Range between(double min, double max);  ///< [min, max]

  /// True when value lies in the range (false for NaN except with any()).
  bool contains(double value) const;
  /// "" for any(), else " > 0", " >= 2", " in [0, 1]" (with a leading space).
  std::string describe() const;

 private:
  enum class Kind { kAny, kAtLeast, kAbove, kBetween };
  Range(Kind kind, double min, double max) : kind_(kind), min_(min), max_(max) {}
  Kind kind_;
  double min_;
  double max_;
};

/// The largest configuration file ConfigNode::load reads (bytes).
inline constexpr std::uintmax_t kMaxConfigFileBytes = std::uintmax_t{1} << 20;

/// One node of a parsed YAML document with its file and key path: a copyable handle (the
/// document is shared). Start-up code only: every call may allocate and every error throws
/// ConfigError with the message formats of the header comment of this file.
class ConfigNode {
 public:
  /// Passed as `size` to the vector getters: any number of entries >= 1.
  static constexpr int kAnySize = -1;

  /// Reads the file at path; `path` as given names it in every message. ConfigError when the file
  /// cannot be read, is not a regular file, is larger than kMaxConfigFileBytes or is not valid
  /// YAML.
  static ConfigNode load(const std::string& path);
  /// Parses YAML text; source names it in messages and its folder resolves relative paths.
  static ConfigNode parse(const std::string& text, const std::string& source);

  /// The file (or source name) the node came from, as given to load() or parse().
  const std::string& source() const { return source_; }
  /// Key path from the top (`dmp.n_basis`, `obstacles[1].position`), "" at the top level.
  const std::string& path() const { return path_; }
  /// This node's key path as written in messages: path(), or "top level".
  std::string where() const;
  /// The one-line rendering of the value used in messages (flow style, shortened past 80 chars;
  /// "(missing)" for a missing key, "null" for null).
  std::string value_text() const;

  bool defined() const;      ///< false for a missing key
  bool is_null() const;      ///< true for a key given with no value (`key:`)
  bool is_map() const;       ///< also true for null (an empty map)
  bool is_sequence() const;  ///< also true for null (an empty list)

  /// True when this node is a map holding key.
  bool has(const std::string& key) const;
  /// The value under key; a missing key gives an undefined node whose getters report it as
  /// missing. ConfigError when this node is neither a map nor null.
  ConfigNode operator[](const std::string& key) const;
  /// The entries of a list (none for null), with paths `path[i]`. ConfigError when this node is
  /// not a list.
  std::vector<ConfigNode> elements() const;
  /// The keys of a map in file order (none for null). ConfigError when this node is not a map or a
  /// key is not a plain scalar.
  std::vector<std::string> keys() const;
  /// ConfigError for the first key not in allowed, and for a key given twice. Requires a map.
  void reject_unknown_keys(std::initializer_list<const char*> allowed) const;
  /// As above, for a list of names built at run time.
  void reject_unknown_keys(const std::vector<std::string>& allowed) const;

  /// This node's value: a finite number in range. ConfigError when missing, of the wrong type or
  /// out of range (the same for the getters below).
  double as_number(const Range& range = Range::any()) const;
  /// An integer (no fraction or exponent) that fits an int, in range.
  int as_integer(const Range& range = Range::any()) const;
  /// A non-empty string.
  std::string as_string() const;
  /// `true` or `false`.
  bool as_boolean() const;
  /// A list of `size` numbers (kAnySize: at least one), each in range. size_of names the key
  /// that fixed the size, for the message ("as many as demo.start").
  Eigen::VectorXd as_vector(int size = kAnySize, const std::string& size_of = "",
                            const Range& range = Range::any()) const;
  /// A quaternion written [w, x, y, z] (scalar first): normalised when |q| is within 1e-5 of 1,
  /// else an error.
  Eigen::Quaterniond as_quaternion() const;
  /// The index in names of this node's string value; ConfigError listing names otherwise.
  int as_choice_index(const std::vector<std::string>& names) const;
  /// An enum from this node's name: options are {"name", value} pairs (name the type,
  /// as_choice<Mode>({...})).
  template <class Enum>
  Enum as_choice(std::initializer_list<std::pair<const char*, Enum>> options) const;

  /// The number under key, required: (*this)[key].as_number(range).
  double number(const std::string& key, const Range& range = Range::any()) const;
  /// The number under key, or `fallback` (not range-checked) when the key is absent.
  double number(const std::string& key, double fallback, const Range& range) const;
  /// The integer under key, required.
  int integer(const std::string& key, const Range& range = Range::any()) const;
  /// The integer under key, or `fallback` when the key is absent.
  int integer(const std::string& key, int fallback, const Range& range) const;
  /// The non-empty string under key, required.
  std::string string(const std::string& key) const;
  /// The non-empty string under key, or `fallback` when the key is absent.
  std::string string(const std::string& key, const std::string& fallback) const;
  /// The boolean under key, or `fallback` when the key is absent.
  bool boolean(const std::string& key, bool fallback) const;
  /// The list of numbers under key, required (as as_vector).
  Eigen::VectorXd vector(const std::string& key, int size = kAnySize,
                         const std::string& size_of = "") const;
  /// The quaternion [w, x, y, z] under key, required (as as_quaternion).
  Eigen::Quaterniond quaternion(const std::string& key) const;

  /// An enum from its name: options are {"name", value} pairs. Required (this form: name the
  /// type, choice<Mode>("mode", {...}), it cannot be deduced).
  template <class Enum>
  Enum choice(const std::string& key,
              std::initializer_list<std::pair<const char*, Enum>> options) const;
  /// As above, with `fallback` when the key is absent.
  template <class Enum>
  Enum choice(const std::string& key, Enum fallback,
              std::initializer_list<std::pair<const char*, Enum>> options) const;

  /// A path given under key, resolved against the folder of the configuration file when relative.
  std::string file_path(const std::string& key) const;
  /// As file_path, with `fallback` (resolved the same way) when the key is absent.
  std::string file_path(const std::string& key, const std::string& fallback) const;
  /// A path resolved against the folder of the configuration file when relative.
  std::string resolve_path(const std::string& path) const;
  /// As file_path, for a file the program will read: when it exists, it must be a regular file
  /// (not a device, pipe or folder) of at most max_bytes, else ConfigError. A missing file is left
  /// to the reader to report.
  std::string input_file(const std::string& key, std::uintmax_t max_bytes) const;

  /// Throws ConfigError "`source`: `path` = `value`: expected `expected`" (or "missing key").
  [[noreturn]] void fail(const std::string& expected) const;
  /// Throws ConfigError "`source`: `path`: `message`" (no value, the message says it all).
  [[noreturn]] void fail_with(const std::string& message) const;

  /// Runs f() and turns a std::invalid_argument or std::runtime_error from the library (parameter
  /// or demonstration validation) into ConfigError "`source`: `path`: `its message`"; a
  /// ConfigError passes unchanged.
  template <class F>
  auto checked(F&& f) const -> decltype(f());

 private:
  ConfigNode(std::shared_ptr<const YAML::Node> node, std::string source, std::string path);
  const YAML::Node& node() const { return *node_; }
  [[noreturn]] void rethrow_library_error(const std::exception& error) const;

  std::shared_ptr<const YAML::Node> node_;
  std::string source_;
  std::string path_;
};

template <class Enum>
Enum ConfigNode::as_choice(std::initializer_list<std::pair<const char*, Enum>> options) const {
  std::vector<std::string> names;
  for (const auto& option : options) names.emplace_back(option.first);
  return (options.begin() + as_choice_index(names))->second;
}

template <class Enum>
Enum ConfigNode::choice(const std::string& key,
                        std::initializer_list<std::pair<const char*, Enum>> options) const {
  return (*this)[key].as_choice(options);
}

template <class Enum>
Enum ConfigNode::choice(const std::string& key, Enum fallback,
                        std::initializer_list<std::pair<const char*, Enum>> options) const {
  return has(key) ? choice(key, options) : fallback;
}

template <class F>
auto ConfigNode::checked(F&& f) const -> decltype(f()) {
  try {
    return f();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& error) {
    rethrow_library_error(error);
  } catch (const std::runtime_error& error) {
    rethrow_library_error(error);
  }
}

}  // namespace dmpfield
