#include "app/workflow/report_figures.hpp"

#include "common/format.hpp"

#include "app/workflow/sweep_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace fs = std::filesystem;
namespace gf = granrheo::fitting;

namespace granrheo::workflow {

namespace {

using format::Sig;

// The fit's name of a per-C constant: kappa_C2 (fitting/pipeline.cpp, "%g").
std::string PerC(const std::string& stem, double C) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", C);
  return stem + b;
}

// mu_d(I) from the fitted law's own functor (fitting/laws.hpp), not retyped.
double MuD(const DerivedColumn::Get& col, const DerivedColumn::Get& k) {
  static const gf::Model model = gf::LawModel(gf::Law::kMuD);
  std::vector<double> theta;
  for (const auto& name : model.parameter_names) theta.push_back(k(name));
  return model.eval(theta.data(), gf::ModelPoint{col("I"), 0, 0, 0}, nullptr);
}
double Beta(const DerivedColumn::Get& col) { return col("nc") * col("alpha_l") * col("corr"); }
double MuS(const DerivedColumn::Get& col, const DerivedColumn::Get& k) {
  return Beta(col) * (1 + k("alphac") * col("C"));
}
double MuI(const DerivedColumn::Get& col, const DerivedColumn::Get& k) { return k("kappa_C") * Beta(col) * col("A"); }

}  // namespace

const std::vector<DerivedColumn>& DerivedColumns() {
  using G = DerivedColumn::Get;
  static const std::vector<DerivedColumn> kDerived = {
      {"sqrtK", "sqrt(K)", {"K"}, {}, [](const G& c, const G&) { return std::sqrt(c("K")); }},
      {"mu_d", "mu_d(I) = mu0 + (mu2 - mu0)/(1 + I0/I), paper Eq. (mud), fitted constants",
       {"I"}, {"mu0", "mu2", "I0"}, MuD},
      {"g", "friction enhancement g = mu / mu_d(I) (paper Fig. 2c, 2d)", {"mu", "I"}, {"mu0", "mu2", "I0"},
       [](const G& c, const G& k) { return c("mu") / MuD(c, k); }},
      {"g_se", "mu_se / mu_d(I): the SE of mu only (mu_d's fitted constants are held fixed)", {"mu_se", "I"},
       {"mu0", "mu2", "I0"}, [](const G& c, const G& k) { return c("mu_se") / MuD(c, k); }},
      {"beta_ends", "nc alpha_l corr from the steady means (our convention: contact ends, centre to contact)",
       {"nc", "alpha_l", "corr"}, {}, [](const G& c, const G&) { return Beta(c); }},
      {"nc_contacts", "contacts (not contact ends) per unit area, nc / 2", {"nc"}, {},
       [](const G& c, const G&) { return c("nc") / 2; }},
      {"nc_phiZ", "phi Z, the paper's n_c (its text: n_c = phi Z)", {"phi", "Z"}, {},
       [](const G& c, const G&) { return c("phi") * c("Z"); }},
      {"beta_cc", "(nc / 2) alpha_l_cc corr: each contact once, centre-to-centre branch", {"nc", "alpha_l_cc", "corr"},
       {}, [](const G& c, const G&) { return c("nc") / 2 * c("alpha_l_cc") * c("corr"); }},
      {"beta_phiZ", "phi Z alpha_l_cc corr: the paper's n_c with the centre-to-centre branch", {"phi", "Z", "alpha_l_cc", "corr"},
       {}, [](const G& c, const G&) { return c("phi") * c("Z") * c("alpha_l_cc") * c("corr"); }},
      {"mu_s", "static component mu^s = beta F0(C), F0 = 1 + alphac C (paper Eq. musmui)",
       {"nc", "alpha_l", "corr", "C"}, {"alphac"}, MuS},
      {"mu_i", "inertial component mu^i = kappa(C) beta A, kappa fitted per C (paper Eq. musmui)",
       {"nc", "alpha_l", "corr", "A", "C"}, {"kappa_C"}, MuI},
      {"mu_s_se", "SE of mu^s from SE(beta) alone (alphac held fixed): F0(C) beta_se",
       {"beta_se", "C"}, {"alphac"}, [](const G& c, const G& k) { return c("beta_se") * (1 + k("alphac") * c("C")); }},
      {"mu_i_se", "SE of mu^i from SE(beta) and SE(A), taken independent (kappa held fixed)",
       {"beta_se", "A", "A_se", "nc", "alpha_l", "corr", "C"}, {"kappa_C"},
       [](const G& c, const G& k) {
         return k("kappa_C") * std::hypot(c("A") * c("beta_se"), Beta(c) * c("A_se"));
       }},
      {"mu_si", "mu^s + mu^i", {"nc", "alpha_l", "corr", "A", "C"}, {"alphac", "kappa_C"},
       [](const G& c, const G& k) { return MuS(c, k) + MuI(c, k); }},
  };
  return kDerived;
}

namespace {

const DerivedColumn* FindDerived(const std::string& name) {
  for (const auto& d : DerivedColumns())
    if (name == d.name) return &d;
  return nullptr;
}

}  // namespace

std::string UnfittedNames(const std::vector<std::string>& names, const std::map<std::string, std::string>& unfitted) {
  std::string out, group_reason;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto it = unfitted.find(names[k]);
    const std::string reason = it == unfitted.end() ? "" : it->second;
    if (k > 0) out += reason == group_reason ? ", " : (group_reason.empty() ? ", " : " (" + group_reason + "), ");
    out += names[k];
    group_reason = reason;
  }
  if (!group_reason.empty()) out += " (" + group_reason + ")";
  return out;
}

