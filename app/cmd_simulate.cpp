// granrheo simulate: flags / INI file -> Scene, RunOptions -> RunSteadyShear
// -> summary, HDF5 run file, CSV row. Exit codes: 0 ok, 1 runtime failure
// (blow-up, I/O), 2 bad input, 128 + signal after SIGINT/SIGTERM (checkpoint
// written; --resume continues). No output file is written unless the run
// succeeds; every file is written complete or not at all. Outputs are
// test-created before the run; a final write that still fails leaves the
// result in a rescue file in $TMPDIR, named on stderr.
#include <fcntl.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <boost/program_options.hpp>
#include <charconv>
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
#include "dem/io/checkpoint.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/io/snapshot.hpp"
#include "dem/run.hpp"
#include "granrheo/version.hpp"

namespace po = boost::program_options;
namespace gd = granrheo::dem;
namespace fs = std::filesystem;

namespace {

constexpr const char* kName = "granrheo simulate";

using granrheo::app::Text;

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

// What the run file records as /run warm_start (NaN: the donor's I unknown,
// after a resume that did not reload the donor).
std::string WarmStartNote(const std::string& path, double donor_I) {
  return "warm start from " + fs::absolute(path).string() +
         (std::isnan(donor_I) ? std::string() : " (I = " + Text(donor_I) + ")");
}

// Validate() messages start with the field name ("I = -1: must be > 0"):
// prefix the flag that sets it.
std::string FlagFor(const std::string& message) {
  static const std::map<std::string, std::string> kFlags = {
      {"window_strain", "--strain"},
      {"sample_strain", "--sample-strain"},
      {"max_transient_strain", "--max-transient-strain"},
      {"target_mu_rel_se", "--target-se"},
      {"target_phi_se", "--target-se-phi"},
      {"min_window_strain", "--min-window"},
      {"check_strain", "--check-strain"},
      {"profile_bins", "--profile-bins"},
      {"steady.min_transient_strain", "--min-transient-strain"},
      {"steady.transient_safety_factor", "--transient-safety"},
  };
  const std::string field = message.substr(0, message.find(' '));
  std::string flag;
  if (const auto it = kFlags.find(field); it != kFlags.end()) {
    flag = it->second;
  } else {
    flag = "--" + field;
    for (char& c : flag)
      if (c == '_') c = '-';
  }
  // "field = value: reason" -> "--flag value: reason" (the internal name is
  // not what the user typed).
  const std::string eq = field + " = ";
  if (message.compare(0, eq.size(), eq) == 0) return flag + " " + message.substr(eq.size());
  return flag + ": " + message;
}

// Rough peak memory of a run, per grain: particle arrays, pair list with
// histories, neighbour and cell lists (measured: peak RSS 20.7 MB at 200
// grains, 22.3 MB at 5000, --threads 1, i.e. ~0.35 kB per grain; taken ~3x),
// plus per-thread force buffers.
constexpr double kBytesPerGrain = 1000, kBytesPerGrainThread = 32;

double PhysicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

std::string Gigabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, bytes >= 1e11 ? "%.0f GB" : "%.3g GB", bytes / 1e9);
  return buf;
}

// Options whose value must be an integer (boost's own message only says the
// argument is invalid).
bool IsIntegerOption(std::string name) {
  while (!name.empty() && name.front() == '-') name.erase(0, 1);
  static const std::set<std::string> kInts = {"grains", "seed", "steps-per-collision", "threads", "profile-bins"};
  return kInts.count(name) > 0;
}

std::string PoMessage(const po::error& e) {
  std::string m = e.what();
  if (const auto* v = dynamic_cast<const po::invalid_option_value*>(&e); v && IsIntegerOption(v->get_option_name()))
    m += ": an integer is expected";
  return m;
}

