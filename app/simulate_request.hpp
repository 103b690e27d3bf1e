#pragma once
// What `granrheo simulate` was asked to do, parsed and checked, so that the
// sweep can check a whole grid (and compare a finished run file with the
// request) before running any of it.

#include <string>
#include <vector>

#include "app/workflow/case_request.hpp"

namespace granrheo::app {

// The typed request of one case (app/workflow/case_request.hpp).
using SimulateRequest = workflow::CaseRequest;
using workflow::DefaultCheckpointPath;
using workflow::DefaultLogPath;

// simulate's defaults: the table's, but 2000 grains (a run of minutes).
inline SimulateRequest DefaultSimulateRequest() { return workflow::DefaultCaseRequest(); }

// Parses and checks simulate's flags (argv[0] is the subcommand name). Returns
// -1 when `request` is complete and valid; otherwise the exit code: 0 after
// --help, 2 after reporting the bad input on stderr.
int ParseSimulate(int argc, char** argv, SimulateRequest& request);

// ParseSimulate's first half: the flags and the INI file read into `request`
// (from DefaultSimulateRequest()), without the checks below. Same returns.
int ParseSimulateOptions(int argc, char** argv, SimulateRequest& request);
// ... of `words`, simulate's options without the subcommand name (a sweep's
// passthrough, a plan's sweep_flags). Same returns.
int ParseSimulateWords(std::vector<std::string> words, SimulateRequest& request);

// The arguments (after "simulate") that ParseSimulate reads back into the
// same request: every parameter that differs from DefaultSimulateRequest()
// in shortest round-trip text, and the outputs. For child processes.
inline std::vector<std::string> SimulateWords(const SimulateRequest& request) { return workflow::CaseWords(request); }

// Runs a checked request (ParseSimulate or workflow::CheckCaseRequest), as
// RunSimulate does after parsing; returns the exit code.
int RunSimulateRequest(SimulateRequest request);

}  // namespace granrheo::app