std::string MissingFor(const gf::Dataset& ds, const std::string& column, const std::map<std::string, double>& fitted,
                       const std::map<std::string, std::string>& unfitted) {
  const DerivedColumn* d = FindDerived(column);
  if (!d) return ds.HasColumn(column) ? "" : "the measurements have no column '" + column + "'";
  for (const auto& c : d->columns)
    if (!ds.HasColumn(c)) return "the measurements have no column '" + c + "' (for " + column + ")";
  for (const auto& k : d->constants) {
    if (k == "kappa_C") {
      const bool any = std::any_of(fitted.begin(), fitted.end(), [](auto& p) { return p.first.starts_with("kappa_C"); });
      if (!any) return "no fitted value for kappa_C<C> (for " + column + ")";
    } else if (!fitted.count(k)) {
      const auto why = unfitted.find(k);
      return "no fitted value for " + k + " (for " + column + (why == unfitted.end() ? "" : "; " + why->second) + ")";
    }
  }
  return "";
}

double ColumnValue(const gf::Dataset& ds, std::size_t r, const std::string& column,
                   const std::map<std::string, double>& fitted) {
  const DerivedColumn* d = FindDerived(column);
  if (!d) return ds.Column(column)[r];
  const DerivedColumn::Get col = [&](const std::string& c) { return ds.Column(c)[r]; };
  const DerivedColumn::Get constant = [&](const std::string& k) {
    const std::string name = k == "kappa_C" ? PerC(k, ds.Column("C")[r]) : k;
    const auto it = fitted.find(name);
    return it == fitted.end() ? NAN : it->second;
  };
  return d->value(col, constant);
}

namespace {

// Where a figure's points lie on its law's inputs (FigureLaw::at).
gf::ModelPoint AtIofCurve(double x, double, double c, double, double K) { return {x, std::isnan(c) ? 0 : c, K, 0}; }
gf::ModelPoint AtC(double x, double, double, double, double K) { return {0, x, K, 0}; }
gf::ModelPoint AtCofCurve(double, double, double c, double, double K) { return {0, c, K, 0}; }
gf::ModelPoint AtSqrtK(double x, double, double c, double i, double) { return {i, c, x * x, 0}; }
gf::ModelPoint AtCW(double x, double y, double, double, double K) { return {x * std::sqrt(K) / y, x, K, 0}; }

const std::vector<std::pair<std::string, double>> kGHeld = {{"mu0", 1.0}, {"mu2", 1.0}};  // g = mu / mu_d

}  // namespace

