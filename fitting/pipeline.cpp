#include "fitting/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "fitting/statistics.hpp"

namespace granrheo::fitting {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool Same(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b)); }

std::string G(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// nu = (a + b)^2 / (a^2/nu_a + b^2/nu_b); infinite dof contribute nothing.
double SatterthwaiteDof(double a, double nu_a, double b, double nu_b) {
  const double den = (std::isinf(nu_a) ? 0.0 : a * a / nu_a) + (std::isinf(nu_b) ? 0.0 : b * b / nu_b);
  if (!(den > 0)) return std::numeric_limits<double>::infinity();
  return (a + b) * (a + b) / den;
}

// Fits one law; an input FitLaw rejects (e.g. no points) becomes a fit that is
// reported as not identifiable rather than silently dropped.
LawFit Run(Law law, const std::string& label, const LawData& d, FitOptions o,
           std::vector<std::string> notes) {
  LawFit f;
  f.law = label;
  f.notes = std::move(notes);
  f.data = d;
  for (const auto& [k, _] : o.fixed) f.fixed.push_back(k);
  try {
    f.summary = FitLaw(law, d, o);
  } catch (const std::exception& e) {
    FitSummary& s = f.summary;
    s.law = law;
    s.provenance = d.provenance;
    s.n = static_cast<int>(d.y.size());
    for (const auto& name : ParameterNames(law)) {
      if (o.fixed.count(name)) continue;
      ParameterEstimate p;
      p.name = name;
      p.value = p.se = p.ci_low = p.ci_high = kNaN;
      s.parameters.push_back(p);
    }
    s.p = static_cast<int>(s.parameters.size());
    s.chi2 = s.chi2_dof = kNaN;
    s.warnings.push_back(std::string("fit not run: ") + e.what());
  }
  return f;
}

// Adds the covariance of upstream values held fixed (names -> values, cov)
// to a downstream fit: J Sigma J^T with J = d(theta)/d(upstream) by central
// differences on warm-started refits. `apply` writes upstream values into
// the options' fixed map.
//
// The interval then uses a Welch-Satterthwaite dof per parameter,
//   nu = (V_c + V_u)^2 / (V_c^2/nu_c + V_u^2/nu_u),
// V_c the conditional variance on nu_c = n - p dof, V_u the added upstream
// variance on the upstream fit's nu_u dof: most of the variance of b and I1
// comes from mu_d's few dof, and t on the g stage's many under-covered.
// Both interval kinds are widened by t(nu) SE_total / (t(nu_c) SE_c).
void PropagateUpstream(LawFit& f, Law law, const LawData& d, const FitOptions& fo,
                       const Eigen::VectorXd& up, const Eigen::MatrixXd& up_cov, double up_dof,
                       const std::function<void(FitOptions&, const Eigen::VectorXd&)>& apply) {
  FitSummary& s = f.summary;
  const int p = static_cast<int>(s.parameters.size());
  const int m = static_cast<int>(up.size());
  if (p == 0 || !s.converged || !s.identifiable || s.covariance.rows() != p) return;
  if (up_cov.rows() != m || !up_cov.allFinite()) {
    f.notes.push_back("upstream covariance unavailable: SE conditional on the fixed values");
    return;
  }
  FitOptions o = fo;
  o.profile_intervals = false;  // only the estimates are needed
  for (const auto& e : s.parameters) o.initial[e.name] = e.value;
  Eigen::MatrixXd J(p, m);
  for (int j = 0; j < m; ++j) {
    const double h = std::sqrt(std::max(up_cov(j, j), 0.0)) * 1e-2;
    if (!(h > 0)) {
      J.col(j).setZero();
      continue;
    }
    Eigen::VectorXd plus = up, minus = up;
    plus(j) += h;
    minus(j) -= h;
    FitOptions op = o, om = o;
    apply(op, plus);
    apply(om, minus);
    FitSummary sp, sm;
    try {
      sp = FitLaw(law, d, op);
      sm = FitLaw(law, d, om);
    } catch (const std::exception& e) {
      f.notes.push_back(std::string("upstream propagation failed: ") + e.what());
      return;
    }
    for (int i = 0; i < p; ++i)
      J(i, j) = (sp.parameters[i].value - sm.parameters[i].value) / (2 * h);
  }
  const Eigen::MatrixXd add = J * up_cov * J.transpose();
  s.covariance += add;
  for (int i = 0; i < p; ++i) {
    auto& e = s.parameters[i];
    const double se_new = std::sqrt(s.covariance(i, i));
    if (!(e.se > 0) || !std::isfinite(se_new)) continue;  // at a bound: nothing to widen
    const double nu = SatterthwaiteDof(e.se * e.se, e.dof, add(i, i), up_dof);
    const double k = se_new * StudentTTwoSided(fo.confidence, nu) /
                     (e.se * StudentTTwoSided(fo.confidence, e.dof));
    e.dof = nu;
    e.ci_low = e.value - k * (e.value - e.ci_low);
    e.ci_high = e.value + k * (e.ci_high - e.value);
    e.t_low = e.value - k * (e.value - e.t_low);
    e.t_high = e.value + k * (e.t_high - e.value);
    e.se = se_new;
    e.ClampToBounds();
  }
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < p; ++j)
      s.correlation(i, j) = s.covariance(i, j) / std::sqrt(s.covariance(i, i) * s.covariance(j, j));
  f.notes.push_back("SE and CI include the fixed upstream values' uncertainty (delta method)");
}

