#include "app/workflow/run_case.hpp"

#include <unistd.h>

#include <H5Cpp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "app/workflow/extend_run.hpp"
#include "common/format.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/io/snapshot.hpp"
#include "granrheo/version.hpp"

namespace fs = std::filesystem;
namespace gd = granrheo::dem;

namespace granrheo::workflow {
namespace {

// The log beside the outputs: command line, version, progress, summary.
class CaseLog {
 public:
  bool Open(const std::string& path) {
    if (path.empty()) return true;
    if (path == kLogOnStdout) {
      on_stdout_ = true;
      return true;
    }
    file_.open(path, std::ios::app);
    return file_.is_open();
  }
  void Line(const std::string& text) {
    std::ostream& out = on_stdout_ ? std::cout : file_;
    if (!out || (!on_stdout_ && !file_.is_open())) return;
    out << text;
    if (text.empty() || text.back() != '\n') out << '\n';
    out.flush();
  }
  // The log is stdout, where the user's lines already go (and stderr beside it).
  bool SharesUserOutput() const { return on_stdout_; }

 private:
  std::ofstream file_;
  bool on_stdout_ = false;
};

// A line for the user and the log (once, when the log is stdout).
struct Say {
  const CaseIo& io;
  CaseLog& log;
  void Out(const std::string& line) const {
    io.out(line);
    if (!log.SharesUserOutput()) log.Line(line);
  }
  void Err(const std::string& line) const {
    io.err(line);
    if (!log.SharesUserOutput()) log.Line(line);
  }
};

std::string ProgressLine(const gd::RunProgress& p) {
  char buf[200];
  if (p.eta_seconds >= 0) {
    std::snprintf(buf, sizeof buf, "progress: strain %.3g / %.3g (steady from %.3g), elapsed %.0f s, ETA %.0f s",
                  p.strain, p.planned_strain, p.steady_strain, p.elapsed_seconds, p.eta_seconds);
  } else {
    std::snprintf(buf, sizeof buf, "progress: strain %.3g / %.3g, elapsed %.0f s", p.strain, p.planned_strain,
                  p.elapsed_seconds);
  }
  return buf;
}

// LAMMPS-style thermo output: a header, then one row per interval.
std::string ThermoHeader() {
  char buf[160];
  std::snprintf(buf, sizeof buf, "thermo %12s %9s %9s %9s %7s %11s %11s %9s %9s", "step", "strain", "mu", "phi", "Z",
                "KE", "max_overlap", "rebuilds", "elapsed_s");
  return buf;
}

std::string ThermoRow(const gd::RunProgress& p) {
  const gd::Sample& s = *p.sample;
  char buf[200];
  std::snprintf(buf, sizeof buf, "thermo %12lld %9.4f %9.5f %9.5f %7.4f %11.4g %11.4g %9lld %9.0f",
                static_cast<long long>(p.steps), p.strain, s.mu, s.phi, s.Z, s.kinetic_energy, s.max_overlap,
                static_cast<long long>(p.neighbour_rebuilds), p.elapsed_seconds);
  return buf;
}

// What the run file records as /run warm_start (NaN: the donor's I unknown,
// after a resume that did not reload the donor).
std::string WarmStartNote(const std::string& path, double donor_I) {
  return "warm start from " + fs::absolute(path).string() +
         (std::isnan(donor_I) ? std::string() : " (I = " + format::Sig(donor_I) + ")");
}

std::string RescuePath(const char* ext) {
  const char* tmp = std::getenv("TMPDIR");
  const fs::path dir = tmp && *tmp ? fs::path(tmp) : fs::temp_directory_path();
  return (dir / ("granrheo-rescue-" + std::to_string(::getpid()) + ext)).string();
}

const char* SignalName(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

CaseOutcome BadInput(std::string why) { return {2, std::move(why)}; }

// ----------------------------------------------------------------- stages

// A checkpoint must be there exactly when resuming. Checked only now: a
// sweep checks its cases long before it runs them.
std::string CheckCheckpointState(const CaseRequest& r) {
  if (r.checkpoint_path.empty()) return "";
  std::error_code ec;
  const bool exists = fs::exists(r.checkpoint_path, ec);
  if (r.resume && !exists) return "--resume: no checkpoint '" + r.checkpoint_path + "' to continue from";
  if (!r.resume && exists)
    return "checkpoint '" + r.checkpoint_path +
           "' of an interrupted run exists: add --resume to continue it, or delete it to start over";
  return "";
}

// A kill -9 during a checkpoint write leaves its temp file (AtomicFile).
void RemoveCheckpointLeftovers(const std::string& checkpoint) {
  if (checkpoint.empty()) return;
  const fs::path ck(checkpoint);
  // Appended, not "." + name + ...: GCC 12 warns falsely (-Wrestrict) on that once inlined here.
  std::string prefix = ".";
  prefix += ck.filename().string();
  prefix += ".tmp-";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(ck.parent_path().empty() ? fs::path(".") : ck.parent_path(), ec))
    if (e.path().filename().string().starts_with(prefix)) fs::remove(e.path(), ec);
}

std::optional<CaseOutcome> ResumeFromCheckpoint(const CaseRequest& r, gd::RunControl& control, const Say& say) {
  const gd::RunParameters& p = r.params;
  gd::io::Checkpoint loaded;
  try {
    loaded = gd::io::ReadCheckpoint(r.checkpoint_path, p.scene, p.simulation, p.run);
  } catch (const gd::io::CheckpointMismatch& e) {
    say.log.Line(std::string("refused: ") + e.what());
    return BadInput(std::string("--resume: ") + e.what());
  } catch (const std::exception& e) {
    say.log.Line(std::string("cannot resume: ") + e.what());
    say.io.err(std::string("--resume: ") + e.what());
    return CaseOutcome{1, ""};
  }
  control.resume_simulation = loaded.simulation;
  control.resume_state = std::move(loaded.loop);
  if (!r.warm_start_path.empty()) control.warm_start_note = WarmStartNote(r.warm_start_path, NAN);
  const auto& st = control.resume_state;
  say.Out("resuming from " + r.checkpoint_path + " at strain " +
          format::Sig(st.samples.back().strain - st.base_strain));
  return std::nullopt;
}

std::optional<CaseOutcome> WarmStartFromDonor(const CaseRequest& r, gd::RunControl& control, const Say& say) {
  const gd::RunParameters& p = r.params;
  try {
    auto start = std::make_shared<gd::Simulation>(p.scene, gd::SimulationOptionsAsUsed(p.scene, p.simulation, p.run));
    H5::Exception::dontPrint();
    H5::H5File donor(r.warm_start_path, H5F_ACC_RDONLY);
    if (!donor.nameExists("/state"))
      return BadInput("--warm-start " + r.warm_start_path + ": the run file holds no final state (/state)");
    const double donor_I = start->WarmStart(donor.openGroup("/state"));
    control.start_simulation = start;
    control.warm_start_note = WarmStartNote(r.warm_start_path, donor_I);
    say.io.out("warm start from " + r.warm_start_path + " (I = " + format::Sig(donor_I) + ")");
    say.log.Line(control.warm_start_note);
  } catch (const H5::Exception& e) {
    return BadInput("--warm-start " + r.warm_start_path + ": " + e.getDetailMsg());
  } catch (const std::exception& e) {
    return BadInput("--warm-start " + r.warm_start_path + ": " + e.what());
  }
  return std::nullopt;
}

// simulate --extend: the shear goes on from the finished run file (its
// /state, its loop replayed at the longer --strain), unless a checkpoint of
// this extension is resumed instead; `file` gets the records it adds.
std::optional<CaseOutcome> ExtendFinishedRun(const CaseRequest& r, gd::RunControl& control, const Say& say,
                                             gd::io::RunFileOptions& file) {
  ExtensionRecord record;
  if (const std::string bad = ContinueFinishedRun(r, control, record); !bad.empty()) {
    say.log.Line("refused: " + bad);
    return BadInput(bad);
  }
  file.command_history = record.command_history;
  file.extended_by = record.extended_by;
  if (r.resume) return std::nullopt;  // ResumeFromCheckpoint says where from
  const auto& st = control.resume_state;
  say.Out("extending " + r.out_path + " from strain " + format::Sig(st.samples.back().strain - st.base_strain) +
          ": the run of --strain " + gd::ValueText(r.params.run.window_strain) + " goes on");
  return std::nullopt;
}

// Checkpoints every so many seconds or strain, and on a signal.
void ArmCheckpoints(const CaseRequest& r, gd::RunControl& control, const Say& say) {
  if (r.checkpoint_path.empty()) return;
  control.checkpoint_every_seconds = r.checkpoint_every_seconds;
  control.checkpoint_every_strain = r.checkpoint_every_strain;
  control.checkpoint = [&r, &say](const gd::Simulation& s, const gd::RunLoopState& st) {
    const gd::RunParameters& p = r.params;
    gd::io::WriteCheckpoint(r.checkpoint_path, p.scene, p.simulation, p.run, s, st, r.command_line);
    say.log.Line("checkpoint at strain " + format::Sig(st.samples.back().strain - st.base_strain) + ": " +
                 r.checkpoint_path);
  };
  control.checkpoint_failed = [&say](const std::string& what) { say.Err("warning: checkpoint not written: " + what); };
}

// Every sample to the terminal's bar; a line every progress_every_seconds;
// a thermo row every thermo_every_strain.
void WireProgress(CaseRequest& r, const Say& say) {
  auto last_line = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  const double every = r.progress_every_seconds, thermo = r.thermo_every_strain;
  auto next_thermo = std::make_shared<double>(-1);  // < 0: header not yet written
  r.params.run.progress = [&say, last_line, every, thermo, next_thermo](const gd::RunProgress& p) {
    if (say.io.sample) say.io.sample(p);
    if (thermo > 0 && p.sample && p.strain >= *next_thermo - 1e-9) {
      const auto emit = [&say](const std::string& line) {
        if (say.io.thermo) say.io.thermo(line);
        say.log.Line(line);
      };
      if (*next_thermo < 0) emit(ThermoHeader());
      emit(ThermoRow(p));
      // The next multiple of the interval (a resumed run keeps the grid).
      *next_thermo = (std::floor(p.strain / thermo + 1e-9) + 1) * thermo;
    }
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - *last_line).count() < every) return;
    *last_line = now;
    const std::string line = ProgressLine(p);
    if (say.io.progress_line) say.io.progress_line(line);
    say.log.Line(line);
  };
}

