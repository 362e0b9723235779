// SPDX-License-Identifier: BSD-3-Clause
#include "common/command_line.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace dmpfield::nodes {
namespace {

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// True when the whole of text is one finite number, stored in value.
bool to_finite(const std::string& text, double& value) {
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && errno != ERANGE && std::isfinite(value);
}

}  // namespace

CommandLine::CommandLine(int argc, const char* const* argv, const std::vector<std::string>& options,
                         const std::vector<std::string>& switches) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (values_.count(flag) > 0 || switches_.count(flag) > 0) {
      throw std::invalid_argument(flag + " given twice, expected at most once");
    }
    if (contains(switches, flag)) {
      switches_.insert(flag);
    } else if (contains(options, flag)) {
      if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
      values_[flag] = argv[++i];
    } else if (flag.rfind("--", 0) == 0) {
      throw std::invalid_argument("unknown option " + flag);
    } else {
      throw std::invalid_argument("unexpected argument '" + flag + "', expected --option value");
    }
  }
}

bool CommandLine::has(const std::string& flag) const {
  return values_.count(flag) > 0 || switches_.count(flag) > 0;
}

std::string CommandLine::text(const std::string& flag, const std::string& fallback) const {
  const auto it = values_.find(flag);
  return it == values_.end() ? fallback : it->second;
}

double CommandLine::number(const std::string& flag, double fallback, double min, double max) const {
  const auto it = values_.find(flag);
  if (it == values_.end()) return fallback;
  const double value = parse_number(flag, it->second);
  if (value < min || value > max) {
    throw std::invalid_argument(flag + " " + it->second + ": expected a number in [" +
                                std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return value;
}

long long CommandLine::integer(const std::string& flag, long long fallback, long long min,
                               long long max) const {
  const auto it = values_.find(flag);
  if (it == values_.end()) return fallback;
  const std::string& text = it->second;
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || value < min || value > max) {
    throw std::invalid_argument(flag + " " + text + ": expected an integer in [" +
                                std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return value;
}

std::array<double, 3> CommandLine::vector3(const std::string& flag,
                                           const std::array<double, 3>& fallback) const {
  const auto it = values_.find(flag);
  if (it == values_.end()) return fallback;
  const std::vector<double> values = parse_numbers(flag, it->second, 3);
  return {values[0], values[1], values[2]};
}

double parse_number(const std::string& flag, const std::string& text) {
  double value = 0.0;
  if (!to_finite(text, value)) {
    throw std::invalid_argument(flag + " '" + text + "': expected a finite number");
  }
  return value;
}

std::vector<double> parse_numbers(const std::string& flag, const std::string& text, int count) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    double value = 0.0;
    const std::string item = text.substr(start, comma - start);
    if (!to_finite(item, value)) {
      throw std::invalid_argument(flag + " '" + text + "': '" + item +
                                  "' is not a finite number; expected " + std::to_string(count) +
                                  " finite numbers separated by commas");
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (static_cast<int>(values.size()) != count) {
    throw std::invalid_argument(flag + " '" + text + "': expected " + std::to_string(count) +
                                " comma-separated numbers, got " + std::to_string(values.size()));
  }
  return values;
}

std::string usage_error_line(const std::string& program, const std::string& error,
                             const std::string& usage) {
  std::string synopsis;
  std::size_t start = 0;
  while (start < usage.size()) {
    const std::size_t end = std::min(usage.find('\n', start), usage.size());
    std::string line = usage.substr(start, end - start);
    start = end + 1;
    const std::size_t text = line.find_first_not_of(' ');
    if (text == std::string::npos) break;
    line = line.substr(text);
    if (synopsis.empty()) {
      synopsis = line.rfind("usage: ", 0) == 0 ? line.substr(7) : line;
    } else if (line[0] == '[') {
      synopsis += " " + line;
    } else if (line.rfind(program + " ", 0) == 0) {
      synopsis += " | " + line;
    } else {
      break;
    }
  }
  return program + ": " + error + " (usage: " + synopsis + "; see --help)";
}

std::string with_receive_buffer(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0 || url.find("recv_buf_size=") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") +
         "recv_buf_size=" + std::to_string(kLcmReceiveBuffer);
}

std::string lcm_url(const CommandLine& command_line) {
  std::string url = command_line.text("--lcm-url", "");
  if (url.empty()) {
    const char* environment = std::getenv("LCM_DEFAULT_URL");
    url = environment != nullptr && environment[0] != '\0' ? environment : kLcmDefaultUrl;
    return with_receive_buffer(url);
  }
  for (const char* provider : {"udpm://", "memq://", "file://", "tcpq://"}) {
    if (url.rfind(provider, 0) == 0) return with_receive_buffer(url);
  }
  throw std::invalid_argument("--lcm-url '" + url +
                              "': expected a URL starting with udpm://, memq://, file:// or "
                              "tcpq://");
}

}  // namespace dmpfield::nodes