struct Columns {
  const Dataset& ds;
  std::vector<std::size_t> rows;  // rows in use (after drop_banded)
  double Get(const std::string& c, std::size_t r) const { return ds.Column(c)[r]; }
  bool Has(const std::string& c) const { return ds.HasColumn(c); }
};

LawData Collect(const Columns& cols, const std::vector<std::size_t>& rows, const std::string& y,
                const std::string& se, const std::string& what) {
  LawData d;
  const bool has_K = cols.Has("K"), has_se = cols.Has(se);
  for (std::size_t r : rows) {
    d.I.push_back(cols.Get("I", r));
    d.C.push_back(cols.Has("C") ? cols.Get("C", r) : 0.0);
    d.K.push_back(has_K ? cols.Get("K", r) : 0.0);
    d.y.push_back(cols.Get(y, r));
    if (has_se) d.sigma.push_back(cols.Get(se, r));
    d.source.push_back(cols.ds.Where(r));
  }
  d.provenance = what + " (" + std::to_string(rows.size()) + " points" +
                 (has_se ? ", sigma from " + se : ", unweighted") + ")";
  return d;
}

}  // namespace

std::vector<std::string> ResolveLaws(const Dataset& ds, const PipelineOptions& o) {
  std::vector<std::string> in = o.laws;
  if (in.empty()) {
    in = {"mu_d", "mu", "phi", "F0"};
    for (const char* x : {"quasi_static", "acceleration", "kappa"})
      if (DatasetSupportsLaw(ds, x)) in.push_back(x);
  }
  std::vector<std::string> out;
  for (std::string l : in) {
    if (!Contains(KnownLawNames(), l))
      throw std::invalid_argument("unknown law '" + l +
                                  "' (known: mu_d, mu (or g), mu_joint, phi, F0, quasi_static, "
                                  "acceleration, kappa)");
    if (l == "g") l = "mu";
    if (l == "mu_joint" || (l == "mu" && o.mode == MuMode::kJoint)) l = "mu_joint";
    if (!Contains(out, l)) out.push_back(l);
  }
  if (o.mode == MuMode::kJoint || Contains(out, "mu_joint")) {
    // The joint fit estimates mu0, mu2, I0 itself: no separate mu_d.
    if (Contains(out, "mu_joint") || Contains(out, "mu"))
      out.erase(std::remove(out.begin(), out.end(), "mu_d"), out.end());
    std::replace(out.begin(), out.end(), std::string("mu"), std::string("mu_joint"));
  } else if (Contains(out, "mu") && !Contains(out, "mu_d")) {
    out.insert(out.begin(), "mu_d");  // staged mu needs the mu_d fit
  }
  // Canonical order.
  static const std::vector<std::string> order = {"mu_d", "mu", "mu_joint", "phi", "F0",
                                                 "quasi_static", "acceleration", "kappa"};
  std::vector<std::string> sorted;
  for (const auto& l : order)
    if (Contains(out, l)) sorted.push_back(l);
  return sorted;
}

