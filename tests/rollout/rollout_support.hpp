// SPDX-License-Identifier: BSD-3-Clause
// Helpers of the dmp-rollout tests: a scratch folder, running $DMPFIELD_BIN/dmp-rollout with its
// stdout and stderr captured, reading the JSON summary and the CSV it writes.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "scratch_dir.hpp"
#include "test_support.hpp"

namespace dmpfield {
class ConfigError;  // dmpfield/config/config_node.hpp, included by the tests that use it
}  // namespace dmpfield

namespace dmpfield::test {

// $name, or fails the test when it is not set (ctest sets DMPFIELD_ROOT and DMPFIELD_BIN).
inline std::string environment(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') {
    std::fprintf(stderr, "%s is not set (run the test through ctest)\n", name);
    fail();
  }
  return value;
}

inline std::string read_text(const std::string& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

inline std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

// Runs the program (a path) with args in the folder cwd (the scratch folder holds the captured
// output), for at most 120 s (then the exit code is 124).
inline Run run_program(const ScratchDir& scratch, const std::string& program,
                       const std::vector<std::string>& args, const std::string& cwd = ".") {
  std::string command = "cd " + shell_quote(cwd) + " && timeout 120 " + shell_quote(program);
  for (const std::string& arg : args) command += " " + shell_quote(arg);
  command +=
      " > " + shell_quote(scratch.file("stdout")) + " 2> " + shell_quote(scratch.file("stderr"));
  const int status = std::system(command.c_str());
  Run run;
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = read_text(scratch.file("stdout"));
  run.err = read_text(scratch.file("stderr"));
  return run;
}

// Runs $DMPFIELD_BIN/dmp-rollout as run_program does.
inline Run run_rollout(const ScratchDir& scratch, const std::vector<std::string>& args,
                       const std::string& cwd = ".") {
  return run_program(scratch, environment("DMPFIELD_BIN") + "/dmp-rollout", args, cwd);
}

inline std::string last_line(const std::string& text) {
  std::string trimmed = text;
  while (!trimmed.empty() && trimmed.back() == '\n') trimmed.pop_back();
  const std::size_t newline = trimmed.rfind('\n');
  return newline == std::string::npos ? trimmed : trimmed.substr(newline + 1);
}

// The raw value of "key" in a one-line flat JSON object ("" when absent).
inline std::string json_raw(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\": ";
  const std::size_t at = json.find(tag);
  if (at == std::string::npos) return "";
  const std::size_t begin = at + tag.size();
  if (json[begin] == '"') return json.substr(begin + 1, json.find('"', begin + 1) - begin - 1);
  return json.substr(begin, json.find_first_of(",}", begin) - begin);
}

// A number of the JSON summary: NaN for null; fails the test when the key is absent.
inline double json_number(const std::string& json, const std::string& key) {
  const std::string raw = json_raw(json, key);
  if (raw.empty()) {
    std::fprintf(stderr, "key %s missing from the JSON summary: %s\n", key.c_str(), json.c_str());
    fail();
  }
  if (raw == "null") return std::numeric_limits<double>::quiet_NaN();
  return std::strtod(raw.c_str(), nullptr);
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

inline Csv read_csv(const std::string& path) {
  Csv csv;
  std::ifstream file(path);
  std::string line;
  bool first = true;
  while (std::getline(file, line)) {
    std::stringstream fields(line);
    std::string field;
    std::vector<double> row;
    while (std::getline(fields, field, ',')) {
      if (first) {
        csv.header.push_back(field);
      } else {
        row.push_back(std::strtod(field.c_str(), nullptr));
      }
    }
    if (!first) csv.rows.push_back(row);
    first = false;
  }
  return csv;
}

inline std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ",") + name;
  return text;
}

// Runs f, which must throw Error (by default ConfigError) with exactly this message.
template <class Error = ConfigError, class F>
void expect_error(F&& f, const std::string& message) {
  try {
    f();
  } catch (const Error& error) {
    if (message != error.what()) std::fprintf(stderr, "message: %s\n", error.what());
    assert_string_equal(error.what(), message.c_str());
    return;
  }
  std::fprintf(stderr, "expected ConfigError: %s\n", message.c_str());
  fail();
}

// Fails unless text contains part, printing both.
inline void contains(const std::string& text, const std::string& part, const char* file, int line) {
  if (text.find(part) == std::string::npos) {
    std::fprintf(stderr, "%s:%d: expected \"%s\" in \"%s\"\n", file, line, part.c_str(),
                 text.c_str());
    _fail(file, line);
  }
}

}  // namespace dmpfield::test

#define ASSERT_CONTAINS(text, part) ::dmpfield::test::contains((text), (part), __FILE__, __LINE__)
