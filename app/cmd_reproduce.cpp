// granrheo reproduce: the paper in one command. Stages:
//   plan   data/plans/<profile>.plan (or --plan FILE): the cases to run
//   sweep  one `granrheo sweep` per plan series, in this process, all into
//          DIR/runs (a rerun keeps finished cases; a finished case that the
//          plan now contradicts stops everything, named by the sweep)
//   fit    the plan's run files -> gf::RunPipeline -> gf::Compare ->
//          DIR/comparison.* (as `fit --out`)
//   report DIR/report.md, DIR/report.html, DIR/figures/
// Exit: 0 ok, 1 some case or the fit failed (the report still says what
// there is), 2 bad input or a plan that contradicts finished runs.
#include <glog/logging.h>
#include <unistd.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/simulate_request.hpp"
#include "app/workflow/identity_check.hpp"
#include "app/workflow/plan_cost.hpp"
#include "common/data_dir.hpp"
#include "common/format.hpp"
#include "app/workflow/reproduce.hpp"
#include "app/workflow/sweep_files.hpp"
#include "fitting/dataset.hpp"
#include "fitting/reference_check.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace gf = granrheo::fitting;
namespace ga = granrheo::app;
namespace gw = granrheo::workflow;

namespace {

constexpr const char* kName = "granrheo reproduce";

int BadInput(const std::string& message) { return ga::ReportBadInput(kName, message); }

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string CommandLine(int argc, char** argv) {
  std::string command = "granrheo";
  for (int i = 0; i < argc; ++i) command += std::string(" ") + argv[i];
  return command;
}

// DataDirectory()/sub (common/data_dir.hpp), for --help.
std::string DataText(const char* sub) { return (granrheo::DataDirectory() / sub).string(); }

struct Options {
  std::string profile = "quick", plan_file, out, check_reference;
  int jobs = 0;
  bool keep_banded = false, rerun_changed = false, dry_run = false;
};

// Stage sweep: `granrheo sweep` per series. Returns -1 when every series ran,
// 2 when a sweep refused the plan, 1 when some case failed.
int RunSeries(const gw::ReproducePlan& plan, const Options& o, const fs::path& runs,
              std::vector<std::string>* notes) {
  int result = -1;
  for (const auto& s : plan.series) {
    std::vector<std::string> words = {"sweep"};
    for (auto& w : plan.SweepWords(s)) words.push_back(w);
    // --snapshots: each case's final configuration, for Fig. 4d (and ParaView, Ovito).
    words.insert(words.end(), {"--dir", runs.string(), "--jobs", std::to_string(o.jobs), "--snapshots"});
    if (o.rerun_changed) words.push_back("--rerun-changed");
    std::cout << kName << ": series '" << s.name << "': granrheo";
    for (const auto& w : words) std::cout << " " << w;
    std::cout << "\n" << std::flush;
    auto argv = gw::ArgvOf(words);
    const int code = ga::RunSweep(static_cast<int>(words.size()), argv.data());
    if (code == 2) {
      std::cerr << kName << ": series '" << s.name << "' of " << plan.path
                << " is refused by the sweep (message above): nothing more was run. Use --rerun-changed "
                   "to replace the finished runs the plan contradicts, or another --out.\n";
      return 2;
    }
    if (code != 0) {
      notes->push_back("series '" + s.name + "': some cases failed (their logs are in runs/logs/)");
      result = 1;
    }
  }
  return result;
}

// Stage fit (workflow::FitRuns), said on stderr when it fails. 0 or 1.
int FitStage(const char* name, const gf::Dataset& data, bool keep_banded, const std::string& command,
             const fs::path& dir, gw::ReportInput& report) {
  if (gw::FitRuns(data, keep_banded, command, dir, report)) return 0;
  std::cerr << name << ": fit failed: " << report.fit_error << "\n";
  return 1;
}

// Stage check against REF (--check-reference). 0 when every run is within
// its band, else 1, with the runs outside it on stderr.
int CheckReference(const fs::path& ref_dir, const gf::Dataset& data, const fs::path& dir, gw::ReportInput& report) {
  gf::ReferenceCheck check;
  try {
    check = gw::CheckAgainstReferenceDir(ref_dir, data, dir, report);
  } catch (const std::exception& e) {
    std::cerr << kName << ": reference check: " << e.what() << "\n";
    return 1;
  }
  std::cout << kName << ": reference check " << (check.Passed() ? "passed" : "FAILED") << " ("
            << check.comparisons.size() << " comparisons, |z| <= " << check.z_max << "); "
            << (dir / "reference_check.md").string() << "\n";
  if (check.Passed()) return 0;
  for (const auto& c : check.comparisons)
    if (!c.pass)
      std::cerr << kName << ": outside the band: I = " << c.I << ", C = " << c.C << ", K = " << c.K
                << ", seed = " << c.seed << ": " << c.column << " = " << c.value << " +- " << c.se
                << " against the reference " << c.reference << " +- " << c.reference_se << " (z = " << c.z
                << ")\n";
  for (const auto& u : check.unmatched) std::cerr << kName << ": " << u << "\n";
  return 1;
}

// Stage check: mu = beta F in every run file (workflow/identity_check.hpp),
// into the report; each failing run on stderr. 0 when it holds, else 1.
int CheckIdentity(const char* name, const std::vector<fs::path>& files, gw::ReportInput& report) {
  const gw::IdentityCheck check = gw::CheckIdentity(files);
  report.identity_check = check.Markdown();
  for (const gw::IdentityRun& r : check.runs) {
    if (!r.error.empty())
      std::cerr << name << ": mu = beta F: " << r.name << ": " << r.error << "\n";
    else if (!check.Holds(r))
      std::cerr << name << ": mu = beta F violated in " << r.name << ": mean residual " << r.mean << " +- " << r.se
                << " (z = " << r.z() << ", band " << check.z_max << ")\n";
  }
  std::cout << name << ": mu = beta F " << (check.Passed() ? "holds" : "FAILED") << " in " << check.runs.size()
            << " runs (largest |z| " << check.WorstZ() << ", band " << check.z_max << ")\n";
  return check.Passed() ? 0 : 1;
}

// Stage report: DIR/report.{md,html} and DIR/figures/. Returns 0, or 1 when
// a file could not be written.
int ReportStage(const char* name, const fs::path& dir, const gw::ReportInput& report,
                std::chrono::steady_clock::time_point t0) {
  try {
    const auto figs = gw::WriteReport(dir, report);
    int rendered = 0;
    for (const auto& f : figs) {
      rendered += f.rendered;
      for (const auto& n : f.notes) std::cout << "figure " << f.id << ": " << n << "\n";
    }
    std::cout << name << ": " << rendered << " of " << figs.size() << " figures rendered; wrote "
              << (dir / "report.md").string() << " and " << (dir / "report.html").string() << " in "
              << static_cast<long>(SecondsSince(t0)) << " s\n";
  } catch (const std::exception& e) {
    std::cerr << name << ": report: " << e.what() << "\n";
    return 1;
  }
  return 0;
}


// --dry-run: what the plan costs and how to run it; nothing is run or
// written. 0, or 2 when the plan's simulate options are refused.
int DryRun(const gw::ReproducePlan& plan, const Options& o, const std::string& profile, const fs::path& dir) {
  gw::CaseRequest base;
  if (ga::ParseSimulateWords(plan.SimulateWords(), base) != -1) {
    std::cerr << kName << ": the plan's simulate options are refused (message above)\n";
    return 2;
  }
  gw::PlanCost cost;
  gw::StepRate rate;
  try {
    cost = gw::EstimatePlan(plan, base, dir / "runs");
    rate = gw::MeasureStepRate(base);
  } catch (const std::exception& e) {
    return BadInput(plan.path + ": " + e.what());
  }
  const int cores = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  std::cout << kName << ": dry run of " << plan.path << " (profile " << profile << "); nothing is run\n";
  for (const auto& s : cost.series)
    std::cout << "  series '" << s.name << "': " << s.cases << " cases (" << s.new_cases << " not in an earlier series)\n";
  std::cout << gw::DescribeCost(cost, rate, cores, dir / "runs");
  const std::string out = " --out " + dir.string();
  std::cout << "  here:         granrheo reproduce "
            << (profile == "custom" ? "--plan " + plan.path : "--profile " + profile) << out << " --jobs " << cores
            << "\n  in N shards (a job array; every shard writes into " << (dir / "runs").string()
            << ", the command above then fits and reports, keeping them), for each series:\n";
  for (const auto& s : plan.series) {
    std::cout << "    granrheo sweep";
    for (const auto& w : plan.SweepWords(s)) std::cout << " " << w;
    std::cout << " --dir " << (dir / "runs").string() << " --snapshots --shard $i/N\n";
  }
  std::cout << "  under MPI (R ranks, one case each), for each series: mpirun -n R granrheo sweep ... --dir "
            << (dir / "runs").string() << " --snapshots (the same words, without --shard)\n";
  return 0;
}

// reproduce's flags, with their defaults from `o`.
po::options_description ReproduceFlags(Options& o) {
  po::options_description opts(
      "usage: granrheo reproduce [--profile smoke|quick|standard|full | --plan FILE] [--out DIR] [--jobs N]\n\n"
      "Runs the plan's DEM sweep into DIR/runs (a rerun keeps finished cases), fits the paper's laws\n"
      "(DIR/comparison.*, as 'fit --out') and writes DIR/report.md, a self-contained DIR/report.html\n"
      "and DIR/figures/ (gnuplot data and scripts). Plans: " + DataText("plans") + ".\n\noptions");
  opts.add_options()
      ("help,h", "show this help")
      ("profile", po::value(&o.profile)->default_value(o.profile),
       "plan data/plans/<profile>.plan: smoke (CI, minutes), quick (the README's main command), standard (2,000 "
       "grains, strain 10: about half an hour on 2 cores), full (the paper's size)")
      ("plan", po::value(&o.plan_file), "a plan file of your own instead of --profile")
      ("out", po::value(&o.out), "output directory (default: reproduce-<profile>)")
      ("jobs", po::value(&o.jobs)->default_value(o.jobs), "cases run at once (0 = the number of cores), as for sweep")
      ("keep-banded", po::bool_switch(&o.keep_banded), "fit banded (inhomogeneous) runs too (default: dropped, as the paper)")
      ("rerun-changed", po::bool_switch(&o.rerun_changed),
       "run again the finished cases the plan now contradicts (default: refuse, naming them)")
      ("dry-run", po::bool_switch(&o.dry_run),
       "run nothing: print the plan's cases, those already done in DIR/runs, the expected particle-steps and "
       "time on --jobs cores (at this machine's step rate, measured in about 2 s), and the commands that run it "
       "here, in shards (batch systems) or under MPI")
      ("check-reference", po::value(&o.check_reference),
       ("compare every run's mu and phi with the same case in REF/measurements.csv (e.g. " + DataText("reference/smoke") +
       ") within bands of their combined SE (fitting/reference_check.hpp); "
       "writes DIR/reference_check.md, adds it to the report, and exits 1 when a run is outside its band").c_str());
  return opts;
}

}  // namespace