const std::vector<FigureSpec>& ReportFigures() {
  using R = FigureRows;
  using V = FigureCurves;
  using L = FigureLaw;
  // n_c is ours: contact ends per unit area (1/d^2); the paper's n_c = phi Z
  // differs by a constant factor (dem/MEASUREMENTS.md).
  static const std::vector<FigureSpec> kFigures = {
      {.id = "2a", .title = "Fig. 2a: friction mu(I) per C, law mu_d(I) g(I,C,K)", .x = "I", .y = "mu",
       .xlabel = "I", .ylabel = "mu", .logx = true,
       .law = L{.law = gf::Law::kMuCohesive, .at = AtIofCurve, .title = "mu_d g"}},
      {.id = "2b", .title = "Fig. 2b: friction at the lowest I against C, linear fit", .x = "C", .y = "mu",
       .xlabel = "C", .ylabel = "mu(I_min)", .rows = R::kLowestIAtFigureK, .curves = V::kOne,
       .law = L{.law = gf::Law::kQuasiStatic, .at = AtC, .title = "qs_a + qs_s C"}},
      {.id = "2c", .title = "Fig. 2c: friction enhancement g = mu/mu_d(I) against sqrt(K) at fixed I and C, law g",
       .x = "sqrtK", .y = "g", .xlabel = "sqrt(K)", .ylabel = "g = mu / mu_d(I)", .rows = R::kStiffnessSeries,
       .curves = V::kPerIC, .law = L{.law = gf::Law::kMuCohesive, .at = AtSqrtK, .held = kGHeld, .title = "g"}},
      {.id = "2d", .title = "Fig. 2d: regime map, markers coloured by the measured g = mu/mu_d(I), background the law g(C, W)",
       .x = "C", .y = "W", .xlabel = "C", .ylabel = "W = C sqrt(K) / I", .curves = V::kOne, .logx = true,
       .logy = true, .law = L{.law = gf::Law::kMuCohesive, .at = AtCW, .held = kGHeld, .title = "g(C, W)"},
       .style = FigureStyle::kRegimeMap, .colour = "g",
       .extra = "set arrow from 1, graph 0 to 1, graph 1 nohead lc 'white' lw 2 front\n"
                "set arrow from graph 0, first 1 to graph 1, first 1 nohead lc 'white' lw 2 front\n",
       .extra_plot = "x with lines dt 2 lw 2 lc 'black' title 'C = W'",
       .caption = "White lines: C = 1 and W = 1; dashed black: C = W, the paper's boundary between the "
                  "cohesive-strength (C < W) and cohesive-energy (C > W) regimes. The map draws the law at our "
                  "constants only: Figs. 2a and 2c draw it at the paper's too."},
      {.id = "4d", .title = "Fig. 4d: contact forces at the lowest and highest I, smallest and largest C; colour "
                            "log10 |f|/(P d), width 1, 2, 3 for |f| < 1, < 3, >= 3",
       .x = "", .y = "", .xlabel = "x / d", .ylabel = "y / d", .curves = V::kOne, .style = FigureStyle::kForceChains,
       .caption = "One panel per run: its final contact network (sweep --snapshots), each contact a segment "
                  "coloured by log10 |f|/(P d) and wider for larger |f|. No law is drawn."},
      {.id = "3a", .title = "Fig. 3a: contact density n_c (contact ends per area) against I per C", .x = "I", .y = "nc",
       .xlabel = "I", .ylabel = "n_c"},
      {.id = "3b", .title = "Fig. 3b: solid fraction phi(I) per C, law (phi0 - bphi I)(1 - cphi C)", .x = "I",
       .y = "phi", .xlabel = "I", .ylabel = "phi", .logx = true,
       .law = L{.law = gf::Law::kPhi, .at = AtIofCurve, .title = "phi law"}},
      {.id = "3c", .title = "Fig. 3c: coordination number Z against I per C", .x = "I", .y = "Z", .xlabel = "I",
       .ylabel = "Z"},
      {.id = "4a", .title = "Fig. 4a: force fluctuation F against I per C, F0(C) = 1 + alphac C", .x = "I", .y = "F",
       .xlabel = "I", .ylabel = "F", .logx = true,
       .law = L{.law = gf::Law::kF0, .at = AtCofCurve, .title = "F0(C)"}},
      {.id = "4b", .title = "Fig. 4b: force fluctuation F against contact density n_c per C (paper: F n_c constant)",
       .x = "nc", .y = "F", .xlabel = "n_c", .ylabel = "F"},
      {.id = "4c", .title = "Fig. 4c: correlation of contact force and branch vector against I per C", .x = "I",
       .y = "corr", .xlabel = "I", .ylabel = "corr"},
      {.id = "5a", .title = "Fig. 5a: micro-acceleration A against I per C, A = aA I", .x = "I", .y = "A",
       .xlabel = "I", .ylabel = "A", .logx = true,
       .law = L{.law = gf::Law::kAcceleration, .at = AtIofCurve, .title = "aA I"}},
      {.id = "5a_filtered",
       .title = "Fig. 5a, rigid-grain A (filtered over accel_filter_time) against I per C, A_f = aA_f I",
       .x = "I", .y = "A_filtered", .xlabel = "I", .ylabel = "A (filtered)", .logx = true,
       .law = L{.law = gf::Law::kAccelerationFiltered, .at = AtIofCurve, .title = "aA_f I"}},
      {.id = "5b", .title = "Fig. 5b: force fluctuation F against acceleration fluctuation A per C (paper: F = F0(C) "
                            "+ kappa A)",
       .x = "A", .y = "F", .xlabel = "A", .ylabel = "F"},
      {.id = "6a", .title = "Fig. 6a: measured mu against mu^s + mu^i = beta (F0(C) + kappa A), per C",
       .x = "mu_si", .y = "mu", .xlabel = "mu^s + mu^i", .ylabel = "mu",
       .extra_plot = "x with lines lc 'black' title 'mu = mu^s + mu^i'",
       .caption = "Black line: mu = mu^s + mu^i, where the paper's decomposition puts every point."},
      {.id = "6b", .title = "Fig. 6b: static component mu^s = beta F0(C) against I per C (SE from beta's)", .x = "I",
       .y = "mu_s", .xlabel = "I", .ylabel = "mu^s"},
      {.id = "6c", .title = "Fig. 6c: inertial component mu^i = kappa beta A against I per C (SE from beta's and A's)",
       .x = "I", .y = "mu_i", .xlabel = "I", .ylabel = "mu^i"},
  };
  return kFigures;
}

const std::vector<std::pair<std::string, std::string>>& NotDrawnFigures() {
  // Every figure of the paper's Figs. 2-6 is drawn; Fig. 1 is the set-up sketch.
  static const std::vector<std::pair<std::string, std::string>> kNotDrawn = {
      {"1", "the set-up sketch and the contact law (no data)"},
  };
  return kNotDrawn;
}

namespace {

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + p.string() + "'");
}

std::string Slurp(const fs::path& p) { return ReadFileOrEmpty(p); }

bool Close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

struct Point {
  double x, y, se, c, i, colour;
};

// One curve: its points and its (C, I) label (I is NaN for a per-C curve).
struct Curve {
  double c = NAN, i = NAN;
  std::vector<Point> points;
};

// The rows a figure draws (FigureRows).
std::vector<std::size_t> SelectRows(const FigureSpec& f, const gf::Dataset& ds, double K) {
  const auto &I = ds.Column("I"), &C = ds.Column("C"), &Kc = ds.Column("K");
  std::vector<std::size_t> rows;
  if (f.rows == FigureRows::kStiffnessSeries) {
    std::map<std::pair<double, double>, std::set<double>> ks;  // (I, C) -> K values
    for (std::size_t r = 0; r < ds.rows(); ++r) ks[{I[r], C[r]}].insert(Kc[r]);
    for (std::size_t r = 0; r < ds.rows(); ++r)
      if (ks[{I[r], C[r]}].size() >= 2) rows.push_back(r);
    return rows;
  }
  double imin = INFINITY;
  for (std::size_t r = 0; r < ds.rows(); ++r)
    if (Close(Kc[r], K)) imin = std::min(imin, I[r]);
  for (std::size_t r = 0; r < ds.rows(); ++r)
    if (Close(Kc[r], K) && (f.rows != FigureRows::kLowestIAtFigureK || Close(I[r], imin))) rows.push_back(r);
  return rows;
}

