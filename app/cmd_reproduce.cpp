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
#include "app/reproduce_plan.hpp"
#include "app/report_figures.hpp"
#include "app/reproduce_report.hpp"
#include "app/workflow/sweep_files.hpp"
#include "dem/io/run_file.hpp"
#include "fitting/compare.hpp"
#include "fitting/dataset.hpp"
#include "fitting/paper.hpp"
#include "fitting/pipeline.hpp"
#include "fitting/reference_check.hpp"
#include "fitting/statistics.hpp"
#include "granrheo/version.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace gf = granrheo::fitting;
namespace gd = granrheo::dem;
namespace ga = granrheo::app;

namespace {

constexpr const char* kName = "granrheo reproduce";
constexpr const char* kPlanCopy = "plan.plan";  // DIR/plan.plan: the plan a reproduce ran

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + p.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int BadInput(const std::string& message) { return ga::ReportBadInput(kName, message); }

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Options {
  std::string profile = "quick", plan_file, out, check_reference;
  int jobs = 0;
  bool keep_banded = false, rerun_changed = false;
};

std::vector<double> Numbers(const std::string& list) {
  std::vector<double> v;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) v.push_back(std::stod(item));
  return v;
}

// Every case of the plan, in series order, each run file once.
std::vector<fs::path> PlanRunFiles(const ga::ReproducePlan& plan, const fs::path& runs) {
  std::vector<fs::path> files;
  std::set<std::string> seen;
  for (const auto& s : plan.series)
    for (double K : Numbers(s.K))
      for (double C : Numbers(s.C))
        for (double I : Numbers(s.I))
          for (double seed : Numbers(plan.seeds)) {
            const std::string name = granrheo::workflow::CaseFileName(I, C, K, static_cast<std::uint64_t>(seed));
            if (seen.insert(name).second) files.push_back(runs / name);
          }
  return files;
}