int granrheo::app::RunReproduce(int argc, char** argv) {
  const auto t0 = std::chrono::steady_clock::now();
  Options o;
  const po::options_description opts = ReproduceFlags(o);
  po::variables_map vm;
  if (const int code = granrheo::app::ParseOrHelp(argc, argv, opts, vm, kName); code != -1) return code;
  if (o.jobs < 0) return BadInput("--jobs: must be >= 0 (0 = the number of cores)");
  if (vm.count("plan") && !vm["profile"].defaulted()) return BadInput("--plan and --profile are exclusive");

  // ---- plan
  gw::ReproducePlan plan;
  const std::string profile = vm.count("plan") ? "custom" : o.profile;
  try {
    plan = gw::ReadReproducePlan(vm.count("plan") ? fs::path(o.plan_file) : gw::ProfilePlanPath(o.profile));
  } catch (const std::invalid_argument& e) {
    return BadInput(e.what());
  }
  const fs::path dir = o.out.empty() ? fs::path("reproduce-" + profile) : fs::path(o.out);
  if (o.dry_run) return DryRun(plan, o, profile, dir);
  std::error_code ec;
  fs::create_directories(dir / "runs", ec);
  if (ec) return BadInput("--out: cannot create '" + (dir / "runs").string() + "': " + ec.message());
  const std::string command = CommandLine(argc, argv);
  FLAGS_minloglevel = 3;  // Ceres' benign solver messages; the summaries carry them
  gw::ReportInput report;
  report.profile = profile;
  report.command_line = command;
  gw::DescribePlan(plan, report);

  // ---- sweep
  const auto t_sweep = std::chrono::steady_clock::now();
  const int sweep = RunSeries(plan, o, dir / "runs", &report.run_notes);
  if (sweep == 2) return 2;
  report.sweep_seconds = SecondsSince(t_sweep);

  // ---- fit, mu = beta F, and the check against the reference (optional)
  const std::vector<fs::path> files = gw::PlanRunFiles(plan, dir / "runs");
  gf::Dataset data;
  try {
    data = gw::ReadPlanRuns(files, report);
  } catch (const std::exception& e) {
    report.fit_error = e.what();
  }
  int code = sweep == 1 ? 1 : 0;
  code = std::max(code, FitStage(kName, data, o.keep_banded, command, dir, report));
  code = std::max(code, CheckIdentity(kName, files, report));
  if (!o.check_reference.empty()) code = std::max(code, CheckReference(o.check_reference, data, dir, report));

  // ---- report, the plan beside it
  try {
    gw::WritePlanCopy(dir, profile, plan);
  } catch (const std::exception& e) {
    report.run_notes.push_back(std::string("the plan was not copied beside the report: ") + e.what());
  }
  report.data = &data;
  report.snapshot_dir = dir / "runs" / "snapshots";
  report.total_seconds = SecondsSince(t0);
  if (ReportStage(kName, dir, report, t0) != 0) return 1;
  return code;
}