// The figure's curves; `why` says why there are none, `dropped` counts points
// left out (not finite, or not positive on a log axis).
std::vector<Curve> CollectCurves(const FigureSpec& f, const FigureInput& in, std::string* why, int* dropped) {
  const gf::Dataset& ds = *in.data;
  for (const std::string col : {"I", "C", "K"})
    if (!ds.HasColumn(col)) {
      *why = "the measurements have no column '" + col + "'";
      return {};
    }
  std::vector<std::string> needed = {f.x, f.y};
  if (*f.colour) needed.push_back(f.colour);
  for (const auto& col : needed)
    if (const std::string m = MissingFor(ds, col, in.fitted, in.unfitted); !m.empty()) {
      *why = m;
      return {};
    }
  const std::string se = std::string(f.y) + "_se";
  const bool has_se = f.style == FigureStyle::kErrorBars && MissingFor(ds, se, in.fitted, in.unfitted).empty();
  std::map<std::pair<double, double>, Curve> curves;  // ordered by (C, I)
  for (const std::size_t r : SelectRows(f, ds, *in.K)) {
    const double c = ds.Column("C")[r], i = ds.Column("I")[r];
    Point p{ColumnValue(ds, r, f.x, in.fitted), ColumnValue(ds, r, f.y, in.fitted),
            has_se ? ColumnValue(ds, r, se, in.fitted) : 0.0, c, i,
            *f.colour ? ColumnValue(ds, r, f.colour, in.fitted) : 0.0};
    const bool ok = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.se) && std::isfinite(p.colour) &&
                    (!f.logx || p.x > 0) && (!f.logy || p.y > 0);
    if (!ok) {
      ++*dropped;
      continue;
    }
    // Curves are ordered by (C, I); a label the grouping does not use is NaN.
    const bool by_c = f.curves != FigureCurves::kOne, by_i = f.curves == FigureCurves::kPerIC;
    auto [it, fresh] = curves.try_emplace({by_c ? c : 0.0, by_i ? i : 0.0});
    if (fresh) std::tie(it->second.c, it->second.i) = std::pair{by_c ? c : NAN, by_i ? i : NAN};
    it->second.points.push_back(p);
  }
  std::vector<Curve> out;
  for (auto& [key, curve] : curves) {
    std::sort(curve.points.begin(), curve.points.end(), [](auto& a, auto& b) { return a.x < b.x; });
    out.push_back(std::move(curve));
  }
  if (out.empty())
    *why = f.rows == FigureRows::kStiffnessSeries ? "no (I, C) was run at two K or more"
                                                   : "no measured point at K = " + Sig(*in.K);
  return out;
}

std::string CurveTitle(const Curve& c) {
  if (std::isnan(c.c)) return "DEM";
  return "C = " + Sig(c.c) + (std::isnan(c.i) ? "" : ", I = " + Sig(c.i));
}

// figID.dat: one block per curve (gnuplot 'index k').
void WriteFigureData(const FigureSpec& f, const std::vector<Curve>& curves, const fs::path& file) {
  std::ostringstream o;
  o << "# " << f.title << "\n# columns: " << f.x << " " << f.y << " " << f.y << "_se C I"
    << (*f.colour ? std::string(" ") + f.colour : "") << "\n";
  for (std::size_t k = 0; k < curves.size(); ++k) {
    if (k) o << "\n\n";
    o << "# " << CurveTitle(curves[k]) << "\n";
    for (const Point& p : curves[k].points) {
      o << Sig(p.x) << " " << Sig(p.y) << " " << Sig(p.se) << " " << Sig(p.c) << " " << Sig(p.i);
      if (*f.colour) o << " " << Sig(p.colour);
      o << "\n";
    }
  }
  WriteText(file, o.str());
}

// A log axis range that holds the points and the reference value 1.
std::pair<double, double> LogRange(const std::vector<Curve>& curves, bool x) {
  double lo = 1, hi = 1;
  for (const auto& c : curves)
    for (const auto& p : c.points) {
      lo = std::min(lo, x ? p.x : p.y);
      hi = std::max(hi, x ? p.x : p.y);
    }
  return {lo / 2, hi * 2};
}

// "Fig. 2a: friction ..." -> "Fig. 2a:\n friction ..." (gnuplot's \n in a
// double-quoted string), the rest wrapped at spaces to fit the plot's width
// (Fig. 2d's title ran off both sides).
std::string TwoLineTitle(const std::string& title) {
  const auto colon = title.find(": ");
  if (colon == std::string::npos) return title;
  std::string out = title.substr(0, colon + 1), line;
  std::istringstream words(title.substr(colon + 2));
  for (std::string w; words >> w;) {
    if (!line.empty() && line.size() + 1 + w.size() > 72) {
      out += "\\n" + line;
      line.clear();
    }
    line += (line.empty() ? "" : " ") + w;
  }
  return out + "\\n" + line;
}

// ---------------------------------------------------------- the law's lines

// The law's parameter vector from a table of constants (held ones set);
// nullopt, and `missing` filled, when a constant is absent.
std::optional<std::vector<double>> LawTheta(const FigureLaw& law, const std::map<std::string, double>& constants,
                                            std::vector<std::string>* missing) {
  std::vector<double> theta;
  for (const auto& name : gf::LawModel(law.law).parameter_names) {
    std::optional<double> v;
    for (const auto& [h, hv] : law.held)
      if (h == name) v = hv;
    if (!v)
      if (const auto it = constants.find(name); it != constants.end()) v = it->second;
    if (!v) missing->push_back(name);
    theta.push_back(v.value_or(NAN));
  }
  if (!missing->empty()) return std::nullopt;
  return theta;
}

