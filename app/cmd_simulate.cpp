// granrheo simulate: flags / INI file -> Scene, RunOptions -> RunSteadyShear
// -> summary, HDF5 run file, CSV row. Exit codes: 0 ok, 1 runtime failure
// (blow-up, I/O), 2 bad input. No output file is written unless the run
// succeeds; every file is written complete or not at all.
#include <unistd.h>

#include <H5Cpp.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/simulate_request.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/run.hpp"
#include "granrheo/version.hpp"

namespace po = boost::program_options;
namespace gd = granrheo::dem;
namespace fs = std::filesystem;

namespace {

constexpr const char* kName = "granrheo simulate";

using granrheo::app::Text;

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

// Validate() messages start with the field name ("I = -1: must be > 0"):
// prefix the flag that sets it.
std::string FlagFor(const std::string& message) {
  static const std::map<std::string, std::string> kFlags = {
      {"window_strain", "--strain"},
      {"sample_strain", "--sample-strain"},
      {"max_transient_strain", "--max-transient-strain"},
      {"target_mu_rel_se", "--target-se"},
      {"min_window_strain", "--min-window"},
      {"check_strain", "--check-strain"},
      {"profile_bins", "--profile-bins"},
      {"steady.min_transient_strain", "--min-transient-strain"},
      {"steady.transient_safety_factor", "--transient-safety"},
  };
  const std::string field = message.substr(0, message.find(' '));
  if (const auto it = kFlags.find(field); it != kFlags.end()) return it->second + ": " + message;
  std::string flag = field;
  for (char& c : flag)
    if (c == '_') c = '-';
  return "--" + flag + ": " + message;
}

// Refuse an output path before a long run rather than after it.
std::string CheckOutputPath(const std::string& flag, const std::string& path) {
  const fs::path p(path);
  if (p.filename().empty()) return flag + ": '" + path + "' is a directory, not a file name";
  std::error_code ec;
  if (fs::is_directory(p, ec)) return flag + ": '" + path + "' is a directory";
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  if (!fs::is_directory(dir, ec)) return flag + ": directory '" + dir.string() + "' does not exist";
  if (::access(dir.c_str(), W_OK) != 0) return flag + ": directory '" + dir.string() + "' is not writable";
  return {};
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
  std::string config_path, coulomb = "repulsive";
  std::uint64_t seed = 1;
  bool& quiet = request.quiet;
  bool& dry_run = request.dry_run;

  po::options_description scene_opts("Scene (dimensionless, d = rho = P = 1; defaults are the paper's unless noted)");
  scene_opts.add_options()
      ("I", po::value(&scene.I)->default_value(scene.I, Text(scene.I)), "inertial number gammadot d sqrt(rho/P), > 0 (paper: 5e-3 .. 0.3)")
      ("C", po::value(&scene.C)->default_value(scene.C, Text(scene.C)), "cohesion number f0/(P d), >= 0 (paper: 0 .. 10)")
      ("K", po::value(&scene.K)->default_value(scene.K, Text(scene.K)), "stiffness number P/k, 0 < K < 0.1 (paper: 1e-5 .. 1e-3)")
      ("grains", po::value(&scene.grains)->default_value(scene.grains, Text(scene.grains)),
       "number of grains, >= 100 (default 2000 so a run takes minutes; PAPER: 10000)")
      ("seed", po::value(&seed)->default_value(seed, Text(seed)), "random seed (same seed and --threads: same result)")
      ("polydispersity", po::value(&scene.polydispersity)->default_value(scene.polydispersity, Text(scene.polydispersity)), "diameters uniform in [(1-p) d, (1+p) d]")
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
       "stop early once SE(mu)/mu <= this (0 = off: full window)")
      ("min-window", po::value(&run.min_window_strain)->default_value(run.min_window_strain, Text(run.min_window_strain)),
       "with --target-se: shortest averaging window, strain")
      ("check-strain", po::value(&run.check_strain)->default_value(run.check_strain, Text(run.check_strain)), "re-detect steady state every this strain")
      ("profile-bins", po::value(&run.profile_bins)->default_value(run.profile_bins, Text(run.profile_bins)), "velocity-profile slabs for the banding check")
      ("threads", po::value(&sim.threads)->default_value(sim.threads, Text(sim.threads)), "OpenMP threads (0 = all cores)")
      ("skin", po::value(&sim.skin)->default_value(sim.skin, Text(sim.skin)), "Verlet skin, d")
      ("max-overlap", po::value(&sim.max_overlap)->default_value(sim.max_overlap, Text(sim.max_overlap)), "stop when an overlap exceeds this, d");

  po::options_description io_opts("Input and output");
  io_opts.add_options()
      ("out", po::value(&out_path), "HDF5 run file to write (parameters, version, series, means, final state)")
      ("csv", po::value(&csv_path),
       "measurements CSV to add this case's row to (created with header if absent); a row of the same "
       "case (I, C, K, seed) is replaced, never duplicated; concurrent writers take turns (file lock)")
      ("config", po::value(&config_path),
       "INI file of the same options as 'name = value' (no leading --); flags given on the command line win")
      ("quiet", po::bool_switch(&quiet), "no progress on stderr (progress only shows on a terminal anyway)")
      ("dry-run", po::bool_switch(&dry_run), "check every option and output path, then exit 0 without running")
      ("help,h", "show this help");