// ---------------------------------------------------------------- report

namespace {

constexpr const char* kReportName = "granrheo report";

struct ReportArgs {
  std::string in_dir, out;
  std::vector<std::string> data_files;
  bool keep_banded = false;
};

// report's flags: -1, or the exit code (0 after --help, 2 after bad input).
int ParseReportArgs(int argc, char** argv, ReportArgs& a) {
  po::options_description opts(
      "usage: granrheo report DIR [--data FILE ...] [--out OUT] [--keep-banded]\n\n"
      "Fits the paper's laws to measurements already made and writes the reproduce report\n"
      "(OUT/report.md, OUT/report.html, OUT/figures/, OUT/comparison.*) without simulating.\n"
      "DIR is a reproduce directory or a directory holding measurements.csv (e.g.\n"
      + DataText("reference/quick") + "). The data: --data files (CSV or HDF5), else\n"
      "DIR/runs/measurements.csv, else DIR/measurements.csv. DIR/plan.plan, when present, says\n"
      "what was run; snapshots (Fig. 4d) are read from DIR/runs/snapshots or DIR/snapshots.\n\noptions");
  opts.add_options()
      ("help,h", "show this help")
      ("dir", po::value(&a.in_dir), "the directory (also the first positional argument)")
      ("data", po::value(&a.data_files)->multitoken(), "measurement files (CSV or HDF5) instead of DIR's")
      ("out", po::value(&a.out), "output directory (default: DIR when it is a reproduce output, DIR/runs/ present; "
                                 "otherwise required)")
      ("keep-banded", po::bool_switch(&a.keep_banded), "fit banded (inhomogeneous) runs too (default: dropped, as the paper)");
  po::positional_options_description pos;
  pos.add("dir", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(opts).positional(pos).style(ga::kNoGuessing).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    return ga::ReportBadInput(kReportName, e.what());
  }
  if (vm.count("help")) {
    std::cout << opts << "\n";
    return 0;
  }
  return -1;
}

// The measurement files and the output directory: "" or what is wrong.
std::string ReportPaths(ReportArgs& a, fs::path& out_dir) {
  if (a.in_dir.empty()) return "no DIR given (granrheo report DIR)";
  const fs::path dir(a.in_dir);
  if (!fs::is_directory(dir)) return "DIR: '" + a.in_dir + "' is not a directory";
  if (a.data_files.empty()) {
    for (const fs::path& f : {dir / "runs" / "measurements.csv", dir / "measurements.csv"})
      if (fs::exists(f)) {
        a.data_files.push_back(f.string());
        break;
      }
    if (a.data_files.empty())
      return "DIR: neither '" + (dir / "runs" / "measurements.csv").string() + "' nor '" +
             (dir / "measurements.csv").string() + "' exists (or give --data FILE)";
  }
  for (const auto& f : a.data_files)
    if (!fs::exists(f)) return "--data: '" + f + "' does not exist";
  // In place only over a reproduce output (DIR/runs/): a directory of bare
  // measurements (data/reference/quick) would get ~70 report files mixed in.
  if (a.out.empty() && !fs::is_directory(dir / "runs"))
    return "--out OUT is needed: '" + a.in_dir + "' is not a reproduce output (no runs/), and the report's ~70 "
           "files would be written into it";
  out_dir = a.out.empty() ? dir : fs::path(a.out);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return "--out: cannot create '" + out_dir.string() + "': " + ec.message();
  return "";
}

// Run files beside the data (a reproduce directory): mu = beta F is checked
// as reproduce checks it; a bare CSV cannot be, and the report says so.
int CheckIdentityBeside(const fs::path& dir, gw::ReportInput& report) {
  std::vector<fs::path> run_files;
  if (fs::is_directory(dir / "runs")) {
    std::ostringstream skipped;
    try {
      run_files = gw::RunFilesIn(dir / "runs", {}, skipped);
    } catch (const std::exception& e) {
      report.run_notes.push_back(std::string("run files not listed: ") + e.what());
    }
  }
  if (!run_files.empty()) return CheckIdentity(kReportName, run_files, report);
  report.run_notes.push_back("mu = beta F not checked: no run files beside the measurements (DIR/runs/*.h5)");
  return 0;
}

}  // namespace

