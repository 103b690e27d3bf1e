#pragma once
// What `granrheo simulate` was asked to do, parsed and checked, so that the
// sweep can check a whole grid (and compare a finished run file with the
// request) before running any of it.

#include <string>
#include <vector>

#include "dem/run_parameters.hpp"

namespace granrheo::app {

struct SimulateRequest {
  dem::RunParameters params;  // scene, simulation and run options (dem/run_parameters.hpp)
  std::string out_path, csv_path;
  // --snapshot PREFIX: the final configuration as PREFIX.vtp (ParaView: grains
  // and contact forces) and PREFIX.xyz (Ovito).
  std::string snapshot_prefix;
  // --warm-start RUN.h5: start from that finished run's final state (another
  // I, same grains, C, K and grain sizes) instead of preparing a packing.
  std::string warm_start_path;
  bool quiet = false, dry_run = false;
  // Checkpoints (default path beside the outputs, see CheckpointPathOf),
  // the log beside the outputs, and progress lines when stdout is no terminal.
  std::string checkpoint_path, log_path;
  bool resume = false;
  double checkpoint_every_seconds = 300, checkpoint_every_strain = 0;
  double progress_every_seconds = 60;
  // As recorded in the run file and the log: the words typed, or the words
  // SimulateWords gives for a request built in code (a sweep's case).
  std::string command_line;
};

// simulate's defaults: the table's, but 2000 grains (a run of minutes).
SimulateRequest DefaultSimulateRequest();

// Where simulate keeps the checkpoint and the log of `request` when not told
// otherwise: beside --out (run.h5 -> run.ckpt.h5, run.log), else beside --csv
// (m.csv -> m.I<I>_C<C>_K<K>_s<seed>.ckpt.h5, m.log, appended); empty when
// the run saves nothing.
std::string DefaultCheckpointPath(const SimulateRequest& request);
std::string DefaultLogPath(const SimulateRequest& request);

// Parses and checks simulate's flags (argv[0] is the subcommand name). Returns
// -1 when `request` is complete and valid; otherwise the exit code: 0 after
// --help, 2 after reporting the bad input on stderr.
int ParseSimulate(int argc, char** argv, SimulateRequest& request);

// ParseSimulate's first half: the flags and the INI file read into `request`
// (from DefaultSimulateRequest()), without the checks below. Same returns.
int ParseSimulateOptions(int argc, char** argv, SimulateRequest& request);

// The checks ParseSimulate makes after reading the flags, for a request built
// in code (a sweep's case): "" or what is wrong, naming the flag. Fills the
// default checkpoint and log paths.
std::string CheckSimulateRequest(SimulateRequest& request);

// The arguments (after "simulate") that ParseSimulate reads back into the
// same request: every parameter that differs from DefaultSimulateRequest()
// in shortest round-trip text, and the outputs. For child processes.
std::vector<std::string> SimulateWords(const SimulateRequest& request);

// Runs a checked request (ParseSimulate or CheckSimulateRequest), as
// RunSimulate does after parsing; returns the exit code.
int RunSimulateRequest(SimulateRequest request);

}  // namespace granrheo::app
