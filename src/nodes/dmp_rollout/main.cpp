#include <iostream>
#include <string>
#include <vector>

#include "dmp_rollout/cli.hpp"

int main(int argc, char** argv) {
  return dmpfield::rollout::run(std::vector<std::string>(argv + 1, argv + argc), std::cout,
                                std::cerr);
}
