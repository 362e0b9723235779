// SPDX-License-Identifier: BSD-3-Clause
// A scratch folder for tests that write files: a fresh folder under the system's temporary folder
// (mkdtemp), so that tests can run in parallel and in two checkouts at once.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "test_support.hpp"

namespace dmpfield::test {

// A fresh folder under the system's temporary folder, removed with the object.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "dmpfield_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) fail();
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Writes text to the file name in this folder and returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name)) << text;
    return file(name);
  }

 private:
  std::filesystem::path path_;
};

}  // namespace dmpfield::test
