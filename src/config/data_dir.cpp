// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/data_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace dmpfield {

std::string data_dir() {
  namespace fs = std::filesystem;
  if (const char* root = std::getenv("DMPFIELD_ROOT"); root != nullptr && root[0] != '\0') {
    return (fs::path(root) / "config").string();
  }
  std::error_code error;
  const fs::path folder = fs::read_symlink("/proc/self/exe", error).parent_path();
  if (error) return ".";
  for (const fs::path& candidate :
       {folder / ".." / "share" / "dmpfield", folder / ".." / ".." / "config"}) {
    if (fs::is_directory(candidate, error)) return candidate.lexically_normal().string();
  }
  return ".";
}

}  // namespace dmpfield
