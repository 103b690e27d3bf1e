// granrheo compare-laws --dir DIR... --out OUT: do the adhesion laws give the
// paper's rheology at matched C and W? Reads every run file in the
// directories (sweeps of each law, e.g. data/plans/adhesion-laws.sh),
// matches runs on (I, C, W) and compares each law with the constant-force
// law point by point (app/workflow/law_comparison.hpp). Writes
// OUT/law-comparison.md, OUT/law-comparison.csv (one row per point, seed, law
// and quantity) and OUT/figures/collapse.{dat,gp,png}: g = mu / mu_d(I) against
// W per law, mu_d at the paper's constants. Exit: 0, 1 I/O, 2 bad input.
#include <boost/program_options.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/workflow/law_comparison.hpp"
#include "app/workflow/plan_cost.hpp"
#include "app/workflow/report_figures.hpp"
#include "common/format.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/scene.hpp"
#include "fitting/paper.hpp"
#include "granrheo/version.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace gd = granrheo::dem;
namespace gw = granrheo::workflow;
namespace gf = granrheo::fitting;
namespace format = granrheo::format;

namespace {

constexpr const char* kName = "granrheo compare-laws";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

std::string G(double v) { return gd::io::FormatCsvNumber(v, false); }
std::string Sig(double v, int d = 3) { return std::isfinite(v) ? format::Sig(v, d) : "-"; }

struct Args {
  std::vector<std::string> dirs;
  std::string out;
  std::string by = "law";  // what names a variant: its adhesion law, or its --dir (any scene change)
  gw::LawComparisonOptions o;
};

int Parse(int argc, char** argv, Args& a) {
  std::string quantities = "mu,phi,Z,F";
  po::options_description opts("Compare laws");
  opts.add_options()
      ("dir", po::value(&a.dirs)->multitoken(), "directories of run files (one sweep per law, any layout)")
      ("out", po::value(&a.out), "where law-comparison.{md,csv} and figures/ go")
      ("reference-law", po::value(&a.o.reference_law)->default_value(a.o.reference_law),
       "the law (with --by dir: the directory's name) every other is compared with")
      ("by", po::value(&a.by)->default_value(a.by),
       "what names a variant: 'law' (the runs' adhesion law) or 'dir' (the --dir it is in, e.g. a series in "
       "--restitution at matched I, C, W)")
      ("quantities", po::value(&quantities)->default_value(quantities), "steady estimates compared, comma list")
      ("no-match-W", po::bool_switch()->notifier([&a](bool v) { a.o.match_W = !v; }),
       "match runs on I, C and seed only: what a change of K or e_n does at fixed I and C (W may differ)")
      ("alarm", po::value(&a.o.alarm)->default_value(a.o.alarm, format::Sig(a.o.alarm)),
       "false-alarm rate of a law's verdict on data from the reference law itself")
      ("help,h", "show this help");
  po::variables_map vm;
  static const char* const kUsage =
      "usage: granrheo compare-laws --dir DIR... --out OUT\n\n"
      "Matches the runs of every adhesion law on (I, C, W) and compares each law's\n"
      "steady means with the reference law's at the same point: z = difference /\n"
      "combined SE; per law and quantity chi^2 = sum z^2 on as many dof; a law differs\n"
      "when a quantity's chi^2 passes alarm / (number of quantities). Writes\n"
      "OUT/law-comparison.md, OUT/law-comparison.csv and OUT/figures/collapse.png.\n\n";
  if (const int code = granrheo::app::ParseOrHelp(argc, argv, opts, vm, kName, kUsage); code != -1) return code;
  if (a.by != "law" && a.by != "dir") return BadInput("--by '" + a.by + "': not 'law' or 'dir'");
  if (a.dirs.empty()) return BadInput("--dir is required");
  if (a.out.empty()) return BadInput("--out is required");
  for (const auto& d : a.dirs)
    if (!fs::is_directory(d)) return BadInput("--dir '" + d + "' is not a directory");
  a.o.quantities.clear();
  std::stringstream ss(quantities);
  for (std::string q; std::getline(ss, q, ',');)
    if (!q.empty()) a.o.quantities.push_back(q);
  if (std::string why; !a.o.IsValid(&why)) return BadInput(why);
  return -1;
}

// A run file's law, point and steady estimates; false (with why) when it is
// not a finished run file.
bool ReadRun(const fs::path& f, const std::vector<std::string>& quantities, gw::LawRun& r, std::string& why) {
  try {
    const gd::RunParameters p = gd::io::ReadRunParameters(f);
    r.law = gd::contact::AdhesionLawName(p.scene.adhesion_law);
    r.I = p.scene.I, r.C = p.scene.C, r.K = p.scene.K, r.W = gd::CohesionEnergyNumber(p.scene);
    r.seed = p.scene.seed;
    r.source = f.filename().string();
    for (const std::string& q : quantities)
      r.values[q] = {gd::io::ReadAttribute(f, "/steady/" + q, "mean"), gd::io::ReadAttribute(f, "/steady/" + q, "se")};
    return true;
  } catch (const std::exception& e) {
    why = e.what();
    return false;
  }
}

std::string Verdicts(const gw::LawComparison& c, const gw::LawComparisonOptions& o) {
  std::ostringstream s;
  std::vector<std::string> agree, differ;
  for (const auto& v : c.verdicts)
    if (v.quantity.empty() && v.verdict != "n/a") (v.verdict == "agrees" ? agree : differ).push_back(v.law);
  auto list = [](const std::vector<std::string>& v) {
    std::string t;
    for (std::size_t k = 0; k < v.size(); ++k) t += (k ? (k + 1 == v.size() ? " and " : ", ") : "") + v[k];
    return t;
  };
  s << "**Verdict.** ";
  if (!agree.empty())
    s << "At matched C and W, " << list(agree) << (agree.size() == 1 ? " gives" : " give") << " the "
      << o.reference_law << " law's " << list(o.quantities) << " within their SEs (no quantity's chi^2 beyond "
      << Sig(o.alarm / o.quantities.size()) << "). ";
  for (const std::string& law : differ) {
    s << law << " differs:";
    for (const auto& v : c.verdicts)
      if (v.law == law && !v.quantity.empty() && v.verdict == "differs")
        s << " " << v.quantity << " (chi^2 " << Sig(v.chi2) << " on " << v.points << ", p = " << Sig(v.p, 2)
          << ", mean z " << Sig(v.mean_z, 2) << ")";
    std::string where;
    for (const auto& w : c.by_regime)
      if (w.law == law && w.verdict == "differs") where += (where.empty() ? "" : ", ") + w.quantity + " in " + w.regime;
    s << (where.empty() ? "" : "; by regime: " + where) << ". ";
  }
  s << "\n";
  return s.str();
}

}  // namespace

