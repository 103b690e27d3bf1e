#include "fitting/pipeline.hpp"

#include <algorithm>
#include <numeric>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "common/format.hpp"
#include "fitting/law_table.hpp"
#include "fitting/staged_fit.hpp"
#include "fitting/statistics.hpp"

namespace granrheo::fitting {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool Same(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b)); }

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
  f.upstream_jacobian = J;
  f.upstream_covariance = up_cov;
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

// The upstream covariance as a prior for the misfit statistic: unscaled
// ((J^T J)^-1 with the stated sigma) when the upstream fit was weighted.
Eigen::MatrixXd UnscaledCovariance(const FitSummary& up) {
  if (up.weighted && std::isfinite(up.s2) && up.s2 > 0) return up.covariance / up.s2;
  return up.covariance;
}

// A staged fit's conditional covariance was scaled by its conditional
// chi^2/(n - p), which counts the upstream error as point noise; rho < 1
// brings it to the calibrated chi^2. Interval half-widths scale by sqrt(rho)
// (the profile threshold is proportional to s^2).
void RescaleConditional(FitSummary& s, double rho) {
  const double k = std::sqrt(rho);
  s.covariance *= rho;
  s.s2 *= rho;
  for (auto& e : s.parameters) {
    if (!std::isfinite(e.se)) continue;
    e.se *= k;
    for (double* end : {&e.ci_low, &e.ci_high, &e.t_low, &e.t_high})
      if (std::isfinite(*end)) *end = e.value + k * (*end - e.value);
  }
}

// The staged fit's chi^2 with the upstream values' uncertainty counted
// (fitting/staged_fit.hpp): summary.chi2 becomes it, the conditional one is
// kept in chi2_conditional, and a scaled covariance follows it.
void CalibrateStagedChi2(LawFit& f, Law law, const LawData& d, const FitOptions& fo, const UpstreamPrior& prior) {
  FitSummary& s = f.summary;
  if (!s.converged || !s.weighted || s.n <= s.p || !std::isfinite(s.chi2)) return;
  std::string why;
  if (!prior.IsValid(&why)) {
    f.notes.push_back("chi2 conditional on the upstream values (their covariance is unusable: " + why + ")");
    return;
  }
  std::map<std::string, double> start;
  for (const auto& e : s.parameters) start[e.name] = e.value;
  PriorRefit r;
  try {
    r = RefitWithUpstreamPrior(law, d, fo, prior, start);
  } catch (const std::exception& e) {
    r.message = e.what();
  }
  if (!r.ok) {
    f.notes.push_back("chi2 conditional on the upstream values (the refit with their prior failed: " + r.message + ")");
    return;
  }
  // The staged point is feasible with zero prior term: the minimum is below it.
  const double chi2 = std::min(r.chi2, s.chi2);
  f.chi2_conditional = s.chi2;
  if (fo.loss == LossKind::kTrivial && !fo.absolute_sigma && s.chi2 > 0) RescaleConditional(s, chi2 / s.chi2);
  s.chi2 = chi2;
  s.chi2_dof = chi2 / (s.n - s.p);
  f.notes.push_back("chi2 " + format::Sig(chi2) + " counts the upstream values' uncertainty (refit with their covariance as "
                    "a prior); held exact it would be " + format::Sig(f.chi2_conditional));
}

