// granrheo simulate: flags / INI file -> Scene, RunOptions -> RunSteadyShear
// -> summary, HDF5 run file, CSV row. Exit codes: 0 ok, 1 runtime failure
// (blow-up, I/O), 2 bad input, 128 + signal after SIGINT/SIGTERM (checkpoint
// written; --resume continues). No output file is written unless the run
// succeeds; every file is written complete or not at all. Outputs are
// test-created before the run; a final write that still fails leaves the
// result in a rescue file in $TMPDIR, named on stderr.
#include <fcntl.h>
#include <unistd.h>


#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <set>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/simulate_request.hpp"
#include "app/workflow/check_case.hpp"
#include "app/workflow/extend_run.hpp"
#include "app/workflow/run_case.hpp"
#include "common/format.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/run.hpp"
#include "dem/run_parameters.hpp"

namespace po = boost::program_options;
namespace gd = granrheo::dem;
namespace fs = std::filesystem;
namespace format = granrheo::format;

namespace {

constexpr const char* kName = "granrheo simulate";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

// The key of an INI line ("" for blanks, comments and sections).
std::string ConfigKeyOf(const std::string& line) {
  std::string t = line.substr(0, line.find('#'));
  const auto a = t.find_first_not_of(" \t\r");
  if (a == std::string::npos || t[a] == '[') return std::string();
  t = t.substr(a);
  t = t.substr(0, std::min(t.find('='), t.find_last_not_of(" \t\r") + 1));
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.pop_back();
  return t;
}

// 1-based line of `key` in an INI file's lines (the last one when `last`), 0 if absent.
// boost names a key under a [section] "section.key": the key is looked for too.
std::size_t ConfigLineOf(const std::vector<std::string>& lines, std::string key, bool last) {
  while (!key.empty() && key.front() == '-') key.erase(0, 1);
  std::size_t found = 0;
  for (const std::string& k : {key, key.find('.') == std::string::npos ? std::string() : key.substr(key.find('.') + 1)}) {
    for (std::size_t i = 0; !k.empty() && i < lines.size(); ++i)
      if (ConfigKeyOf(lines[i]) == k) {
        found = i + 1;
        if (!last) break;
      }
    if (found) break;
  }
  return found;
}

std::vector<std::string> ConfigLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// Reads an INI file as parse_config_file does, but names the file and line
// of any error (boost names neither). Stores into vm.
std::string ParseConfig(const std::string& path, const po::options_description& all, po::variables_map& vm) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "--config: '" + path + "' is a directory, not an INI file";
  std::ifstream in(path);
  if (!in) return "--config: cannot read '" + path + "'";
  const std::vector<std::string> lines = ConfigLines(path);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string t = lines[i].substr(0, lines[i].find('#'));
    const auto a = t.find_first_not_of(" \t\r");
    if (a == std::string::npos) continue;
    // Section headers too: boost prefixes the section to every option name
    // below it, so a placeholder there loops its error text as well (the CI
    // fuzzer's regress_placeholder_in_section.ini).
    if (const std::string ph = granrheo::app::BoostPlaceholderIn(t); !ph.empty())
      return "--config: " + path + ":" + std::to_string(i + 1) + ": contains '" + ph + "', which no option takes";
    if (t[a] == '[') continue;
    if (t.find('=') == std::string::npos) {
      std::string shown = lines[i];
      while (!shown.empty() && (shown.back() == '\r' || shown.back() == ' ')) shown.pop_back();
      return "--config: " + path + ":" + std::to_string(i + 1) + ": '" + shown + "' is not 'name = value'";
    }
  }
  try {
    std::ifstream again(path);
    po::store(po::parse_config_file(again, all, /*allow_unregistered=*/false), vm);
  } catch (const po::error& e) {
    std::string name;
    if (const auto* ve = dynamic_cast<const po::error_with_option_name*>(&e)) name = ve->get_option_name();
    std::string where = "--config: " + path;
    // The first line of that option; the last one when it is given twice.
    const bool last = dynamic_cast<const po::multiple_occurrences*>(&e) != nullptr;
    if (const std::size_t line = ConfigLineOf(lines, name, last)) where += ":" + std::to_string(line);
    std::string hint;
    if (name.find('.') != std::string::npos)
      hint = " (a [section] line prefixes its name to the keys below it; simulate's keys take no section)";
    return where + ": " + std::string(e.what()) + hint;
  }
  return {};
}

// Set by SIGINT/SIGTERM: the signal number. The run loop checks it between
// samples, writes a checkpoint and returns.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void OnStopSignal(int sig) {
  g_stop_signal = sig;
  // A second Ctrl-C ends the process at once. SIGTERM keeps the handler: it
  // often comes twice (timeout(1), batch systems signal the process and its
  // group), and the run stops at the next sample anyway.
  if (sig == SIGINT) std::signal(sig, SIG_DFL);
}

