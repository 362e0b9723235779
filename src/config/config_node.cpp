// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/config_node.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace dmpfield {
namespace {

constexpr std::size_t kMaxValueText = 80;
constexpr double kQuaternionNormTolerance = 1e-5;

std::string format_number(double value) {
  std::ostringstream text;
  text.precision(10);
  text << value;
  return text.str();
}

// Strict parse of a whole scalar as one finite number (no trailing characters).
bool parse_finite(const std::string& text, double& value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  return *end == '\0' && errno != ERANGE && std::isfinite(value);
}

bool parse_integer(const std::string& text, long long& value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtoll(text.c_str(), &end, 10);
  return *end == '\0' && errno != ERANGE;
}

std::string join(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  return text;
}

std::string shortened(std::string text) {
  text = one_line(std::move(text));
  if (text.size() > kMaxValueText) text = text.substr(0, kMaxValueText - 3) + "...";
  return text;
}

}  // namespace

Range Range::any() { return Range(Kind::kAny, 0.0, 0.0); }
Range Range::positive() { return above(0.0); }
Range Range::non_negative() { return at_least(0.0); }
Range Range::at_least(double min) { return Range(Kind::kAtLeast, min, 0.0); }
Range Range::above(double min) { return Range(Kind::kAbove, min, 0.0); }
Range Range::between(double min, double max) { return Range(Kind::kBetween, min, max); }

bool Range::contains(double value) const {
  switch (kind_) {
    case Kind::kAny:
      return true;
    case Kind::kAtLeast:
      return value >= min_;
    case Kind::kAbove:
      return value > min_;
    case Kind::kBetween:
      return value >= min_ && value <= max_;
  }
  return false;
}

std::string Range::describe() const {
  switch (kind_) {
    case Kind::kAny:
      return "";
    case Kind::kAtLeast:
      return " >= " + format_number(min_);
    case Kind::kAbove:
      return " > " + format_number(min_);
    case Kind::kBetween:
      return " in [" + format_number(min_) + ", " + format_number(max_) + "]";
  }
  return "";
}

ConfigNode::ConfigNode(std::shared_ptr<const YAML::Node> node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {}

namespace {

// Why path cannot be read as an input file of at most max_bytes: "" when it can (or does not
// exist), else "is a directory", "is not a regular file" or "has N bytes".
std::string input_file_problem(const std::string& path, std::uintmax_t max_bytes) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) return "";
  if (std::filesystem::is_directory(status)) return "is a directory";
  if (!std::filesystem::is_regular_file(status)) return "is not a regular file";
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (!error && size > max_bytes) return "has " + std::to_string(size) + " bytes";
  return "";
}

}  // namespace

ConfigNode ConfigNode::load(const std::string& path) {
  const std::string problem = input_file_problem(path, kMaxConfigFileBytes);
  if (!problem.empty()) {
    throw ConfigError(path + ": " + problem + ", expected a YAML configuration file of at most " +
                      std::to_string(kMaxConfigFileBytes) + " bytes");
  }
  std::ifstream file(path);
  if (!file) {
    throw ConfigError(path + ": cannot open the configuration file (" +
                      std::string(std::strerror(errno)) + ")");
  }
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw ConfigError(path + ": cannot read the configuration file");
  return parse(text.str(), path);
}

ConfigNode ConfigNode::parse(const std::string& text, const std::string& source) {
  try {
    return ConfigNode(std::make_shared<const YAML::Node>(YAML::Load(text)), source, "");
  } catch (const YAML::Exception& error) {
    std::ostringstream message;
    message << source;
    if (!error.mark.is_null()) message << ":" << error.mark.line + 1;
    message << ": YAML syntax error";
    if (!error.mark.is_null()) message << " at column " << error.mark.column + 1;
    message << ": " << one_line(error.msg);
    throw ConfigError(message.str());
  }
}

std::string ConfigNode::where() const { return path_.empty() ? "top level" : path_; }

std::string ConfigNode::value_text() const {
  if (!defined()) return "(missing)";
  if (node().IsNull()) return "null";
  if (node().IsScalar()) return shortened(node().Scalar());
  YAML::Emitter emitter;
  emitter.SetSeqFormat(YAML::Flow);
  emitter.SetMapFormat(YAML::Flow);
  emitter << node();
  return shortened(emitter.c_str());
}

