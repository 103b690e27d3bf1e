#include "app/workflow/reproduce_report.hpp"

#include "common/format.hpp"

#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "app/workflow/report_tables.hpp"
#include "app/workflow/reproduce_plan.hpp"
#include "common/data_dir.hpp"
#include "fitting/paper.hpp"
#include "granrheo/version.hpp"

namespace fs = std::filesystem;
namespace gf = granrheo::fitting;

namespace granrheo::workflow {

namespace {

using format::Seconds;
using format::Sig;

// A path as the report names it: "data/..." inside the data directory (as
// DataPathText), else relative to the report's directory. A path that is not
// there, nor its directory (other than /), is no path of this machine: unchanged.
std::string ReportPathText(const std::string& path, const fs::path& dir) {
  std::error_code ec;
  const fs::path given(path), parent = given.parent_path();
  const bool here = fs::exists(given, ec) || (!parent.empty() && parent != given.root_path() && fs::exists(parent, ec));
  if (path.empty() || !here) return path;
  const fs::path p = fs::weakly_canonical(given, ec);
  if (ec) return path;
  const fs::path in_data = p.lexically_relative(fs::weakly_canonical(DataDirectory(), ec));
  if (!ec && !in_data.empty() && *in_data.begin() != "..") return (fs::path("data") / in_data).string();
  const fs::path rel = p.lexically_relative(fs::weakly_canonical(dir, ec));
  return ec || rel.empty() ? path : rel.string();
}

// Every absolute path of this machine in `text` (a word starting with '/',
// up to a space, quote, bracket, colon or comma) as ReportPathText names it,
// so that no report carries the machine's directories.
std::string RelativePaths(const std::string& text, const fs::path& dir) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const bool starts = text[i] == '/' && (i == 0 || std::strchr(" (`'\"=[\n", text[i - 1])) && i + 1 < text.size() &&
                        std::isalnum(static_cast<unsigned char>(text[i + 1]));
    if (!starts) {
      out += text[i++];
      continue;
    }
    const std::size_t end = std::min(text.find_first_of(" \t\n`'\")],;|:", i), text.size());
    out += ReportPathText(text.substr(i, end - i), dir);
    i = end;
  }
  return out;
}