PipelineResult RunPipeline(const Dataset& ds, const PipelineOptions& o) {
  PipelineResult res;
  res.laws = ResolveLaws(ds, o);
  res.provenance = ds.Provenance();
  ValidateForLaws(ds, res.laws);  // throws DatasetError: nothing is fitted

  Columns cols{ds, {}};
  const bool banded = ds.HasColumn("banded");
  std::size_t n_banded = 0;
  for (std::size_t r = 0; r < ds.rows(); ++r) {
    const bool b = banded && std::isfinite(ds.Column("banded")[r]) && ds.Column("banded")[r] != 0;
    n_banded += b;
    if (!(b && o.drop_banded)) cols.rows.push_back(r);
  }
  if (n_banded > 0)
    res.notes.push_back(std::to_string(n_banded) + " rows flagged banded " +
                        (o.drop_banded ? "dropped (--drop-banded)" : "kept"));

  auto want = [&](const char* l) { return Contains(res.laws, l); };
  auto select = [&](auto pred) {
    std::vector<std::size_t> out;
    for (std::size_t r : cols.rows)
      if (pred(r)) out.push_back(r);
    return out;
  };
  auto C = [&](std::size_t r) { return cols.Get("C", r); };

  FitOptions base = o.fit;
  base.fixed.clear();
  base.initial.clear();

  std::optional<FitSummary> mud_fit;
  if (want("mu_d")) {
    const auto rows = select([&](std::size_t r) { return C(r) <= o.mu_d_cmax; });
    const std::string what = o.mu_d_cmax == 0 ? "mu_d: points with C = 0"
                                              : "mu_d: points with C <= " + G(o.mu_d_cmax);
    auto f = Run(Law::kMuD, "mu_d", Collect(cols, rows, "mu", "mu_se", what), base, {});
    mud_fit = f.summary;
    res.fits.push_back(std::move(f));
  }
  if (want("mu")) {
    const auto rows = select([&](std::size_t r) { return C(r) > o.cohesive_cmin; });
    FitOptions fo = base;
    std::vector<std::string> notes;
    for (const char* n : {"mu0", "mu2", "I0"}) {
      const auto* e = mud_fit ? mud_fit->Find(n) : nullptr;
      fo.fixed[n] = e ? e->value : kNaN;
    }
    notes.push_back("staged: mu0, mu2, I0 fixed at the mu_d fit");
    const LawData d =
        Collect(cols, rows, "mu", "mu_se", "mu: cohesive points with C > " + G(o.cohesive_cmin));
    LawFit f = Run(Law::kMuCohesive, "mu", d, fo, notes);
    if (o.propagate_upstream && mud_fit && mud_fit->parameters.size() == 3) {
      Eigen::VectorXd up(3);
      for (int j = 0; j < 3; ++j) up(j) = mud_fit->parameters[j].value;
      const std::vector<std::string> names = {mud_fit->parameters[0].name,
                                              mud_fit->parameters[1].name,
                                              mud_fit->parameters[2].name};
      PropagateUpstream(f, Law::kMuCohesive, d, fo, up, mud_fit->covariance,
                        mud_fit->parameters[0].dof,
                        [&](FitOptions& x, const Eigen::VectorXd& v) {
                          for (int j = 0; j < 3; ++j) x.fixed[names[j]] = v(j);
                        });
    } else if (!o.propagate_upstream) {
      f.notes.push_back("SE conditional on mu_d (upstream uncertainty not propagated)");
    }
    res.fits.push_back(std::move(f));
  }
  if (want("mu_joint")) {
    res.fits.push_back(Run(Law::kMuJoint, "mu_joint",
                           Collect(cols, cols.rows, "mu", "mu_se", "mu_joint: all points"), base,
                           {"joint: mu0, mu2, I0, b, I1 fitted together on all points"}));
  }
  if (want("phi")) {
    res.fits.push_back(
        Run(Law::kPhi, "phi", Collect(cols, cols.rows, "phi", "phi_se", "phi: all points"), base, {}));
  }

  // Figure-level fits at one K.
  const bool figure = want("F0") || want("quasi_static") || want("acceleration") || want("kappa");
  double figK = kNaN;
  std::vector<std::size_t> at_K;
  if (figure) {
    if (o.figure_K) {
      figK = *o.figure_K;
    } else {
      std::vector<std::pair<double, int>> counts;
      for (std::size_t r : cols.rows) {
        const double k = cols.Get("K", r);
        auto it = std::find_if(counts.begin(), counts.end(), [&](auto& p) { return Same(p.first, k); });
        if (it == counts.end())
          counts.push_back({k, 1});
        else
          ++it->second;
      }
      int best = -1;
      for (const auto& [k, n] : counts)
        if (n > best || (n == best && k > figK)) {
          best = n;
          figK = k;
        }
    }
    at_K = select([&](std::size_t r) { return Same(cols.Get("K", r), figK); });
    res.notes.push_back("F0, quasi_static, acceleration, kappa use the " + std::to_string(at_K.size()) +
                        " rows at K = " + G(figK) + (o.figure_K ? " (--figure-k)" : " (the K with most rows)"));
  }
  // Lowest-I row of each C at figure K.
  std::vector<double> c_values;
  std::map<std::size_t, std::size_t> lowest;  // index in c_values -> row
  std::vector<std::string> skipped;
  if (figure) {
    double imin = std::numeric_limits<double>::infinity();
    for (std::size_t r : at_K) imin = std::min(imin, cols.Get("I", r));
    const double imax = o.quasi_static_imax.value_or(imin * (1 + 1e-6));
    for (std::size_t r : at_K) {
      auto it = std::find_if(c_values.begin(), c_values.end(), [&](double c) { return Same(c, C(r)); });
      std::size_t k = it - c_values.begin();
      if (it == c_values.end()) c_values.push_back(C(r));
      auto lt = lowest.find(k);
      if (lt == lowest.end() || cols.Get("I", r) < cols.Get("I", lt->second)) lowest[k] = r;
    }
    for (auto it = lowest.begin(); it != lowest.end();) {
      if (cols.Get("I", it->second) > imax) {
        skipped.push_back("C = " + G(c_values[it->first]) + " (lowest I " + G(cols.Get("I", it->second)) + ")");
        it = lowest.erase(it);
      } else {
        ++it;
      }
    }
  }
  std::vector<std::size_t> low_rows;
  for (const auto& [k, r] : lowest) low_rows.push_back(r);
  std::vector<std::string> low_notes;
  if (!skipped.empty()) {
    std::string s = "skipped, lowest I above the quasi-static limit:";
    for (const auto& x : skipped) s += " " + x;
    low_notes.push_back(s);
  }

  std::optional<FitSummary> f0_fit;
  if (want("F0")) {
    auto f = Run(Law::kF0, "F0",
                 Collect(cols, low_rows, "F", "F_se", "F0: F at the lowest I of each C, K = " + G(figK)),
                 base, low_notes);
    f0_fit = f.summary;
    res.fits.push_back(std::move(f));
  }
  if (want("quasi_static")) {
    res.fits.push_back(Run(
        Law::kQuasiStatic, "quasi_static",
        Collect(cols, low_rows, "mu", "mu_se", "quasi_static: mu at the lowest I of each C, K = " + G(figK)),
        base, low_notes));
  }
  if (want("acceleration")) {
    res.fits.push_back(Run(Law::kAcceleration, "acceleration",
                           Collect(cols, at_K, "A", "A_se", "acceleration: all points at K = " + G(figK)),
                           base, {}));
  }
  if (want("kappa")) {
    const ParameterEstimate* alphac = f0_fit ? f0_fit->Find("alphac") : nullptr;
    const bool law_ok = alphac && std::isfinite(alphac->value) && f0_fit->identifiable;
    for (std::size_t k = 0; k < c_values.size(); ++k) {
      const double c = c_values[k];
      const auto rows = select([&](std::size_t r) { return Same(C(r), c) && Same(cols.Get("K", r), figK); });
      if (static_cast<int>(rows.size()) < o.kappa_min_points) {
        res.notes.push_back("kappa at C = " + G(c) + " skipped: " + std::to_string(rows.size()) +
                            " points < " + std::to_string(o.kappa_min_points));
        continue;
      }
      LawData d = Collect(cols, rows, "F", "F_se", "kappa: F vs A at C = " + G(c) + ", K = " + G(figK));
      for (std::size_t r : rows) d.aux.push_back(cols.Get("A", r));
      FitOptions fo = base;
      std::vector<std::string> notes;
      Eigen::VectorXd up(1);
      Eigen::MatrixXd up_cov(1, 1);
      double up_dof = std::numeric_limits<double>::infinity();  // a measured F: its SE is taken as known
      std::function<void(FitOptions&, const Eigen::VectorXd&)> apply;
      if (o.kappa_f0 == KappaF0::kLaw && law_ok) {
        fo.fixed["F0"] = 1 + alphac->value * c;
        notes.push_back("F0 = 1 + alphac C = " + G(fo.fixed["F0"]) + " from the F0 fit");
        up(0) = alphac->value;
        up_cov(0, 0) = alphac->se * alphac->se;
        up_dof = alphac->dof;
        apply = [c](FitOptions& x, const Eigen::VectorXd& v) { x.fixed["F0"] = 1 + v(0) * c; };
      } else {
        auto lt = lowest.find(k);
        if (lt == lowest.end()) {
          res.notes.push_back("kappa at C = " + G(c) + " skipped: no F0 (no F0 fit and no lowest-I point)");
          continue;
        }
        fo.fixed["F0"] = cols.Get("F", lt->second);
        notes.push_back("F0 = F measured at I = " + G(cols.Get("I", lt->second)) + ": " + G(fo.fixed["F0"]) +
                        (o.kappa_f0 == KappaF0::kLaw ? " (F0 fit unavailable)" : ""));
        up(0) = fo.fixed["F0"];
        up_cov(0, 0) = cols.Has("F_se") ? std::pow(cols.Get("F_se", lt->second), 2) : kNaN;
        apply = [](FitOptions& x, const Eigen::VectorXd& v) { x.fixed["F0"] = v(0); };
      }
      auto f = Run(Law::kKappa, "kappa_C" + G(c), d, fo, notes);
      if (o.propagate_upstream)
        PropagateUpstream(f, Law::kKappa, d, fo, up, up_cov, up_dof, apply);
      f.param_suffix = "_C" + G(c);
      res.fits.push_back(std::move(f));
    }
  }
  return res;
}

}  // namespace granrheo::fitting
