// Helpers shared by the subcommands (app/cli.hpp).
#include "app/cli.hpp"

#include <iostream>

int granrheo::app::ReportBadInput(const char* command, const std::string& message) {
  std::cerr << command << ": " << message << "\n(see '" << command << " --help')\n";
  return 2;
}