// Stage sweep: `granrheo sweep` per series. Returns -1 when every series ran,
// 2 when a sweep refused the plan, 1 when some case failed.
int RunSeries(const ga::ReproducePlan& plan, const Options& o, const fs::path& runs,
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
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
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

gf::Dataset ReadRuns(const std::vector<fs::path>& files, std::vector<std::string>* notes, std::string* se_methods) {
  std::vector<std::string> present;
  std::set<std::string> methods;
  for (const auto& f : files) {
    if (fs::exists(f)) {
      present.push_back(f.string());
      try {
        methods.insert(gd::io::ReadStringAttribute(f, "/run", "blocking.se_method"));
      } catch (const std::exception&) {
        methods.insert("blocking (run files before --se-method)");
      }
    } else {
      notes->push_back("no run file " + f.filename().string() + ": that case is missing from the fit");
    }
  }
  for (const auto& m : methods) *se_methods += (se_methods->empty() ? "" : ", ") + m;
  if (present.empty()) return {};
  return gf::ReadDatasets(present);
}

std::vector<std::pair<std::string, std::string>> Settings(const std::string& command, const std::string& plan_path,
                                                          const gf::PipelineOptions& p) {
  return {{"granrheo_version", granrheo::kVersion},
          {"git_describe", granrheo::kGitDescribe},
          {"command_line", command},
          {"plan", plan_path},
          {"mode", "staged"},
          {"drop_banded", p.drop_banded ? "true" : "false"}};
}

// Stage fit: RunPipeline -> Compare -> DIR/comparison.*; the table (or why
// there is none) goes into `report`. Returns 0, or 1 when the fit failed.
int FitStage(const char* name, const gf::Dataset& data, bool keep_banded, const std::string& command,
             const std::string& plan_path, const fs::path& dir, ga::ReportInput& report) {
  const auto t_fit = std::chrono::steady_clock::now();
  int code = 0;
  try {
    if (!report.fit_error.empty()) throw std::runtime_error(report.fit_error);
    gf::PipelineOptions popt;
    popt.drop_banded = !keep_banded;
    if (data.rows() == 0) throw std::runtime_error("no run file of the plan was written");
    const gf::PipelineResult result = gf::RunPipeline(data, popt);
    gf::ComparisonTable table = gf::Compare(result.fits, gf::ReadPaperConstants(gf::DefaultPaperConstantsPath()),
                                            {}, result.provenance);
    table.notes = result.notes;
    table.settings = Settings(command, plan_path, popt);
    gf::WriteComparisonFiles(table, dir.string());
    report.table = std::move(table);
  } catch (const std::exception& e) {
    report.fit_error = e.what();
    std::cerr << name << ": fit failed: " << e.what() << "\n";
    code = 1;
  }
  report.fit_seconds = SecondsSince(t_fit);
  return code;
}

// Stage check: the runs against REF/measurements.csv (--check-reference).
// Returns 0 when every run is within its band, else 1 (said on stderr).
int CheckReference(const fs::path& ref_dir, const gf::Dataset& data, const fs::path& dir, ga::ReportInput& report) {
  try {
    const fs::path ref = fs::is_directory(ref_dir) ? ref_dir / "measurements.csv" : ref_dir;
    const gf::ReferenceCheck check = gf::CheckAgainstReference(data, gf::ReadDataset(ref.string()));
    report.reference_check = check.Markdown() + "\nReference: `" + ref.string() + "`.\n";
    // The file is the report's section as a page of its own: "## Check ..." -> "# Check ...".
    gf::WriteFileAtomically((dir / "reference_check.md").string(), report.reference_check.substr(1));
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
  } catch (const std::exception& e) {
    report.reference_check = "The check against the reference `" + ref_dir.string() + "` failed: " + e.what();
    std::cerr << kName << ": reference check: " << e.what() << "\n";
    return 1;
  }
}

// Stage check: mu = beta F in every run file. With beta = n_c alpha_l corr,
// beta F P is exactly the contact stress sigma_yx^c (forces sum to zero over
// contact ends), so sigma_xy^c - beta F P is the antisymmetric contact
// stress, which vanishes on average in a steady flow (torque balance,
// dem/MEASUREMENTS.md). Each run's steady mean residual is tested against
// its own SE, z = mean / se, with a Bonferroni band over the runs at a
// family-wise alpha of 0.01 (as the reference check): a correct code fails
// with probability 1%, a wrong n_c, alpha_l, corr, F or stress by far more.
// mu also carries the kinetic stress: mu_contact / mu is shown beside it.
// Returns 0 when every run is in the band, else 1 (said on stderr).
constexpr double kIdentityFamilyAlpha = 0.01;

int CheckIdentity(const std::vector<fs::path>& files, ga::ReportInput& report) {
  using granrheo::dem::io::ReadAttribute;
  struct Row {
    std::string name;
    double I = 0, C = 0, K = 0, seed = 0, mean = 0, se = 0, rel = 0, mu = 0, mu_c = 0;
    std::string error;
  };
  std::vector<Row> rows;
  for (const auto& f : files) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) continue;
    Row r;
    r.name = f.filename().string();
    try {
      r.I = ReadAttribute(f, "/scene", "I");
      r.C = ReadAttribute(f, "/scene", "C");
      r.K = ReadAttribute(f, "/scene", "K");
      r.seed = ReadAttribute(f, "/scene", "seed");
      r.mean = ReadAttribute(f, "/steady/identity_residual", "mean");
      r.se = ReadAttribute(f, "/steady/identity_residual", "se");
      r.rel = ReadAttribute(f, "/steady", "identity_relative");
      r.mu = ReadAttribute(f, "/steady/mu", "mean");
      r.mu_c = ReadAttribute(f, "/steady/sxy_contact", "mean") / ReadAttribute(f, "/steady/syy", "mean");
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    rows.push_back(r);
  }
  const std::size_t m = rows.size();
  const double z_max = m > 0 ? gf::NormalQuantile(1 - kIdentityFamilyAlpha / (2.0 * m)) : 0;
  std::ostringstream md;
  md << "## Check: mu = beta F in every run\n\n"
     << "beta F P (beta = n_c alpha_l corr, our n_c and alpha_l) is the contact stress sigma_yx^c, so the "
        "residual sigma_xy^c - beta F P is the antisymmetric contact stress: zero on average in a steady flow. "
        "Each run's mean residual is tested against its SE, |z| <= "
     << ga::ReportNumber(z_max) << " (Bonferroni over the " << m << " runs at a family-wise alpha of "
     << kIdentityFamilyAlpha << "). mu also carries the kinetic stress: mu_contact / mu is shown beside it.\n\n"
     << "| I | C | K | seed | mean residual / P | SE | z | residual / sigma_xy^c | mu | mu_contact / mu | verdict |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  int failed = 0;
  double worst = 0;
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      md << "| " << r.name << " | | | | | | | | | | **unreadable**: " << r.error << " |\n";
      std::cerr << kName << ": mu = beta F: " << r.name << ": " << r.error << "\n";
      ++failed;
      continue;
    }
    const double z = r.se > 0 ? r.mean / r.se : (r.mean == 0 ? 0.0 : INFINITY);
    const bool pass = std::abs(z) <= z_max;
    worst = std::max(worst, std::abs(z));
    md << "| " << ga::ReportNumber(r.I) << " | " << ga::ReportNumber(r.C) << " | " << ga::ReportNumber(r.K) << " | "
       << ga::ReportNumber(r.seed) << " | " << ga::ReportNumber(r.mean) << " | " << ga::ReportNumber(r.se) << " | "
       << ga::ReportNumber(z) << " | " << ga::ReportNumber(r.rel) << " | " << ga::ReportNumber(r.mu) << " | "
       << ga::ReportNumber(r.mu_c / r.mu) << " | " << (pass ? "holds" : "**violated**") << " |\n";
    if (!pass) {
      ++failed;
      std::cerr << kName << ": mu = beta F violated in " << r.name << ": mean residual " << r.mean << " +- " << r.se
                << " (z = " << z << ", band " << z_max << ")\n";
    }
  }
  md << "\n" << m << " runs checked, largest |z| " << ga::ReportNumber(worst) << ": "
     << (failed == 0 ? "**holds**" : "**failed**") << ".\n";
  report.identity_check = md.str();
  std::cout << kName << ": mu = beta F " << (failed == 0 ? "holds" : "FAILED") << " in " << m
            << " runs (largest |z| " << worst << ", band " << z_max << ")\n";
  return failed == 0 ? 0 : 1;
}

