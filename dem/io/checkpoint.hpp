#pragma once
// The checkpoint file of a run in progress: enough to continue it so that it
// ends bit-identically to a run that was never stopped (same thread count).
//
//   /             attributes: format ("granrheo-checkpoint"), format_version,
//                 granrheo_version, git_describe, created_utc, command_line
//   /scene, /run  the request's parameters, as in the run file (run_file.hpp)
//   /loop         scalars (io::WriteLoopScalars): base_strain, next_check,
//                 planned, steady_strain, target_window, prepare_seconds,
//                 elapsed_seconds, next_frame; /loop/timeseries: the series so
//                 far (every Sample field, lossless); /loop/frames: the frames
//                 kept so far
//   /state        Simulation::Save()
//
// Written to a temp file beside `path`, flushed to disk and renamed, so a
// crash (even kill -9) leaves the previous checkpoint or the new one, whole.

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "dem/run.hpp"

namespace granrheo::dem::io {

void WriteCheckpoint(const std::filesystem::path& path, const Scene& scene, const SimulationOptions& simulation,
                     const RunOptions& run, const Simulation& state, const RunLoopState& loop,
                     const std::string& command_line);

// The checkpoint was written for another request (scene, options, threads).
class CheckpointMismatch : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct Checkpoint {
  std::shared_ptr<Simulation> simulation;  // loaded, ready to Advance()
  RunLoopState loop;
  std::string command_line;
};

// Throws CheckpointMismatch naming the first differing parameter, and
// std::runtime_error naming the file when it cannot be read.
Checkpoint ReadCheckpoint(const std::filesystem::path& path, const Scene& scene,
                          const SimulationOptions& simulation, const RunOptions& run);

}  // namespace granrheo::dem::io
