#pragma once
// Small helpers shared by the subcommands (app/cmd_*.cpp).

#include <sstream>
#include <string>

namespace granrheo::app {

// "granrheo <command>: <message>" and a pointer to --help on stderr; returns
// the bad-input exit code 2. Defined in app/main.cpp.
int ReportBadInput(const char* command, const std::string& message);

// Shortest text of a value, so 0.1 prints as 0.1 rather than 0.10000000000000001
// (--help defaults, run-file names, argument words).
template <typename T>
std::string Text(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace granrheo::app