// Stage report: DIR/report.{md,html} and DIR/figures/. Returns 0, or 1 when
// a file could not be written.
int ReportStage(const char* name, const fs::path& dir, const ga::ReportInput& report,
                std::chrono::steady_clock::time_point t0) {
  try {
    const auto figs = WriteReport(dir, report);
    int rendered = 0;
    for (const auto& f : figs) {
      rendered += f.rendered;
      for (const auto& n : f.notes) std::cout << "figure " << f.id << ": " << n << "\n";
    }
    std::cout << name << ": " << rendered << " of " << figs.size() << " figures rendered; wrote "
              << (dir / "report.md").string() << " and " << (dir / "report.html").string() << " in "
              << ga::Text(static_cast<long>(SecondsSince(t0))) << " s\n";
  } catch (const std::exception& e) {
    std::cerr << name << ": report: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int granrheo::app::RunReproduce(int argc, char** argv) {
  const auto t0 = std::chrono::steady_clock::now();
  Options o;
  po::options_description opts(
      "usage: granrheo reproduce [--profile smoke|quick|full | --plan FILE] [--out DIR] [--jobs N]\n\n"
      "Runs the plan's DEM sweep into DIR/runs (a rerun keeps finished cases), fits the paper's laws\n"
      "(DIR/comparison.*, as 'fit --out') and writes DIR/report.md, a self-contained DIR/report.html\n"
      "and DIR/figures/ (gnuplot data and scripts). Plans: " GRANRHEO_SOURCE_DIR "/data/plans/.\n\noptions");
  opts.add_options()
      ("help,h", "show this help")
      ("profile", po::value(&o.profile)->default_value(o.profile),
       "plan data/plans/<profile>.plan: smoke (CI, minutes), quick (the README's main command), full (the paper's size)")
      ("plan", po::value(&o.plan_file), "a plan file of your own instead of --profile")
      ("out", po::value(&o.out), "output directory (default: reproduce-<profile>)")
      ("jobs", po::value(&o.jobs)->default_value(o.jobs), "cases run at once (0 = the number of cores), as for sweep")
      ("keep-banded", po::bool_switch(&o.keep_banded), "fit banded (inhomogeneous) runs too (default: dropped, as the paper)")
      ("rerun-changed", po::bool_switch(&o.rerun_changed),
       "run again the finished cases the plan now contradicts (default: refuse, naming them)")
      ("check-reference", po::value(&o.check_reference),
       "compare every run's mu and phi with the same case in REF/measurements.csv (e.g. " GRANRHEO_SOURCE_DIR
       "/data/reference/smoke) within bands of their combined SE (fitting/reference_check.hpp); "
       "writes DIR/reference_check.md, adds it to the report, and exits 1 when a run is outside its band");
  po::variables_map vm;
  if (const int code = granrheo::app::ParseOrHelp(argc, argv, opts, vm, kName); code != -1) return code;
  if (o.jobs < 0) return BadInput("--jobs: must be >= 0 (0 = the number of cores)");
  if (vm.count("plan") && !vm["profile"].defaulted()) return BadInput("--plan and --profile are exclusive");

  // ---- plan
  ReproducePlan plan;
  std::string profile = vm.count("plan") ? "custom" : o.profile;
  try {
    plan = ReadReproducePlan(vm.count("plan") ? fs::path(o.plan_file) : ProfilePlanPath(o.profile));
  } catch (const std::invalid_argument& e) {
    return BadInput(e.what());
  }
  const fs::path dir = o.out.empty() ? fs::path("reproduce-" + profile) : fs::path(o.out);
  std::error_code ec;
  fs::create_directories(dir / "runs", ec);
  if (ec) return BadInput("--out: cannot create '" + (dir / "runs").string() + "': " + ec.message());
  std::string command = "granrheo";
  for (int i = 0; i < argc; ++i) command += std::string(" ") + argv[i];
  FLAGS_minloglevel = 3;  // Ceres' benign solver messages; the summaries carry them

  // ---- sweep
  ReportInput report;
  const auto t_sweep = std::chrono::steady_clock::now();
  const int sweep = RunSeries(plan, o, dir / "runs", &report.run_notes);
  if (sweep == 2) return 2;
  report.sweep_seconds = SecondsSince(t_sweep);

  // ---- fit
  gf::Dataset data;
  int code = sweep == 1 ? 1 : 0;
  try {
    data = ReadRuns(PlanRunFiles(plan, dir / "runs"), &report.run_notes, &report.se_methods);
  } catch (const std::exception& e) {
    report.fit_error = e.what();
  }
  if (FitStage(kName, data, o.keep_banded, command, plan.path, dir, report) != 0) code = 1;

  // ---- mu = beta F in every run
  if (CheckIdentity(PlanRunFiles(plan, dir / "runs"), report) != 0) code = 1;

  // ---- check against the reference (optional)
  if (!o.check_reference.empty() && CheckReference(o.check_reference, data, dir, report) != 0) code = 1;

  // ---- report (the plan beside it, so that `granrheo report DIR` can say what was run)
  try {
    gf::WriteFileAtomically((dir / kPlanCopy).string(),
                            "# profile: " + profile + " (copied from " + plan.path + " by granrheo reproduce)\n" +
                                Slurp(plan.path));
  } catch (const std::exception& e) {
    report.run_notes.push_back(std::string("the plan was not copied beside the report: ") + e.what());
  }
  report.profile = profile;
  report.plan_path = plan.path;
  report.plan_text = plan.Text();
  report.identifies = plan.identifies;
  report.grains = plan.grains;
  report.strain = plan.strain;
  report.seeds = plan.seeds;
  report.command_line = command;
  report.data = &data;
  report.snapshot_dir = dir / "runs" / "snapshots";
  report.total_seconds = SecondsSince(t0);
  if (ReportStage(kName, dir, report, t0) != 0) return 1;
  return code;
}

// granrheo report: the fit and the report of `reproduce` from measurements
// already made (a reproduce directory, a committed reference, a user's files).
int granrheo::app::RunReport(int argc, char** argv) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string in_dir, out;
  std::vector<std::string> data_files;
  bool keep_banded = false;
  po::options_description opts(
      "usage: granrheo report DIR [--data FILE ...] [--out OUT] [--keep-banded]\n\n"
      "Fits the paper's laws to measurements already made and writes the reproduce report\n"
      "(OUT/report.md, OUT/report.html, OUT/figures/, OUT/comparison.*) without simulating.\n"
      "DIR is a reproduce directory or a directory holding measurements.csv (e.g.\n"
      GRANRHEO_SOURCE_DIR "/data/reference/quick). The data: --data files (CSV or HDF5), else\n"
      "DIR/runs/measurements.csv, else DIR/measurements.csv. DIR/plan.plan, when present, says\n"
      "what was run; snapshots (Fig. 4d) are read from DIR/runs/snapshots or DIR/snapshots.\n\noptions");
  opts.add_options()
      ("help,h", "show this help")
      ("dir", po::value(&in_dir), "the directory (also the first positional argument)")
      ("data", po::value(&data_files)->multitoken(), "measurement files (CSV or HDF5) instead of DIR's")
      ("out", po::value(&out), "output directory (default: DIR when it is a reproduce output, DIR/runs/ present; "
                               "otherwise required)")
      ("keep-banded", po::bool_switch(&keep_banded), "fit banded (inhomogeneous) runs too (default: dropped, as the paper)");
  po::positional_options_description pos;
  pos.add("dir", 1);
  po::variables_map vm;
  const auto bad = [](const std::string& m) { return ga::ReportBadInput("granrheo report", m); };
  try {
    po::store(po::command_line_parser(argc, argv).options(opts).positional(pos).style(ga::kNoGuessing).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    return bad(e.what());
  }
  if (vm.count("help")) {
    std::cout << opts << "\n";
    return 0;
  }
  if (in_dir.empty()) return bad("no DIR given (granrheo report DIR)");
  const fs::path dir(in_dir);
  if (!fs::is_directory(dir)) return bad("DIR: '" + in_dir + "' is not a directory");
  const bool data_from_dir = data_files.empty();
  if (data_files.empty()) {
    for (const fs::path& f : {dir / "runs" / "measurements.csv", dir / "measurements.csv"})
      if (fs::exists(f)) {
        data_files.push_back(f.string());
        break;
      }
    if (data_files.empty())
      return bad("DIR: neither '" + (dir / "runs" / "measurements.csv").string() + "' nor '" +
                 (dir / "measurements.csv").string() + "' exists (or give --data FILE)");
  }
  for (const auto& f : data_files)
    if (!fs::exists(f)) return bad("--data: '" + f + "' does not exist");
  // In place only over a reproduce output (DIR/runs/): a directory of bare
  // measurements (data/reference/quick) would get ~70 report files mixed in.
  if (out.empty() && !fs::is_directory(dir / "runs"))
    return bad("--out OUT is needed: '" + in_dir + "' is not a reproduce output (no runs/), and the report's ~70 "
               "files would be written into it");
  const fs::path out_dir = out.empty() ? dir : fs::path(out);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return bad("--out: cannot create '" + out_dir.string() + "': " + ec.message());
  std::string command = "granrheo";
  for (int i = 0; i < argc; ++i) command += std::string(" ") + argv[i];
  FLAGS_minloglevel = 3;

  ReportInput report;
  report.profile = "none: rendered from data (granrheo report)";
  report.plan_path = "none";
  if (fs::exists(dir / kPlanCopy)) {
    try {
      const ReproducePlan plan = ReadReproducePlan(dir / kPlanCopy);
      const std::string text = Slurp(dir / kPlanCopy);
      const std::string tag = "# profile: ";
      report.profile = text.starts_with(tag) ? text.substr(tag.size(), text.find(' ', tag.size()) - tag.size())
                                             : "custom";
      report.plan_path = (dir / kPlanCopy).string();
      report.plan_text = plan.Text();
      report.identifies = plan.identifies;
      report.grains = plan.grains;
      report.strain = plan.strain;
      report.seeds = plan.seeds;
    } catch (const std::exception& e) {
      report.run_notes.push_back(std::string("the plan beside the data was not read: ") + e.what());
    }
  }
  gf::Dataset data;
  try {
    data = gf::ReadDatasets(data_files);
  } catch (const std::exception& e) {
    std::cerr << "granrheo report: " << e.what() << "\n";
    return 2;
  }
  std::string files;
  for (const auto& f : data_files) files += (files.empty() ? "" : ", ") + f;
  report.run_notes.push_back("measurements read from " + files + " (no simulation in this command)");
  report.se_methods = "as recorded when the data were made (not in the CSV)";
  int code = FitStage("granrheo report", data, keep_banded, command, report.plan_path, out_dir, report);
  // Run files beside the data (a reproduce directory): mu = beta F is checked
  // as reproduce checks it; a bare CSV cannot be, and the report says so.
  std::vector<fs::path> run_files;
  if (data_from_dir && fs::is_directory(dir / "runs")) {
    std::ostringstream skipped;
    try {
      run_files = granrheo::workflow::RunFilesIn(dir / "runs", {}, skipped);
    } catch (const std::exception& e) {
      report.run_notes.push_back(std::string("run files not listed: ") + e.what());
    }
  }
  if (!run_files.empty()) {
    if (CheckIdentity(run_files, report) != 0 && code == 0) code = 1;
  } else {
    report.run_notes.push_back("mu = beta F not checked: no run files beside the measurements (DIR/runs/*.h5)");
  }
  report.command_line = command;
  report.data = &data;
  report.snapshot_dir = fs::exists(dir / "runs" / "snapshots") ? dir / "runs" / "snapshots" : dir / "snapshots";
  report.total_seconds = SecondsSince(t0);
  if (ReportStage("granrheo report", out_dir, report, t0) != 0) return 1;
  return code;
}
