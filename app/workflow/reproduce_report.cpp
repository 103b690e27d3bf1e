#include "app/workflow/reproduce_report.hpp"

#include "common/format.hpp"

#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "fitting/paper.hpp"
#include "granrheo/version.hpp"

namespace fs = std::filesystem;
namespace gf = granrheo::fitting;

namespace granrheo::workflow {

namespace {

using format::Seconds;
using format::Sig;

std::string Slurp(const fs::path& p) { return ReadFileOrEmpty(p); }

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
  o << "\n## Conventions: n_c and alpha_l (ours and the paper's)\n\n";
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

std::string ReportMarkdown(const ReportInput& in, const std::vector<FigureResult>& figs, std::optional<double> K) {
  std::ostringstream o;
  o << "# Reproduction of Macaulay & Rognon, profile `" << in.profile << "`\n\n"
    << "*Viscosity of cohesive granular flows*: the paper's DEM experiment rerun with granrheo, its laws "
       "fitted and compared with the published constants.\n\n"
    << "## Run\n\n"
    << "| item | value |\n|---|---|\n"
    << "| profile | " << in.profile << " |\n"
    << "| plan | " << in.plan_path << " |\n"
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
    o << "\n";
  }
  if (in.table) o << in.table->Markdown() << "\n";
  else o << "## Fitted constants vs Macaulay & Rognon\n\nThe fit did not run: " << in.fit_error << "\n\n";
  if (!in.reference_check.empty()) o << in.reference_check << "\n";
  if (!in.identity_check.empty()) o << in.identity_check << "\n";
  o << "## Not identified\n\n";
  const auto missing = NotIdentified(in);
  if (missing.empty()) o << "Every constant of the table was identified.\n";
  for (const auto& m : missing) o << "- " << m << "\n";
  if (const auto warnings = FitWarnings(in); !warnings.empty()) {
    o << "\nWarnings of the fits (intervals, solver, misfit):\n\n";
    for (const auto& w : warnings) o << "- " << w << "\n";
  }
  o << ConventionsMarkdown(in, K);
  o << "\n## Figures\n\nData and gnuplot scripts are in `figures/` (`cd figures && gnuplot figNN.gp`). The figures "
       "show the runs at K = " << (K ? Sig(*K) : std::string("n/a"))
    << " (the K with most runs, as the paper's Figs. 2-6), except Fig. 2c, which draws the stiffness series at "
       "every K; runs at other K enter the fits (b, I1, phi). Each law is drawn twice from the functor the fit used "
       "(fitting/laws.hpp; the points in figures/figNN.law.dat): solid at the fitted constants above, dashed at the "
       "paper's (data/paper/constants.csv), so that our curve and the paper's can be compared by eye. "
       "Quantities the runs do not measure are computed per run from measured columns and fitted constants:\n\n";
  for (const auto& d : DerivedColumns()) o << "- `" << d.name << "`: " << d.meaning << "\n";
  o << "\n";
  for (const auto& f : figs) {
    o << "### " << f.title << "\n\n";
    if (f.rendered) o << "![" << f.title << "](figures/fig" << f.id << ".png)\n\n";
    for (const auto& n : f.notes) o << "- " << n << "\n";
    if (!f.notes.empty()) o << "\n";
  }
  o << "### Figures of the paper this version does not draw\n\n";
  for (const auto& [id, why] : NotDrawnFigures()) o << "- Fig. " << id << ": " << why << "\n";
  return o.str();
}

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

// Escapes and turns `code` spans into <code>.
std::string Inline(const std::string& s) {
  std::string o;
  bool code = false;
  for (char c : s) {
    if (c == '`') {
      o += code ? "</code>" : "<code>";
      code = !code;
    } else {
      o += Escape(std::string(1, c));
    }
  }
  if (code) o += "</code>";
  return o;
}

std::vector<std::string> Cells(const std::string& row) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|') {
      cells.push_back(cur);
      cur.clear();
    } else {
      cur += row[i];
    }
  }
  for (auto& c : cells) {
    const auto b = c.find_first_not_of(' ');
    c = b == std::string::npos ? "" : c.substr(b, c.find_last_not_of(' ') - b + 1);
  }
  return cells;
}

}  // namespace

std::string Base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8 | (unsigned char)bytes[i + 2];
    out += {k[v >> 18], k[v >> 12 & 63], k[v >> 6 & 63], k[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[i] << 16;
    out += {k[v >> 18], k[v >> 12 & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8;
    out += {k[v >> 18], k[v >> 12 & 63], k[v >> 6 & 63], '='};
  }
  return out;
}

std::string MarkdownToHtml(const std::string& md, const fs::path& base) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>granrheo reproduce report</title>\n"
       "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
       "table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:2px 6px}"
       "th{background:#eee}pre{background:#f6f6f6;padding:.5em;overflow:auto}img{max-width:100%}</style>\n"
       "</head><body>\n";
  std::istringstream in(md);
  std::string line, para;
  bool pre = false, list = false, table = false, header = false;
  auto flush = [&] {
    if (!para.empty()) h << "<p>" << Inline(para) << "</p>\n";
    para.clear();
    if (list) h << "</ul>\n";
    if (table) h << "</table>\n";
    list = table = false;
  };
  while (std::getline(in, line)) {
    if (line.starts_with("```")) {
      if (!pre) flush();
      h << (pre ? "</pre>\n" : "<pre>");
      pre = !pre;
      continue;
    }
    if (pre) {
      h << Escape(line) << "\n";
      continue;
    }
    if (line.empty()) {
      flush();
      continue;
    }
    if (line.starts_with("#")) {
      flush();
      const std::size_t level = line.find_first_not_of('#');
      h << "<h" << level << ">" << Inline(line.substr(level + 1)) << "</h" << level << ">\n";
    } else if (line.starts_with("|")) {
      if (!table) {
        flush();
        h << "<table>\n";
        table = header = true;
      }
      if (line.starts_with("|---")) continue;
      const char* tag = header ? "th" : "td";
      h << "<tr>";
      for (const auto& c : Cells(line)) h << "<" << tag << ">" << Inline(c) << "</" << tag << ">";
      h << "</tr>\n";
      header = false;
    } else if (line.starts_with("- ")) {
      if (!list) {
        flush();
        h << "<ul>\n";
        list = true;
      }
      h << "<li>" << Inline(line.substr(2)) << "</li>\n";
    } else if (line.starts_with("![")) {
      flush();
      const auto close = line.find("](");
      const std::string title = line.substr(2, close - 2);
      const std::string src = line.substr(close + 2, line.rfind(')') - close - 2);
      h << "<figure><img alt=\"" << Escape(title) << "\" src=\"data:image/png;base64,"
        << Base64(Slurp(base / src)) << "\"><figcaption>" << Inline(title) << "</figcaption></figure>\n";
    } else {
      if (list || table) flush();
      para += (para.empty() ? "" : " ") + line;
    }
  }
  if (pre) h << "</pre>\n";
  flush();
  h << "</body></html>\n";
  return h.str();
}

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
  const std::string md = ReportMarkdown(in, figs, K);
  gf::WriteFileAtomically((dir / "report.md").string(), md);
  gf::WriteFileAtomically((dir / "report.html").string(), MarkdownToHtml(md, dir));
  return figs;
}

}  // namespace granrheo::workflow
