// SPDX-License-Identifier: BSD-3-Clause
#include "common/program_version.hpp"
#include "dmp_scenarios/scenarios.hpp"

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "dmp-scenarios")) return 0;
  return dmpfield::scenarios::main(argc, argv);
}