std::optional<CaseOutcome> Shear(const CaseRequest& r, const gd::RunControl& control, const Say& say,
                                 gd::RunResult& result) {
  const gd::RunParameters& p = r.params;
  auto done = [&] {
    if (say.io.progress_done) say.io.progress_done();
  };
  try {
    result = gd::RunSteadyShear(p.scene, p.simulation, p.run, control);
  } catch (const gd::SimulationError& e) {
    done();
    std::error_code ec;
    if (!r.checkpoint_path.empty()) fs::remove(r.checkpoint_path, ec);  // it would blow up again
    say.log.Line(std::string("the simulation failed: ") + e.what());
    say.io.err(std::string("the simulation failed: ") + e.what() + "\nno output written");
    return CaseOutcome{1, ""};
  } catch (const std::invalid_argument& e) {
    done();
    say.log.Line(std::string("refused: ") + e.what());
    return BadInput(gd::WithFlagName(e.what()));
  } catch (const std::exception& e) {
    done();
    say.log.Line(std::string("failed: ") + e.what());
    say.io.err(std::string(e.what()) + "\nno output written");
    return CaseOutcome{1, ""};
  }
  done();
  return std::nullopt;
}

CaseOutcome ReportInterruption(const gd::RunResult& result, const CaseRequest& r, const Say& say) {
  const int sig = say.io.stop ? *say.io.stop : 0;
  std::string msg =
      std::string("interrupted by ") + SignalName(sig) + " at strain " + format::Sig(result.interrupted_strain);
  if (result.interrupted_in_preparation) {
    msg = std::string("interrupted by ") + SignalName(sig) + " during the preparation (" +
          format::Sig(std::round(result.prepare_seconds * 10) / 10) +
          " s in): nothing was sheared, so there is no checkpoint; run the same command again to start over";
  } else if (r.checkpoint_path.empty()) {
    msg += "; no checkpoint (no --out, --csv or --checkpoint): the run is lost";
  } else {
    msg += "; checkpoint written to " + r.checkpoint_path + "\nresume with: " + r.command_line +
           (r.resume ? "" : " --resume");
  }
  say.Err(msg);
  return {128 + (sig > 0 ? sig : SIGTERM), ""};
}

