// Placeholder until the subcommand lands.
#include <iostream>

#include "app/commands.hpp"

int granrheo::app::RunSimulate(int, char**) {
  std::cerr << "granrheo simulate: not implemented yet\n";
  return 1;
}
