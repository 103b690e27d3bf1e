// Helpers shared by the subcommands (app/cli.hpp).
#include "app/cli.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>

int granrheo::app::ReportBadInput(const char* command, const std::string& message) {
  std::cerr << command << ": " << message << "\n(see '" << command << " --help')\n";
  return 2;
}

std::vector<double> granrheo::app::ParseList(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      throw std::invalid_argument(flag + ": '" + item + "' is not a number (expected a comma list)");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument(flag + ": empty list");
  return out;
}