// Writes `write(path)`; on failure says why and keeps the result in a rescue
// copy in $TMPDIR. Returns whether it had to.
template <typename Write>
bool WriteOrRescue(const std::string& path, const char* ext, const char* what, const Say& say, Write&& write) {
  try {
    write(path);
    return false;
  } catch (const std::exception& e) {
    say.Err(e.what());
    const std::string rescue = RescuePath(ext);
    try {
      write(rescue);
      say.Err(std::string("the ") + what + " is kept in " + rescue + " (" +
              (std::string(ext) == ".csv" ? "add it to " : "move it to ") + path + ")");
    } catch (const std::exception& e2) {
      say.Err(std::string("and the rescue copy failed too: ") + e2.what());
    }
    return true;
  }
}

// The run file, the CSV row and the snapshot; the checkpoint goes only once
// all of them are safe.
CaseOutcome WriteOutputs(const gd::RunResult& result, const CaseRequest& r, const Say& say,
                         gd::io::RunFileOptions fo) {
  bool rescued = false;
  if (!r.out_path.empty()) {
    fo.save_state = [&](H5::Group& g) { result.simulation->Save(g); };
    const bool kept = WriteOrRescue(r.out_path, ".h5", "result", say,
                                    [&](const std::string& p) { gd::io::WriteRunFile(p, result, fo); });
    if (!kept) say.Out("wrote " + r.out_path);
    rescued = rescued || kept;
  }
  if (!r.csv_path.empty()) {
    gd::io::AppendResult added{};
    const bool kept = WriteOrRescue(r.csv_path, ".csv", "row", say, [&](const std::string& p) {
      added = gd::io::AppendMeasurementsCsv(p, result.measurements);
    });
    if (!kept)
      say.Out((added == gd::io::AppendResult::kReplaced ? "replaced this case's row in " : "appended a row to ") +
              r.csv_path);
    rescued = rescued || kept;
  }
  bool snapshot_failed = false;
  if (!r.snapshot_prefix.empty() && result.simulation) {
    const gd::io::SnapshotFrame frame =
        gd::io::CaptureFrame(result.simulation->engine(), result.simulation->strain(), result.simulation->time());
    try {
      gd::io::WriteVtp(r.snapshot_prefix + ".vtp", frame);
      gd::io::WriteExtendedXyz(r.snapshot_prefix + ".xyz", frame);
      gd::io::WriteContactsCsv(r.snapshot_prefix + ".contacts.csv", frame);
      say.Out("wrote " + r.snapshot_prefix + ".{vtp,xyz,contacts.csv}");
    } catch (const std::exception& e) {
      say.Err(e.what());  // the run's outputs above stand; the exit status says this failed
      snapshot_failed = true;
    }
  }
  std::error_code ec;
  if (rescued) {
    if (!r.checkpoint_path.empty() && fs::exists(r.checkpoint_path, ec))
      say.Err("the checkpoint " + r.checkpoint_path + " is kept");
    return {1, ""};
  }
  if (!r.checkpoint_path.empty()) fs::remove(r.checkpoint_path, ec);
  return {snapshot_failed ? 1 : 0, ""};
}

}  // namespace

