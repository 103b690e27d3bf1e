// common/processor.hpp: the processor's model name, printed beside every
// timing (the engine's speed relative to LAMMPS depends on it).
#pragma once

#include <fstream>
#include <string>

namespace granrheo {

// /proc/cpuinfo's first "model name", "unknown processor" if none.
inline std::string ProcessorModel() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      const std::size_t start = colon == std::string::npos ? colon : line.find_first_not_of(" \t", colon + 1);
      if (start != std::string::npos) return line.substr(start);
    }
  return "unknown processor";
}

}  // namespace granrheo
