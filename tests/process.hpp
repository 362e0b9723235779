// SPDX-License-Identifier: BSD-3-Clause
// Child processes for the node and integration tests: run a binary of $DMPFIELD_BIN to completion
// (capturing its stderr); the background child of child_process.hpp. Temporary config files.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "child_process.hpp"

namespace dmpfield::test {

struct Run {
  int exit_code;
  std::string error_output;
};

// Runs name with args to completion (at most 30 s).
inline Run run_to_exit(const std::string& name, const std::vector<std::string>& args) {
  ChildProcess child(name, args, true);
  const int code = child.wait(30.0);
  return Run{code, child.read_stderr()};
}

// Writes text into a new temporary file; returns its path. The file is removed at exit.
inline std::string temporary_file(const std::string& text) {
  static std::vector<std::string> files;
  char path[] = "/tmp/dmpfield_simtest_XXXXXX.yaml";
  const int fd = mkstemps(path, 5);
  assert_true(fd >= 0);
  assert_int_equal(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fd);
  if (files.empty()) {
    std::atexit([] {
      for (const std::string& file : files) unlink(file.c_str());
    });
  }
  files.push_back(path);
  return path;
}

// A simulator config: the repository's URDF by absolute path plus extra YAML lines.
inline std::string sim_config(const std::string& extra) {
  return temporary_file("urdf: " + repo_path("config/robots/iiwa14.urdf") + "\n" + extra);
}

}  // namespace dmpfield::test