namespace granrheo::app {

int RunCompareLaws(int argc, char** argv) {
  Args a;
  if (const int rc = Parse(argc, argv, a); rc >= 0) return rc;
  std::vector<gw::LawRun> runs;
  std::vector<std::string> skipped;
  for (const auto& d : a.dirs) {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(d))
      if (e.is_regular_file() && e.path().extension() == ".h5" && e.path().string().find("checkpoint") == std::string::npos)
        files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      gw::LawRun r;
      if (std::string why; ReadRun(f, a.o.quantities, r, why)) {
        fs::path dp = fs::path(d).lexically_normal();
        if (dp.filename().empty()) dp = dp.parent_path();  // "dir/"
        const std::string dir_name = dp.filename().string();
        r.source = dir_name + "/" + fs::relative(f, d).string();
        if (a.by == "dir") r.law = dir_name;
        runs.push_back(r);
      } else {
        skipped.push_back(f.string() + ": " + why);
      }
    }
  }
  if (runs.empty()) return BadInput("no run files in the --dir directories");
  const gw::LawComparison c = gw::CompareLaws(runs, a.o);

  // mu_d(I) at the paper's constants, for g = mu / mu_d.
  const gf::PaperConstants paper = gf::ReadPaperConstants(gf::DefaultPaperConstantsPath());
  const double mu0 = paper.Value("mu0"), mu2 = paper.Value("mu2"), I0 = paper.Value("I0");
  const double b = paper.Value("b"), I1 = paper.Value("I1");
  auto mud = [&](double I) { return mu0 + (mu2 - mu0) / (1 + I0 / I); };

  std::ostringstream md, csv;
  md << "# Adhesion laws at matched C and W\n\n"
     << "Made by `granrheo compare-laws";
  for (int k = 1; k < argc; ++k) md << " " << argv[k];
  md << "` (granrheo " << granrheo::kVersion << ", " << granrheo::kGitDescribe << ") on "
     << gw::ProcessorModel() << ": " << runs.size() << " run files. Reference law: " << a.o.reference_law
     << ". Each run is matched to the reference run at the same I, C, " << (a.o.match_W ? "W " : "")
     << "and seed" << (a.o.match_W ? "" : " (not W: --no-match-W)") << " (W = sqrt(2 w0 / (P d^2)) / I; "
     << "C sqrt(K) / I for the constant law), whatever its K. z = (law - reference) / sqrt(SE^2 + SE_ref^2), "
     << "SEs from each run's steady window (spectral). Per law and quantity, chi^2 = sum of z^2 over the points "
     << "(independent runs) on as many dof; a law **differs** when any quantity's chi^2 has p < alarm / "
     << a.o.quantities.size() << " (alarm " << Sig(a.o.alarm) << ", Bonferroni over the quantities), so on laws "
     << "drawn from the reference itself the verdict raises a false alarm at most " << Sig(a.o.alarm)
     << " of the time (tests/app/workflow/test_law_comparison.cpp measures it). Regimes as the paper's: "
     << "non-cohesive when C < 1 or W < 1, else cohesive-strength (C < W) or cohesive-energy (C >= W).\n\n"
     << Verdicts(c, a.o) << "\n";
  md << "## Per law and quantity\n\n| law | quantity | points | chi^2 | p | mean z | max abs z | verdict |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& v : c.verdicts)
    md << "| " << v.law << " | " << (v.quantity.empty() ? "**all**" : v.quantity) << " | " << v.points << " | "
       << (v.quantity.empty() ? "" : Sig(v.chi2)) << " | " << Sig(v.p, 2) << " | "
       << (v.quantity.empty() ? "" : Sig(v.mean_z, 2)) << " | " << Sig(v.max_abs_z, 2) << " | " << v.verdict
       << " |\n";
  md << "\n## By regime\n\n| law | regime | quantity | points | chi^2 | p | mean z | verdict |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& v : c.by_regime)
    md << "| " << v.law << " | " << v.regime << " | " << v.quantity << " | " << v.points << " | " << Sig(v.chi2)
       << " | " << Sig(v.p, 2) << " | " << Sig(v.mean_z, 2) << " | " << v.verdict << " |\n";
  md << "\n## Point by point\n\nvalue ± SE (z against the reference), one block per point and seed\n\n"
        "| I | C | W | seed | regime | law | K |";
  for (const auto& q : a.o.quantities) md << " " << q << " |";
  md << "\n|---|---|---|---|---|---|---|";
  for (std::size_t k = 0; k < a.o.quantities.size(); ++k) md << "---|";
  md << "\n";
  csv << "I,C,W,seed,regime,law,K,quantity,value,se,reference_value,reference_se,reference_K,z\n";
  for (const auto& d : c.differences)
    csv << G(d.I) << "," << G(d.C) << "," << G(d.W) << "," << d.seed << "," << d.regime << "," << d.law << ","
        << G(d.K) << "," << d.quantity << "," << G(d.value) << "," << G(d.se) << "," << G(d.ref_value) << ","
        << G(d.ref_se) << "," << G(d.ref_K) << "," << G(d.z) << "\n";
  // One row per law run (its differences are consecutive), grouped by point
  // and seed in first-seen order, the reference's values above them.
  struct RunRow {
    std::tuple<double, double, double, unsigned long long> point;
    std::vector<const gw::LawDifference*> q;
  };
  std::vector<RunRow> rows;
  for (const auto& d : c.differences) {
    const auto point = std::make_tuple(d.I, d.C, d.W, d.seed);
    if (rows.empty() || rows.back().point != point || rows.back().q.front()->law != d.law) rows.push_back({point, {}});
    rows.back().q.push_back(&d);
  }
  std::vector<decltype(RunRow::point)> points;
  for (const auto& r : rows)
    if (std::find(points.begin(), points.end(), r.point) == points.end()) points.push_back(r.point);
  auto cell = [&](const RunRow& r, const std::string& q, bool reference) {
    for (const gw::LawDifference* d : r.q)
      if (d->quantity == q)
        return reference ? Sig(d->ref_value, 4) + " ± " + Sig(d->ref_se, 2)
                         : Sig(d->value, 4) + " ± " + Sig(d->se, 2) + " (" + Sig(d->z, 2) + ")";
    return std::string("-");
  };
  for (const auto& point : points) {
    bool first = true;
    for (const RunRow& r : rows) {
      if (r.point != point) continue;
      const gw::LawDifference& d0 = *r.q.front();
      if (first) {
        md << "| " << Sig(d0.I) << " | " << Sig(d0.C) << " | " << Sig(d0.W) << " | " << d0.seed << " | " << d0.regime
           << " | " << a.o.reference_law << " | " << Sig(d0.ref_K) << " |";
        for (const auto& q : a.o.quantities) md << " " << cell(r, q, true) << " |";
        md << "\n";
        first = false;
      }
      md << "| | | | | | " << d0.law << " | " << Sig(d0.K) << " |";
      for (const auto& q : a.o.quantities) md << " " << cell(r, q, false) << " |";
      md << "\n";
    }
  }
  if (!c.unmatched.empty()) {
    md << "\n## Runs without a reference at their point\n\n";
    for (const auto& u : c.unmatched) md << "- " << u << "\n";
  }
  if (!skipped.empty()) {
    md << "\n## Files skipped (not finished run files)\n\n";
    for (const auto& s : skipped) md << "- " << s << "\n";
  }

  // The collapse figure: g = mu / mu_d(I) against W, one point style per law.
  const fs::path fig_dir = fs::path(a.out) / "figures";
  std::string figure_note;
  try {
    fs::create_directories(fig_dir);
    std::ostringstream dat, gp;
    std::vector<std::string> laws = {a.o.reference_law};
    for (const auto& r : runs)
      if (std::find(laws.begin(), laws.end(), r.law) == laws.end()) laws.push_back(r.law);
    double g_max = 1;  // the data's top: the paper's lines may leave it far behind
    for (const std::string& law : laws) {
      dat << "# law " << law << ": W g g_se C I\n";
      for (const auto& r : runs)
        if (r.law == law && r.values.count("mu") && r.C > 0) {
          const auto [mu, se] = r.values.at("mu");
          dat << G(r.W) << " " << G(mu / mud(r.I)) << " " << G(se / mud(r.I)) << " " << G(r.C) << " " << G(r.I)
              << "\n";
          if (std::isfinite(mu + se)) g_max = std::max(g_max, (mu + se) / mud(r.I));
        }
      dat << "\n\n";
    }
    std::set<double> Is;
    for (const auto& r : runs) Is.insert(r.I);
    gp << "set terminal pngcairo size 900,640\nset output 'collapse.png'\nset logscale x\n"
       << "set xlabel 'W = sqrt(2 w0/(P d^2)) / I'\nset ylabel 'g = mu / mu_d(I)'\nset key top left\n"
       << "set yrange [0:" << G(1.3 * g_max) << "]\n"
       << "set title 'Adhesion laws at matched C and W (mu_d at the paper constants)'\n"
       << "b = " << G(b) << "; I1 = " << G(I1) << "\nplot ";
    const char* pts[] = {"7", "5", "9", "13", "11", "3"};
    for (std::size_t k = 0; k < laws.size(); ++k)
      gp << (k ? ", \\\n     " : "") << "'collapse.dat' index " << k << " using 1:2:3 with yerrorbars pt "
         << pts[k % 6] << " ps 1.3 title '" << laws[k] << "'";
    for (double I : Is)
      gp << ", \\\n     1 + b * x / (1 + I1 / " << G(I) << ") with lines dt 2 lc 'gray' title 'paper g at I = "
         << G(I) << "'";
    gp << "\n";
    gd::io::WriteTextAtomically(fig_dir / "collapse.dat", dat.str());
    gd::io::WriteTextAtomically(fig_dir / "collapse.gp", gp.str());
    std::string looked;
    const std::string gnuplot = gw::FindGnuplot(&looked);
    if (gnuplot.empty()) {
      figure_note = "no figure: no gnuplot (" + looked + ")";
    } else {
      const std::string cmd = "cd '" + fig_dir.string() + "' && '" + gnuplot + "' collapse.gp > collapse.log 2>&1";
      figure_note = std::system(cmd.c_str()) == 0 ? "" : "gnuplot failed: see " + (fig_dir / "collapse.log").string();
    }
  } catch (const std::exception& e) {
    figure_note = std::string("no figure: ") + e.what();
  }
  md << "\n## Collapse\n\n![g against W per law](figures/collapse.png)\n\ng = mu / mu_d(I) with mu_d at the paper's "
        "constants (mu0, mu2, I0 of data/paper/constants.csv); dashed: the paper's g = 1 + b W / (1 + I1 / I) at its "
        "b and I1, one line per I of the runs. A law that obeys the two-number claim puts its points on the "
        "constant law's at the same W.\n"
     << (figure_note.empty() ? "" : "\n" + figure_note + "\n");
  try {
    fs::create_directories(a.out);
    gd::io::WriteTextAtomically(fs::path(a.out) / "law-comparison.md", md.str());
    gd::io::WriteTextAtomically(fs::path(a.out) / "law-comparison.csv", csv.str());
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  std::cout << Verdicts(c, a.o) << "wrote " << (fs::path(a.out) / "law-comparison.md").string() << "\n";
  if (!figure_note.empty()) std::cerr << kName << ": " << figure_note << "\n";
  return 0;
}

}  // namespace granrheo::app
