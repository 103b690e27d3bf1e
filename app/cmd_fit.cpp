// granrheo fit: measurements (CSV/HDF5) or a synthetic dataset -> the paper's
// laws -> comparison table with the paper's constants (stdout, and
// DIR/comparison.{md,csv,json} with --out). --paper-audit cross-checks the
// paper's own constants. Exit codes: 0 ok, 1 runtime failure, 2 bad input
// (the message names the flag, or the file, line and column). Nothing is
// written unless every fit ran; each file is written complete or not at all.
#include <glog/logging.h>

#include <algorithm>
#include <boost/program_options.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "common/format.hpp"
#include "fitting/compare.hpp"
#include "fitting/dataset.hpp"
#include "fitting/paper.hpp"
#include "fitting/paper_audit.hpp"
#include "fitting/law_table.hpp"
#include "fitting/pipeline.hpp"
#include "fitting/synthetic.hpp"
#include "granrheo/version.hpp"

namespace po = boost::program_options;
namespace gf = granrheo::fitting;
namespace fs = std::filesystem;
namespace format = granrheo::format;

namespace {

// --laws' help from the law table: every name (and alias), and which the
// default fits.
const std::string& LawsHelp() {
  static const std::string text = [] {
    std::string all, always, extras;
    for (const auto& spec : granrheo::fitting::LawTable()) {
      std::string name = spec.name;
      for (const auto& a : spec.aliases) name += " (or " + a + ")";
      // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "" + string here.
      if (!all.empty()) all += ", ";
      all += name;
      if (spec.default_use == granrheo::fitting::DefaultUse::kAlways) {
        if (!always.empty()) always += ",";
        always += spec.name;
      } else if (spec.default_use == granrheo::fitting::DefaultUse::kWhereColumnsExist) {
        if (!extras.empty()) extras += ", ";
        extras += spec.name;
      }
    }
    return "comma list of " + all + " (default: " + always + ", and " + extras + " where their columns exist)";
  }();
  return text;
}

constexpr const char* kName = "granrheo fit";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto b = item.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    out.push_back(item.substr(b, item.find_last_not_of(' ') - b + 1));
  }
  return out;
}

// The fewest %g digits that read back exactly. Not format::RoundTripG, whose
// layout differs (100 and 1e+02, 1.23456789e+08 and 123456789): the settings
// line of every comparison file keeps this text.
std::string Shortest(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  for (int prec = 1; prec <= 17; ++prec) {
    char c[32];
    std::snprintf(c, sizeof c, "%.*g", prec, v);
    if (std::strtod(c, nullptr) == v) return c;
  }
  return b;
}

// "I0=0.5,mu0=0.3" ("none" when empty), for the settings line.
std::string Pairs(const std::map<std::string, double>& m) {
  std::string out;
  for (const auto& [k, v] : m) out += (out.empty() ? "" : ",") + k + "=" + Shortest(v);
  return out.empty() ? "none" : out;
}

std::string Bounds(const std::map<std::string, std::pair<double, double>>& m) {
  std::string out;
  for (const auto& [k, b] : m) out += (out.empty() ? "" : ",") + k + "=" + Shortest(b.first) + ":" + Shortest(b.second);
  return out.empty() ? "none" : out;
}