std::vector<double> Grid(double lo, double hi, bool log, int n) {
  std::vector<double> g;
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / (n - 1);
    g.push_back(log ? lo * std::pow(hi / lo, t) : lo + (hi - lo) * t);
  }
  return g;
}

// One line of the law: which curve, at whose constants, its points.
struct LawLine {
  std::size_t curve;
  bool paper;
  std::vector<std::pair<double, double>> xy;
};

// The law along x for every curve, at the fitted and at the paper's
// constants (each when all its constants are there).
std::vector<LawLine> LawLines(const FigureSpec& f, const std::vector<Curve>& curves, const FigureInput& in,
                              const std::optional<std::vector<double>>& fitted,
                              const std::optional<std::vector<double>>& paper) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& c : curves)
    for (const auto& p : c.points) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
  if (!(hi > lo)) hi = lo + 1, lo = f.logx ? lo : lo - 1;  // one point: a short line around it
  const gf::Model model = gf::LawModel(f.law->law);
  std::vector<LawLine> lines;
  for (std::size_t k = 0; k < curves.size(); ++k)
    for (const bool is_paper : {false, true}) {
      const auto& theta = is_paper ? paper : fitted;
      if (!theta) continue;
      LawLine line{k, is_paper, {}};
      for (const double x : Grid(lo, hi, f.logx, 120)) {
        const double y = model.eval(theta->data(), f.law->at(x, NAN, curves[k].c, curves[k].i, *in.K), nullptr);
        if (std::isfinite(y) && (!f.logy || y > 0)) line.xy.emplace_back(x, y);
      }
      if (!line.xy.empty()) lines.push_back(std::move(line));
    }
  return lines;
}

// figID.law.dat, one block per line (gnuplot 'index k'), in `lines`' order.
void WriteLawLines(const FigureSpec& f, const std::vector<Curve>& curves, const std::vector<LawLine>& lines,
                   const fs::path& file) {
  std::ostringstream o;
  o << "# " << f.title << "\n# the law " << gf::LawName(f.law->law) << " (fitting/laws.hpp) along " << f.x
    << "; columns: " << f.x << " " << f.y << "\n";
  for (std::size_t n = 0; n < lines.size(); ++n) {
    if (n) o << "\n\n";
    o << "# " << CurveTitle(curves[lines[n].curve]) << ", " << (lines[n].paper ? "the paper's" : "fitted")
      << " constants\n";
    for (const auto& [x, y] : lines[n].xy) o << Sig(x) << " " << Sig(y) << "\n";
  }
  WriteText(file, o.str());
}

// The regime map's background: the law on a 100 x 100 grid over the axes.
void WriteLawMap(const FigureSpec& f, const std::vector<Curve>& curves, const FigureInput& in,
                 const std::vector<double>& theta, const fs::path& file) {
  const auto [x0, x1] = LogRange(curves, true);
  const auto [y0, y1] = LogRange(curves, false);
  const gf::Model model = gf::LawModel(f.law->law);
  std::ostringstream o;
  o << "# " << f.title << "\n# the law " << gf::LawName(f.law->law) << " at the fitted constants; columns: " << f.x
    << " " << f.y << " " << f.colour << "\n";
  for (const double x : Grid(x0, x1, true, 100))
    for (const double y : Grid(y0, y1, true, 100)) {
      const double v = model.eval(theta.data(), f.law->at(x, y, NAN, NAN, *in.K), nullptr);
      if (std::isfinite(v)) o << Sig(x) << " " << Sig(y) << " " << Sig(v) << "\n";
    }
  WriteText(file, o.str());
}

