#pragma once
// The checks a case request passes before anything runs: its parameters
// (named by the flag that sets them), the memory it needs, its output
// paths (really created and removed, so root in /proc is caught), the warm
// start's donor, and its checkpoint and log beside the outputs. `granrheo
// simulate` runs them after parsing, a sweep on every case of its grid.

#include <string>

#include "app/workflow/case_request.hpp"

namespace granrheo::workflow {

// "" or what is wrong with writing a file at `path`, named `flag`: a
// directory, a missing or unwritable directory (a probe file is created and
// removed).
std::string CheckOutputPath(const std::string& flag, const std::string& path);

// "" or the first thing wrong with `request`, naming the flag ("--strain 0:
// must be > 0"). Fills the default checkpoint and log paths.
std::string CheckCaseRequest(CaseRequest& request);

// The same checks but for the files: a dry run's, which writes nothing
// (its output directory may not exist yet).
std::string CheckCaseParameters(const CaseRequest& request);

}  // namespace granrheo::workflow