// The K of the figures: the caller's, else the K with most rows (as the pipeline).
std::optional<double> FigureK(const gf::Dataset& ds, std::optional<double> asked) {
  if (asked) return asked;
  if (ds.rows() == 0 || !ds.HasColumn("K")) return std::nullopt;
  std::map<double, int> count;
  for (double k : ds.Column("K")) ++count[k];
  return std::max_element(count.begin(), count.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
}

// Fitted values by parameter name (only those with a value).
std::map<std::string, double> FittedValues(const std::optional<gf::ComparisonTable>& t) {
  std::map<std::string, double> out;
  if (!t) return out;
  for (const auto& p : t->parameters)
    if (p.value && std::isfinite(*p.value)) out[p.name] = *p.value;
  return out;
}

// Why each constant of a fit without a value has none: the fit's first
// warning (too few points, not converged, ...), named by its law.
std::map<std::string, std::string> UnfittedReasons(const std::optional<gf::ComparisonTable>& t) {
  std::map<std::string, std::string> out;
  if (!t) return out;
  const auto fitted = FittedValues(t);
  for (const gf::FitRecord& fit : t->fits) {
    // The warning's first clause, named by its law once: "mu_d: too few
    // points to identify the law (n = 1 <= p = 3 free parameters)".
    const std::string first = fit.warnings.empty() ? std::string("no value") : fit.warnings.front();
    const std::string prefix = fit.law + ": ";
    std::string why = first.substr(0, first.find(';'));
    if (!why.starts_with(prefix)) why = prefix + why;
    for (const auto& name : fit.parameter_names)
      if (!fitted.count(name)) out.emplace(name, why);
  }
  return out;
}

// The paper's constants the figures draw their dashed lines with: the
// table's paper column, and any other the constants file holds.
std::map<std::string, double> PaperValues(const std::optional<gf::ComparisonTable>& t) {
  std::map<std::string, double> out;
  if (!t) return out;
  try {
    if (!t->paper_path.empty())
      for (const auto& c : gf::ReadPaperConstants(t->paper_path).constants) out[c.name] = c.value;
  } catch (const std::exception&) {
    // The table's own paper column below is then all there is.
  }
  for (const auto& p : t->parameters)
    if (p.paper && std::isfinite(*p.paper)) out[p.name] = *p.paper;
  return out;
}

std::string Machine() {
  struct utsname u {};
  std::string m = "unknown";
  if (::uname(&u) == 0)
    m = std::string(u.sysname) + " " + u.release + " " + u.machine + " (host " + u.nodename + ")";
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return m + ", " + std::to_string(n > 0 ? n : 1) + " cores online (nproc)";
}

std::string Now() {
  const std::time_t t = std::time(nullptr);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
  return b;
}

// The paper's constants the report is about, in the paper's order.
const std::vector<std::string>& MainConstants() {
  static const std::vector<std::string> k = {"mu0", "mu2", "I0", "b", "I1", "phi0", "bphi", "cphi",
                                             "alphac", "qs_a", "qs_s", "aA"};
  return k;
}

// "What could not be identified and why": constants absent from the table,
// parameters whose verdict says the fit did not pin them, fits' warnings.
std::vector<std::string> NotIdentified(const ReportInput& in) {
  std::vector<std::string> out;
  if (!in.table) {
    out.push_back("no constant: the fit did not run (" + in.fit_error + ")");
    return out;
  }
  std::set<std::string> present;
  for (const auto& p : in.table->parameters) {
    present.insert(p.name);
    static const std::set<std::string> bad = {"not identifiable", "at bound", "not converged"};
    if (bad.count(p.verdict) || !p.value)
      out.push_back(p.name + " (" + p.law + "): " + (p.verdict.empty() ? "no value" : p.verdict) +
                    " (n = " + std::to_string(p.n) + " points)");
    else if (p.ci_low_open && p.ci_high_open)  // a value, but any value fits as well
      out.push_back(p.name + " (" + p.law + "): not pinned by the data, its profile interval is open at both ends (n = " +
                    std::to_string(p.n) + " points)");
  }
  for (const auto& c : MainConstants())
    if (!present.count(c)) out.push_back(c + ": not fitted (its law had no usable points; see the notes below)");
  return out;
}

// Every fit's warnings (solver, intervals, misfit): what limits the rest.
std::vector<std::string> FitWarnings(const ReportInput& in) {
  std::vector<std::string> out;
  if (in.table)
    for (const auto& f : in.table->fits)
      for (const auto& w : f.warnings) out.push_back("fit " + f.law + ": " + w);
  return out;
}

// "Where our measurement and the paper's differ, show both": n_c and alpha_l.
// The mean and sd over the runs at the figure K of each convention's alpha_l
// and of beta F / mu, which is 1 (up to the kinetic stress) for the
// convention that closes mu = beta F.
std::string ConventionsMarkdown(const ReportInput& in, std::optional<double> K) {
  std::ostringstream o;
  o << "## Conventions: n_c and alpha_l (ours and the paper's)\n\n";
  if (!in.data || !K) return o.str() + "No measurements.\n";
  const gf::Dataset& ds = *in.data;
  const std::map<std::string, double> none;
  for (const std::string c : {"alpha_l", "alpha_l_cc", "phi", "Z", "nc", "corr", "F", "mu", "K"})
    if (!ds.HasColumn(c)) return o.str() + "Not shown: the measurements have no column '" + c + "' (runs made before it).\n";
  const auto stats = [&](auto value) {
    double s = 0, ss = 0;
    int n = 0;
    for (std::size_t r = 0; r < ds.rows(); ++r) {
      if (std::abs(ds.Column("K")[r] - *K) > 1e-9 * *K) continue;
      const double v = value(r);
      if (!std::isfinite(v)) continue;
      s += v;
      ss += v * v;
      ++n;
    }
    const double mean = n ? s / n : NAN;
    const double sd = n > 1 ? std::sqrt(std::max(0.0, (ss - n * mean * mean) / (n - 1))) : NAN;
    return Sig(mean) + " +- " + Sig(sd) + " (" + std::to_string(n) + " runs)";
  };
  const auto col = [&](const char* c) { return [&ds, c](std::size_t r) { return ds.Column(c)[r]; }; };
  const auto ratio = [&](const char* beta) {
    return [&ds, beta, &none](std::size_t r) { return ColumnValue(ds, r, beta, none) * ds.Column("F")[r] / ds.Column("mu")[r]; };
  };
  double paper_alpha = NAN;
  try {
    paper_alpha = gf::ReadPaperConstants(gf::DefaultPaperConstantsPath()).Value("alpha_l");
  } catch (const std::exception&) {
  }
  o << "The paper defines l as joining a grain's centre to the contact point and n_c as contacts per unit "
       "volume (with n_c = phi Z), and quotes alpha_l = std(l^x)/d = "
    << Sig(paper_alpha)
    << " (data/paper/constants.csv). We measure over contact ends (each contact twice) with the centre-to-contact "
       "l, for which beta F P equals the contact stress sigma_yx^c per sample (and sigma_xy^c on average); both conventions are shown, over the runs at K = "
    << Sig(*K) << " (mean +- sd over runs):\n\n"
    << "| convention | alpha_l | beta F / mu |\n|---|---|---|\n"
    << "| ours: contact ends, centre to contact (nc alpha_l corr) | " << stats(col("alpha_l")) << " | "
    << stats(ratio("beta_ends")) << " |\n"
    << "| each contact once, centre to centre ((nc/2) alpha_l_cc corr) | " << stats(col("alpha_l_cc")) << " | "
    << stats(ratio("beta_cc")) << " |\n"
    << "| the paper's n_c = phi Z, centre to centre (phi Z alpha_l_cc corr) | " << stats(col("alpha_l_cc")) << " | "
    << stats(ratio("beta_phiZ")) << " |\n"
    << "| the paper | " << Sig(paper_alpha) << " | 1 (Eq. mu = beta F) |\n\n"
    << "beta F / mu differs from 1 by the kinetic part of the stress (mu includes it, beta F does not); the "
       "convention that closes the paper's mu = beta F is the row nearest 1. In 2D phi Z = (pi/4) <d^2> nc. "
       "Figs. 3a and 4b draw our nc (contact ends per area).\n";
  return o.str();
}

// ------------------------------------------------------------ the sections

// "<details><summary>title</summary>" around body: collapsed on GitHub and
// in report.html alike (a blank line after the summary keeps the body Markdown).
std::string Collapsed(const std::string& title, const std::string& body) {
  return "<details><summary>" + title + "</summary>\n\n" + body + "\n</details>\n\n";
}

// A section written with its own "## Title" line, collapsed under that title.
std::string CollapsedSection(const std::string& md) {
  if (!md.starts_with("## ")) return Collapsed("Details", md);
  const auto eol = md.find('\n');
  return Collapsed(md.substr(3, eol - 3), eol == std::string::npos ? "" : md.substr(eol + 1));
}

// The facts the summary adds to the verdicts: the runs' size against the
// paper's design (data/plans/full.plan), short windows, what was not identified.
SummaryFacts FactsOf(const ReportInput& in) {
  SummaryFacts s;
  s.runs = in.data ? in.data->rows() : 0;
  s.grains = in.grains;
  s.strain = in.strain;
  s.seeds = in.seeds;
  try {
    const ReproducePlan full = ReadReproducePlan(ProfilePlanPath("full"));
    s.paper_grains = full.grains;
    s.paper_strain = full.strain;
    s.paper_design = DataPathText(full.path);
  } catch (const std::exception&) {
    // Not installed with the data: the summary then says nothing of the size.
  }
  if (in.data && in.data->HasColumn("short_window"))
    for (double v : in.data->Column("short_window")) s.short_window += v != 0;
  s.not_identified = NotIdentified(in);
  return s;
}

// The checks' verdict lines ("9 runs checked, largest |z| 1.2: **holds**.").
std::string ChecksText(const ReportInput& in) {
  std::string o;
  std::istringstream id(in.identity_check);
  for (std::string line; std::getline(id, line);)
    if (line.find("runs checked, largest |z|") != std::string::npos) o += " The check of mu = beta F: " + line;
  if (const auto v = in.reference_check.find("Verdict: **"); v != std::string::npos) {
    const auto end = in.reference_check.find(").", v);
    o += " The check against the reference: " + in.reference_check.substr(v, end == std::string::npos ? 20 : end + 2 - v);
  }
  return o;
}

std::string HeadMarkdown(const ReportInput& in) {
  std::string o = "# Reproduction of Macaulay & Rognon, profile `" + in.profile + "`\n\n" +
                  "*Viscosity of cohesive granular flows*: the paper's DEM experiment rerun with granrheo, its laws "
                  "fitted and compared with the published constants.\n\n";
  std::string summary = SummaryMarkdown(in.table ? &*in.table : nullptr, in.fit_error, FactsOf(in));
  while (summary.ends_with("\n")) summary.pop_back();
  o += summary + ChecksText(in) + "\n\n";
  if (in.table) o += ConstantsMarkdown(*in.table);
  else o += "## Fitted constants vs Macaulay & Rognon\n\nThe fit did not run: " + in.fit_error + "\n\n";
  return o;
}

std::string FiguresMarkdown(const std::vector<FigureResult>& figs, std::optional<double> K) {
  std::ostringstream o;
  const std::string k = K ? Sig(*K) : std::string("n/a");
  o << "## Figures\n\nMarkers: our runs at K = " << k
    << " (Fig. 2c: every K), mean ± SE; solid: each law at our fitted constants; dashed: the same law at the "
       "paper's. How they are made: *Figure data* below.\n\n";
  for (const auto& f : figs) {
    o << "### " << f.title << "\n\n";
    if (f.rendered) o << "![" << f.title << "](figures/fig" << f.id << ".png)\n\n";
    if (!f.caption.empty()) o << f.caption << "\n\n";
    for (const auto& n : f.notes) o << "- " << n << "\n";
    if (!f.notes.empty()) o << "\n";
  }
  o << "### Figures of the paper this version does not draw\n\n";
  for (const auto& [id, why] : NotDrawnFigures()) o << "- Fig. " << id << ": " << why << "\n";
  return o.str() + "\n";
}

std::string NotIdentifiedMarkdown(const ReportInput& in) {
  std::ostringstream o;
  const auto missing = NotIdentified(in);
  if (missing.empty()) o << "Every constant of the table was identified.\n";
  for (const auto& m : missing) o << "- " << m << "\n";
  if (const auto warnings = FitWarnings(in); !warnings.empty()) {
    o << "\nWarnings of the fits (intervals, solver, misfit):\n\n";
    for (const auto& w : warnings) o << "- " << w << "\n";
  }
  return o.str();
}

std::string RunMarkdown(const ReportInput& in, std::optional<double> K, const fs::path& dir) {
  std::ostringstream o;
  o << "| item | value |\n|---|---|\n"
    << "| profile | " << in.profile << " |\n"
    << "| plan | " << ReportPathText(in.plan_path, dir) << " |\n"
    << "| grains | " << (in.grains > 0 ? std::to_string(in.grains) : "not planned: see the data's grains column")
    << " |\n"
    << "| strain window | " << (in.strain > 0 ? Sig(in.strain) : "not planned: see the data's strain column")
    << " |\n"
    << "| seeds | " << (in.seeds.empty() ? "not planned: see the data's seed column" : in.seeds) << " |\n"
    << "| SE of each mean | " << (in.se_methods.empty() ? std::string("n/a") : in.se_methods)
    << " (dem/MEASUREMENTS.md) |\n"
    << "| measured runs | " << (in.data ? in.data->rows() : 0) << " |\n"
    << "| figure K | " << (K ? Sig(*K) : std::string("n/a")) << " |\n"
    << "| code version | " << granrheo::kVersion << " (" << granrheo::kGitDescribe << ") |\n"
    << "| machine | " << Machine() << " |\n"
    << "| wall time | sweep " << Seconds(in.sweep_seconds) << ", fit " << Seconds(in.fit_seconds)
    << ", total before the report " << Seconds(in.total_seconds) << " |\n"
    << "| finished | " << Now() << " |\n"
    << "| command | `" << in.command_line << "` |\n\n";
  if (!in.identifies.empty()) o << "The plan says it identifies: " << in.identifies << ".\n\n";
  if (!in.plan_text.empty())
    o << "Plan (series share one run directory, `runs/`):\n\n```\n" << in.plan_text << "```\n\n";
  if (!in.run_notes.empty()) {
    o << "Runs:\n\n";
    for (const auto& n : in.run_notes) o << "- " << n << "\n";
  }
  return o.str();
}

std::string FigureDataMarkdown(std::optional<double> K) {
  std::ostringstream o;
  o << "Data and gnuplot scripts are in `figures/` (`cd figures && gnuplot figNN.gp`). The figures show the runs "
       "at K = " << (K ? Sig(*K) : std::string("n/a"))
    << " (the K with most runs, as the paper's Figs. 2-6), except Fig. 2c, which draws the stiffness series at "
       "every K; runs at other K enter the fits (b, I1, phi). Each law is drawn twice from the functor the fit used "
       "(fitting/laws.hpp; the points in figures/figNN.law.dat): solid at the fitted constants above, dashed at the "
       "paper's (data/paper/constants.csv), so that our curve and the paper's can be compared by eye. "
       "Quantities the runs do not measure are computed per run from measured columns and fitted constants:\n\n";
  for (const auto& d : DerivedColumns()) o << "- `" << d.name << "`: " << d.meaning << "\n";
  return o.str();
}

// Everything below the figures, each part collapsed.
std::string DetailsMarkdown(const ReportInput& in, std::optional<double> K, const fs::path& dir) {
  std::string o = "## Details\n\n";
  if (in.table)
    o += Collapsed("Fit diagnostics: law adequacy, each fit, residuals, how the verdicts are made",
                   DiagnosticsMarkdown(*in.table));
  o += Collapsed("Not identified", NotIdentifiedMarkdown(in));
  o += CollapsedSection(ConventionsMarkdown(in, K));
  if (!in.identity_check.empty()) o += CollapsedSection(in.identity_check);
  if (!in.reference_check.empty()) o += CollapsedSection(in.reference_check);
  o += Collapsed("Run and provenance: plan, runs, version, machine, command, times", RunMarkdown(in, K, dir));
  o += Collapsed("Figure data: scripts and derived columns", FigureDataMarkdown(K));
  return o;
}

// The report's paths relative to it; the command line's relative to where it
// ran, as its other arguments are (the run's directory is not named).
std::string ReportMarkdown(const ReportInput& in, const std::vector<FigureResult>& figs, std::optional<double> K,
                           const fs::path& dir) {
  std::string md = HeadMarkdown(in) + FiguresMarkdown(figs, K) + DetailsMarkdown(in, K, dir);
  std::error_code ec;
  const std::string command = RelativePaths(in.command_line, fs::current_path(ec));
  if (!in.command_line.empty() && command != in.command_line)
    for (auto at = md.find(in.command_line); at != std::string::npos; at = md.find(in.command_line, at + command.size()))
      md.replace(at, in.command_line.size(), command);
  return RelativePaths(md, dir);
}

}  // namespace

