// SPDX-License-Identifier: BSD-3-Clause
#include <iostream>
#include <string>
#include <vector>

#include "common/program_version.hpp"
#include "dmp_learn/learn.hpp"

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "dmp-learn")) return 0;
  return dmpfield::learn::run(std::vector<std::string>(argv + 1, argv + argc), std::cout,
                              std::cerr);
}
