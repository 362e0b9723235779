#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"

int main(int argc, char** argv) {
  return dmpfield::iiwa_kin::run(std::vector<std::string>(argv + 1, argv + argc), std::cout,
                                 std::cerr);
}
