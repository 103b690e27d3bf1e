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
  bool quiet = false, dry_run = false;
};

// Parses and checks simulate's flags (argv[0] is the subcommand name). Returns
// -1 when `request` is complete and valid; otherwise the exit code: 0 after
// --help, 2 after reporting the bad input on stderr.
int ParseSimulate(int argc, char** argv, SimulateRequest& request);

}  // namespace granrheo::app