std::vector<FigureResult> WriteReport(const fs::path& dir, const ReportInput& in) {
  const fs::path fig_dir = dir / "figures";
  std::error_code ec;
  fs::create_directories(fig_dir, ec);
  if (ec) throw std::runtime_error("cannot create '" + fig_dir.string() + "': " + ec.message());
  std::string looked;
  FigureInput fin;
  fin.gnuplot = FindGnuplot(&looked);
  fin.no_gnuplot = "gnuplot not found (looked for " + looked + "; install gnuplot-nox)";
  fin.data = in.data;
  fin.K = in.data ? FigureK(*in.data, in.figure_K) : std::nullopt;
  fin.fitted = FittedValues(in.table);
  fin.paper = PaperValues(in.table);
  fin.unfitted = UnfittedReasons(in.table);
  fin.snapshot_dir = in.snapshot_dir;
  const auto K = fin.K;
  std::vector<FigureResult> figs;
  for (const auto& f : ReportFigures()) figs.push_back(MakeFigure(f, fin, fig_dir));
  const std::string md = ReportMarkdown(in, figs, K, dir);
  gf::WriteFileAtomically((dir / "report.md").string(), md);
  gf::WriteFileAtomically((dir / "report.html").string(), MarkdownToHtml(md, dir));
  return figs;
}

}  // namespace granrheo::workflow
