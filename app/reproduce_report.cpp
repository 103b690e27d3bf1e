#include "app/reproduce_report.hpp"

#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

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

#include "granrheo/version.hpp"

namespace fs = std::filesystem;
namespace gf = granrheo::fitting;

namespace granrheo::app {

const std::vector<FigureSpec>& ReportFigures() {
  // x = "C": the points at the lowest I; any other column: one curve per C at
  // the figure K (log axis for I).
  // n_c is ours: contact ends per unit area (1/d^2); the paper's n_c = phi Z
  // differs by a constant factor (dem/MEASUREMENTS.md).
  static const std::vector<FigureSpec> kFigures = {
      {"2a", "Fig. 2a: friction mu(I) per C, law mu_d(I) g(I,C,K)", "I", "mu", "mu",
       "(mu0 + (mu2 - mu0)/(1 + I0/x)) * (1 + b*(c*sqrt(K)/x)/(1 + I1/x))", {"mu0", "mu2", "I0", "b", "I1"},
       "mu_d g"},
      {"2b", "Fig. 2b: friction at the lowest I against C, linear fit", "C", "mu", "mu(I_min)", "qs_a + qs_s*x",
       {"qs_a", "qs_s"}, "qs_a + qs_s C"},
      {"3a", "Fig. 3a: contact density n_c (contact ends per area) against I per C", "I", "nc", "n_c", "", {}, ""},
      {"3b", "Fig. 3b: solid fraction phi(I) per C, law (phi0 - bphi I)(1 - cphi C)", "I", "phi", "phi",
       "(phi0 - bphi*x)*(1 - cphi*c)", {"phi0", "bphi", "cphi"}, "phi law"},
      {"3c", "Fig. 3c: coordination number Z against I per C", "I", "Z", "Z", "", {}, ""},
      {"4a", "Fig. 4a: force fluctuation F against I per C, F0(C) = 1 + alphac C", "I", "F", "F",
       "1 + alphac*c", {"alphac"}, "F0(C)"},
      {"4b", "Fig. 4b: force fluctuation F against contact density n_c per C (paper: F n_c constant)", "nc", "F", "F",
       "", {}, ""},
      {"4c", "Fig. 4c: correlation of contact force and branch vector against I per C (no SE column)", "I", "corr",
       "corr", "", {}, ""},
      {"5a", "Fig. 5a: micro-acceleration A against I per C, A = aA I", "I", "A", "A", "aA*x", {"aA"}, "aA I"},
      {"5b", "Fig. 5b: force fluctuation F against acceleration fluctuation A per C (paper: F = F0(C) + kappa A)",
       "A", "F", "F", "", {}, ""},
  };
  return kFigures;
}

const std::vector<std::pair<std::string, std::string>>& NotDrawnFigures() {
  static const std::vector<std::pair<std::string, std::string>> kNotDrawn = {
      {"2c", "g = mu / mu_d(I) against sqrt(K) at fixed I and C: not implemented yet (the K series is run and "
             "fitted)"},
      {"2d", "the regime map in (C, W) coloured by g: not implemented yet"},
      {"4d", "force-chain snapshots: 'granrheo simulate --snapshot PREFIX' writes PREFIX.vtp (ParaView: "
             "contacts coloured by force) and PREFIX.xyz (Ovito); the report does not render them yet"},
      {"6a-c", "mu against mu^s + mu^i, and mu^s, mu^i: the friction decomposition is not measured yet"},
  };
  return kNotDrawn;
}

namespace {

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + p.string() + "'");
}

bool Close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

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

struct Point {
  double x, c, y, se;
};

// The figure's points at the figure K: (x, C, y, SE).
std::vector<Point> FigurePoints(const FigureSpec& f, const gf::Dataset& ds, double K, std::string* why) {
  const std::string y = f.y, se = y + "_se";
  for (const std::string& col : {std::string("I"), std::string("C"), std::string("K"), std::string(f.x), y})
    if (!ds.HasColumn(col)) {
      *why = "the measurements have no column '" + col + "'";
      return {};
    }
  const auto &I = ds.Column("I"), &C = ds.Column("C"), &Kc = ds.Column("K"), &Y = ds.Column(y), &X = ds.Column(f.x);
  const bool has_se = ds.HasColumn(se);
  double imin = INFINITY;
  for (std::size_t r = 0; r < ds.rows(); ++r)
    if (Close(Kc[r], K)) imin = std::min(imin, I[r]);
  std::vector<Point> pts;
  for (std::size_t r = 0; r < ds.rows(); ++r) {
    if (!Close(Kc[r], K) || !std::isfinite(Y[r])) continue;
    if (std::string(f.x) == "C" && !Close(I[r], imin)) continue;
    pts.push_back({X[r], C[r], Y[r], has_se ? ds.Column(se)[r] : 0.0});
  }
  std::sort(pts.begin(), pts.end(), [](auto& a, auto& b) { return a.c != b.c ? a.c < b.c : a.x < b.x; });
  if (pts.empty()) *why = "no measured point at K = " + Num(K);
  return pts;
}