bool ConfigNode::defined() const { return node().IsDefined(); }
bool ConfigNode::is_null() const { return defined() && node().IsNull(); }
bool ConfigNode::is_map() const { return defined() && (node().IsMap() || node().IsNull()); }
bool ConfigNode::is_sequence() const {
  return defined() && (node().IsSequence() || node().IsNull());
}

bool ConfigNode::has(const std::string& key) const {
  if (!defined() || !node().IsMap()) return false;
  return node()[key].IsDefined();
}

ConfigNode ConfigNode::operator[](const std::string& key) const {
  if (!is_map()) fail("a map (key: value, ...) holding " + key);
  const std::string path = path_.empty() ? key : path_ + "." + key;
  const YAML::Node child = node().IsNull() ? YAML::Node(YAML::NodeType::Undefined) : node()[key];
  return ConfigNode(std::make_shared<const YAML::Node>(child), source_, path);
}

std::vector<ConfigNode> ConfigNode::elements() const {
  if (!is_sequence()) fail("a list");
  std::vector<ConfigNode> result;
  if (node().IsNull()) return result;
  for (std::size_t i = 0; i < node().size(); ++i) {
    result.push_back(ConfigNode(std::make_shared<const YAML::Node>(node()[i]), source_,
                                path_ + "[" + std::to_string(i) + "]"));
  }
  return result;
}

std::vector<std::string> ConfigNode::keys() const {
  if (!is_map()) fail("a map (key: value, ...)");
  std::vector<std::string> result;
  if (node().IsNull()) return result;
  for (const auto& entry : node()) {
    if (!entry.first.IsScalar()) {
      fail_with("a key is not a plain name: " + shortened(YAML::Dump(entry.first)));
    }
    result.push_back(entry.first.Scalar());
  }
  return result;
}

void ConfigNode::reject_unknown_keys(std::initializer_list<const char*> allowed) const {
  reject_unknown_keys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void ConfigNode::reject_unknown_keys(const std::vector<std::string>& allowed) const {
  std::set<std::string> seen;
  for (const std::string& key : keys()) {
    const std::string path = path_.empty() ? key : path_ + "." + key;
    if (!seen.insert(key).second) {
      throw ConfigError(source_ + ": " + path + ": key given twice, expected it at most once");
    }
    bool known = false;
    for (const std::string& name : allowed) known = known || name == key;
    if (!known) {
      throw ConfigError(source_ + ": " + path + ": unknown key (expected one of: " + join(allowed) +
                        ")");
    }
  }
}

double ConfigNode::as_number(const Range& range) const {
  const std::string expected =
      range.describe().empty() ? "a finite number" : "a number" + range.describe();
  double value = 0.0;
  if (!defined() || !node().IsScalar() || !parse_finite(node().Scalar(), value) ||
      !range.contains(value)) {
    fail(expected);
  }
  return value;
}

int ConfigNode::as_integer(const Range& range) const {
  const std::string expected = "an integer" + range.describe();
  long long value = 0;
  if (!defined() || !node().IsScalar() || !parse_integer(node().Scalar(), value) ||
      value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max() ||
      !range.contains(static_cast<double>(value))) {
    fail(expected);
  }
  return static_cast<int>(value);
}

std::string ConfigNode::as_string() const {
  if (!defined() || !node().IsScalar() || node().Scalar().empty()) fail("a non-empty string");
  return node().Scalar();
}

bool ConfigNode::as_boolean() const {
  if (defined() && node().IsScalar()) {
    if (node().Scalar() == "true") return true;
    if (node().Scalar() == "false") return false;
  }
  fail("true or false");
}

Eigen::VectorXd ConfigNode::as_vector(int size, const std::string& size_of,
                                      const Range& range) const {
  std::string expected = "a list of numbers";
  if (size == 1) expected = "a list of 1 number";
  if (size > 1) expected = "a list of " + std::to_string(size) + " numbers";
  if (!range.describe().empty()) expected += ", each" + range.describe();
  if (!size_of.empty()) expected += " (as many as " + size_of + ")";
  if (!defined() || !node().IsSequence()) fail(expected);
  const int count = static_cast<int>(node().size());
  if ((size == kAnySize && count == 0) || (size != kAnySize && count != size)) fail(expected);
  Eigen::VectorXd values(count);
  for (int i = 0; i < count; ++i) {
    const YAML::Node entry = node()[static_cast<std::size_t>(i)];
    if (!entry.IsScalar() || !parse_finite(entry.Scalar(), values[i]) ||
        !range.contains(values[i])) {
      fail(expected);
    }
  }
  return values;
}

Eigen::Quaterniond ConfigNode::as_quaternion() const {
  const char* expected = "a unit quaternion [w, x, y, z] (norm within 1e-5 of 1)";
  if (!defined() || !node().IsSequence() || node().size() != 4) fail(expected);
  Eigen::Vector4d wxyz;
  for (int i = 0; i < 4; ++i) {
    const YAML::Node entry = node()[static_cast<std::size_t>(i)];
    if (!entry.IsScalar() || !parse_finite(entry.Scalar(), wxyz[i])) fail(expected);
  }
  const double norm = wxyz.norm();
  if (!(std::fabs(norm - 1.0) <= kQuaternionNormTolerance)) {
    fail(std::string(expected) + ", its norm is " + format_number(norm));
  }
  wxyz /= norm;
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}

int ConfigNode::as_choice_index(const std::vector<std::string>& names) const {
  const std::string expected = "one of: " + join(names);
  if (defined() && node().IsScalar()) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (node().Scalar() == names[i]) return static_cast<int>(i);
    }
  }
  fail(expected);
}