// What a reader needs to tell two comparison files apart and re-run one.
std::vector<std::pair<std::string, std::string>> Settings(int argc, char** argv,
                                                          const gf::PipelineOptions& p,
                                                          const std::string& mode,
                                                          const std::string& loss,
                                                          const std::string& synthetic_seed) {
  std::string cmd = "granrheo";
  for (int i = 0; i < argc; ++i) cmd += std::string(" ") + argv[i];
  std::string laws;
  for (const auto& l : p.laws) laws += (laws.empty() ? "" : ",") + l;
  return {{"granrheo_version", granrheo::kVersion},
          {"git_describe", granrheo::kGitDescribe},
          {"command_line", cmd},
          {"mode", mode},
          {"laws", laws.empty() ? "default" : laws},
          {"loss", loss},
          {"loss_scale", Shortest(p.fit.loss_scale)},
          {"absolute_sigma", p.fit.absolute_sigma ? "true" : "false"},
          {"confidence", Shortest(p.fit.confidence)},
          {"intervals", p.fit.profile_intervals ? "profile" : "student-t"},
          {"propagate_upstream", p.propagate_upstream ? "true" : "false"},
          {"pool_replica_se", p.pool_replica_se ? "true" : "false"},
          {"mu_d_cmax", Shortest(p.mu_d_cmax)},
          {"cohesive_cmin", Shortest(p.cohesive_cmin)},
          {"figure_K", p.figure_K ? Shortest(*p.figure_K) : "most rows"},
          {"kappa_f0", p.kappa_f0 == gf::KappaF0::kLaw ? "law" : "measured"},
          {"drop_banded", p.drop_banded ? "true" : "false"},
          {"fixed_by_user", Pairs(p.fix)},
          {"started_by_user", Pairs(p.start)},
          {"bounds_by_user", Bounds(p.bounds)},
          {"synthetic_seed", synthetic_seed.empty() ? "none" : synthetic_seed}};
}

}  // namespace

