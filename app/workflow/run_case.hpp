#pragma once
// One simulate case from a checked request to its files, in named stages:
// the checkpoint's state (refuse a stale one, clear a killed write's
// leftovers), the start (resume from the checkpoint, or warm-start from a
// donor run file, or prepare), checkpoints on a timer and on a signal, the
// run, and the outputs, each written whole or kept in a rescue copy. It
// prints nothing itself: lines go through CaseIo, and into the case's log.

#include <csignal>
#include <functional>
#include <string>

#include "app/workflow/case_request.hpp"
#include "dem/run.hpp"

namespace granrheo::workflow {

// How a case talks; the command decides where each goes.
struct CaseIo {
  std::function<void(const std::string&)> out;  // results, e.g. "wrote run.h5"
  std::function<void(const std::string&)> err;  // failures and warnings
  // Every sample (a terminal's progress bar throttles itself), and a progress
  // line every request.progress_every_seconds (also written to the log).
  std::function<void(const dem::RunProgress&)> sample;
  std::function<void(const std::string&)> progress_line;
  std::function<void()> progress_done;  // before any other line after the run
  // Thermo lines (CaseRequest::thermo_every_strain), the header first; also
  // in the log. Empty: the log only.
  std::function<void(const std::string&)> thermo;
  // Set by the command's signal handler to the signal number: the run
  // writes a checkpoint at the next sample and returns.
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct CaseOutcome {
  int exit_code = 0;      // 0 ok, 1 failed (said through CaseIo::err), 2 bad input, 128 + signal
  std::string bad_input;  // with exit code 2: what was wrong, naming the flag
};

CaseOutcome RunCase(CaseRequest request, const CaseIo& io);

}  // namespace granrheo::workflow