// Reads an INI file as parse_config_file does, but names the file and line
// of any error (boost names neither). Stores into vm.
std::string ParseConfig(const std::string& path, const po::options_description& all, po::variables_map& vm) {
  std::ifstream in(path);
  if (!in) return "--config: cannot read '" + path + "'";
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  auto key_of = [](const std::string& line) {
    std::string t = line.substr(0, line.find('#'));
    const auto a = t.find_first_not_of(" \t\r");
    if (a == std::string::npos) return std::string();
    t = t.substr(a);
    return t.substr(0, std::min(t.find('='), t.find_last_not_of(" \t\r") + 1));
  };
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
    // Find the line of the offending option.
    std::string name;
    if (const auto* ve = dynamic_cast<const po::error_with_option_name*>(&e)) name = ve->get_option_name();
    while (!name.empty() && name.front() == '-') name.erase(0, 1);
    std::string where = "--config: " + path;
    // The first line of that option; the last one when it is given twice.
    const bool last = dynamic_cast<const po::multiple_occurrences*>(&e) != nullptr;
    std::size_t found = 0;
    for (std::size_t i = 0; !name.empty() && i < lines.size(); ++i) {
      std::string k = key_of(lines[i]);
      while (!k.empty() && (k.back() == ' ' || k.back() == '\t')) k.pop_back();
      if (k == name) {
        found = i + 1;
        if (!last) break;
      }
    }
    if (found) where += ":" + std::to_string(found);
    return where + ": " + PoMessage(e);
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

// The log beside the outputs: command line, version, progress, summary.
class RunLog {
 public:
  void Open(const std::string& path) {
    if (path.empty()) return;
    out_.open(path, std::ios::app);
    path_ = path;
  }
  bool open() const { return out_.is_open(); }
  const std::string& path() const { return path_; }
  void Line(const std::string& text) {
    if (!out_) return;
    out_ << text;
    if (text.empty() || text.back() != '\n') out_ << '\n';
    out_.flush();
  }

 private:
  std::ofstream out_;
  std::string path_;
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

int granrheo::app::ParseSimulate(int argc, char** argv, SimulateRequest& request) {
  request = SimulateRequest{};
  gd::Scene& scene = request.scene;
  scene.grains = 2000;  // CLI default: a run of minutes; the paper used 10,000
  gd::SimulationOptions& sim = request.sim;
  gd::RunOptions& run = request.run;
  std::string& out_path = request.out_path;
  std::string& csv_path = request.csv_path;
  std::string size_sampling = gd::SizeSamplingName(scene.size_sampling);
  std::string config_path, coulomb = "repulsive", se_method = gd::SeMethodName(run.blocking.se_method);
  std::uint64_t seed = 1;
  std::string seed_text;
  bool& quiet = request.quiet;
  bool& dry_run = request.dry_run;

  po::options_description scene_opts("Scene (dimensionless, d = rho = P = 1; defaults are the paper's unless noted)");
  scene_opts.add_options()
      ("I", po::value(&scene.I)->default_value(scene.I, Text(scene.I)), "inertial number gammadot d sqrt(rho/P), > 0 (paper: 5e-3 .. 0.3)")
      ("C", po::value(&scene.C)->default_value(scene.C, Text(scene.C)), "cohesion number f0/(P d), >= 0 (paper: 0 .. 10)")
      ("K", po::value(&scene.K)->default_value(scene.K, Text(scene.K)), "stiffness number P/k, 0 < K < 0.1 (paper: 1e-5 .. 1e-3)")
      ("grains", po::value(&scene.grains)->default_value(scene.grains, Text(scene.grains)),
       "number of grains, >= 100 (default 2000 so a run takes minutes; PAPER: 10000)")
      // Read as text: boost's unsigned parse takes "-1" as 2^64 - 1.
      ("seed", po::value(&seed_text)->default_value(Text(seed)), "random seed, a whole number >= 0 (same seed and --threads: same result)")
      ("polydispersity", po::value(&scene.polydispersity)->default_value(scene.polydispersity, Text(scene.polydispersity)), "diameters uniform in [(1-p) d, (1+p) d]")
      ("size-sampling", po::value(&size_sampling)->default_value(size_sampling, Text(size_sampling)),
       "diameters: 'stratified' (one draw per 1/N slice of the range: every seed has the distribution) or "
       "'random' (N independent draws; the mean d^2 then varies ~1% between seeds at 400 grains)")
      ("restitution", po::value(&scene.restitution)->default_value(scene.restitution, Text(scene.restitution)), "normal restitution e_n")
      ("friction", po::value(&scene.friction)->default_value(scene.friction, Text(scene.friction)), "contact friction mu_p")
      ("kt-over-k", po::value(&scene.kt_over_k)->default_value(scene.kt_over_k, Text(scene.kt_over_k)), "tangential stiffness k_t / k")
      ("coulomb-base", po::value(&coulomb)->default_value(coulomb, Text(coulomb)),
       "normal force bounding friction: 'repulsive' (adhesion excluded) or 'total'")
      ("steps-per-collision", po::value(&scene.steps_per_collision)->default_value(scene.steps_per_collision, Text(scene.steps_per_collision)), "dt = t_c / this, >= 10")
      ("barostat-gain", po::value(&scene.barostat_gain)->default_value(scene.barostat_gain, Text(scene.barostat_gain)), "hdot/h = gain gammadot (syy - P)/P")
      ("barostat-max-rate", po::value(&scene.barostat_max_rate)->default_value(scene.barostat_max_rate, Text(scene.barostat_max_rate)), "cap on |hdot/h| / gammadot");

  po::options_description run_opts("Run and statistics");
  run_opts.add_options()
      ("strain", po::value(&run.window_strain)->default_value(run.window_strain, Text(run.window_strain)),
       "averaging window after steady state, in shear strain (PAPER: 15)")
      ("sample-strain", po::value(&run.sample_strain)->default_value(run.sample_strain, Text(run.sample_strain)), "strain between samples")
      ("min-transient-strain", po::value(&run.steady.min_transient_strain)->default_value(run.steady.min_transient_strain, Text(run.steady.min_transient_strain)),
       "never average before this strain")
      ("transient-safety", po::value(&run.steady.transient_safety_factor)->default_value(run.steady.transient_safety_factor, Text(run.steady.transient_safety_factor)),
       "steady start = this x the strain MSER detects")
      ("max-transient-strain", po::value(&run.max_transient_strain)->default_value(run.max_transient_strain, Text(run.max_transient_strain)),
       "give up waiting for steady state after this strain (result flagged)")
      ("target-se", po::value(&run.target_mu_rel_se)->default_value(run.target_mu_rel_se, Text(run.target_mu_rel_se)),
       "stop early once SE(mu)/mu <= this (0 = off: full window), two-stage: after a pilot of --min-window strain "
       "the run commits to the window that brings every target's SE to it (SE ~ W^-1/2) with >= 20 effective "
       "samples, and runs to it (stopping where the SE first looks small picks lucky windows). "
       "The summary says whether each target was met")
      ("target-se-phi", po::value(&run.target_phi_se)->default_value(run.target_phi_se, Text(run.target_phi_se)),
       "stop early once SE(phi) <= this, absolute (0 = off)")
      ("min-window", po::value(&run.min_window_strain)->default_value(run.min_window_strain, Text(run.min_window_strain)),
       "with --target-se: the pilot window, strain")
      ("check-strain", po::value(&run.check_strain)->default_value(run.check_strain, Text(run.check_strain)), "re-detect steady state every this strain")
      ("se-method", po::value(&se_method)->default_value(se_method, Text(se_method)),
       "SE of every mean: 'spectral' (AR spectral density at zero over the series and its block means) or "
       "'blocking' (Flyvbjerg-Petersen plateau; low by 15-30% on short windows). Both are stored in --out")
      ("profile-bins", po::value(&run.profile_bins)->default_value(run.profile_bins, Text(run.profile_bins)), "velocity-profile slabs for the banding check")
      ("threads", po::value(&sim.threads)->default_value(sim.threads, Text(sim.threads)), "OpenMP threads (0 = all cores from 10,000 grains, else 1: threads do not pay below)")
      ("skin", po::value(&sim.skin)->default_value(sim.skin, Text(sim.skin)), "Verlet skin, d")
      ("accel-filter-time", po::value(&sim.accel_filter_time)->default_value(sim.accel_filter_time, Text(sim.accel_filter_time)),
       "time constant of the low-pass filter on each grain's acceleration behind A_filtered, t_i = d sqrt(rho/P) "
       "(0 = off); >> the collision time, it gives the rigid-grain limit")
      ("max-overlap", po::value(&sim.max_overlap)->default_value(sim.max_overlap, Text(sim.max_overlap)), "stop as blown up when an overlap exceeds this, d (0 = max(0.1, 20 K): the largest contact forces reach ~10 P d)");

  po::options_description io_opts("Input and output");
  io_opts.add_options()
      ("out", po::value(&out_path), "HDF5 run file to write (parameters, version, series, means, final state)")
      ("snapshot", po::value(&request.snapshot_prefix),
       "write the final configuration to PREFIX.vtp (ParaView: grains as points with radius, contacts as "
       "lines coloured by force), PREFIX.xyz (extended XYZ for Ovito) and PREFIX.contacts.csv (the contact "
       "network as a table: segments and forces)")
      ("warm-start", po::value(&request.warm_start_path),
       "start from the final state of a finished run file (another I; same grains, C, K, sizes and contact "
       "parameters) instead of preparing a packing: velocities are rescaled to this I. Skips the preparation "
       "and shortens the transient; recorded in --out (/run warm_start)")
      ("snapshots", po::value(&run.frame_every_strain)->default_value(run.frame_every_strain, Text(run.frame_every_strain)),
       "keep a frame (grains and contact forces) at strain 0, every this much strain and at the end, in --out's "
       "/frames group (h5py: one group per frame); 'granrheo export' writes them for Ovito and ParaView (0 = none)")
      ("csv", po::value(&csv_path),
       "measurements CSV to add this case's row to (created with header if absent); a row of the same "
       "case (I, C, K, seed) is replaced, never duplicated; concurrent writers take turns (file lock)")
      ("config", po::value(&config_path),
       "INI file of the same options as 'name = value' (no leading --); flags given on the command line win")
      ("quiet", po::bool_switch(&quiet), "no progress on stderr (progress only shows on a terminal anyway)")
      ("dry-run", po::bool_switch(&dry_run), "check every option and output path, then exit 0 without running")
      ("resume", po::bool_switch(&request.resume),
       "continue the interrupted run from its checkpoint (same options; the result is bit-identical to an "
       "uninterrupted run at the same --threads)")
      ("checkpoint", po::value(&request.checkpoint_path),
       "checkpoint file (default: beside --out, run.h5 -> run.ckpt.h5; else beside --csv); removed when the run succeeds")
      ("checkpoint-every", po::value(&request.checkpoint_every_seconds)->default_value(request.checkpoint_every_seconds, Text(request.checkpoint_every_seconds)),
       "write the checkpoint every this many seconds of wall time (0 = only on SIGINT/SIGTERM)")
      ("checkpoint-strain", po::value(&request.checkpoint_every_strain)->default_value(request.checkpoint_every_strain, Text(request.checkpoint_every_strain)),
       "... and/or every this much strain (0 = off)")
      ("progress-every", po::value(&request.progress_every_seconds)->default_value(request.progress_every_seconds, Text(request.progress_every_seconds)),
       "seconds between progress lines on stdout (when it is not a terminal) and in the log")
      ("help,h", "show this help");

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
    for (const char* name : {"out", "csv", "config", "checkpoint", "coulomb-base", "se-method"})
      if (vm.count(name) && !vm[name].defaulted())
        if (const auto& v = vm[name].as<std::string>(); !v.empty() && v[0] == '-')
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
    return BadInput(PoMessage(e));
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
    return BadInput(PoMessage(e) + where);
  }

  {
    const char* b = seed_text.data();
    const char* e = b + seed_text.size();
    const auto [end, ec] = std::from_chars(b, e, seed);
    if (seed_text.empty() || ec != std::errc() || end != e)
      return BadInput("--seed '" + seed_text + "': a whole number from 0 to 18446744073709551615 is expected");
  }
  scene.seed = seed;
  if (coulomb == "repulsive") scene.coulomb_base = gd::CoulombBase::kRepulsive;
  else if (coulomb == "total") scene.coulomb_base = gd::CoulombBase::kTotal;
  else return BadInput("--coulomb-base: '" + coulomb + "' is not 'repulsive' or 'total'");
  if (size_sampling == "stratified") scene.size_sampling = gd::SizeSampling::kStratified;
  else if (size_sampling == "random") scene.size_sampling = gd::SizeSampling::kRandom;
  else return BadInput("--size-sampling: '" + size_sampling + "' is not 'stratified' or 'random'");
  try {
    run.blocking.se_method = gd::ParseSeMethod(se_method);
  } catch (const std::invalid_argument& e) {
    return BadInput(std::string("--se-method: ") + e.what());
  }
  if (const std::string bad = sim.Validate(scene); !bad.empty()) return BadInput(FlagFor(bad));
  if (const std::string bad = run.Validate(); !bad.empty()) return BadInput(FlagFor(bad));
  if (sim.threads < 0) return BadInput("--threads: must be >= 0");
  const long cores = ::sysconf(_SC_NPROCESSORS_ONLN);
  const double threads = sim.threads > 0 ? sim.threads : static_cast<double>(cores > 0 ? cores : 1);
  if (const double need = (kBytesPerGrain + kBytesPerGrainThread * threads) * scene.grains,
      have = PhysicalMemoryBytes();
      have > 0 && need > have)
    return BadInput("--grains " + Text(scene.grains) + ": needs about " + Gigabytes(need) +
                    " of memory; this machine has " + Gigabytes(have));
  for (const auto& [flag, v] : {std::pair{"--checkpoint-every", request.checkpoint_every_seconds},
                                std::pair{"--checkpoint-strain", request.checkpoint_every_strain},
                                std::pair{"--progress-every", request.progress_every_seconds}})
    if (!(v >= 0) || !std::isfinite(v)) return BadInput(std::string(flag) + " " + Text(v) + ": must be >= 0");
  if (!out_path.empty()) {
    if (const std::string bad = CheckOutputPath("--out", out_path); !bad.empty()) return BadInput(bad);
  }
  // Frames live only in the run file: without one they would be computed and lost.
  if (run.frame_every_strain > 0 && out_path.empty())
    return BadInput("--snapshots " + Text(run.frame_every_strain) +
                    ": frames are kept in the run file's /frames group; give --out FILE.h5 (or --snapshot PREFIX "
                    "for one final frame as files)");
  if (!csv_path.empty()) {
    if (const std::string bad = CheckOutputPath("--csv", csv_path); !bad.empty()) return BadInput(bad);
    if (const std::string bad = gd::io::CheckMeasurementsCsv(csv_path); !bad.empty())
      return BadInput("--csv: " + bad);
  }
  if (!request.snapshot_prefix.empty())
    for (const char* ext : {".vtp", ".xyz", ".contacts.csv"})
      if (const std::string bad = CheckOutputPath("--snapshot", request.snapshot_prefix + ext); !bad.empty())
        return BadInput(bad);
  if (!out_path.empty() && !csv_path.empty() && fs::absolute(out_path) == fs::absolute(csv_path))
    return BadInput("--out and --csv name the same file");
  if (!request.warm_start_path.empty()) {
    std::error_code ec;
    if (!fs::is_regular_file(request.warm_start_path, ec))
      return BadInput("--warm-start " + request.warm_start_path + ": no such file");
    if (!out_path.empty() && fs::absolute(out_path) == fs::absolute(request.warm_start_path))
      return BadInput("--warm-start and --out name the same file");
    // The donor must be this scene but for I (and the seed): same grains,
    // sizes, C, K and contact parameters.
    try {
      const std::string diff = gd::io::FirstParameterDifference(
          request.warm_start_path, scene, sim, run, [](const gd::io::RecordedParameter& p) {
            return p.group == "scene" && p.name != "I" && p.name != "W" && p.name != "seed" && p.name != "shear_rate";
          });
      if (!diff.empty()) return BadInput("--warm-start " + request.warm_start_path + ": " + diff);
    } catch (const std::exception& e) {
      return BadInput("--warm-start " + request.warm_start_path + ": " + e.what());
    }
  }

  if (request.checkpoint_path.empty()) request.checkpoint_path = DefaultCheckpointPath(request);
  request.log_path = DefaultLogPath(request);
  if (!request.checkpoint_path.empty()) {
    if (const std::string bad = CheckOutputPath("--checkpoint", request.checkpoint_path); !bad.empty())
      return BadInput(bad);
  } else if (request.resume) {
    return BadInput("--resume: nothing to resume from (give --out, --csv or --checkpoint)");
  }
  if (!request.log_path.empty()) {
    if (const std::string bad = CheckOutputPath("log file", request.log_path); !bad.empty()) return BadInput(bad);
  }
  return -1;
}

namespace {

std::string WithExtension(const std::string& path, const std::string& ext) {
  return fs::path(path).replace_extension(ext).string();
}

}  // namespace

std::string granrheo::app::DefaultCheckpointPath(const SimulateRequest& r) {
  if (!r.out_path.empty()) return WithExtension(r.out_path, ".ckpt.h5");
  if (!r.csv_path.empty())
    return WithExtension(r.csv_path, ".I" + Text(r.scene.I) + "_C" + Text(r.scene.C) + "_K" + Text(r.scene.K) +
                                         "_s" + Text(r.scene.seed) + ".ckpt.h5");
  return {};
}

std::string granrheo::app::DefaultLogPath(const SimulateRequest& r) {
  const std::string& beside = !r.out_path.empty() ? r.out_path : r.csv_path;
  if (beside.empty()) return {};
  const std::string log = WithExtension(beside, ".log");
  return log == r.out_path || log == r.csv_path ? beside + ".log" : log;
}

namespace {

std::string RescuePath(const char* ext) {
  const char* tmp = std::getenv("TMPDIR");
  const fs::path dir = tmp && *tmp ? fs::path(tmp) : fs::temp_directory_path();
  return (dir / ("granrheo-rescue-" + std::to_string(::getpid()) + ext)).string();
}

const char* SignalName(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

}  // namespace

int granrheo::app::RunSimulate(int argc, char** argv) {
  SimulateRequest request;
  if (const int code = ParseSimulate(argc, argv, request); code >= 0) return code;
  if (request.dry_run) return 0;
  const gd::Scene& scene = request.scene;
  const gd::SimulationOptions& sim = request.sim;
  gd::RunOptions& run = request.run;
  const std::string& out_path = request.out_path;
  const std::string& csv_path = request.csv_path;
  const std::string& ckpt_path = request.checkpoint_path;

  // Whether a checkpoint is there is checked only now (a sweep parses its
  // cases long before it runs them).
  if (!ckpt_path.empty()) {
    std::error_code ec;
    const bool exists = fs::exists(ckpt_path, ec);
    if (request.resume && !exists) return BadInput("--resume: no checkpoint '" + ckpt_path + "' to continue from");
    if (!request.resume && exists)
      return BadInput("checkpoint '" + ckpt_path +
                      "' of an interrupted run exists: add --resume to continue it, or delete it to start over");
  }

  // A kill -9 during a checkpoint write leaves its temp file (AtomicFile):
  // remove such leftovers of this checkpoint.
  if (!ckpt_path.empty()) {
    const fs::path ck(ckpt_path);
    const std::string prefix = "." + ck.filename().string() + ".tmp-";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(ck.parent_path().empty() ? fs::path(".") : ck.parent_path(), ec))
      if (e.path().filename().string().starts_with(prefix)) fs::remove(e.path(), ec);
  }

  std::string command = "granrheo";
  for (int i = 0; i < argc; ++i) command += std::string(" ") + argv[i];
  // The command to continue this run after an interruption.
  std::string resume_command = command;
  if (!request.resume) resume_command += " --resume";

  RunLog log;
  log.Open(request.log_path);
  if (!request.log_path.empty() && !log.open()) {
    std::cerr << kName << ": cannot open the log '" << request.log_path << "'\n";
    return 2;
  }
  log.Line("=== " + granrheo::dem::io::UtcNow() + " " + command);
  log.Line(std::string("granrheo ") + granrheo::kVersion + " (" + granrheo::kGitDescribe + ")");
  if (out_path.empty() && csv_path.empty())
    std::cerr << kName << ": warning: no --out or --csv: the result is printed but nothing will be saved\n";

  gd::RunControl control;
  gd::io::Checkpoint loaded;
  if (request.resume) {
    try {
      loaded = gd::io::ReadCheckpoint(ckpt_path, scene, sim, run);
    } catch (const gd::io::CheckpointMismatch& e) {
      log.Line(std::string("refused: ") + e.what());
      return BadInput(std::string("--resume: ") + e.what());
    } catch (const std::exception& e) {
      log.Line(std::string("cannot resume: ") + e.what());
      std::cerr << kName << ": --resume: " << e.what() << "\n";
      return 1;
    }
    control.resume_simulation = loaded.simulation;
    control.resume_state = std::move(loaded.loop);
    if (!request.warm_start_path.empty()) control.warm_start_note = WarmStartNote(request.warm_start_path, NAN);
    const auto& st = control.resume_state;
    const std::string msg = "resuming from " + ckpt_path + " at strain " +
                            Text(st.samples.back().strain - st.base_strain);
    std::cout << msg << "\n";
    log.Line(msg);
  }
  if (!request.resume && !request.warm_start_path.empty()) {
    try {
      auto start = std::make_shared<gd::Simulation>(scene, gd::SimulationOptionsAsUsed(scene, sim, run));
      H5::Exception::dontPrint();
      H5::H5File donor(request.warm_start_path, H5F_ACC_RDONLY);
      if (!donor.nameExists("/state"))
        return BadInput("--warm-start " + request.warm_start_path + ": the run file holds no final state (/state)");
      const double donor_I = start->WarmStart(donor.openGroup("/state"));
      control.start_simulation = start;
      control.warm_start_note = WarmStartNote(request.warm_start_path, donor_I);
      std::cout << "warm start from " << request.warm_start_path << " (I = " << Text(donor_I) << ")\n";
      log.Line(control.warm_start_note);
    } catch (const H5::Exception& e) {
      return BadInput("--warm-start " + request.warm_start_path + ": " + e.getDetailMsg());
    } catch (const std::exception& e) {
      return BadInput("--warm-start " + request.warm_start_path + ": " + e.what());
    }
  }
  if (!ckpt_path.empty()) {
    control.checkpoint_every_seconds = request.checkpoint_every_seconds;
    control.checkpoint_every_strain = request.checkpoint_every_strain;
    control.checkpoint = [&](const gd::Simulation& s, const gd::RunLoopState& st) {
      gd::io::WriteCheckpoint(ckpt_path, scene, sim, run, s, st, command);
      log.Line("checkpoint at strain " + Text(st.samples.back().strain - st.base_strain) + ": " + ckpt_path);
    };
    control.checkpoint_failed = [&](const std::string& what) {
      std::cerr << kName << ": warning: checkpoint not written: " << what << "\n";
      log.Line("warning: checkpoint not written: " + what);
    };
  }
  g_stop_signal = 0;
  control.stop = &g_stop_signal;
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

  ProgressPrinter printer(!request.quiet && ::isatty(STDERR_FILENO));
  const bool lines_on_stdout = !request.quiet && !::isatty(STDOUT_FILENO);
  auto last_line = std::chrono::steady_clock::now();
  run.progress = [&](const gd::RunProgress& p) {
    printer(p);
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_line).count() < request.progress_every_seconds) return;
    last_line = now;
    const std::string line = ProgressLine(p);
    if (lines_on_stdout) std::cout << line << std::endl;
    log.Line(line);
  };

  gd::RunResult result;
  try {
    result = gd::RunSteadyShear(scene, sim, run, control);
  } catch (const gd::SimulationError& e) {
    printer.Finish();
    std::error_code ec;
    if (!ckpt_path.empty()) fs::remove(ckpt_path, ec);  // it would blow up again
    log.Line(std::string("the simulation failed: ") + e.what());
    std::cerr << kName << ": the simulation failed: " << e.what() << "\nno output written\n";
    return 1;
  } catch (const std::invalid_argument& e) {
    printer.Finish();
    log.Line(std::string("refused: ") + e.what());
    return BadInput(FlagFor(e.what()));
  } catch (const std::exception& e) {
    printer.Finish();
    log.Line(std::string("failed: ") + e.what());
    std::cerr << kName << ": " << e.what() << "\nno output written\n";
    return 1;
  }
  printer.Finish();

  if (result.interrupted) {
    const int sig = g_stop_signal;
    std::string msg = std::string("interrupted by ") + SignalName(sig) + " at strain " +
                      Text(result.interrupted_strain);
    if (result.interrupted_in_preparation) {
      msg = std::string("interrupted by ") + SignalName(sig) + " during the preparation (" +
            Text(std::round(result.prepare_seconds * 10) / 10) +
            " s in): nothing was sheared, so there is no checkpoint; run the same command again to start over";
    } else if (ckpt_path.empty()) {
      msg += "; no checkpoint (no --out, --csv or --checkpoint): the run is lost";
    } else {
      msg += "; checkpoint written to " + ckpt_path + "\nresume with: " + resume_command;
    }
    std::cerr << kName << ": " << msg << "\n";
    log.Line(msg);
    return 128 + (sig > 0 ? sig : SIGTERM);
  }

  std::cout << result.Summary();
  log.Line(result.Summary());
  bool rescued = false;
  auto say = [&](const std::string& line) {
    std::cout << line << "\n";
    log.Line(line);
  };
  auto fail = [&](const std::string& line) {
    std::cerr << kName << ": " << line << "\n";
    log.Line(line);
  };
  if (!out_path.empty()) {
    gd::io::RunFileOptions fo;
    fo.command_line = command;
    fo.save_state = [&](H5::Group& g) { result.simulation->Save(g); };
    try {
      gd::io::WriteRunFile(out_path, result, fo);
      say("wrote " + out_path);
    } catch (const std::exception& e) {
      fail(e.what());
      const std::string rescue = RescuePath(".h5");
      try {
        gd::io::WriteRunFile(rescue, result, fo);
        fail("the result is kept in " + rescue + " (move it to " + out_path + ")");
      } catch (const std::exception& e2) {
        fail(std::string("and the rescue copy failed too: ") + e2.what());
      }
      rescued = true;
    }
  }
  if (!csv_path.empty()) {
    try {
      const auto added = gd::io::AppendMeasurementsCsv(csv_path, result.measurements);
      say((added == gd::io::AppendResult::kReplaced ? "replaced this case's row in " : "appended a row to ") +
          csv_path);
    } catch (const std::exception& e) {
      fail(e.what());
      const std::string rescue = RescuePath(".csv");
      try {
        gd::io::AppendMeasurementsCsv(rescue, result.measurements);
        fail("the row is kept in " + rescue + " (add it to " + csv_path + ")");
      } catch (const std::exception& e2) {
        fail(std::string("and the rescue copy failed too: ") + e2.what());
      }
      rescued = true;
    }
  }
  bool snapshot_failed = false;
  if (!request.snapshot_prefix.empty() && result.simulation) {
    const gd::io::SnapshotFrame frame = gd::io::CaptureFrame(
        result.simulation->engine(), result.simulation->strain(), result.simulation->time());
    try {
      gd::io::WriteVtp(request.snapshot_prefix + ".vtp", frame);
      gd::io::WriteExtendedXyz(request.snapshot_prefix + ".xyz", frame);
      gd::io::WriteContactsCsv(request.snapshot_prefix + ".contacts.csv", frame);
      say("wrote " + request.snapshot_prefix + ".{vtp,xyz,contacts.csv}");
    } catch (const std::exception& e) {
      fail(e.what());  // the run's outputs above stand; the exit status says this failed
      snapshot_failed = true;
    }
  }
  if (rescued) {
    if (!ckpt_path.empty() && fs::exists(ckpt_path)) fail("the checkpoint " + ckpt_path + " is kept");
    return 1;
  }
  std::error_code ec;
  if (!ckpt_path.empty()) fs::remove(ckpt_path, ec);
  return snapshot_failed ? 1 : 0;
}
