#pragma once
// The whole of a file as a string (tests compare outputs and logs); empty
// when it cannot be read.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace granrheo::testing {

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace granrheo::testing