std::string GnuplotScript(const FigureSpec& f, const std::vector<Curve>& curves, const FigureInput& in,
                          const std::vector<LawLine>& lines, bool map_background) {
  const std::string id = std::string("fig") + f.id;
  const bool all_k = f.rows == FigureRows::kStiffnessSeries;
  std::ostringstream g;
  g << "# " << f.title << "\n# re-render: cd figures && gnuplot " << id << ".gp\n"
    << "set terminal pngcairo size 800,560 font ',11'\nset output '" << id << ".png'\n"
    << "set title \"" << TwoLineTitle(f.title) << (all_k ? "" : " (K = " + Sig(*in.K) + ")") << "\" noenhanced\n"
    << "set xlabel '" << f.xlabel << "' noenhanced\nset ylabel '" << f.ylabel << "' noenhanced\n"
    << (f.logx ? "set logscale x\n" : "") << (f.logy ? "set logscale y\n" : "")
    // The map's key in its empty corner (low C, high W): below the plot it ran off the canvas.
    << (f.style == FigureStyle::kRegimeMap ? "set key top left opaque box noenhanced\n"
                                           : "set key outside right noenhanced\n")
    << "set grid\n"
    << "set datafile commentschars '#'\n";
  if (f.style == FigureStyle::kErrorBars)
    g << "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame\n";
  g << f.extra;
  std::vector<std::string> items;
  const std::string law_title = f.law ? f.law->title : "";
  if (f.style == FigureStyle::kRegimeMap) {
    const auto [x0, x1] = LogRange(curves, true);
    const auto [y0, y1] = LogRange(curves, false);
    double cmax = 1.5;  // colour range [1, cmax]: g >= 1 by the law; the data's largest g plus 10%
    for (const auto& c : curves)
      for (const auto& p : c.points) cmax = std::max(cmax, 1.1 * p.colour);
    g << "set xrange [" << Sig(x0) << ":" << Sig(x1) << "]\nset yrange [" << Sig(y0) << ":" << Sig(y1)
      << "]\nset palette rgb 33,13,10\nset cbrange [1:" << Sig(cmax) << "]\nset cblabel '" << f.colour
      << "' noenhanced\n";
    if (map_background) {
      // gnuplot 5.4 drew only one of two palette-coloured elements here, so the
      // background computes the same colours (rgbformulae 33, 13, 10) itself.
      g << "clip(v) = v < 0 ? 0 : v > 1 ? 1 : v\nfrac(v) = clip((v - 1) / (" << Sig(cmax) << " - 1))\n"
        << "rgb(f) = int(255*clip(abs(2*f - 0.5)))*65536 + int(255*clip(sin(pi*f)))*256 + int(255*clip(cos(pi/2*f)))\n";
      items.push_back("'" + id + ".law.dat' using 1:2:(rgb(frac($3))) with points pt 5 ps 1.5 lc rgb variable title '" +
                      law_title + " at our constants (background)'");
    }
    items.push_back("'" + id + ".dat' using 1:2:6 with points pt 7 ps 2 lc palette title 'DEM'");
    items.push_back("'" + id + ".dat' using 1:2 with points pt 6 ps 2 lc 'black' notitle");
  } else {
    for (std::size_t k = 0; k < curves.size(); ++k) {
      const bool labelled = curves.size() > 1 || !std::isnan(curves[k].c);
      items.push_back("'" + id + ".dat' index " + std::to_string(k) + " using 1:2:3 with yerrorbars pt 7 lc " +
                      std::to_string(k + 1) + " title '" + (labelled ? CurveTitle(curves[k]) : "DEM") + "'");
      for (std::size_t n = 0; n < lines.size(); ++n) {
        if (lines[n].curve != k) continue;
        const std::string who = lines[n].paper ? "paper: " : "fit: ";
        items.push_back("'" + id + ".law.dat' index " + std::to_string(n) + " using 1:2 with lines lc " +
                        std::to_string(k + 1) + (lines[n].paper ? " dt 2" : " lw 2") +
                        (curves.size() == 1 ? " title '" + who + law_title + "'" : " notitle"));
      }
    }
    // Several curves: one key entry per line style instead of one per line.
    if (curves.size() > 1)
      for (const bool paper : {false, true}) {
        bool any = false;
        for (const auto& l : lines) any = any || l.paper == paper;
        if (any)
          items.push_back(std::string("keyentry with lines lc 'black'") + (paper ? " dt 2" : " lw 2") + " title '" +
                          (paper ? "paper: " : "fit: ") + law_title + "'");
      }
  }
  if (*f.extra_plot) items.push_back(f.extra_plot);
  g << "plot ";
  for (std::size_t k = 0; k < items.size(); ++k) g << (k ? ", \\\n     " : "") << items[k];
  g << "\n";
  return g.str();
}

// Runs gnuplot on figID.gp in `dir`; "" on success, else the reason.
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

// A snapshot of one run for Fig. 4d.
struct Snapshot {
  double I, C;
  fs::path file;
};

// Up to four runs at the figure K with a snapshot: the lowest and highest I,
// each at the smallest and largest C.
std::vector<Snapshot> ForceChainRuns(const FigureInput& in, std::string* why) {
  const gf::Dataset& ds = *in.data;
  for (const std::string col : {"I", "C", "K", "seed"})
    if (!ds.HasColumn(col)) {
      *why = "the measurements have no column '" + col + "'";
      return {};
    }
  std::vector<Snapshot> all;
  int missing = 0;
  for (std::size_t r = 0; r < ds.rows(); ++r) {
    const double I = ds.Column("I")[r], C = ds.Column("C")[r], K = ds.Column("K")[r];
    if (!Close(K, *in.K)) continue;
    const auto seed = static_cast<std::uint64_t>(ds.Column("seed")[r]);
    const fs::path f = in.snapshot_dir / (fs::path(granrheo::workflow::CaseFileName(I, C, K, seed)).stem().string() + ".contacts.csv");
    std::error_code ec;
    if (fs::exists(f, ec)) all.push_back({I, C, f});
    else ++missing;
  }
  if (all.empty()) {
    *why = "no snapshot in " + in.snapshot_dir.string() + " (" + std::to_string(missing) +
           " runs at the figure K without one: runs made before sweep --snapshots; rerun them to draw it)";
    return {};
  }
  const auto [imin, imax] = std::minmax_element(all.begin(), all.end(), [](auto& a, auto& b) { return a.I < b.I; });
  const auto [cmin, cmax] = std::minmax_element(all.begin(), all.end(), [](auto& a, auto& b) { return a.C < b.C; });
  std::vector<Snapshot> out;
  for (const double I : {imin->I, imax->I})
    for (const double C : {cmin->C, cmax->C}) {
      const auto it = std::find_if(all.begin(), all.end(), [&](auto& s) { return s.I == I && s.C == C; });
      const bool dup = std::any_of(out.begin(), out.end(), [&](auto& s) { return s.I == I && s.C == C; });
      if (it != all.end() && !dup) out.push_back(*it);
    }
  return out;
}