// chi^2 test and intrinsic scatter of a finished fit (fitting/adequacy.hpp).
// `staged`: the staged fit's upstream prior; the scatter refits use it when
// the fit's chi^2 was calibrated with it (chi2_conditional set).
void AssessFit(LawFit& f, Law law, const FitOptions& fo, const std::optional<UpstreamPrior>& staged,
               const PipelineOptions& o) {
  const UpstreamPrior* prior = staged && std::isfinite(f.chi2_conditional) ? &*staged : nullptr;
  const FitSummary& s = f.summary;
  if (!s.weighted || !s.converged) {
    f.adequacy.note = s.weighted ? "the fit did not converge" : "unweighted fit: no SEs to test against";
    return;
  }
  ScatterChi2 chi2_at;
  if (o.intrinsic_scatter && s.identifiable) {
    const LawData& d = f.data;
    std::vector<double> model(d.y.size());
    for (std::size_t i = 0; i < d.y.size() && i < s.residuals.size(); ++i) model[i] = d.y[i] - s.residuals[i] * d.sigma[i];
    std::map<std::string, double> start;
    for (const auto& e : s.parameters) start[e.name] = e.value;
    FitOptions q = fo;
    q.profile_intervals = false;
    q.absolute_sigma = true;  // only chi2 is read
    for (const auto& [k, v] : start) q.initial[k] = v;
    chi2_at = [&f, law, q, prior, model, start](double sc) -> std::optional<double> {
      LawData d2 = f.data;
      for (std::size_t i = 0; i < d2.sigma.size(); ++i) d2.sigma[i] = std::hypot(d2.sigma[i], sc * model[i]);
      try {
        if (prior) {
          const PriorRefit r = RefitWithUpstreamPrior(law, d2, q, *prior, start);
          if (!r.ok) return std::nullopt;
          return r.chi2;
        }
        const FitSummary s2 = FitLaw(law, d2, q);
        if (!s2.converged) return std::nullopt;
        return s2.chi2;
      } catch (const std::exception&) {
        return std::nullopt;
      }
    };
  }
  // Residuals scaled to the chi2 in use (a staged fit's counts its upstream
  // prior; its residuals are the conditional ones).
  double ss = 0;
  for (double r : s.residuals) ss += r * r;
  std::vector<double> residuals = s.residuals;
  if (ss > 0 && std::isfinite(s.chi2))
    for (double& r : residuals) r *= std::sqrt(s.chi2 / ss);
  f.adequacy = AssessAdequacy(s.chi2, s.n - s.p, chi2_at, fo.confidence, residuals, f.data.sigma_dof);
}

struct Columns {
  const Dataset& ds;
  std::vector<std::size_t> rows;  // rows in use (after drop_banded)
  double Get(const std::string& c, std::size_t r) const { return ds.Column(c)[r]; }
  bool Has(const std::string& c) const { return ds.HasColumn(c); }
};

// Replicas of one case share one SE: the dof-weighted pool of theirs
// (PipelineOptions::pool_replica_se). Rows without finite dof are left alone.
// Returns the number of cases pooled.
std::size_t PoolReplicaSigmas(const Columns& cols, const std::vector<std::size_t>& rows, LawData& d) {
  if (d.sigma.size() != rows.size() || d.sigma_dof.size() != rows.size()) return 0;
  const bool has_grains = cols.Has("grains");
  std::map<std::array<double, 4>, std::vector<std::size_t>> cases;  // (I, C, K, grains) -> points
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!std::isfinite(d.sigma_dof[i]) || !(d.sigma[i] > 0)) continue;
    cases[{d.I[i], d.C[i], d.K[i], has_grains ? cols.Get("grains", rows[i]) : 0.0}].push_back(i);
  }
  std::size_t pooled = 0;
  for (const auto& [key, points] : cases) {
    if (points.size() < 2) continue;
    double num = 0, dof = 0;
    for (std::size_t i : points) {
      num += d.sigma_dof[i] * d.sigma[i] * d.sigma[i];
      dof += d.sigma_dof[i];
    }
    for (std::size_t i : points) {
      d.sigma[i] = std::sqrt(num / dof);
      d.sigma_dof[i] = dof;
    }
    ++pooled;
  }
  return pooled;
}

