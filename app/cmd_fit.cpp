// Placeholder until the subcommand lands.
#include <iostream>

#include "app/commands.hpp"

int granrheo::app::RunFit(int, char**) {
  std::cerr << "granrheo fit: not implemented yet\n";
  return 1;
}
