#pragma once
// Thrown when the flow blows up (an overlap beyond the limit, a NaN) or a
// scene is refused (e.g. a time step beyond the stability limit). Its own
// header: the engine and the neighbour list throw it without depending on
// the Simulation above them.

#include <stdexcept>

namespace granrheo::dem {

class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granrheo::dem