LawData Collect(const Columns& cols, const std::vector<std::size_t>& rows, const std::string& y,
                const std::string& se, const std::string& what, bool pool_replicas) {
  LawData d;
  const bool has_K = cols.Has("K"), has_se = cols.Has(se), has_dof = has_se && cols.Has(se + "_dof");
  for (std::size_t r : rows) {
    d.I.push_back(cols.Get("I", r));
    d.C.push_back(cols.Has("C") ? cols.Get("C", r) : 0.0);
    d.K.push_back(has_K ? cols.Get("K", r) : 0.0);
    d.y.push_back(cols.Get(y, r));
    if (has_se) d.sigma.push_back(cols.Get(se, r));
    // A row without it (a file from before the column): its SE taken as exact.
    if (has_dof) {
      const double nu = cols.Get(se + "_dof", r);
      d.sigma_dof.push_back(std::isfinite(nu) && nu > 0 ? nu : std::numeric_limits<double>::infinity());
    }
    d.source.push_back(cols.ds.Where(r));
  }
  const std::size_t pooled = pool_replicas ? PoolReplicaSigmas(cols, rows, d) : 0;
  d.provenance = what + " (" + std::to_string(rows.size()) + " points" +
                 (has_se ? ", sigma from " + se : ", unweighted") +
                 (pooled ? ", pooled over the replicas of " + std::to_string(pooled) + " cases" : "") + ")";
  return d;
}

}  // namespace

std::vector<std::string> ResolveLaws(const Dataset& ds, const PipelineOptions& o, std::vector<std::string>* notes) {
  std::vector<std::string> in = o.laws;
  if (in.empty()) {
    for (const auto& spec : LawTable()) {
      if (spec.default_use == DefaultUse::kAlways) {
        in.emplace_back(spec.name);
      } else if (spec.default_use == DefaultUse::kWhereColumnsExist && DatasetSupportsLaw(ds, spec.name)) {
        // Left out for empty cells is said, not dropped silently.
        if (const std::string why = EmptyRequiredValues(ds, spec.name); why.empty())
          in.emplace_back(spec.name);
        else if (notes)
          notes->push_back("law '" + std::string(spec.name) + "' not fitted: " + why);
      }
    }
  }
  std::vector<std::string> out;
  for (const std::string& word : in) {
    const LawSpec* spec = FindSpec(word);
    if (!spec) {
      std::string known;
      for (const auto& k : KnownLawNames()) known += (known.empty() ? "" : ", ") + k;
      throw std::invalid_argument("unknown law '" + word + "' (known: " + known + ")");
    }
    std::string l = spec->name;
    if (l == "mu" && o.mode == MuMode::kJoint) l = "mu_joint";
    if (!Contains(out, l)) out.push_back(l);
  }
  if (o.mode == MuMode::kJoint || Contains(out, "mu_joint")) {
    // The joint fit estimates mu0, mu2, I0 itself: no separate mu_d.
    if (Contains(out, "mu_joint") || Contains(out, "mu"))
      out.erase(std::remove(out.begin(), out.end(), "mu_d"), out.end());
    std::replace(out.begin(), out.end(), std::string("mu"), std::string("mu_joint"));
  }
  // A staged law pulls in its upstream fit.
  for (const auto& spec : LawTable()) {
    if (!Contains(out, spec.name)) continue;
    if (spec.upstream == Upstream::kMuD && !Contains(out, "mu_d")) out.push_back("mu_d");
  }
  // Table order.
  std::vector<std::string> sorted;
  for (const auto& spec : LawTable())
    if (Contains(out, spec.name)) sorted.emplace_back(spec.name);
  return sorted;
}

namespace {

// The rows and groups of rows a law is fitted on (see RowSelection).
class RowPlan {
 public:
  RowPlan(const Dataset& ds, const PipelineOptions& o, PipelineResult* res) : cols_{ds, {}}, o_(o) {
    const bool banded = ds.HasColumn("banded");
    std::size_t n_banded = 0;
    for (std::size_t r = 0; r < ds.rows(); ++r) {
      const bool b = banded && std::isfinite(ds.Column("banded")[r]) && ds.Column("banded")[r] != 0;
      n_banded += b;
      if (!(b && o.drop_banded)) cols_.rows.push_back(r);
    }
    if (n_banded > 0)
      res->notes.push_back(std::to_string(n_banded) + " rows flagged banded " +
                           (o.drop_banded ? "dropped (--drop-banded)" : "kept"));
    // Kept: their *_se_dof (< 2) already make the misfit test allow for
    // their rough SEs; the note says where to run longer.
    if (ds.HasColumn("short_window")) {
      std::size_t n_short = 0;
      for (std::size_t r : cols_.rows) n_short += ds.Column("short_window")[r] == 1;
      if (n_short > 0)
        res->notes.push_back(std::to_string(n_short) +
                             " rows flagged short_window (fewer than ~4 effective samples of a fitted quantity; "
                             "their SEs are rough guesses, kept on their se_dof)");
    }
  }