// figN.dat: for x = I one block per C (gnuplot 'index k'), else one block.
std::vector<double> WriteFigureData(const FigureSpec& f, const std::vector<Point>& pts, const fs::path& file) {
  std::ostringstream o;
  o << "# " << f.title << "\n# columns: " << f.x << " " << f.y << " " << f.y << "_se C\n";
  std::vector<double> blocks;
  const bool per_c = std::string(f.x) != "C";
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (per_c && (blocks.empty() || pts[k].c != blocks.back())) {
      if (!blocks.empty()) o << "\n\n";
      blocks.push_back(pts[k].c);
      o << "# C = " << Num(pts[k].c) << "\n";
    }
    o << Num(pts[k].x) << " " << Num(pts[k].y) << " " << Num(pts[k].se) << " " << Num(pts[k].c) << "\n";
  }
  WriteText(file, o.str());
  return per_c ? blocks : std::vector<double>{};
}

std::string GnuplotScript(const FigureSpec& f, const std::vector<double>& blocks, double K,
                          const std::map<std::string, double>& fitted, bool with_model) {
  const std::string id = std::string("fig") + f.id;
  std::ostringstream g;
  g << "# " << f.title << "\n# re-render: cd figures && gnuplot " << id << ".gp\n"
    << "set terminal pngcairo size 800,560 font ',11'\nset output '" << id << ".png'\n"
    << "set title \"" << f.title << " (K = " << Num(K) << ")\" noenhanced\n"
    << "set xlabel '" << f.x << "'\nset ylabel '" << f.ylabel << "' noenhanced\n"
    << (std::string(f.x) == "I" ? "set logscale x\n" : "") << "set key outside right noenhanced\nset grid\n"
    << "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame\n"
    << "set datafile commentschars '#'\nK = " << Num(K) << "\n";
  if (with_model) {
    for (const auto& c : f.constants) g << c << " = " << Num(fitted.at(c)) << "\n";
    g << "model(x, c) = " << f.model << "\n";
  }
  g << "plot ";
  if (blocks.empty()) {
    g << "'" << id << ".dat' using 1:2:3 with yerrorbars pt 7 title 'DEM'";
    if (with_model) g << ", model(x, 0) with lines lw 2 title '" << f.model_title << "'";
  } else {
    for (std::size_t k = 0; k < blocks.size(); ++k) {
      g << (k ? ", \\\n     " : "") << "'" << id << ".dat' index " << k
        << " using 1:2:3 with yerrorbars pt 7 lc " << k + 1 << " title 'C = " << Num(blocks[k]) << "'";
      if (with_model)
        g << ", model(x, " << Num(blocks[k]) << ") with lines lc " << k + 1 << " notitle";
    }
  }
  g << "\n";
  return g.str();
}