class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool enabled) : enabled_(enabled) {}
  void operator()(const gd::RunProgress& p) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    char buf[160];
    if (p.eta_seconds >= 0) {
      std::snprintf(buf, sizeof buf, "\rstrain %.2f / %.2f (steady from %.2f)  elapsed %.0f s  ETA %.0f s   ",
                    p.strain, p.planned_strain, p.steady_strain, p.elapsed_seconds, p.eta_seconds);
    } else {
      std::snprintf(buf, sizeof buf, "\rstrain %.2f / %.2f  elapsed %.0f s   ", p.strain, p.planned_strain,
                    p.elapsed_seconds);
    }
    std::cerr << buf << std::flush;
    shown_ = true;
  }
  void Finish() {
    if (shown_) std::cerr << "\r" << std::string(90, ' ') << "\r" << std::flush;
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace

namespace {

// One option per settable row of the parameter table, read as text and set
// through the row: a flag takes exactly the text it is given, and every
// error names the flag.
void AddParameterOptions(po::options_description& d, gd::ParameterSection section, const gd::RunParameters& base) {
  for (const gd::ParameterRow& row : gd::RunParameterTable()) {
    if (!row.flag || row.section != section) continue;
    d.add_options()(row.flag, po::value<std::string>()->default_value(gd::ValueText(row.get(base))), row.help);
  }
}

bool OnCommandLine(int argc, char** argv, const std::string& flag) {
  const std::string f = "--" + flag;
  for (int i = 1; i < argc; ++i)
    if (const std::string_view w = argv[i]; w == f || (w.starts_with(f) && w[f.size()] == '=')) return true;
  return false;
}

// Sets every row given on the command line or in the INI file; "" or what is wrong.
std::string SetParameters(const po::variables_map& vm, int argc, char** argv, const std::string& config_path,
                          gd::RunParameters& p) {
  for (const gd::ParameterRow& row : gd::RunParameterTable()) {
    if (!row.flag || !vm.count(row.flag) || vm[row.flag].defaulted()) continue;
    const std::string& text = vm[row.flag].as<std::string>();
    const std::string why = row.set(p, text);
    if (why.empty()) continue;
    if (!config_path.empty() && !OnCommandLine(argc, argv, row.flag)) {
      const std::size_t line = ConfigLineOf(ConfigLines(config_path), row.flag, /*last=*/false);
      return "--config: " + config_path + (line ? ":" + std::to_string(line) : "") + ": " + row.flag + " = '" + text +
             "': " + why;
    }
    return std::string("--") + row.flag + " '" + text + "': " + why;
  }
  return "";
}

// --extend: the run file's parameters (any flag given must agree), with
// --strain lengthened. "" or what is wrong.
std::string ApplyExtension(const po::variables_map& vm, granrheo::app::SimulateRequest& request) {
  if (!request.warm_start_path.empty())
    return "--extend and --warm-start: an extension goes on from the run file's own final state";
  const auto given = [&vm](const gd::ParameterRow& row) { return vm.count(row.flag) && !vm[row.flag].defaulted(); };
  gd::RunParameters params;
  if (std::string bad = granrheo::workflow::ExtensionParameters(request.out_path, request.extend_strain,
                                                                 request.params, given, params);
      !bad.empty())
    return bad;
  request.params = params;
  return "";
}

void AddIoOptions(po::options_description& io, granrheo::app::SimulateRequest& request, std::string& config_path) {
  io.add_options()
      ("out", po::value(&request.out_path), "HDF5 run file to write (parameters, version, series, means, final state)")
      ("snapshot", po::value(&request.snapshot_prefix),
       "write the final configuration to PREFIX.vtp (ParaView: grains as points with radius, contacts as "
       "lines coloured by force), PREFIX.xyz (extended XYZ for Ovito) and PREFIX.contacts.csv (the contact "
       "network as a table: segments and forces)")
      ("warm-start", po::value(&request.warm_start_path),
       "start from the final state of a finished run file (another I; same grains, C, K, sizes and contact "
       "parameters) instead of preparing a packing: velocities are rescaled to this I. Skips the preparation "
       "and shortens the transient; recorded in --out (/run warm_start)")
      ("csv", po::value(&request.csv_path),
       "measurements CSV to add this case's row to (created with header if absent); a row of the same "
       "case (I, C, K, seed) is replaced, never duplicated; concurrent writers take turns (file lock)")
      ("config", po::value(&config_path),
       "INI file of the same options as 'name = value' (no leading --); flags given on the command line win")
      ("quiet", po::bool_switch(&request.quiet), "no progress on stderr (progress only shows on a terminal anyway)")
      ("dry-run", po::bool_switch(&request.dry_run), "check every option and output path, then exit 0 without running")
      ("extend", po::value(&request.extend_strain),
       "STRAIN: go on with the finished run file --out names as one run of --strain that much longer, and "
       "rewrite it (atomically: the old file stays whole on failure or Ctrl-C; checkpoints and --resume work "
       "as for any run). Its parameters are read from the file (a flag that differs is refused); its "
       "/timeseries and /measurements are those of the run with --strain A+STRAIN, bit for bit at the same "
       "--threads; /run extended_by and the root's command_history record it")
      ("resume", po::bool_switch(&request.resume),
       "continue the interrupted run from its checkpoint (same options; the result is bit-identical to an "
       "uninterrupted run at the same --threads)")
      ("checkpoint", po::value(&request.checkpoint_path),
       "checkpoint file (default: beside --out, run.h5 -> run.ckpt.h5; else beside --csv); removed when the run succeeds")
      ("log", po::value(&request.log_path),
       "the run's log, appended: command, version, progress, thermo, summary (default: beside --out, run.h5 -> "
       "run.log; else beside --csv); '-': on stdout, as a sweep's cases write it into DIR/logs/")
      ("checkpoint-every", po::value(&request.checkpoint_every_seconds)->default_value(request.checkpoint_every_seconds, format::Sig(request.checkpoint_every_seconds)),
       "write the checkpoint every this many seconds of wall time (0 = only on SIGINT/SIGTERM)")
      ("checkpoint-strain", po::value(&request.checkpoint_every_strain)->default_value(request.checkpoint_every_strain, format::Sig(request.checkpoint_every_strain)),
       "... and/or every this much strain (0 = off)")
      ("progress-every", po::value(&request.progress_every_seconds)->default_value(request.progress_every_seconds, format::Sig(request.progress_every_seconds)),
       "seconds between progress lines on stdout (when it is not a terminal) and in the log")
      ("thermo", po::value(&request.thermo_every_strain)->default_value(request.thermo_every_strain, format::Sig(request.thermo_every_strain)),
       "a thermo line (step, strain, mu, phi, Z, kinetic energy, max overlap, rebuilds) every this much strain, "
       "in the log and on stdout when it is not a terminal; given, also on a terminal instead of the progress bar "
       "(0 = none)")
      ("help,h", "show this help");
}

}  // namespace

int granrheo::app::ParseSimulateOptions(int argc, char** argv, SimulateRequest& request) {
  request = granrheo::app::DefaultSimulateRequest();
  const gd::RunParameters defaults = request.params;
  std::string config_path;

  po::options_description scene_opts("Scene (dimensionless, d = rho = P = 1; defaults are the paper's unless noted)");
  AddParameterOptions(scene_opts, gd::ParameterSection::kScene, defaults);
  po::options_description run_opts("Run and statistics");
  AddParameterOptions(run_opts, gd::ParameterSection::kRun, defaults);
  po::options_description io_opts("Input and output");
  AddParameterOptions(io_opts, gd::ParameterSection::kOutput, defaults);
  AddIoOptions(io_opts, request, config_path);
  po::options_description all;
  all.add(scene_opts).add(run_opts).add(io_opts);

  for (int i = 1; i < argc; ++i)
    if (const std::string ph = granrheo::app::BoostPlaceholderIn(argv[i]); !ph.empty())
      return BadInput("argument '" + std::string(argv[i]) + "' contains '" + ph + "', which no option takes");

  po::variables_map vm;
  try {
    // Positional words are collected only to be refused by name below.
    po::options_description hidden;
    hidden.add_options()("positional", po::value<std::vector<std::string>>());
    po::options_description cli;
    cli.add(all).add(hidden);
    po::positional_options_description positional;
    positional.add("positional", -1);
    po::store(po::command_line_parser(argc, argv)
                  .options(cli)
                  .positional(positional)
                  // No abbreviations: --gra must not quietly mean --grains.
                  .style(granrheo::app::kNoGuessing)
                  .run(),
              vm);
    if (vm.count("positional"))
      return BadInput("unexpected argument '" + vm["positional"].as<std::vector<std::string>>().front() +
                      "' (options start with --)");
    // boost takes the word after a flag that wants a value even when it is a
    // flag: `--csv --dry-run` ran the whole simulation and wrote the CSV
    // '--dry-run' (found by tests/fuzz/fuzz_simulate_cli.cpp). A file name
    // starting with '-' is written ./-name.
    for (const char* name : {"out", "csv", "config", "checkpoint", "log", "coulomb-base", "se-method"})
      if (vm.count(name) && !vm[name].defaulted())
        if (const auto& v = vm[name].as<std::string>(); !v.empty() && v[0] == '-' && !(v == "-" && name == std::string("log")))
          return BadInput(std::string("--") + name + " '" + v + "': a value is expected, not an option" +
                          (std::string(name) == "coulomb-base" || std::string(name) == "se-method"
                               ? ""
                               : " (write ./" + v + " for a file named so)"));
    if (vm.count("help")) {
      std::cout << "usage: granrheo simulate [options]\n\n"
                   "Steady plane shear of cohesive disks (Lees-Edwards, prescribed shear rate and\n"
                   "normal stress); prints mu, phi, Z, ... with block-averaged standard errors.\n"
                   "The paper (Macaulay & Rognon) used 10,000 grains and a strain window of 15.\n\n"
                << all << "\n";
      return 0;
    }
  } catch (const po::error& e) {
    return BadInput(std::string(e.what()));
  }
  try {
    if (vm.count("config")) {
      // Stored after the command line, so flags win (store keeps the first value).
      if (const std::string bad = ParseConfig(vm["config"].as<std::string>(), all, vm); !bad.empty())
        return BadInput(bad);
    }
    po::notify(vm);
  } catch (const po::error& e) {
    std::string where = vm.count("config") ? " (command line or --config file)" : "";
    return BadInput(std::string(e.what()) + where);
  }
  if (const std::string bad = SetParameters(vm, argc, argv, config_path, request.params); !bad.empty())
    return BadInput(bad);
  if (vm.count("extend"))
    if (const std::string bad = ApplyExtension(vm, request); !bad.empty()) return BadInput(bad);
  request.thermo_on_terminal = vm.count("thermo") && !vm["thermo"].defaulted();
  return -1;
}


int granrheo::app::ParseSimulateWords(std::vector<std::string> words, SimulateRequest& request) {
  words.insert(words.begin(), "simulate");
  auto argv = granrheo::workflow::ArgvOf(words);
  return ParseSimulateOptions(static_cast<int>(words.size()), argv.data(), request);
}

int granrheo::app::ParseSimulate(int argc, char** argv, SimulateRequest& request) {
  if (const int code = ParseSimulateOptions(argc, argv, request); code != -1) return code;
  if (const std::string bad = granrheo::workflow::CheckCaseRequest(request); !bad.empty()) return BadInput(bad);
  request.command_line = "granrheo";
  for (int i = 0; i < argc; ++i) request.command_line += std::string(" ") + argv[i];
  return -1;
}


int granrheo::app::RunSimulate(int argc, char** argv) {
  SimulateRequest request;
  if (const int code = ParseSimulate(argc, argv, request); code >= 0) return code;
  return RunSimulateRequest(std::move(request));
}

int granrheo::app::RunSimulateRequest(SimulateRequest request) {
  if (request.dry_run) {
    std::cout << kName << ": dry run: every option and output path checks out; nothing was run\n";
    return 0;
  }
  // SIGINT/SIGTERM: a checkpoint at the next sample, then exit 128 + signal.
  g_stop_signal = 0;
  struct sigaction action{}, old_int{}, old_term{};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, &old_int);
  ::sigaction(SIGTERM, &action, &old_term);
  struct RestoreSignals {
    struct sigaction i, t;
    ~RestoreSignals() {
      ::sigaction(SIGINT, &i, nullptr);
      ::sigaction(SIGTERM, &t, nullptr);
    }
  } restore{old_int, old_term};

  const bool thermo_shown = !request.quiet && (request.thermo_on_terminal || !::isatty(STDOUT_FILENO));
  ProgressPrinter printer(!request.quiet && ::isatty(STDERR_FILENO) && !(thermo_shown && request.thermo_on_terminal));
  const bool lines_on_stdout = !request.quiet && !::isatty(STDOUT_FILENO);
  auto line = [](std::ostream& o, const std::string& text, const char* prefix) {
    o << prefix << text << (text.empty() || text.back() != '\n' ? "\n" : "") << std::flush;
  };
  granrheo::workflow::CaseIo io;
  io.out = [&](const std::string& t) { line(std::cout, t, ""); };
  io.err = [&](const std::string& t) { line(std::cerr, t, "granrheo simulate: "); };
  io.sample = [&](const gd::RunProgress& p) { printer(p); };
  io.progress_line = [&](const std::string& t) {
    if (lines_on_stdout) std::cout << t << std::endl;
  };
  io.progress_done = [&] { printer.Finish(); };
  if (thermo_shown) io.thermo = [](const std::string& t) { std::cout << t << std::endl; };
  io.stop = &g_stop_signal;
  const granrheo::workflow::CaseOutcome outcome = granrheo::workflow::RunCase(std::move(request), io);
  if (outcome.exit_code == 2 && !outcome.bad_input.empty()) return BadInput(outcome.bad_input);
  return outcome.exit_code;
}