  const Columns& cols() const { return cols_; }
  double C(std::size_t r) const { return cols_.Get("C", r); }

  template <class Pred>
  std::vector<std::size_t> Select(Pred pred) const {
    std::vector<std::size_t> out;
    for (std::size_t r : cols_.rows)
      if (pred(r)) out.push_back(r);
    return out;
  }

  // Figure-level selections at one K: the rows there, the C values and the
  // lowest-I row of each C (quasi-static), computed once.
  void PrepareFigure(PipelineResult* res) {
    if (figure_ready_) return;
    figure_ready_ = true;
    if (o_.figure_K) {
      figK_ = *o_.figure_K;
    } else {
      std::vector<std::pair<double, int>> counts;
      for (std::size_t r : cols_.rows) {
        const double k = cols_.Get("K", r);
        auto it = std::find_if(counts.begin(), counts.end(), [&](auto& p) { return Same(p.first, k); });
        if (it == counts.end())
          counts.push_back({k, 1});
        else
          ++it->second;
      }
      int best = -1;
      for (const auto& [k, n] : counts)
        if (n > best || (n == best && k > figK_)) {
          best = n;
          figK_ = k;
        }
    }
    at_K_ = Select([&](std::size_t r) { return Same(cols_.Get("K", r), figK_); });
    res->notes.push_back("F0, quasi_static, acceleration, kappa use the " + std::to_string(at_K_.size()) +
                         " rows at K = " + format::Sig(figK_) + (o_.figure_K ? " (--figure-k)" : " (the K with most rows)"));
    // The per-C groups serve the laws that read C (F0, quasi_static, kappa);
    // acceleration reads I, K and A only, so a file without C is valid for it.
    if (!cols_.Has("C")) return;
    double imin = std::numeric_limits<double>::infinity();
    for (std::size_t r : at_K_) imin = std::min(imin, cols_.Get("I", r));
    const double imax = o_.quasi_static_imax.value_or(imin * (1 + 1e-6));
    for (std::size_t r : at_K_) {
      auto it = std::find_if(c_values_.begin(), c_values_.end(), [&](double c) { return Same(c, C(r)); });
      const std::size_t k = it - c_values_.begin();
      if (it == c_values_.end()) c_values_.push_back(C(r));
      auto lt = lowest_.find(k);
      if (lt == lowest_.end() || cols_.Get("I", r) < cols_.Get("I", lt->second)) lowest_[k] = r;
    }
    std::vector<std::string> skipped;
    for (auto it = lowest_.begin(); it != lowest_.end();) {
      if (cols_.Get("I", it->second) > imax) {
        skipped.push_back("C = " + format::Sig(c_values_[it->first]) + " (lowest I " + format::Sig(cols_.Get("I", it->second)) + ")");
        it = lowest_.erase(it);
      } else {
        ++it;
      }
    }
    for (const auto& [k, r] : lowest_) low_rows_.push_back(r);
    if (!skipped.empty()) {
      std::string text = "skipped, lowest I above the quasi-static limit:";
      for (const auto& x : skipped) text += " " + x;
      low_notes_.push_back(text);
    }
  }