CaseOutcome RunCase(CaseRequest request, const CaseIo& io) {
  if (const std::string bad = CheckCheckpointState(request); !bad.empty()) return BadInput(bad);
  RemoveCheckpointLeftovers(request.checkpoint_path);
  CaseLog log;
  if (!log.Open(request.log_path)) {
    io.err("cannot open the log '" + request.log_path + "'");
    return {2, ""};
  }
  // A log on stdout carries the thermo and progress lines itself (quiet or not).
  CaseIo shown = io;
  if (log.SharesUserOutput()) shown.thermo = shown.progress_line = nullptr;
  const Say say{shown, log};
  log.Line("=== " + dem::io::UtcNow() + " " + request.command_line);
  log.Line(std::string("granrheo ") + kVersion + " (" + kGitDescribe + ")");
  if (request.out_path.empty() && request.csv_path.empty())
    io.err("warning: no --out or --csv: the result is printed but nothing will be saved");

  dem::RunControl control;
  dem::io::RunFileOptions file;
  file.command_line = request.command_line;
  if (request.extend_strain > 0) {
    if (auto stop = ExtendFinishedRun(request, control, say, file)) return *stop;
  }
  if (request.resume) {
    if (auto stop = ResumeFromCheckpoint(request, control, say)) return *stop;
  } else if (!request.warm_start_path.empty()) {
    if (auto stop = WarmStartFromDonor(request, control, say)) return *stop;
  }
  ArmCheckpoints(request, control, say);
  control.stop = io.stop;
  WireProgress(request, say);

  dem::RunResult result;
  if (auto stop = Shear(request, control, say, result)) return *stop;
  if (result.interrupted) return ReportInterruption(result, request, say);
  say.Out(result.Summary());
  return WriteOutputs(result, request, say, std::move(file));
}

}  // namespace granrheo::workflow
