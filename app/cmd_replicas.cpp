// granrheo replicas --dir DIR: the replica check of the reported SEs. Reads
// every run file in DIR, recomputes each quantity's mean and SE over the
// run's own steady window by every SE method (so that old run files are
// judged by today's estimators too), groups the runs that differ only in
// their seed, and compares the spread of the means with the rms SE
// (app/workflow/replica_check.hpp). Writes DIR/replicas.csv (long format: one row per
// case, quantity and method) and DIR/replicas.md. Exit: 0, 1 I/O, 2 bad input,
// 3 with --fail-on-low when a pooled row says the spectral SE is low.
#include <boost/program_options.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/workflow/sweep_files.hpp"
#include "common/format.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "app/workflow/replica_check.hpp"
#include "dem/steady_state.hpp"
#include "granrheo/version.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace gd = granrheo::dem;
namespace gw = granrheo::workflow;
namespace format = granrheo::format;

namespace {

constexpr const char* kName = "granrheo replicas";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

// The quantities a replica check can judge: name and Measurements member.
struct Quantity {
  const char* name;
  gd::Estimate gd::Measurements::*member;
};
constexpr Quantity kQuantities[] = {
    {"mu", &gd::Measurements::mu}, {"phi", &gd::Measurements::phi}, {"Z", &gd::Measurements::Z},
    {"nc", &gd::Measurements::nc}, {"F", &gd::Measurements::F},     {"A", &gd::Measurements::A},
};
// The SE methods, in column order: name and Estimate member.
struct Method {
  const char* name;
  double gd::Estimate::*se;
};
constexpr Method kMethods[] = {{"spectral", &gd::Estimate::se_spectral}, {"blocking", &gd::Estimate::se_blocking}};

std::string G(double v) { return gd::io::FormatCsvNumber(v, false); }

struct CaseInfo {
  double I, C, K, strain;
  long long grains;
};

// One run file re-analysed: its case and its measurements by both methods.
struct Run {
  std::string key;
  CaseInfo info;
  gd::Measurements m;
  double stored_mu_se = NAN;  // /steady/mu se as the run wrote it
};

Run Analyse(const fs::path& f, const gd::BlockingOptions& blocking) {
  Run r;
  const gd::RunParameters p = gd::io::ReadRunParameters(f);  // through the parameter table
  const gd::Scene& scene = p.scene;
  const double strain = p.run.window_strain;
  const std::size_t start = static_cast<std::size_t>(gd::io::ReadAttribute(f, "/run", "steady_index"));
  const std::vector<gd::Sample> samples = gd::io::ReadSamples(f);
  if (start >= samples.size())
    throw std::runtime_error("run file '" + f.string() + "': steady_index " + std::to_string(start) +
                             " is beyond its " + std::to_string(samples.size()) + " samples");
  r.m = gd::ComputeMeasurements(scene, samples, start, samples.size(), blocking);
  r.info = {scene.I, scene.C, scene.K, strain, scene.grains};
  r.key = "I=" + G(scene.I) + " C=" + G(scene.C) + " K=" + G(scene.K) + " grains=" + std::to_string(scene.grains) +
          " strain=" + G(strain);
  try {
    r.stored_mu_se = gd::io::ReadAttribute(f, "/steady/mu", "se");
  } catch (const std::exception&) {
  }
  return r;
}

// "-" where a ratio or bound is not finite.
std::string Fixed(double v, int digits) { return std::isfinite(v) ? format::Fixed(v, digits) : "-"; }

// replicas' flags, as given.
struct ReplicasArgs {
  std::vector<std::string> dirs;
  std::string out_dir;
  bool fail_on_low = false;
  gd::BlockingOptions blocking;
  gw::ReplicaCheckOptions o;
};

// Reads and checks the flags: -1, or the exit code (0 after --help, 2 after bad input).
int ParseReplicasArgs(int argc, char** argv, ReplicasArgs& a) {
  po::options_description opts("Replicas");
  opts.add_options()
      ("dir", po::value(&a.dirs)->multitoken(),
       "directories of run files (sweeps with --seeds 1,2,...); runs of one case in several directories are "
       "pooled")
      ("out", po::value(&a.out_dir), "where replicas.csv and replicas.md go (default: the first --dir)")
      ("spectral-min-blocks", po::value(&a.blocking.spectral_min_blocks)->default_value(a.blocking.spectral_min_blocks),
       "re-analyse with the spectral SE's block levels down to this many blocks (the runs' default: 32; fewer "
       "reaches slower components, at a higher SE on white noise)")
      ("fail-on-low", po::bool_switch(&a.fail_on_low),
       "exit 3 when the pooled row of any quantity says the reported (spectral) SE is low")
      ("confidence", po::value(&a.o.confidence)->default_value(a.o.confidence, format::Sig(a.o.confidence)),
       "confidence of the interval on sd / rms(SE)")
      ("tolerance", po::value(&a.o.tolerance)->default_value(a.o.tolerance, format::Sig(a.o.tolerance)),
       "an SE is 'low' where the whole interval says it is low by more than this fraction")
      ("help,h", "show this help");
  po::variables_map vm;
  static const char* const kUsage =
      "usage: granrheo replicas --dir DIR... [--out DIR] [--fail-on-low]\n\n"
      "The replica check of the reported standard errors. Every run file in DIR is\n"
      "re-analysed over its own steady window by each SE method (spectral, blocking);\n"
      "runs that differ only in their seed are replicas of one case. Per case and\n"
      "quantity, sd / rms(SE) should be 1: it is printed with an interval that also\n"
      "carries the noise of the SEs themselves (F on n - 1 and their own dof), a\n"
      "verdict and the coverage of each run's 1.96 SE interval, then pooled over the\n"
      "cases. Writes DIR/replicas.csv and DIR/replicas.md.\n\n";
  if (const int code = granrheo::app::ParseOrHelp(argc, argv, opts, vm, kName, kUsage); code != -1) return code;
  if (a.dirs.empty()) return BadInput("--dir is required");
  for (const auto& m : kMethods) a.o.methods.emplace_back(m.name);
  if (std::string why; !a.o.IsValid(&why)) return BadInput("--" + why);
  for (const auto& d : a.dirs)
    if (!fs::is_directory(d)) return BadInput("--dir '" + d + "' is not a directory");
  if (a.out_dir.empty()) a.out_dir = a.dirs.front();
  if (a.blocking.spectral_min_blocks < 16)  // an AR fit needs 16 samples
    return BadInput("--spectral-min-blocks must be >= 16, got " + std::to_string(a.blocking.spectral_min_blocks));
  return -1;
}

// The report's opening: what was read and how to read the tables.
void WriteIntro(const ReplicasArgs& a, std::size_t runs, const std::string& dir, std::ostream& csv, std::ostream& md) {
  csv << "case,I,C,K,grains,strain,quantity,replicas,mean,sd,method,rms_se,ratio,ratio_low,ratio_high,verdict,"
         "se_dof,coverage\n";
  md << "# Replica check of the reported SEs\n\n"
     << "granrheo " << granrheo::kVersion << " (" << granrheo::kGitDescribe << "), " << runs
     << " run files in `" << dir << "`; spectral SE with block levels down to " << a.blocking.spectral_min_blocks
     << " blocks. Per case, sd is the spread of the replicas' means (n - 1);\n"
     << "ratio = sd / rms(SE) should be 1. Interval: " << Fixed(100 * a.o.confidence, 0)
     << "% from F(n - 1, nu), nu the dof of rms(SE)^2 from the replicas' SEs (their own noise). 'SE low' / "
     << "'SE high': the whole interval says the SE is off by more than " << Fixed(100 * a.o.tolerance, 0)
     << "%. Coverage: how often a run's mean +- 1.96 sqrt(SE^2 + sd_others^2/(n - 1)) holds the other "
     << "replicas' mean (0.95 when the SEs are right).\n";
}

// Rows where the spectral SE reads low, and the quantities whose pooled row does.
struct LowTally {
  int rows = 0;
  std::vector<std::string> pooled;
};

// One row (a case, or the pooled one) of one quantity: its Markdown cells
// and one CSV line per method.
void WriteRow(const Quantity& q, const gw::ReplicaRow& row, const std::map<std::string, CaseInfo>& info,
              std::ostream& csv, std::ostream& md, LowTally& low) {
  const bool pooled = row.case_key.empty();
  md << "| " << (pooled ? "**pooled**" : row.case_key) << " | " << row.replicas << " | "
     << (pooled ? "" : format::Sig(row.mean, 4)) << " | " << (pooled ? "" : format::Sig(row.sd, 4)) << " |";
  const CaseInfo ci = pooled ? CaseInfo{NAN, NAN, NAN, NAN, 0} : info.at(row.case_key);
  for (std::size_t k = 0; k < std::size(kMethods); ++k) {
    const auto& r = row.by_method[k];
    md << " " << (pooled ? "" : format::Sig(r.rms_se, 4)) << " | " << Fixed(r.ratio, 2) << " [" << Fixed(r.low, 2)
       << ", " << Fixed(r.high, 2) << "] | " << (r.covered_runs > 0 ? Fixed(r.coverage, 2) : std::string("n/a"))
       << " | " << r.verdict << " |";
    if (k == 0 && r.verdict == "SE low") {
      ++low.rows;
      if (pooled) low.pooled.emplace_back(q.name);
    }
    csv << (pooled ? "pooled" : "\"" + row.case_key + "\"") << "," << (pooled ? "" : G(ci.I)) << ","
        << (pooled ? "" : G(ci.C)) << "," << (pooled ? "" : G(ci.K)) << ","
        << (pooled ? "" : std::to_string(ci.grains)) << "," << (pooled ? "" : G(ci.strain)) << "," << q.name << ","
        << row.replicas << "," << (pooled ? "" : G(row.mean)) << "," << (pooled ? "" : G(row.sd)) << ","
        << kMethods[k].name << "," << (pooled ? "" : G(r.rms_se)) << "," << G(r.ratio) << "," << G(r.low) << ","
        << G(r.high) << "," << r.verdict << "," << (std::isfinite(r.se_dof) ? G(r.se_dof) : "inf") << ","
        << (r.covered_runs > 0 ? G(r.coverage) : "") << "\n";
  }
  md << "\n";
}

// One quantity's section: the replica check of its SEs, case by case and pooled.
void WriteQuantity(const Quantity& q, const std::vector<Run>& runs, const std::map<std::string, CaseInfo>& info,
                   const gw::ReplicaCheckOptions& o, std::ostream& csv, std::ostream& md, LowTally& low) {
  std::vector<gw::ReplicaValue> values;
  for (const auto& r : runs) {
    const gd::Estimate& e = r.m.*(q.member);
    gw::ReplicaValue v{r.key, e.mean, {}};
    for (const auto& m : kMethods) v.se.push_back(e.*(m.se));
    values.push_back(std::move(v));
  }
  const auto rows = gw::CheckReplicas(values, o);
  if (rows.empty()) return;
  md << "\n## " << q.name << "\n\n| case | n | mean | sd |";
  for (const auto& m : kMethods)
    md << " " << m.name << " rms SE | ratio [" << Fixed(100 * o.confidence, 0) << "%] | coverage | verdict |";
  md << "\n|---|---|---|---|";
  for (std::size_t k = 0; k < std::size(kMethods); ++k) md << "---|---|---|---|";
  md << "\n";
  for (const auto& row : rows) WriteRow(q, row, info, csv, md, low);
}

// Consistency: the blocking SE recomputed here is the one the run stored
// when it was made with --se-method blocking (all files before 0a56ae0).
std::string ReanalysisCheck(const std::vector<Run>& runs) {
  int same = 0, compared = 0;
  for (const auto& r : runs)
    if (std::isfinite(r.stored_mu_se)) {
      ++compared;
      same += r.stored_mu_se == r.m.mu.se_blocking || r.stored_mu_se == r.m.mu.se_spectral;
    }
  return "\nRe-analysis check: the stored SE(mu) of " + std::to_string(same) + " of " + std::to_string(compared) +
         " run files equals one of the recomputed ones exactly.\n";
}

}  // namespace

