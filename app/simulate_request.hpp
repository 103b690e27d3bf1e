#pragma once
// What `granrheo simulate` was asked to do, parsed and checked, so that the
// sweep can check a whole grid (and compare a finished run file with the
// request) before running any of it.

#include <string>

#include "dem/run.hpp"
#include "dem/scene.hpp"
#include "dem/simulation.hpp"

namespace granrheo::app {

struct SimulateRequest {
  dem::Scene scene;
  dem::SimulationOptions sim;
  dem::RunOptions run;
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
};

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

}  // namespace granrheo::app
