// SPDX-License-Identifier: BSD-3-Clause
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "common/program_version.hpp"

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "iiwa-kin")) return 0;
  return dmpfield::iiwa_kin::run(std::vector<std::string>(argv + 1, argv + argc), std::cout,
                                 std::cerr);
}