  double figK() const { return figK_; }
  const std::vector<std::size_t>& at_K() const { return at_K_; }
  const std::vector<double>& c_values() const { return c_values_; }
  const std::vector<std::size_t>& low_rows() const { return low_rows_; }
  const std::vector<std::string>& low_notes() const { return low_notes_; }
  const PipelineOptions& options() const { return o_; }
  // Lowest-I row of c_values()[k], if it counts as quasi-static.
  std::optional<std::size_t> Lowest(std::size_t k) const {
    const auto it = lowest_.find(k);
    if (it == lowest_.end()) return std::nullopt;
    return it->second;
  }

 private:
  Columns cols_;
  const PipelineOptions& o_;
  bool figure_ready_ = false;
  double figK_ = kNaN;
  std::vector<std::size_t> at_K_, low_rows_;
  std::vector<double> c_values_;
  std::map<std::size_t, std::size_t> lowest_;
  std::vector<std::string> low_notes_;
};

LawData CollectFor(const LawSpec& spec, const RowPlan& plan, const std::vector<std::size_t>& rows,
                   const std::string& what) {
  LawData d = Collect(plan.cols(), rows, spec.y_column, spec.SigmaColumn(), what, plan.options().pool_replica_se);
  if (*spec.aux_column)
    for (std::size_t r : rows) d.aux.push_back(plan.cols().Get(spec.aux_column, r));
  if (*spec.energy_column && plan.cols().Has(spec.energy_column)) {
    for (std::size_t r : rows) d.W.push_back(plan.cols().Get(spec.energy_column, r));
    d.provenance += "; W from column " + std::string(spec.energy_column);
  } else if (*spec.energy_column) {
    d.provenance += "; W = C sqrt(K)/I (no " + std::string(spec.energy_column) + " column)";
  }
  return d;
}

const FitSummary* Fitted(const PipelineResult& res, const std::string& law) {
  for (const auto& f : res.fits)
    if (f.law == law) return &f.summary;
  return nullptr;
}

// Staged on mu_d: mu0, mu2, I0 fixed at the mu_d fit, its covariance propagated.
LawFit FitOnMuD(const LawSpec& spec, const LawData& d, const FitOptions& base,
                const PipelineOptions& o, const PipelineResult& res) {
  const FitSummary* mud = Fitted(res, "mu_d");
  FitOptions fo = base;
  for (const char* n : {"mu0", "mu2", "I0"}) {
    if (const auto* e = mud ? mud->Find(n) : nullptr) fo.fixed[n] = e->value;
    else if (mud && mud->fixed.count(n)) fo.fixed[n] = mud->fixed.at(n);  // held in mu_d too (--fix)
    else fo.fixed[n] = kNaN;
  }
  LawFit f = Run(spec.law, spec.name, d, fo, {"staged: mu0, mu2, I0 fixed at the mu_d fit"});
  std::optional<UpstreamPrior> prior;
  // mu_d's free parameters (three, fewer when the user fixed some) carry
  // their uncertainty downstream.
  const int m = mud ? static_cast<int>(mud->parameters.size()) : 0;
  if (o.propagate_upstream && m > 0) {
    Eigen::VectorXd up(m);
    std::vector<std::string> names;
    for (int j = 0; j < m; ++j) {
      up(j) = mud->parameters[j].value;
      names.push_back(mud->parameters[j].name);
    }
    prior = UpstreamPrior{names, up, UnscaledCovariance(*mud)};
    CalibrateStagedChi2(f, spec.law, d, fo, *prior);
    PropagateUpstream(f, spec.law, d, fo, up, mud->covariance, mud->parameters[0].dof,
                      [names](FitOptions& x, const Eigen::VectorXd& v) {
                        for (std::size_t j = 0; j < names.size(); ++j) x.fixed[names[j]] = v(static_cast<Eigen::Index>(j));
                      });
    f.upstream_law = "mu_d";
    f.upstream_names = names;
  } else if (!o.propagate_upstream) {
    f.notes.push_back("SE and chi2 conditional on mu_d (upstream uncertainty not propagated)");
  }
  AssessFit(f, spec.law, fo, prior, o);
  return f;
}

// Staged on F0 at one C: F0 = 1 + alphac C from the F0 fit (or the F
// measured at the lowest I), its uncertainty propagated. nullopt: no F0.
std::optional<LawFit> FitOnF0(const LawSpec& spec, const LawData& d, const FitOptions& base,
                              const PipelineOptions& o, const RowPlan& plan, std::size_t k,
                              PipelineResult* res) {
  const double c = plan.c_values()[k];
  const FitSummary* f0 = Fitted(*res, "F0");
  const ParameterEstimate* alphac = f0 ? f0->Find("alphac") : nullptr;
  const bool law_ok = alphac && std::isfinite(alphac->value) && f0->identifiable;
  FitOptions fo = base;
  std::vector<std::string> notes;
  Eigen::VectorXd up(1);
  Eigen::MatrixXd up_cov(1, 1);
  // A measured F's SE: on its F_se_dof where the file has it, else taken as known.
  double up_dof = std::numeric_limits<double>::infinity();
  std::function<void(FitOptions&, const Eigen::VectorXd&)> apply;
  const bool law_f0 = o.kappa_f0 == KappaF0::kLaw && law_ok;
  if (law_f0) {
    fo.fixed["F0"] = 1 + alphac->value * c;
    notes.push_back("F0 = 1 + alphac C = " + format::Sig(fo.fixed["F0"]) + " from the F0 fit");
    up(0) = alphac->value;
    up_cov(0, 0) = alphac->se * alphac->se;
    up_dof = alphac->dof;
    apply = [c](FitOptions& x, const Eigen::VectorXd& v) { x.fixed["F0"] = 1 + v(0) * c; };
  } else {
    const auto low = plan.Lowest(k);
    if (!low) {
      res->notes.push_back(std::string(spec.name) + " at C = " + format::Sig(c) +
                           " skipped: no F0 (no F0 fit and no lowest-I point)");
      return std::nullopt;
    }
    const Columns& cols = plan.cols();
    fo.fixed["F0"] = cols.Get("F", *low);
    notes.push_back("F0 = F measured at I = " + format::Sig(cols.Get("I", *low)) + ": " + format::Sig(fo.fixed["F0"]) +
                    (o.kappa_f0 == KappaF0::kLaw ? " (F0 fit unavailable)" : ""));
    up(0) = fo.fixed["F0"];
    up_cov(0, 0) = cols.Has("F_se") ? std::pow(cols.Get("F_se", *low), 2) : kNaN;
    if (cols.Has("F_se_dof") && std::isfinite(cols.Get("F_se_dof", *low)) && cols.Get("F_se_dof", *low) > 0)
      up_dof = cols.Get("F_se_dof", *low);
    apply = [](FitOptions& x, const Eigen::VectorXd& v) { x.fixed["F0"] = v(0); };
  }
  LawFit f = Run(spec.law, std::string(spec.name) + "_C" + format::Sig(c), d, fo, notes);
  std::optional<UpstreamPrior> prior;
  if (o.propagate_upstream && law_f0 && c != 0) {
    // F0 = 1 + alphac C: a prior on F0 with variance C^2 var(alphac).
    Eigen::VectorXd v(1);
    v(0) = fo.fixed["F0"];
    prior = UpstreamPrior{{"F0"}, v, UnscaledCovariance(*f0) * c * c};
    CalibrateStagedChi2(f, spec.law, d, fo, *prior);
  } else if (o.propagate_upstream && !law_f0) {
    f.notes.push_back("chi2 conditional on the measured F0 (that point is also fitted here)");
  }
  if (o.propagate_upstream) PropagateUpstream(f, spec.law, d, fo, up, up_cov, up_dof, apply);
  if (o.propagate_upstream && law_f0) {
    f.upstream_law = "F0";
    f.upstream_names = {"alphac"};
  }
  f.param_suffix = "_C" + format::Sig(c);
  AssessFit(f, spec.law, fo, prior, o);
  return f;
}

// One law of the table on its rows: a single fit, or one per C (kPerC).
// `base` with the user's --fix, --start and --bounds for this law's
// parameters, each said in `notes`; the parameters held go into `held`.
FitOptions WithUserChoices(const FitOptions& base, Law law, const PipelineOptions& o,
                           std::vector<std::string>* notes, std::map<std::string, double>* held) {
  FitOptions f = base;
  for (const auto& name : ParameterNames(law)) {
    if (const auto it = o.fix.find(name); it != o.fix.end()) {
      f.fixed[name] = (*held)[name] = it->second;
      notes->push_back(name + " fixed at " + format::Sig(it->second) + " (--fix)");
    }
    if (const auto it = o.start.find(name); it != o.start.end()) f.initial[name] = it->second;
    if (const auto it = o.bounds.find(name); it != o.bounds.end()) {
      f.lower_bounds[name] = it->second.first;
      f.upper_bounds[name] = it->second.second;
      notes->push_back(name + " bounded to [" + format::Sig(it->second.first) + ", " + format::Sig(it->second.second) +
                       "] (--bounds)");
    }
  }
  return f;
}

void FitLawRows(const LawSpec& spec, RowPlan& plan, const FitOptions& base, const PipelineOptions& o,
                PipelineResult* res) {
  const std::string name = spec.name;
  const bool figure = spec.rows == RowSelection::kAtFigureK || spec.rows == RowSelection::kLowestIPerC ||
                      spec.rows == RowSelection::kPerC;
  if (figure) plan.PrepareFigure(res);
  const std::string atK = ", K = " + format::Sig(plan.figK());
  std::vector<std::size_t> rows;
  std::string what;
  std::vector<std::string> notes;
  switch (spec.rows) {
    case RowSelection::kNonCohesive:
      rows = plan.Select([&](std::size_t r) { return plan.C(r) <= o.mu_d_cmax; });
      what = name + (o.mu_d_cmax == 0 ? ": points with C = 0" : ": points with C <= " + format::Sig(o.mu_d_cmax));
      break;
    case RowSelection::kCohesive:
      rows = plan.Select([&](std::size_t r) { return plan.C(r) > o.cohesive_cmin; });
      what = name + ": cohesive points with C > " + format::Sig(o.cohesive_cmin);
      if (o.mu_d_cmax > o.cohesive_cmin) {
        // The same rows in mu_d and here: the staged SEs and the chi2 then
        // count their noise twice and miss its correlation (not modelled).
        const auto both = plan.Select([&](std::size_t r) { return plan.C(r) > o.cohesive_cmin && plan.C(r) <= o.mu_d_cmax; });
        if (!both.empty())
          notes.push_back(std::to_string(both.size()) + " rows (" + format::Sig(o.cohesive_cmin) + " < C <= " + format::Sig(o.mu_d_cmax) +
                          ") are fitted both in mu_d and here (--mu-d-cmax above --cohesive-cmin): their noise "
                          "enters twice and its correlation is not in the SEs or the chi2");
      }
      break;
    case RowSelection::kAll:
      rows = plan.cols().rows;
      what = name + ": all points";
      break;
    case RowSelection::kAtFigureK:
      rows = plan.at_K();
      what = name + ": all points" + atK;
      break;
    case RowSelection::kLowestIPerC:
      rows = plan.low_rows();
      what = name + ": " + spec.y_column + " at the lowest I of each C" + atK;
      notes = plan.low_notes();
      break;
    case RowSelection::kPerC: {
      // In increasing C, whatever order the rows came in (kappa_C0, C0.5, C1, ...).
      std::vector<std::size_t> order(plan.c_values().size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return plan.c_values()[a] < plan.c_values()[b]; });
      for (const std::size_t k : order) {
        const double c = plan.c_values()[k];
        const auto at_c = plan.Select(
            [&](std::size_t r) { return Same(plan.C(r), c) && Same(plan.cols().Get("K", r), plan.figK()); });
        if (static_cast<int>(at_c.size()) < o.kappa_min_points) {
          res->notes.push_back(name + " at C = " + format::Sig(c) + " skipped: " + std::to_string(at_c.size()) +
                               " points < " + std::to_string(o.kappa_min_points));
          continue;
        }
        const LawData d = CollectFor(spec, plan, at_c,
                                     name + ": " + spec.y_column + " vs " + spec.aux_column + " at C = " + format::Sig(c) + atK);
        if (auto f = FitOnF0(spec, d, base, o, plan, k, res)) res->fits.push_back(std::move(*f));
      }
      return;
    }
  }
  const LawData d = CollectFor(spec, plan, rows, what);
  if (spec.upstream == Upstream::kMuD) {
    LawFit f = FitOnMuD(spec, d, base, o, *res);
    f.notes.insert(f.notes.end(), notes.begin(), notes.end());
    res->fits.push_back(std::move(f));
  } else {
    if (*spec.note) notes.emplace_back(spec.note);
    LawFit f = Run(spec.law, name, d, base, notes);
    AssessFit(f, spec.law, base, std::nullopt, o);
    res->fits.push_back(std::move(f));
  }
}