namespace {

// fit's flags, as given.
struct FitArgs {
  std::vector<std::string> data;
  std::string laws, mode = "staged", out_dir, loss = "trivial", paper_path, kappa_f0 = "law";
  std::string paper_se_missing = "none", write_synthetic;
  double loss_scale = 1, mu_d_cmax = 0, cohesive_cmin = 0, figure_k = 0, qs_imax = 0, noise = 1;
  unsigned long long seed = 0;
  bool verbose = false, audit = false, synthetic = false, unweighted = false;
  std::vector<std::string> fix, start, bounds;  // NAME=V, NAME=V, NAME=LO:HI (each repeatable, or comma lists)
  double confidence = 0.95;
};

void AddFitOptions(po::options_description& opts, FitArgs& a) {
  std::vector<std::string>& data = a.data;
  std::string &laws = a.laws, &mode = a.mode, &out_dir = a.out_dir, &loss = a.loss, &paper_path = a.paper_path,
              &kappa_f0 = a.kappa_f0, &paper_se_missing = a.paper_se_missing, &write_synthetic = a.write_synthetic;
  double &loss_scale = a.loss_scale, &mu_d_cmax = a.mu_d_cmax, &cohesive_cmin = a.cohesive_cmin,
         &figure_k = a.figure_k, &qs_imax = a.qs_imax, &noise = a.noise;
  unsigned long long& seed = a.seed;
  opts.add_options()
      ("help,h", "show this help")
      ("data", po::value(&data)->multitoken()->composing(),
       "measurements files, CSV or HDF5 (.h5): --data a.csv b.h5 (what a glob gives) or repeated; "
       "all are fitted as one dataset, each point keeping its source file and line")
      ("laws", po::value(&laws), LawsHelp().c_str())
      ("mode", po::value(&mode)->default_value(mode),
       "staged (mu_d fixed from the C = 0 fit, the paper's way) or joint (all five together)")
      ("out", po::value(&out_dir),
       "write DIR/comparison.md, .csv, .json (and paper_audit.txt with --paper-audit), "
       "atomically; without it, stdout only")
      ("absolute-sigma", "take the *_se columns as absolute (default: covariance scaled by chi2/dof)")
      ("loss", po::value(&loss)->default_value(loss), "trivial, huber or cauchy (one block per point)")
      ("loss-scale", po::value(&loss_scale)->default_value(loss_scale),
       "robust loss scale, in units of the weighted residual")
      ("no-profile", "skip profile-likelihood intervals (Student-t only)")
      ("mu-d-cmax", po::value(&mu_d_cmax)->default_value(mu_d_cmax), "mu_d uses points with C <= this")
      ("cohesive-cmin", po::value(&cohesive_cmin)->default_value(cohesive_cmin),
       "staged mu uses points with C > this")
      ("figure-k", po::value(&figure_k),
       "K of the figure-level fits F0, quasi_static, acceleration, kappa (default: the K with most rows)")
      ("qs-imax", po::value(&qs_imax),
       "lowest I of a C counts as quasi-static if <= this (default: the lowest I in the data)")
      ("kappa-f0", po::value(&kappa_f0)->default_value(kappa_f0),
       "F0(C) in F = F0 + kappa A: law (1 + alphac C, fitted) or measured (F at the lowest I)")
      ("unweighted", "fit laws whose SE column is missing, unweighted (every point equal, no misfit test); "
                     "without it such a fit is refused")
      ("no-pool-replicas", "weight each replica (rows of one case, other seeds) by its own SE instead of the pool of theirs (fitting/README.md)")
      ("no-propagate", "staged fits: SEs and chi2 conditional on the upstream values (no delta-method propagation, no upstream prior in the misfit test)")
      ("drop-banded", "drop rows with banded != 0 before fitting")
      ("paper-se-missing", po::value(&paper_se_missing)->default_value(paper_se_missing),
       "paper value without SE: none (verdict 'no paper SE') or zero (z from the fitted SE)")
      ("paper", po::value(&paper_path)->default_value(gf::DefaultPaperConstantsPath()),
       "paper constants CSV (sampling.csv is read from the same directory)")
      ("paper-audit", "print cross-checks of the paper's own constants")
      ("synthetic", po::value(&seed),
       "fit a synthetic dataset from the paper's constants and sampling with this seed")
      ("synthetic-noise", po::value(&noise)->default_value(noise),
       "multiplies the synthetic relative noise (mu 1%, phi 0.2%, F 1%, A 1%)")
      ("write-synthetic", po::value(&write_synthetic), "also write the synthetic dataset as CSV")
      ("fix", po::value(&a.fix)->composing(),
       "hold a parameter at a value in every law that has it, NAME=V (repeat, or NAME=V,NAME2=V2); "
       "a staged law downstream holds it too (e.g. --fix I0=0.5)")
      ("start", po::value(&a.start)->composing(), "start a parameter from a value, NAME=V (default: the law's data-driven start)")
      ("bounds", po::value(&a.bounds)->composing(),
       "keep a parameter in [LO, HI], NAME=LO:HI (either end may be inf or -inf; a fit ending on one is flagged)")
      ("confidence", po::value(&a.confidence)->default_value(a.confidence),
       "level of the profile-likelihood (or Student-t) intervals, in (0, 1)")
      ("verbose,v", "print each fit's full report (estimates, correlation, chi2/dof, residuals)");

}

// --fix, --start, --bounds and --confidence into `popt`: "" or what is wrong,
// naming the flag and the word.
std::string ReadUserChoices(const FitArgs& a, gf::PipelineOptions& popt) {
  const auto number = [](const std::string& t, double& v) {
    char* end = nullptr;
    v = std::strtod(t.c_str(), &end);
    return !t.empty() && end == t.c_str() + t.size();
  };
  const auto each = [](const std::vector<std::string>& words) {
    std::vector<std::string> out;
    for (const auto& w : words)
      for (auto& item : SplitList(w)) out.push_back(item);
    return out;
  };
  for (const auto& [flag, words, into] : {std::tuple{"--fix", &a.fix, &popt.fix}, {"--start", &a.start, &popt.start}})
    for (const auto& w : each(*words)) {
      const auto eq = w.find('=');
      double v = 0;
      if (eq == std::string::npos || eq == 0 || !number(w.substr(eq + 1), v))
        return std::string(flag) + " " + w + ": not NAME=VALUE (e.g. " + flag + " I0=0.5)";
      (*into)[w.substr(0, eq)] = v;
    }
  for (const auto& w : each(a.bounds)) {
    const auto eq = w.find('='), colon = w.find(':', eq == std::string::npos ? 0 : eq);
    double lo = 0, hi = 0;
    if (eq == std::string::npos || eq == 0 || colon == std::string::npos ||
        !number(w.substr(eq + 1, colon - eq - 1), lo) || !number(w.substr(colon + 1), hi))
      return "--bounds " + w + ": not NAME=LO:HI (e.g. --bounds I0=0:2)";
    popt.bounds[w.substr(0, eq)] = {lo, hi};
  }
  if (!(a.confidence > 0 && a.confidence < 1)) return "--confidence " + Shortest(a.confidence) + ": must be in (0, 1)";
  popt.fit.confidence = a.confidence;
  if (std::string why; !popt.IsValid(&why)) return why;
  return "";
}

// The pipeline's and the comparison's options from the flags: -1, or the exit code.
int MakeOptions(const FitArgs& a, const po::variables_map& vm, gf::PipelineOptions& popt,
                gf::ComparisonOptions& copt) {
  if (vm.count("laws")) {
    popt.laws = SplitList(a.laws);
    if (popt.laws.empty()) return BadInput("--laws: empty list");
  }
  if (a.mode == "staged") popt.mode = gf::MuMode::kStaged;
  else if (a.mode == "joint") popt.mode = gf::MuMode::kJoint;
  else return BadInput("--mode: '" + a.mode + "' is not staged or joint");
  if (a.loss == "trivial") popt.fit.loss = gf::LossKind::kTrivial;
  else if (a.loss == "huber") popt.fit.loss = gf::LossKind::kHuber;
  else if (a.loss == "cauchy") popt.fit.loss = gf::LossKind::kCauchy;
  else return BadInput("--loss: '" + a.loss + "' is not trivial, huber or cauchy");
  if (!(a.loss_scale > 0)) return BadInput("--loss-scale: must be > 0");
  popt.fit.loss_scale = a.loss_scale;
  popt.fit.absolute_sigma = vm.count("absolute-sigma") > 0;
  popt.fit.profile_intervals = vm.count("no-profile") == 0;
  if (!(a.mu_d_cmax >= 0)) return BadInput("--mu-d-cmax: must be >= 0");
  if (!(a.cohesive_cmin >= 0)) return BadInput("--cohesive-cmin: must be >= 0");
  popt.mu_d_cmax = a.mu_d_cmax;
  popt.cohesive_cmin = a.cohesive_cmin;
  if (vm.count("figure-k")) {
    if (!(a.figure_k > 0)) return BadInput("--figure-k: must be > 0");
    popt.figure_K = a.figure_k;
  }
  if (vm.count("qs-imax")) {
    if (!(a.qs_imax > 0)) return BadInput("--qs-imax: must be > 0");
    popt.quasi_static_imax = a.qs_imax;
  }
  if (a.kappa_f0 == "law") popt.kappa_f0 = gf::KappaF0::kLaw;
  else if (a.kappa_f0 == "measured") popt.kappa_f0 = gf::KappaF0::kMeasured;
  else return BadInput("--kappa-f0: '" + a.kappa_f0 + "' is not law or measured");
  popt.propagate_upstream = vm.count("no-propagate") == 0;
  popt.pool_replica_se = vm.count("no-pool-replicas") == 0;
  popt.drop_banded = vm.count("drop-banded") > 0;
  if (const std::string bad = ReadUserChoices(a, popt); !bad.empty()) return BadInput(bad);
  if (a.paper_se_missing == "none") copt.missing_paper_se = gf::MissingPaperSe::kNoVerdict;
  else if (a.paper_se_missing == "zero") copt.missing_paper_se = gf::MissingPaperSe::kTreatAsZero;
  else return BadInput("--paper-se-missing: '" + a.paper_se_missing + "' is not none or zero");
  if (!(a.noise > 0)) return BadInput("--synthetic-noise: must be > 0");
  if (!a.out_dir.empty()) {
    std::error_code ec;
    if (fs::exists(a.out_dir, ec) && !fs::is_directory(a.out_dir, ec))
      return BadInput("--out: '" + a.out_dir + "' exists and is not a directory");
  }
  return -1;
}

// --paper-audit: prints the paper's cross-checks (and writes them with
// --out). -1 to go on fitting, or the exit code when there is nothing to fit.
int RunAudit(const FitArgs& a, const gf::PaperConstants& paper, const gf::PaperSampling& sampling,
             std::string& report) {
  try {
    report = gf::AuditPaper(paper, sampling).Report();
  } catch (const std::exception& e) {
    return BadInput(std::string("--paper: ") + e.what());
  }
  std::cout << report;
  if (!a.data.empty() || a.synthetic) return -1;
  if (a.out_dir.empty()) return 0;
  try {
    fs::create_directories(a.out_dir);
    gf::WriteFileAtomically((fs::path(a.out_dir) / "paper_audit.txt").string(), report);
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// The measurements, or a synthetic dataset from the paper's constants: -1, or the exit code.
int LoadDataset(const FitArgs& a, const gf::PaperConstants& paper, const gf::PaperSampling& sampling,
                gf::Dataset& ds) {
  try {
    if (a.synthetic) {
      auto so = gf::SyntheticOptions::FromPaper(paper, sampling);
      so.seed = a.seed;
      so.rel_noise_mu *= a.noise;
      so.rel_noise_phi *= a.noise;
      so.rel_noise_F *= a.noise;
      so.rel_noise_A *= a.noise;
      ds = gf::MakeSyntheticDataset(so);
      std::cout << "Synthetic dataset: " << so.Describe() << "\n  true constants:";
      for (const auto& [k, v] : so.truth) std::cout << " " << k << "=" << v;
      std::cout << "\n\n";
    } else {
      ds = gf::ReadDatasets(a.data);
    }
  } catch (const gf::DatasetError& e) {
    return BadInput(e.what());
  } catch (const std::out_of_range& e) {
    return BadInput(std::string("--paper: ") + e.what());
  }
  return -1;
}

// An unweighted fit moves the constants (b: 0.56 -> 0.71 on the quick
// data) and loses its misfit test; one table cell saying so was too quiet.
// -1, or the exit code when a law's SE column is missing from the data and
// --unweighted was not given. (A fit with no points is unweighted too: that
// is RefuseTooFewPoints's to say, not a missing column.)
int RefuseUnweighted(const FitArgs& a, const gf::PipelineResult& result, const gf::Dataset& ds) {
  if (a.unweighted) return -1;
  std::string laws, columns;
  for (const auto& f : result.fits) {
    if (f.summary.weighted) continue;
    std::string missing;
    for (const auto& c : gf::SigmaColumns(gf::LawName(f.summary.law)))
      if (!ds.HasColumn(c) && columns.find(c) == std::string::npos) missing += (missing.empty() ? "" : ", ") + c;
    if (missing.empty()) continue;
    laws += (laws.empty() ? "" : ", ") + f.law;
    columns += (columns.empty() ? "" : ", ") + missing;
  }
  if (laws.empty()) return -1;
  return BadInput("no standard errors for " + laws + " (column " + columns +
                  " missing): the fit would be unweighted, every point equal and no misfit test; add the "
                  "column, or pass --unweighted to fit so");
}

// A law left with fewer points than free parameters is named with the
// points it had and how they were chosen (issue 21: a 1-row file, or a
// --figure-k no row has, gave "not converged" rows and exit 0).
int RefuseTooFewPoints(const gf::PipelineResult& result, const gf::Dataset& ds) {
  std::string what;
  for (const auto& f : result.fits) {
    if (f.summary.n >= f.summary.p && f.summary.n > 0) continue;
    std::string how;
    for (const auto& n : f.notes) how += (how.empty() ? "" : "; ") + n;
    what += "\n  " + f.law + ": " + std::to_string(f.summary.n) + " point(s), needs at least " +
            std::to_string(std::max(1, f.summary.p)) + (how.empty() ? "" : " (" + how + ")");
  }
  if (what.empty()) return -1;
  std::string ks;
  if (ds.HasColumn("K")) {
    std::vector<double> k = ds.Column("K");
    std::sort(k.begin(), k.end());
    k.erase(std::unique(k.begin(), k.end()), k.end());
    for (double v : k) ks += (ks.empty() ? "" : ", ") + format::Sig(v);
  }
  return BadInput(std::to_string(ds.rows()) + " row(s) in the data leave too few points for:" + what +
                  (ks.empty() ? "" : "\nthe data's K: " + ks + " (--figure-k chooses the figure-level fits' K)") +
                  "\nchoose the laws with --laws, or add rows");
}

// The comparison table on stdout and, with --out, in files. 0 or 1.
int CompareAndWrite(const FitArgs& a, int argc, char** argv, const gf::PipelineOptions& popt,
                    const gf::ComparisonOptions& copt, const gf::PaperConstants& paper,
                    const gf::PipelineResult& result, const gf::Dataset& ds, const std::string& audit_report) {
  if (a.verbose) {
    for (const auto& f : result.fits) {
      std::cout << f.summary.FullReport(&f.data);
      for (const auto& n : f.notes) std::cout << "  note: " << n << "\n";
      std::cout << "\n";
    }
  }
  gf::ComparisonTable table;
  try {
    table = gf::Compare(result.fits, paper, copt, result.provenance);
  } catch (const std::exception& e) {
    std::cerr << kName << ": comparison failed: " << e.what() << "\n";
    return 1;
  }
  table.notes = result.notes;
  table.settings = Settings(argc, argv, popt, a.mode, a.loss, a.synthetic ? std::to_string(a.seed) : "");
  std::cout << table.Markdown();
  try {
    if (!a.write_synthetic.empty()) gf::WriteCsv(ds, a.write_synthetic);
    if (!a.out_dir.empty()) {
      gf::WriteComparisonFiles(table, a.out_dir);
      if (a.audit) gf::WriteFileAtomically((fs::path(a.out_dir) / "paper_audit.txt").string(), audit_report);
      std::cout << "\nWrote " << (fs::path(a.out_dir) / "comparison.{md,csv,json}").string() << ", "
                << (fs::path(a.out_dir) / "covariance.csv").string() << ", "
                << (fs::path(a.out_dir) / "residuals.csv").string() << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int granrheo::app::RunFit(int argc, char** argv) {
  FitArgs a;
  po::options_description opts(
      "usage: granrheo fit (--data FILE... | --synthetic SEED | --paper-audit) [options]\n\n"
      "Fits the paper's laws (--laws) to measurements and prints a table beside the\n"
      "paper's constants.\n\noptions");
  AddFitOptions(opts, a);
  po::variables_map vm;
  if (const int code = granrheo::app::ParseOrHelp(argc, argv, opts, vm, kName); code != -1) return code;
  a.verbose = vm.count("verbose") > 0;
  // Ceres logs benign solver terminations through glog; the summaries carry them.
  if (!a.verbose) FLAGS_minloglevel = 3;
  a.audit = vm.count("paper-audit") > 0;
  a.synthetic = vm.count("synthetic") > 0;
  a.unweighted = vm.count("unweighted") > 0;
  if (a.data.empty() && !a.synthetic && !a.audit) return BadInput("give --data FILE, --synthetic SEED or --paper-audit");
  if (!a.data.empty() && a.synthetic) return BadInput("--data and --synthetic are exclusive");
  if (vm.count("write-synthetic") && !a.synthetic) return BadInput("--write-synthetic needs --synthetic SEED");

  gf::PipelineOptions popt;
  gf::ComparisonOptions copt;
  if (const int code = MakeOptions(a, vm, popt, copt); code != -1) return code;
  gf::PaperConstants paper;
  gf::PaperSampling sampling;
  try {
    paper = gf::ReadPaperConstants(a.paper_path);
    sampling = gf::ReadPaperSampling(gf::SamplingPathFor(a.paper_path));
  } catch (const std::exception& e) {
    return BadInput(std::string("--paper: ") + e.what());
  }
  std::string audit_report;
  if (a.audit)
    if (const int code = RunAudit(a, paper, sampling, audit_report); code != -1) return code;
  gf::Dataset ds;
  if (const int code = LoadDataset(a, paper, sampling, ds); code != -1) return code;
  gf::PipelineResult result;
  try {
    result = gf::RunPipeline(ds, popt);
  } catch (const gf::DatasetError& e) {
    return BadInput(e.what());
  } catch (const std::invalid_argument& e) {
    return BadInput(std::string("--laws: ") + e.what());
  } catch (const std::exception& e) {
    std::cerr << kName << ": fit failed: " << e.what() << "\n";
    return 1;
  }
  if (const int code = RefuseTooFewPoints(result, ds); code != -1) return code;
  if (const int code = RefuseUnweighted(a, result, ds); code != -1) return code;
  return CompareAndWrite(a, argc, argv, popt, copt, paper, result, ds, audit_report);
}