// granrheo report: the fit and the report of `reproduce` from measurements
// already made (a reproduce directory, a committed reference, a user's files).
int granrheo::app::RunReport(int argc, char** argv) {
  const auto t0 = std::chrono::steady_clock::now();
  ReportArgs a;
  if (const int code = ParseReportArgs(argc, argv, a); code != -1) return code;
  const bool data_from_dir = a.data_files.empty();
  fs::path out_dir;
  if (const std::string bad = ReportPaths(a, out_dir); !bad.empty()) return ga::ReportBadInput(kReportName, bad);
  const fs::path dir(a.in_dir);
  FLAGS_minloglevel = 3;

  gw::ReportInput report;
  report.profile = "none: rendered from data (granrheo report)";
  report.plan_path = "none";
  report.command_line = CommandLine(argc, argv);
  gw::ReadPlanCopy(dir, report);
  gf::Dataset data;
  try {
    data = gf::ReadDatasets(a.data_files);
  } catch (const std::exception& e) {
    std::cerr << kReportName << ": " << e.what() << "\n";
    return 2;
  }
  std::string files;
  for (const auto& f : a.data_files) files += (files.empty() ? "" : ", ") + f;
  report.run_notes.push_back("measurements read from " + files + " (no simulation in this command)");
  report.se_methods = "as recorded when the data were made (not in the CSV)";
  int code = FitStage(kReportName, data, a.keep_banded, report.command_line, out_dir, report);
  if (data_from_dir) code = std::max(code, CheckIdentityBeside(dir, report));
  else report.run_notes.push_back("mu = beta F not checked: no run files beside the measurements (DIR/runs/*.h5)");
  report.data = &data;
  report.snapshot_dir = fs::exists(dir / "runs" / "snapshots") ? dir / "runs" / "snapshots" : dir / "snapshots";
  report.total_seconds = SecondsSince(t0);
  if (ReportStage(kReportName, out_dir, report, t0) != 0) return 1;
  return code;
}