// One law's fits (one, or one per C), with the user's --fix, --start and
// --bounds applied and the parameters they held marked for the table.
void FitOneLaw(const LawSpec& spec, RowPlan& plan, const FitOptions& law_base, const PipelineOptions& o,
               PipelineResult* res) {
  std::vector<std::string> user_notes;
  std::map<std::string, double> held;
  const FitOptions base = WithUserChoices(law_base, spec.law, o, &user_notes, &held);
  for (const auto& n : user_notes) res->notes.push_back(spec.name + std::string(": ") + n);
  const std::size_t first = res->fits.size();
  FitLawRows(spec, plan, base, o, res);
  for (std::size_t k = first; k < res->fits.size(); ++k) res->fits[k].user_fixed = held;
}

}  // namespace

std::vector<std::string> KnownParameterNames() {
  std::vector<std::string> names;
  for (const auto& spec : LawTable())
    for (const auto& n : ParameterNames(spec.law))
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

bool PipelineOptions::IsValid(std::string* why) const {
  const auto known = KnownParameterNames();
  const auto check = [&](const char* flag, const std::string& name) {
    if (std::find(known.begin(), known.end(), name) != known.end()) return true;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    *why = std::string(flag) + " " + name + ": no law has a parameter '" + name + "' (known: " + list + ")";
    return false;
  };
  for (const auto& [k, v] : fix) {
    if (!check("--fix", k)) return false;
    if (!std::isfinite(v)) return *why = "--fix " + k + ": the value is not finite", false;
  }
  for (const auto& [k, v] : start) {
    if (!check("--start", k)) return false;
    if (!std::isfinite(v)) return *why = "--start " + k + ": the value is not finite", false;
  }
  for (const auto& [k, b] : bounds) {
    if (!check("--bounds", k)) return false;
    if (!(b.first < b.second)) return *why = "--bounds " + k + ": need LO < HI", false;
    if (fix.count(k)) return *why = "--bounds " + k + ": also fixed by --fix", false;
  }
  return fit.IsValid(why);
}

PipelineResult RunPipeline(const Dataset& ds, const PipelineOptions& o) {
  if (std::string why; !o.IsValid(&why)) throw std::invalid_argument("PipelineOptions: " + why);
  PipelineResult res;
  res.laws = ResolveLaws(ds, o, &res.notes);
  res.provenance = ds.Provenance();
  ValidateForLaws(ds, res.laws);  // throws DatasetError: nothing is fitted

  RowPlan plan(ds, o, &res);
  FitOptions base = o.fit;
  base.fixed.clear();
  base.initial.clear();
  for (const auto& spec : LawTable())
    if (Contains(res.laws, spec.name)) FitOneLaw(spec, plan, base, o, &res);
  return res;
}

}  // namespace granrheo::fitting
