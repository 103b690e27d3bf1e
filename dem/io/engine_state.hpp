#pragma once
// An engine's state (dem::EngineState) as one HDF5 group: one dataset per
// array, one attribute-like scalar dataset per number (dem/h5util.hpp). The
// names are the run file's /state/engine layout (dem/io/run_file.hpp).

#include "dem/engine.hpp"

namespace H5 { class Group; }

namespace granrheo::dem::io {

void WriteEngineState(H5::Group& group, const EngineState& state);
// Throws std::runtime_error naming a missing or malformed object (h5util).
EngineState ReadEngineState(const H5::Group& group);

}  // namespace granrheo::dem::io