// figID.dat: three blocks per run (|f| < 1, < 3, >= 3 in units of P d), each
// line "x y dx dy log10|f| |f|" from the run's contacts CSV. (gnuplot draws
// only the last of several `vectors` elements that filter one file by a
// NaN colour; blocks avoid that.) Returns the runs it could read.
std::vector<Snapshot> WriteForceChainData(const std::vector<Snapshot>& runs, const fs::path& file,
                                          std::vector<std::string>* notes) {
  static constexpr double kBins[] = {1, 3};
  std::ostringstream o;
  o << "# the runs' final contact networks (sweep --snapshots): x y dx dy log10|f| |f|, |f| in P d;\n"
    << "# per run three blocks: |f| < 1, 1 <= |f| < 3, |f| >= 3\n";
  std::vector<Snapshot> read;
  for (const auto& s : runs) {
    std::ifstream in(s.file);
    std::string line;
    std::getline(in, line);  // header
    if (line.rfind("i,j,x1,y1,x2,y2,force_normal,force_magnitude", 0) != 0) {
      notes->push_back(s.file.string() + ": not a contacts table (header '" + line + "'), left out");
      continue;
    }
    std::ostringstream block[3];
    while (std::getline(in, line)) {
      std::istringstream cells(line);
      double v[8];
      std::string cell;
      int n = 0;
      while (n < 8 && std::getline(cells, cell, ',')) v[n++] = std::strtod(cell.c_str(), nullptr);
      if (n < 8 || !(v[7] > 0)) continue;
      const int b = v[7] < kBins[0] ? 0 : v[7] < kBins[1] ? 1 : 2;
      block[b] << Sig(v[2]) << " " << Sig(v[3]) << " " << Sig(v[4] - v[2]) << " " << Sig(v[5] - v[3]) << " "
               << Sig(std::log10(v[7])) << " " << Sig(v[7]) << "\n";
    }
    for (int b = 0; b < 3; ++b) {
      o << "# I = " << Sig(s.I) << ", C = " << Sig(s.C) << ", block " << b << "\n";
      const std::string text = block[b].str();
      o << (text.empty() ? "NaN NaN NaN NaN NaN NaN\n" : text) << "\n\n";  // a block gnuplot can skip
    }
    read.push_back(s);
  }
  WriteText(file, o.str());
  return read;
}