  po::options_description all;
  all.add(scene_opts).add(run_opts).add(io_opts);

  po::variables_map vm;
  try {
    // Positional words are collected only to be refused by name below.
    po::options_description hidden;
    hidden.add_options()("positional", po::value<std::vector<std::string>>());
    po::options_description cli;
    cli.add(all).add(hidden);
    po::positional_options_description positional;
    positional.add("positional", -1);
    po::store(po::command_line_parser(argc, argv).options(cli).positional(positional).run(), vm);
    if (vm.count("positional"))
      return BadInput("unexpected argument '" + vm["positional"].as<std::vector<std::string>>().front() +
                      "' (options start with --)");
    if (vm.count("help")) {
      std::cout << "usage: granrheo simulate [options]\n\n"
                   "Steady plane shear of cohesive disks (Lees-Edwards, prescribed shear rate and\n"
                   "normal stress); prints mu, phi, Z, ... with block-averaged standard errors.\n"
                   "The paper (Macaulay & Rognon) used 10,000 grains and a strain window of 15.\n\n"
                << all << "\n";
      return 0;
    }
    if (vm.count("config")) {
      const std::string path = vm["config"].as<std::string>();
      std::ifstream in(path);
      if (!in) return BadInput("--config: cannot read '" + path + "'");
      // Stored after the command line, so flags win (store keeps the first value).
      po::store(po::parse_config_file(in, all, /*allow_unregistered=*/false), vm);
    }
    po::notify(vm);
  } catch (const po::error& e) {
    std::string where = vm.count("config") ? " (command line or --config file)" : "";
    return BadInput(std::string(e.what()) + where);
  }

  scene.seed = seed;
  if (coulomb == "repulsive") scene.coulomb_base = gd::CoulombBase::kRepulsive;
  else if (coulomb == "total") scene.coulomb_base = gd::CoulombBase::kTotal;
  else return BadInput("--coulomb-base: '" + coulomb + "' is not 'repulsive' or 'total'");
  if (const std::string bad = scene.Validate(); !bad.empty()) return BadInput(FlagFor(bad));
  if (const std::string bad = run.Validate(); !bad.empty()) return BadInput(FlagFor(bad));
  if (sim.threads < 0) return BadInput("--threads: must be >= 0");
  if (!out_path.empty()) {
    if (const std::string bad = CheckOutputPath("--out", out_path); !bad.empty()) return BadInput(bad);
  }
  if (!csv_path.empty()) {
    if (const std::string bad = CheckOutputPath("--csv", csv_path); !bad.empty()) return BadInput(bad);
    if (const std::string bad = gd::io::CheckMeasurementsCsv(csv_path); !bad.empty())
      return BadInput("--csv: " + bad);
  }
  if (!out_path.empty() && !csv_path.empty() && fs::absolute(out_path) == fs::absolute(csv_path))
    return BadInput("--out and --csv name the same file");

  return -1;
}

int granrheo::app::RunSimulate(int argc, char** argv) {
  SimulateRequest request;
  if (const int code = ParseSimulate(argc, argv, request); code >= 0) return code;
  if (request.dry_run) return 0;
  const gd::Scene& scene = request.scene;
  const gd::SimulationOptions& sim = request.sim;
  gd::RunOptions& run = request.run;
  const std::string& out_path = request.out_path;
  const std::string& csv_path = request.csv_path;

  ProgressPrinter printer(!request.quiet && ::isatty(STDERR_FILENO));
  run.progress = [&](const gd::RunProgress& p) { printer(p); };

  gd::RunResult result;
  try {
    result = gd::RunSteadyShear(scene, sim, run);
  } catch (const gd::SimulationError& e) {
    printer.Finish();
    std::cerr << kName << ": the simulation failed: " << e.what() << "\nno output written\n";
    return 1;
  } catch (const std::invalid_argument& e) {
    printer.Finish();
    return BadInput(FlagFor(e.what()));
  } catch (const std::exception& e) {
    printer.Finish();
    std::cerr << kName << ": " << e.what() << "\nno output written\n";
    return 1;
  }
  printer.Finish();

  std::cout << result.Summary();
  try {
    if (!out_path.empty()) {
      std::string command = "granrheo";
      for (int i = 0; i < argc; ++i) command += std::string(" ") + argv[i];
      gd::io::RunFileOptions fo;
      fo.command_line = command;
      fo.save_state = [&](H5::Group& g) { result.simulation->Save(g); };
      gd::io::WriteRunFile(out_path, result, fo);
      std::cout << "wrote " << out_path << "\n";
    }
    if (!csv_path.empty()) {
      const auto added = gd::io::AppendMeasurementsCsv(csv_path, result.measurements);
      std::cout << (added == gd::io::AppendResult::kReplaced ? "replaced this case's row in "
                                                             : "appended a row to ")
                << csv_path << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
