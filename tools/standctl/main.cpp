// standctl: the operator's command-line client of standd (docs/api.md); see commands.hpp.
#include <unistd.h>

#include <iostream>

#include "tools/standctl/commands.hpp"

int main(int argc, char** argv) {
  return calstand::standctl::standctl_main(argc, argv, std::cout, std::cerr,
                                           ::isatty(STDOUT_FILENO) == 1);
}