int granrheo::app::RunReplicas(int argc, char** argv) {
  ReplicasArgs a;
  if (const int code = ParseReplicasArgs(argc, argv, a); code != -1) return code;
  std::string dir;  // as printed in the report
  for (const auto& d : a.dirs) dir += (dir.empty() ? "" : "`, `") + d;
  std::ostringstream notes;
  std::vector<Run> runs;
  try {
    for (const auto& d : a.dirs)
      for (const auto& f : gw::RunFilesIn(d, {}, notes)) runs.push_back(Analyse(f, a.blocking));
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  if (runs.empty()) return BadInput("--dir '" + dir + "' holds no granrheo run file");
  std::map<std::string, CaseInfo> info;
  for (const auto& r : runs) info[r.key] = r.info;

  std::ostringstream csv, md;
  WriteIntro(a, runs.size(), dir, csv, md);
  LowTally low;
  for (const auto& q : kQuantities) WriteQuantity(q, runs, info, a.o, csv, md, low);
  md << ReanalysisCheck(runs);
  if (!notes.str().empty()) md << "\n" << notes.str();
  try {
    fs::create_directories(a.out_dir);
    for (const auto& [name, text] : {std::pair{"replicas.csv", csv.str()}, std::pair{"replicas.md", md.str()}})
      gd::io::WriteTextAtomically(fs::path(a.out_dir) / name, text);
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  std::cout << md.str() << "\nwrote " << (fs::path(a.out_dir) / "replicas.csv").string() << " and "
            << (fs::path(a.out_dir) / "replicas.md").string() << "\n";
  if (low.rows > 0) std::cerr << kName << ": " << low.rows << " row(s) where the spectral SE is low\n";
  if (a.fail_on_low && !low.pooled.empty()) {
    std::string q;
    for (const auto& n : low.pooled) q += (q.empty() ? "" : ", ") + n;
    std::cerr << kName << ": the pooled spectral SE is low for " << q << " (--fail-on-low)\n";
    return 3;
  }
  return 0;
}