std::string ForceChainScript(const FigureSpec& f, const std::vector<Snapshot>& runs, const FigureInput& in) {
  const std::string id = std::string("fig") + f.id;
  std::ostringstream g;
  g << "# " << f.title << "\n# re-render: cd figures && gnuplot " << id << ".gp\n"
    << "set terminal pngcairo size 1000,1000 font ',11'\nset output '" << id << ".png'\n"
    << "set size ratio -1\nset palette rgb 33,13,10\n"
    << "set cbrange [-2:1]\nset cblabel 'log10 |f| / (P d)'\nunset key\n"
    << "set multiplot layout " << (runs.size() > 2 ? 2 : 1) << "," << (runs.size() > 1 ? 2 : 1) << " title \""
    << TwoLineTitle(f.title) << " (K = " << Sig(*in.K) << ")\" noenhanced\n";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    g << "set title 'I = " << Sig(runs[k].I) << ", C = " << Sig(runs[k].C) << "'\nset xlabel '" << f.xlabel
      << "'\nset ylabel '" << f.ylabel << "'\nplot ";
    for (int b = 0; b < 3; ++b)
      g << (b ? ", \\\n     " : "") << "'" << id << ".dat' index " << 3 * k + b
        << " using 1:2:3:4:5 with vectors nohead lw " << b + 1 << " lc palette";
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

// ---------------------------------------------------------- the caption

// What a caption says about the lines: which were drawn (the notes say why
// one was not).
struct CaptionLines {
  bool fit = false, paper = false;
  std::string no_paper;  // the constants the paper does not give
};

// "Fig. 2a" of "Fig. 2a: friction ...", "Fig. 5a, rigid-grain A (...)" of
// a title without a colon.
std::string CaptionLabel(const std::string& title) {
  return title.substr(0, std::min(title.find(": "), title.find(" against")));
}

// Which runs the markers are, at which K.
std::string CaptionRuns(const FigureSpec& f, double K) {
  const std::string k = Sig(K);
  const char* per = f.curves == FigureCurves::kPerC ? ", one colour per C"
                    : f.curves == FigureCurves::kPerIC ? ", one colour per (I, C)" : "";
  switch (f.rows) {
    case FigureRows::kLowestIAtFigureK: return "the run at the lowest I of each C, K = " + k + per;
    case FigureRows::kStiffnessSeries: return std::string("the stiffness series (each (I, C) run at two K or more), every K") + per;
    case FigureRows::kAtFigureK: break;
  }
  return "the runs at K = " + k + per;
}

std::string Caption(const FigureSpec& f, const FigureInput& in, const CaptionLines& lines) {
  std::string o = "**" + CaptionLabel(f.title) + ".** ";
  const std::string law = f.law ? f.law->title : "";
  if (f.style == FigureStyle::kForceChains) {
    o += "The runs at K = " + Sig(*in.K) + ". ";
  } else if (f.style == FigureStyle::kRegimeMap) {
    o += std::string("Markers: ") + CaptionRuns(f, *in.K) + ", at (" + f.xlabel + ", " + f.ylabel + "), coloured by the measured " +
         f.colour + " (colour bar)";
    o += lines.fit ? "; background: the law " + law + " at our fitted constants, in the same colours. " : ". ";
  } else {
    const std::string se = std::string(f.y) + "_se";
    const bool has_se = MissingFor(*in.data, se, in.fitted, in.unfitted).empty();
    o += std::string("Markers: ") + f.ylabel + " against " + f.xlabel + ", " + CaptionRuns(f, *in.K) +
         (has_se ? "; mean ± SE of each run. " : "; each run's mean (no SE column). ");
    if (lines.fit) o += "Solid: " + law + " at our fitted constants (the table above). ";
    if (lines.paper) o += "Dashed: the same law at the paper's constants (data/paper/constants.csv). ";
    else if (f.law && !lines.no_paper.empty()) o += "No dashed line: the paper gives no " + lines.no_paper + ". ";
    if (!f.law) o += "No law is drawn. ";
  }
  o += f.caption;
  while (o.ends_with(" ")) o.pop_back();
  return o;
}

// The law over the points: its lines at our and the paper's constants (a
// regime map: its background at ours) into `law_file`, each line not drawn
// named in r.notes. Returns which were drawn.
CaptionLines LawStage(const FigureSpec& f, const FigureInput& in, const std::vector<Curve>& curves,
                      const fs::path& law_file, FigureResult& r, std::vector<LawLine>& lines) {
  auto named = [](const std::vector<std::string>& v) {
    std::string m;
    for (const auto& c : v) m += (m.empty() ? "" : ", ") + c;
    return m;
  };
  std::vector<std::string> no_fit, no_paper;
  const auto fitted = LawTheta(*f.law, in.fitted, &no_fit);
  const auto paper = LawTheta(*f.law, in.paper, &no_paper);
  if (!fitted) r.notes.push_back("fitted law not drawn: no fitted value for " + UnfittedNames(no_fit, in.unfitted));
  CaptionLines drawn;
  drawn.no_paper = named(no_paper);
  if (f.style == FigureStyle::kRegimeMap) {
    if (fitted) WriteLawMap(f, curves, in, *fitted, law_file);
    drawn.fit = fitted.has_value();
    return drawn;
  }
  if (!paper) r.notes.push_back("the paper's law not drawn: the paper gives no " + drawn.no_paper);
  lines = LawLines(f, curves, in, fitted, paper);
  if (!lines.empty()) WriteLawLines(f, curves, lines, law_file);
  for (const auto& l : lines) (l.paper ? drawn.paper : drawn.fit) = true;
  return drawn;
}

// Renders figID.gp; fills r.rendered / r.png or the reason in r.notes.
void RenderInto(FigureResult& r, const FigureInput& in, const fs::path& fig_dir, const std::string& id) {
  if (in.gnuplot.empty()) {
    r.notes.push_back("not rendered: " + in.no_gnuplot + " (data and script are in figures/" + id + ".{dat,gp})");
    return;
  }
  if (const std::string err = Render(in.gnuplot, fig_dir, id); !err.empty()) {
    r.notes.push_back("not rendered: " + err);
    return;
  }
  r.rendered = true;
  r.png = (fig_dir / (id + ".png")).string();
}

FigureResult MakeForceChainFigure(const FigureSpec& f, const FigureInput& in, const fs::path& fig_dir) {
  FigureResult r{f.id, f.title, false, "", {}, ""};
  std::string why;
  const auto runs = ForceChainRuns(in, &why);
  if (runs.empty()) {
    r.notes.push_back("not drawn: " + why);
    return r;
  }
  const std::string id = std::string("fig") + f.id;
  const auto drawn = WriteForceChainData(runs, fig_dir / (id + ".dat"), &r.notes);
  if (drawn.empty()) {
    r.notes.push_back("not drawn: no snapshot could be read");
    return r;
  }
  WriteText(fig_dir / (id + ".gp"), ForceChainScript(f, drawn, in));
  RenderInto(r, in, fig_dir, id);
  r.caption = Caption(f, in, {});
  return r;
}

}  // namespace

std::string ReadFileOrEmpty(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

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

FigureResult MakeFigure(const FigureSpec& f, const FigureInput& in, const fs::path& fig_dir) {
  FigureResult r{f.id, f.title, false, "", {}, ""};
  const std::string id = std::string("fig") + f.id;
  std::string why;
  int dropped = 0;
  std::vector<Curve> curves;
  if (!in.data || in.data->rows() == 0) why = "no measurements";
  else if (!in.K) why = "no K column";
  else if (f.style == FigureStyle::kForceChains) return MakeForceChainFigure(f, in, fig_dir);
  else curves = CollectCurves(f, in, &why, &dropped);
  if (curves.empty()) {
    r.notes.push_back("not drawn: " + why);
    return r;
  }
  if (dropped > 0)
    r.notes.push_back(std::to_string(dropped) + " run(s) left out: a value not finite" +
                      (f.logx || f.logy ? std::string(" or not positive on a log axis (e.g. C = 0)") : ""));
  WriteFigureData(f, curves, fig_dir / (id + ".dat"));
  std::vector<LawLine> lines;
  const CaptionLines drawn = f.law ? LawStage(f, in, curves, fig_dir / (id + ".law.dat"), r, lines) : CaptionLines{};
  const bool map_background = f.style == FigureStyle::kRegimeMap && drawn.fit;
  r.caption = Caption(f, in, drawn);
  WriteText(fig_dir / (id + ".gp"), GnuplotScript(f, curves, in, lines, map_background));
  RenderInto(r, in, fig_dir, id);
  return r;
}

}  // namespace granrheo::workflow
