#include "app/workflow/extend_run.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "common/format.hpp"
#include "dem/io/run_file.hpp"

namespace fs = std::filesystem;
namespace gd = granrheo::dem;

namespace granrheo::workflow {

namespace {

// a + b as typed: the sum to 15 significant digits, read back, so that
// --strain 1.2 and --extend 0.8 + 1 is --strain 3, not 3.0000000000000004.
double DecimalSum(double a, double b) { return std::strtod(format::Sig(a + b, 15).c_str(), nullptr); }

}  // namespace

std::string ExtensionParameters(const std::string& path, double strain, const dem::RunParameters& typed,
                                const std::function<bool(const dem::ParameterRow&)>& given,
                                dem::RunParameters& params) {
  if (!(strain > 0) || !std::isfinite(strain))
    return "--extend " + format::Sig(strain) + ": must be > 0 (the strain to add to the run's --strain)";
  if (path.empty()) return "--extend: give the finished run file to go on with as --out RUN.h5";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "--extend: no run file '" + path + "' to extend (--out names it)";
  try {
    gd::io::RequireFinishedState(path);
    params = gd::io::ReadRunParameters(path);
  } catch (const std::exception& e) {
    return std::string("--extend: ") + e.what();
  }
  for (const gd::ParameterRow& row : gd::RunParameterTable()) {
    if (!row.flag || !given(row) || row.get(typed) == row.get(params)) continue;
    // Appended: GCC 12 warns falsely (-Wrestrict) on "lit" + std::string.
    std::string why = "--";
    why += row.flag;
    why += ' ';
    why += gd::ValueText(row.get(typed));
    why += ": ";
    why += path;
    why += " was run with ";
    why += gd::ValueText(row.get(params));
    why += ", and --extend goes on with the run's own parameters (drop --";
    why += row.flag;
    why += ")";
    return why;
  }
  params.run.window_strain = DecimalSum(params.run.window_strain, strain);
  return "";
}

namespace {

// "" when the run loop, replayed over the file's series with the file's own
// options, ends at its last sample in the state /loop records; else how not.
std::string OwnLoopMismatch(const gd::io::FinishedRun& f) {
  const gd::LoopReplay own = gd::ReplayRunLoop(f.params.run, f.samples);
  if (own.stop_index + 1 != f.samples.size())
    return own.stop_index < f.samples.size()
               ? "this version's run loop stops it at sample " + std::to_string(own.stop_index) + " of " +
                     std::to_string(f.samples.size())
               : "this version's run loop does not stop it at its last sample";
  const gd::RunLoopState &a = own.state, &b = f.loop;
  if (a.base_strain != b.base_strain || a.next_check != b.next_check || a.planned != b.planned ||
      a.steady_strain != b.steady_strain || a.target_window != b.target_window || a.next_frame != b.next_frame ||
      own.frames_due != f.frames_kept)
    return "its /loop is not the state this version's run loop reaches over its series";
  return "";
}

// How to remake the file: its first command, at its whole --strain.
std::string RemakeHint(const gd::io::FinishedRun& f) {
  std::string hint = "; remake it with this version: ";
  hint += f.command_history.substr(0, f.command_history.find('\n'));
  if (f.extended_by > 0) hint += " (with --strain " + gd::ValueText(f.params.run.window_strain) + ")";
  return hint;
}

// Why the longer run has no more to shear: it stops within the file's series.
std::string StopsAlready(const CaseRequest& r, const gd::io::FinishedRun& f, const gd::LoopReplay& longer) {
  const double at = f.samples[longer.stop_index].strain - f.samples.front().strain;
  const double end = f.samples.back().strain - f.samples.front().strain;
  std::string why = "--extend " + format::Sig(r.extend_strain) + ": ";
  if (longer.stopped_on_target)
    return why + r.out_path + " stopped at the window its SE targets asked for (--target-se, --target-se-phi), " +
           "which a longer --strain does not move: remake it with smaller targets or none";
  return why + "the run of --strain " + format::Sig(r.params.run.window_strain) + " stops at strain " +
         format::Sig(at) + ", within this run (it ends at " + format::Sig(end) + "): extend by more";
}

}  // namespace

std::string ContinueFinishedRun(const CaseRequest& r, dem::RunControl& control, ExtensionRecord& record) {
  gd::io::FinishedRun f;
  try {
    f = gd::io::ReadFinishedRun(r.out_path);
  } catch (const std::exception& e) {
    return std::string("--extend: ") + e.what();
  }
  if (const std::string bad = OwnLoopMismatch(f); !bad.empty())
    return "--extend: " + r.out_path + ": " + bad + RemakeHint(f);
  gd::LoopReplay longer = gd::ReplayRunLoop(r.params.run, f.samples);
  if (longer.stop_index < f.samples.size()) return StopsAlready(r, f, longer);
  gd::RunLoopState& st = longer.state;  // the samples: the file's whole series
  st.frames = std::move(f.loop.frames);
  st.prepare_seconds = f.loop.prepare_seconds;
  st.elapsed_seconds = f.loop.elapsed_seconds;
  control.resume_simulation = f.simulation;
  control.resume_state = std::move(st);
  control.warm_start_note = f.warm_start;
  record.command_history = f.command_history + "\n" + r.command_line;
  record.extended_by = DecimalSum(f.extended_by, r.extend_strain);
  return "";
}

}  // namespace granrheo::workflow
