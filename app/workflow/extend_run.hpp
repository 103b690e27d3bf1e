#pragma once
// `simulate --extend STRAIN --out RUN.h5`: a finished run goes on as one
// longer run.
//
// "One longer run" is the run `simulate --strain A+STRAIN` (every other
// parameter RUN.h5's, same --threads), where A is RUN.h5's --strain
// (/run window_strain): the extended file's /timeseries and /measurements are
// that run's, bit for bit. The run loop's length is not fixed in advance: it
// stops at the first steady-state check where the window since the
// (re-detected) steady start reaches --strain, or at the cap
// --max-transient-strain + --strain, and its checks fall where the planned
// end was at the last one. So the loop state of the run of --strain A
// (RUN.h5's /loop) is not the longer run's at the same sample: the loop is
// replayed over RUN.h5's series with --strain A+STRAIN
// (dem::ReplayRunLoop), and the shear goes on from its /state with that
// state. The strain added is therefore about STRAIN, not exactly: the longer
// run ends where --strain A+STRAIN ends.
//
// Refused, naming why: a file without /state and /loop (from a granrheo
// before --extend: remake it), a flag that differs from the file's
// parameters, a series the current run loop would not have ended where the
// file does (another version's loop), and a longer run that would have
// stopped already (SE targets met: --target-se stops the same way at any
// --strain).

#include <functional>
#include <string>

#include "app/workflow/case_request.hpp"
#include "dem/run.hpp"

namespace granrheo::workflow {

// The parameters of `--extend strain` of the run file `path`: the file's,
// with --strain plus `strain`. A row the user set (`given`) with a value
// other than the file's is refused naming its flag. Checks that the file
// has what an extension needs (/state, /loop). "" or what is wrong.
std::string ExtensionParameters(const std::string& path, double strain, const dem::RunParameters& typed,
                                const std::function<bool(const dem::ParameterRow&)>& given,
                                dem::RunParameters& params);

// What the extended file records about the commands that made it.
struct ExtensionRecord {
  std::string command_history;  // the file's, then this command (one a line)
  double extended_by = 0;       // the file's plus this extension's strain
};

// Loads request.out_path and sets control.resume_simulation, resume_state
// and warm_start_note so that RunSteadyShear goes on as the request's
// longer run (request.params, from ExtensionParameters). "" or why not.
std::string ContinueFinishedRun(const CaseRequest& request, dem::RunControl& control, ExtensionRecord& record);

}  // namespace granrheo::workflow