// GRANRHEO_GNUPLOT, else `gnuplot` in PATH; empty when none is executable.
std::string FindGnuplot(std::string* looked) {
  const char* env = std::getenv("GRANRHEO_GNUPLOT");
  const std::string name = env && *env ? env : "gnuplot";
  *looked = env && *env ? "GRANRHEO_GNUPLOT=" + name : "'gnuplot' in PATH";
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');) {
    const fs::path p = fs::path(d.empty() ? "." : d) / name;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

// Runs gnuplot on figN.gp in `dir`; "" on success, else the reason.
std::string Render(const std::string& gnuplot, const fs::path& dir, const std::string& id) {
  const std::string cmd = "cd '" + dir.string() + "' && '" + gnuplot + "' " + id + ".gp >" + id + ".log 2>&1";
  const int status = std::system(cmd.c_str());
  const fs::path png = dir / (id + ".png");
  std::error_code ec;
  if (status != 0 || !fs::exists(png) || fs::file_size(png, ec) == 0) {
    std::string log = Slurp(dir / (id + ".log"));
    if (log.size() > 300) log = log.substr(0, 300) + "...";
    return "gnuplot failed on " + id + ".gp (exit status " + std::to_string(status) + "): " + log;
  }
  return "";
}

FigureResult MakeFigure(const FigureSpec& f, const ReportInput& in, std::optional<double> K,
                        const std::map<std::string, double>& fitted, const fs::path& fig_dir,
                        const std::string& gnuplot, const std::string& no_gnuplot) {
  FigureResult r{f.id, f.title, false, "", {}};
  const std::string id = std::string("fig") + f.id;
  std::string why;
  std::vector<Point> pts;
  if (!in.data || in.data->rows() == 0) why = "no measurements";
  else if (!K) why = "no K column";
  else pts = FigurePoints(f, *in.data, *K, &why);
  if (pts.empty()) {
    r.notes.push_back("not drawn: " + why);
    return r;
  }
  std::vector<std::string> missing;
  for (const auto& c : f.constants)
    if (!fitted.count(c)) missing.push_back(c);
  const bool with_model = *f.model && missing.empty();
  if (!missing.empty()) {
    std::string m;
    for (const auto& c : missing) m += (m.empty() ? "" : ", ") + c;
    r.notes.push_back("model line not drawn: no fitted value for " + m);
  }
  const auto blocks = WriteFigureData(f, pts, fig_dir / (id + ".dat"));
  WriteText(fig_dir / (id + ".gp"), GnuplotScript(f, blocks, *K, fitted, with_model));
  if (gnuplot.empty()) {
    r.notes.push_back("not rendered: " + no_gnuplot + " (data and script are in figures/" + id + ".{dat,gp})");
    return r;
  }
  if (const std::string err = Render(gnuplot, fig_dir, id); !err.empty()) {
    r.notes.push_back("not rendered: " + err);
    return r;
  }
  r.rendered = true;
  r.png = (fig_dir / (id + ".png")).string();
  return r;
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

std::string Seconds(double s) {
  char b[64];
  if (s >= 60) std::snprintf(b, sizeof b, "%.0f s (%.1f min)", s, s / 60);
  else std::snprintf(b, sizeof b, "%.1f s", s);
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

std::string ReportMarkdown(const ReportInput& in, const std::vector<FigureResult>& figs, std::optional<double> K) {
  std::ostringstream o;
  o << "# Reproduction of Macaulay & Rognon, profile `" << in.profile << "`\n\n"
    << "*Viscosity of cohesive granular flows*: the paper's DEM experiment rerun with granrheo, its laws "
       "fitted and compared with the published constants.\n\n"
    << "## Run\n\n"
    << "| item | value |\n|---|---|\n"
    << "| profile | " << in.profile << " |\n"
    << "| plan | " << in.plan_path << " |\n"
    << "| grains | " << in.grains << " |\n"
    << "| strain window | " << Num(in.strain) << " |\n"
    << "| seeds | " << in.seeds << " |\n"
    << "| SE of each mean | " << (in.se_methods.empty() ? std::string("n/a") : in.se_methods)
    << " (dem/MEASUREMENTS.md) |\n"
    << "| measured runs | " << (in.data ? in.data->rows() : 0) << " |\n"
    << "| figure K | " << (K ? Num(*K) : std::string("n/a")) << " |\n"
    << "| code version | " << granrheo::kVersion << " (" << granrheo::kGitDescribe << ") |\n"
    << "| machine | " << Machine() << " |\n"
    << "| wall time | sweep " << Seconds(in.sweep_seconds) << ", fit " << Seconds(in.fit_seconds)
    << ", total before the report " << Seconds(in.total_seconds) << " |\n"
    << "| finished | " << Now() << " |\n"
    << "| command | `" << in.command_line << "` |\n\n";
  if (!in.identifies.empty()) o << "The plan says it identifies: " << in.identifies << ".\n\n";
  o << "Plan (series share one run directory, `runs/`):\n\n```\n" << in.plan_text << "```\n\n";
  if (!in.run_notes.empty()) {
    o << "Runs:\n\n";
    for (const auto& n : in.run_notes) o << "- " << n << "\n";
    o << "\n";
  }
  if (in.table) o << in.table->Markdown() << "\n";
  else o << "## Fitted constants vs Macaulay & Rognon\n\nThe fit did not run: " << in.fit_error << "\n\n";
  o << "## Not identified\n\n";
  const auto missing = NotIdentified(in);
  if (missing.empty()) o << "Every constant of the table was identified.\n";
  for (const auto& m : missing) o << "- " << m << "\n";
  if (const auto warnings = FitWarnings(in); !warnings.empty()) {
    o << "\nWarnings of the fits (intervals, solver, misfit):\n\n";
    for (const auto& w : warnings) o << "- " << w << "\n";
  }
  o << "\n## Figures\n\nData and gnuplot scripts are in `figures/` (`cd figures && gnuplot figNN.gp`). The figures "
       "show the runs at K = " << (K ? Num(*K) : std::string("n/a"))
    << " (the K with most runs, as the paper's Figs. 2-5); runs at other K enter the fits (b, I1, phi) "
       "but are not drawn. Model lines use the fitted constants above.\n\n";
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
  const std::string gnuplot = FindGnuplot(&looked);
  const std::string no_gnuplot = "gnuplot not found (looked for " + looked + "; install gnuplot-nox)";
  const auto K = in.data ? FigureK(*in.data, in.figure_K) : std::nullopt;
  const auto fitted = FittedValues(in.table);
  std::vector<FigureResult> figs;
  for (const auto& f : ReportFigures()) figs.push_back(MakeFigure(f, in, K, fitted, fig_dir, gnuplot, no_gnuplot));
  const std::string md = ReportMarkdown(in, figs, K);
  gf::WriteFileAtomically((dir / "report.md").string(), md);
  gf::WriteFileAtomically((dir / "report.html").string(), MarkdownToHtml(md, dir));
  return figs;
}

}  // namespace granrheo::app