double ConfigNode::number(const std::string& key, const Range& range) const {
  return (*this)[key].as_number(range);
}

double ConfigNode::number(const std::string& key, double fallback, const Range& range) const {
  return has(key) ? number(key, range) : fallback;
}

int ConfigNode::integer(const std::string& key, const Range& range) const {
  return (*this)[key].as_integer(range);
}

int ConfigNode::integer(const std::string& key, int fallback, const Range& range) const {
  return has(key) ? integer(key, range) : fallback;
}

std::string ConfigNode::string(const std::string& key) const { return (*this)[key].as_string(); }

std::string ConfigNode::string(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

bool ConfigNode::boolean(const std::string& key, bool fallback) const {
  return has(key) ? (*this)[key].as_boolean() : fallback;
}

Eigen::VectorXd ConfigNode::vector(const std::string& key, int size,
                                   const std::string& size_of) const {
  return (*this)[key].as_vector(size, size_of);
}

Eigen::Quaterniond ConfigNode::quaternion(const std::string& key) const {
  return (*this)[key].as_quaternion();
}

std::string ConfigNode::file_path(const std::string& key) const {
  return resolve_path(string(key));
}

std::string ConfigNode::file_path(const std::string& key, const std::string& fallback) const {
  return resolve_path(has(key) ? string(key) : fallback);
}

std::string ConfigNode::resolve_path(const std::string& path) const {
  const std::filesystem::path given = path;
  if (given.is_absolute()) return given.string();
  return (std::filesystem::path(source_).parent_path() / given).lexically_normal().string();
}

std::string ConfigNode::input_file(const std::string& key, std::uintmax_t max_bytes) const {
  const std::string path = file_path(key);
  const std::string problem = input_file_problem(path, max_bytes);
  if (!problem.empty()) {
    (*this)[key].fail("a regular file of at most " + std::to_string(max_bytes) + " bytes (" + path +
                      " " + problem + ")");
  }
  return path;
}

void ConfigNode::fail(const std::string& expected) const {
  if (!defined())
    throw ConfigError(source_ + ": " + where() + ": missing key (expected " + expected + ")");
  throw ConfigError(source_ + ": " + where() + " = " + value_text() + ": expected " + expected);
}

void ConfigNode::fail_with(const std::string& message) const {
  throw ConfigError(source_ + ": " + where() + ": " + one_line(message));
}

void ConfigNode::rethrow_library_error(const std::exception& error) const {
  fail_with(error.what());
}

}  // namespace dmpfield
