// SPDX-License-Identifier: BSD-3-Clause
// --version, the same for every program: "<program> <version>" on stdout, exit code 0. The
// version is CMakeLists.txt's project(dmpfield VERSION ...), through the generated
// dmpfield/version.hpp. Mains call print_version first, before any other argument is parsed.
#pragma once

#include <cstdio>
#include <cstring>

#include "dmpfield/version.hpp"

namespace dmpfield::nodes {

// True (after printing "<program> <version>") when the command line is exactly "--version".
inline bool print_version(int argc, const char* const* argv, const char* program) {
  if (argc != 2 || std::strcmp(argv[1], "--version") != 0) return false;
  std::printf("%s %s\n", program, kVersion);
  std::fflush(stdout);
  return true;
}

}  // namespace dmpfield::nodes
