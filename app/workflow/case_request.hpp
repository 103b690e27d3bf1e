#pragma once
// One simulate case as a typed request: its parameters, its outputs and the
// policies of its run (checkpoints, resume, warm start, progress). `granrheo
// simulate` fills one from its flags; a sweep builds one per case and never
// passes values as text it would have to re-parse.

#include <string>
#include <vector>

#include "dem/run_parameters.hpp"

namespace granrheo::workflow {

struct CaseRequest {
  dem::RunParameters params;  // scene, simulation and run options (dem/run_parameters.hpp)
  std::string out_path, csv_path;
  // The final configuration as PREFIX.vtp (ParaView: grains and contact
  // forces), PREFIX.xyz (Ovito) and PREFIX.contacts.csv.
  std::string snapshot_prefix;
  // Start from that finished run's final state (another I, same grains, C,
  // K and grain sizes) instead of preparing a packing.
  std::string warm_start_path;
  // > 0: `simulate --extend`: go on with the finished run file out_path as
  // one run of --strain that much longer (app/workflow/extend_run.hpp);
  // params are then the file's, window_strain already lengthened. Never a
  // sweep's: CaseWords leaves it out.
  double extend_strain = 0;
  bool quiet = false, dry_run = false;
  // Checkpoints (default path beside the outputs, see DefaultCheckpointPath),
  // the log beside the outputs, and progress lines when stdout is no terminal.
  // log_path kLogOnStdout: the log's lines on stdout (a sweep's case, whose
  // stdout and stderr the runner keeps in DIR/logs/<case>.log: one log).
  std::string checkpoint_path, log_path;
  bool resume = false;
  double checkpoint_every_seconds = 300, checkpoint_every_strain = 0;
  double progress_every_seconds = 60;
  // A thermo line (step, strain, mu, phi, Z, kinetic energy, max overlap,
  // rebuilds) every this much strain, in the log and through CaseIo::thermo
  // (LAMMPS's thermo); 0 = none.
  double thermo_every_strain = 1.0;
  bool thermo_on_terminal = false;  // --thermo given: shown on a terminal too (instead of the progress bar)
  // As recorded in the run file and the log: the words typed, or the words
  // app::SimulateWords gives for a request built in code (a sweep's case).
  std::string command_line;
};

inline constexpr const char* kLogOnStdout = "-";

// Where a case keeps its checkpoint and its log when not told otherwise:
// beside out_path (run.h5 -> run.ckpt.h5, run.log), else beside csv_path
// (m.csv -> m.I<I>_C<C>_K<K>_s<seed>.ckpt.h5, m.log, appended); empty when
// the case saves nothing.
std::string DefaultCheckpointPath(const CaseRequest& request);
std::string DefaultLogPath(const CaseRequest& request);

// `granrheo simulate`'s defaults: the parameter table's, but 2000 grains
// (a run of minutes; the paper used 10,000).
CaseRequest DefaultCaseRequest();

// The arguments (after "simulate") that app::ParseSimulate reads back into
// the same request: every parameter that differs from DefaultCaseRequest()
// in shortest round-trip text, and the outputs. For child processes.
std::vector<std::string> CaseWords(const CaseRequest& request);

// argv for `words` (pointers into them, null-terminated): for exec and for
// a command's parser called in process. `words` must outlive it.
std::vector<char*> ArgvOf(std::vector<std::string>& words);

}  // namespace granrheo::workflow
