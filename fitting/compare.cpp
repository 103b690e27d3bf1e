#include "fitting/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include <Eigen/Dense>

#include "common/data_dir.hpp"
#include "common/format.hpp"
#include "fitting/statistics.hpp"

namespace granrheo::fitting {
namespace {

std::optional<double> Finite(double v) {
  if (std::isfinite(v)) return v;
  return std::nullopt;
}

// `digits` significant digits, "n/a" for a value not there.
std::string Num(const std::optional<double>& v, int digits = 4) { return v ? format::Sig(*v, digits) : "n/a"; }

// The same with the sign always shown (%+.3g, %+.2f): format:: has no signed form.
std::string SignedNum(const std::optional<double>& v, const char* fmt) {
  if (!v) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, *v);
  return buf;
}

std::string JsonNum(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? format::Sig(*v, 17) : "null";
}

std::string CsvNum(const std::optional<double>& v) { return v && std::isfinite(*v) ? format::Sig(*v, 10) : ""; }

std::string JsonStr(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      case '\r': o += "\\r"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += static_cast<char>(c);
        }
    }
  }
  return o + "\"";
}

std::string CsvStr(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

// Markdown cell: no pipes or newlines.
std::string Cell(std::string s) {
  for (auto& c : s)
    if (c == '|' || c == '\n') c = ' ';
  return s;
}

}  // namespace

std::string VerdictForZ(double z, double q_agree, double q_tension) {
  if (!std::isfinite(z)) return "not identifiable";
  const double a = std::fabs(z);
  if (a <= q_agree) return "agrees";
  if (a <= q_tension) return "tension";
  return "disagrees";
}

bool ComparisonOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(tension_confidence > 0 && tension_confidence < 1))
    return fail("tension_confidence must be in (0, 1)");
  if (!(misfit_p > 0 && misfit_p < 1)) return fail("misfit_p must be in (0, 1)");
  if (!(outlier_sigma > 0)) return fail("outlier_sigma must be > 0");
  return true;
}

namespace {

// The fit's record: quality (chi^2 p-value, AIC/BIC as lmfit defines them),
// covariance, residuals with their sources, and residuals beyond the limit.
FitRecord RecordOf(const LawFit& f, const ComparisonOptions& options) {
  const FitSummary& s = f.summary;
  FitRecord rec;
  rec.law = f.law;
  rec.n = s.n;
  rec.p = s.p;
  if (s.n > s.p) rec.chi2_dof = Finite(s.chi2_dof);
  rec.converged = s.converged;
  rec.identifiable = s.identifiable;
  rec.provenance = s.provenance;
  rec.warnings = s.warnings;
  rec.notes = f.notes;
  rec.weighted = s.weighted;
  rec.covariance_method = s.covariance_method;
  rec.chi2 = Finite(s.chi2);
  rec.s2 = Finite(s.s2);
  for (const auto& [k, v] : s.fixed) rec.fixed.emplace_back(k, v);
  for (const auto& e : s.parameters) rec.parameter_names.push_back(e.name + f.param_suffix);
  rec.covariance = s.covariance;
  rec.correlation = s.correlation;
  rec.adequacy = f.adequacy;
  rec.chi2_conditional = Finite(f.chi2_conditional);
  if (const auto ic = InformationCriteriaOf(s)) {
    rec.aic = ic->aic;
    rec.bic = ic->bic;
  }
  if (s.weighted && s.n > s.p && std::isfinite(s.chi2)) {
    // The adequacy's p allows for estimated SEs (their dof); else chi2(n - p).
    rec.chi2_p = f.adequacy.assessed && std::isfinite(f.adequacy.p) ? f.adequacy.p : ChiSquareSurvival(s.chi2, s.n - s.p);
    rec.misfit = *rec.chi2_p < options.misfit_p;
    if (rec.misfit) {
      char b[160];
      std::snprintf(b, sizeof b, "misfit: chi2 = %.4g on %d dof (p = %.2g < %g); the law does not "
                    "describe these points within their SEs", s.chi2, s.n - s.p, *rec.chi2_p, options.misfit_p);
      rec.warnings.push_back(b);
    }
  }
  const LawData& d = f.data;
  const double scale = std::isfinite(s.s2) && s.s2 > 0 ? std::sqrt(s.s2) : NAN;
  for (std::size_t i = 0; i < s.residuals.size() && i < d.y.size(); ++i) {
    ResidualRow r;
    r.source = i < d.source.size() ? d.source[i] : "point " + std::to_string(i);
    auto at = [&](const std::vector<double>& v) { return i < v.size() ? v[i] : 0.0; };
    r.I = at(d.I);
    r.C = at(d.C);
    r.K = at(d.K);
    r.aux = at(d.aux);
    r.y = d.y[i];
    if (i < d.sigma.size()) r.sigma = d.sigma[i];
    r.residual = s.residuals[i];
    r.model = r.y - r.residual * r.sigma.value_or(1.0);
    r.standardized = r.residual / scale;
    // In units of each point's own SE when weighted, of the fit's s otherwise.
    const double in_sigma = s.weighted ? r.residual : r.standardized;
    if (std::fabs(in_sigma) > options.outlier_sigma) {
      char b[64];
      std::snprintf(b, sizeof b, ": residual %+.3g sigma", in_sigma);
      rec.outliers.push_back(r.source + b);
    }
    rec.residuals.push_back(r);
  }
  return rec;
}

// z from the printed interval (see ComparisonOptions); q_agree its quantile.
// An open profile side takes the Student-t side (*from_t set); NaN when that
// is not finite either.
double IntervalZ(const ParameterEstimate& e, double diff, double pse, double q_agree, bool* from_t) {
  const bool paper_above = diff < 0;
  double w = paper_above ? e.ci_high - e.value : e.value - e.ci_low;
  *from_t = false;
  if (!std::isfinite(w)) {
    w = paper_above ? e.t_high - e.value : e.value - e.t_low;
    *from_t = true;
  }
  if (!std::isfinite(w) || !(w >= 0)) return std::numeric_limits<double>::quiet_NaN();
  const double side_se = w / q_agree;
  return diff / std::sqrt(side_se * side_se + pse * pse);
}

std::string VerdictForP(double p, const ComparisonOptions& o, double confidence) {
  if (!std::isfinite(p)) return "not identifiable";
  if (p >= 1 - confidence) return "agrees";
  if (p >= 1 - o.tension_confidence) return "tension";
  return "disagrees";
}

// Holm's step-down adjustment of the rows' two-sided p-values.
void HolmAdjust(std::vector<ParameterComparison>& rows, const ComparisonOptions& o, double confidence) {
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k].p_value) idx.push_back(k);
  std::sort(idx.begin(), idx.end(), [&](auto a, auto b) { return *rows[a].p_value < *rows[b].p_value; });
  const std::size_t m = idx.size();
  double running = 0;
  for (std::size_t j = 0; j < m; ++j) {
    auto& r = rows[idx[j]];
    running = std::max(running, std::min(1.0, double(m - j) * *r.p_value));
    r.p_holm = running;
    r.verdict_holm = VerdictForP(running, o, confidence);
  }
}

// Where row r's parameter sits: its fit and its index in that fit.
struct Slot {
  const LawFit* fit = nullptr;
  int index = -1;
};

// cov(theta_a, theta_b) across the fits (see JointTest).
double JointCovariance(const Slot& a, const Slot& b) {
  const LawFit& fa = *a.fit;
  const LawFit& fb = *b.fit;
  if (&fa == &fb) {
    const Eigen::MatrixXd& c = fa.summary.covariance;
    if (c.rows() > std::max(a.index, b.index) && c.cols() == c.rows()) return c(a.index, b.index);
    return a.index == b.index ? std::pow(fa.summary.parameters[a.index].se, 2) : 0.0;  // no matrix: SEs only
  }
  auto upstream_col = [](const LawFit& down, const LawFit& up, int i) {
    const std::string& name = up.summary.parameters[i].name;
    const auto it = std::find(down.upstream_names.begin(), down.upstream_names.end(), name);
    return it == down.upstream_names.end() ? -1 : static_cast<int>(it - down.upstream_names.begin());
  };
  auto staged_on = [](const LawFit& down, const LawFit& up) {
    return !down.upstream_law.empty() && down.upstream_law == up.law &&
           down.upstream_jacobian.rows() == static_cast<Eigen::Index>(down.summary.parameters.size()) &&
           down.upstream_covariance.rows() == down.upstream_jacobian.cols();
  };
  if (staged_on(fa, fb)) {
    const int j = upstream_col(fa, fb, b.index);
    return j < 0 ? 0.0 : (fa.upstream_jacobian * fa.upstream_covariance)(a.index, j);
  }
  if (staged_on(fb, fa)) {
    const int j = upstream_col(fb, fa, a.index);
    return j < 0 ? 0.0 : (fb.upstream_jacobian * fb.upstream_covariance)(b.index, j);
  }
  if (!fa.upstream_law.empty() && fa.upstream_law == fb.upstream_law && fa.upstream_names == fb.upstream_names &&
      fa.upstream_jacobian.cols() == fb.upstream_jacobian.cols() && fa.upstream_jacobian.rows() > a.index &&
      fb.upstream_jacobian.rows() > b.index)
    return (fa.upstream_jacobian.row(a.index) * fa.upstream_covariance * fb.upstream_jacobian.row(b.index).transpose())(0, 0);
  return 0.0;
}

JointTest JointTestOf(const std::vector<ParameterComparison>& rows, const std::vector<Slot>& slots,
                      const ComparisonOptions& o, double confidence) {
  JointTest jt;
  std::vector<std::size_t> use;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k].p_value && slots[k].fit && rows[k].diff) use.push_back(k);
  jt.k = static_cast<int>(use.size());
  for (auto k : use) jt.names.push_back(rows[k].name);
  jt.expected_non_agree = jt.k * (1 - confidence);
  jt.p_any_non_agree = 1 - std::pow(confidence, jt.k);
  if (jt.k == 0) {
    jt.verdict = "not tested: no constant has a z";
    return jt;
  }
  Eigen::MatrixXd M(jt.k, jt.k);
  Eigen::VectorXd d(jt.k);
  for (int a = 0; a < jt.k; ++a) {
    d(a) = *rows[use[a]].diff;
    for (int b = 0; b < jt.k; ++b) M(a, b) = JointCovariance(slots[use[a]], slots[use[b]]);
    M(a, a) += std::pow(rows[use[a]].paper_se.value_or(0.0), 2);
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(0.5 * (M + M.transpose()));
  if (!M.allFinite() || ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) {
    jt.verdict = "not tested: the joint covariance is not positive definite";
    return jt;
  }
  jt.chi2 = d.dot(ldlt.solve(d));
  jt.p = ChiSquareSurvival(*jt.chi2, jt.k);
  jt.verdict = VerdictForP(*jt.p, o, confidence);
  return jt;
}

}  // namespace

namespace {

// One fitted parameter's row: its value, SE and interval, the paper's
// value, z and the verdict (the first failing condition names it).
ParameterComparison RowOf(const LawFit& f, const ParameterEstimate& e, const FitRecord& rec, const PaperConstants& paper,
                          const ComparisonOptions& options) {
  const FitSummary& s = f.summary;
  ParameterComparison r;
  r.name = e.name + f.param_suffix;
  r.law = f.law;
  r.n = s.n;
  r.chi2_dof = rec.chi2_dof;
  r.value = Finite(e.value);
  r.misfit = rec.misfit;
  r.start = Finite(e.start);
  r.lower = Finite(e.lower);
  r.upper = Finite(e.upper);
  r.dof = Finite(e.dof);
  const bool se_ok = std::isfinite(e.se) && e.se > 0;
  if (se_ok) r.se = e.se;
  const bool lo_ok = std::isfinite(e.ci_low) || e.ci_low_open;
  const bool hi_ok = std::isfinite(e.ci_high) || e.ci_high_open;
  if (lo_ok && hi_ok && se_ok) {
    r.ci_low_open = e.ci_low_open;
    r.ci_high_open = e.ci_high_open;
    if (std::isfinite(e.ci_low)) r.ci_low = e.ci_low;
    if (std::isfinite(e.ci_high)) r.ci_high = e.ci_high;
  }
  r.ci_method = e.ci_method == IntervalMethod::kProfileLikelihood ? "profile" : "student-t";
  if (const auto* pc = paper.Find(r.name)) {
    r.paper = pc->value;
    r.paper_se = pc->se;
    r.paper_source = pc->source;
    if (r.value) r.diff = *r.value - pc->value;
  }
  // The first failing condition names the verdict; z only when it means something.
  // At a bound the value stands (it is the bound) but has no SE: said
  // before "not identifiable", which its missing SE would otherwise read as.
  if (!s.converged) {
    r.verdict = "not converged";
  } else if (e.at_bound && r.value) {
    r.verdict = "at bound";
  } else if (!s.identifiable || !se_ok || !r.value || !(lo_ok && hi_ok)) {
    r.verdict = "not identifiable";
  } else {
    // A misfit law's parameters say so whether or not the paper has a number.
    const bool has_z = r.paper && (r.paper_se || options.missing_paper_se == MissingPaperSe::kTreatAsZero);
    // z on the interval's t scale, reported as the normal deviate of the
    // same tail probability (on 1 dof, t = 10.6 is only z = 1.9).
    const double q = StudentTTwoSided(s.confidence, e.dof);
    if (has_z) {
      // A misfit law fitted with absolute sigma: z on the SEs scaled by
      // sqrt(chi2/dof), as the default scaled covariance has them.
      const double inflate = rec.misfit && s.s2 == 1.0 && s.chi2_dof > 1 ? std::sqrt(s.chi2_dof) : 1.0;
      ParameterEstimate wide = e;
      for (double* end : {&wide.ci_low, &wide.ci_high, &wide.t_low, &wide.t_high})
        *end = e.value + inflate * (*end - e.value);
      const double zt = IntervalZ(wide, *r.diff, r.paper_se.value_or(0.0), q, &r.z_from_student_t);
      if (std::isfinite(zt)) r.z = StudentTToNormal(zt, e.dof);
    }
    if (r.z) r.p_value = ChiSquareSurvival(*r.z * *r.z, 1);
    if (!r.paper) r.verdict = "no paper value";
    else if (has_z && !r.z) r.verdict = "not identifiable";
    else if (!has_z) r.verdict = "no paper SE";
    else r.verdict = VerdictForZ(*r.z, NormalQuantile(0.5 * (1 + s.confidence)),
                                 NormalQuantile(0.5 * (1 + options.tension_confidence)));
  }
  // An estimate from a fit that did not converge or cannot identify it is
  // no number to stand behind: the table shows n/a (FullReport has the rest).
  if (r.verdict == "not converged" || r.verdict == "not identifiable") {
    r.value.reset();
    r.se.reset();
    r.ci_low.reset();
    r.ci_high.reset();
    r.ci_low_open = r.ci_high_open = false;
    r.diff.reset();
    r.z.reset();
    r.p_value.reset();
  }
  return r;
}

// The parameters the user held (fit --fix): a row at the value each was held
// at, with no SE, no z and no place in the joint test.
ParameterComparison UserFixedRowOf(const LawFit& f, const std::string& name, double v, const PaperConstants& paper) {
  ParameterComparison r;
  r.name = name + f.param_suffix;
  r.law = f.law;
  r.n = f.summary.n;
  r.value = v;
  if (const auto* pc = paper.Find(r.name)) {
    r.paper = pc->value;
    r.paper_se = pc->se;
    r.paper_source = pc->source;
    r.diff = v - pc->value;
  }
  r.verdict = "fixed (--fix)";
  return r;
}

}  // namespace

ComparisonTable Compare(const std::vector<LawFit>& fits, const PaperConstants& paper,
                        const ComparisonOptions& options, const std::string& provenance) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ComparisonOptions: " + why);
  ComparisonTable t;
  t.provenance = provenance;
  t.paper_path = DataPathText(paper.path);  // "data/paper/constants.csv", not this machine's path
  t.misfit_p = options.misfit_p;
  std::vector<Slot> slots;  // beside t.parameters
  for (const auto& f : fits) {
    const FitSummary& s = f.summary;
    const FitRecord rec = RecordOf(f, options);
    t.fits.push_back(rec);

    for (const auto& e : s.parameters) {
      bool fixed = false;
      for (const auto& x : f.fixed) fixed = fixed || x == e.name;
      if (fixed) continue;
      t.parameters.push_back(RowOf(f, e, rec, paper, options));
      slots.push_back({&f, static_cast<int>(&e - s.parameters.data())});
    }
    for (const auto& [name, v] : f.user_fixed) {
      t.parameters.push_back(UserFixedRowOf(f, name, v, paper));
      slots.push_back({&f, -1});
    }
  }
  const double conf = fits.empty() ? 0.95 : fits.front().summary.confidence;
  t.confidence = conf;
  HolmAdjust(t.parameters, options, conf);
  t.joint = JointTestOf(t.parameters, slots, options, conf);
  return t;
}

namespace {

// "[a, b]" with enough digits that the ends differ (never "[0.812, 0.812]"),
// and -inf/inf for open ends.
std::string IntervalText(const ParameterComparison& r, bool unicode) {
  if (!((r.ci_low || r.ci_low_open) && (r.ci_high || r.ci_high_open))) return unicode ? "n/a" : "";
  const char* inf = unicode ? "∞" : "inf";
  for (int prec = 4; prec <= 17; ++prec) {
    const std::string lo = r.ci_low ? Num(r.ci_low, prec) : std::string("-") + inf;
    const std::string hi = r.ci_high ? Num(r.ci_high, prec) : std::string(inf);
    if (lo != hi || prec == 17) return "[" + lo + ", " + hi + "]";
  }
  return "";
}

std::string JointText(const JointTest& j) {
  char b[400];
  if (!j.chi2) {
    std::snprintf(b, sizeof b, "Joint test of the %d constants with a z: %s.", j.k, j.verdict.c_str());
    return b;
  }
  std::snprintf(b, sizeof b,
                "Joint test of the %d constants with a z (their joint covariance plus the paper's SEs): "
                "chi2 = %.3g on %d dof, p = %.2g: %s. By chance alone %.2g of %d verdicts would read "
                "other than \"agrees\" (at least one in %.0f%% of tables).",
                j.k, *j.chi2, j.k, *j.p, j.verdict.c_str(), j.expected_non_agree, j.k, 100 * j.p_any_non_agree);
  return b;
}

std::string Flags(const ParameterComparison& r) {
  std::string f;
  if (r.ci_low_open) f += " open below";
  if (r.ci_high_open) f += " open above";
  return f;
}

std::string Join(const std::vector<std::string>& v) {
  std::string w;
  for (std::size_t k = 0; k < v.size(); ++k) w += (k ? "; " : "") + v[k];
  return w.empty() ? std::string("-") : w;
}

std::string JsonStrList(const std::vector<std::string>& v) {
  std::string o = "[";
  for (std::size_t k = 0; k < v.size(); ++k) o += (k ? ", " : "") + JsonStr(v[k]);
  return o + "]";
}

std::string JsonMatrix(const Eigen::MatrixXd& m) {
  std::string o = "[";
  for (Eigen::Index a = 0; a < m.rows(); ++a) {
    o += a ? ", [" : "[";
    for (Eigen::Index b = 0; b < m.cols(); ++b) o += (b ? ", " : "") + JsonNum(m(a, b));
    o += "]";
  }
  return o + "]";
}

}  // namespace

std::string ComparisonTable::Markdown() const {
  std::ostringstream o;
  o << "## Fitted constants vs Macaulay & Rognon\n\n";
  o << "| law | parameter | fitted ± SE | " << format::Sig(100 * confidence, 4) << "% CI | paper ± SE | difference | z | verdict | Holm |\n";
  o << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : parameters) {
    std::string ci = IntervalText(r, true);
    if (ci != "n/a") ci += " " + r.ci_method + Flags(r);
    std::string pap = "n/a";
    if (r.paper) pap = Num(r.paper) + " ± " + (r.paper_se ? Num(r.paper_se) : std::string("?"));
    o << "| " << Cell(r.law) << " | " << Cell(r.name) << " | " << Num(r.value) << " ± "
      << Num(r.se) << " | " << ci << " | " << pap << " | " << SignedNum(r.diff, "%+.3g") << " | "
      << SignedNum(r.z, "%+.2f") << (r.z_from_student_t ? " (t side)" : "") << " | " << r.verdict
      << (r.misfit ? " (law misfits)" : "") << " | " << (r.verdict_holm.empty() ? "-" : r.verdict_holm) << " |\n";
  }
  o << "\n" << JointText(joint) << "\n";
  o << "\n### Law adequacy\n\n| law | n | dof | chi2/dof | p | intrinsic scatter [95% CI] | reading |\n"
       "|---|---|---|---|---|---|---|\n";
  for (const auto& f : fits) {
    const Adequacy& a = f.adequacy;
    std::string sc = "n/a";
    if (a.scatter_computed)
      sc = Num(100 * a.scatter, 2) + "% [" + Num(100 * a.scatter_low, 2) + ", " +
           (a.scatter_high_open ? ">" : "") + Num(100 * a.scatter_high, 2) + "]%";
    std::string reading = !a.assessed ? Cell(a.Text())
                          : f.misfit ? "misfit (p < " + format::Sig(misfit_p) + "): its z use the covariance scaled by chi2/dof = " +
                                           Num(f.chi2_dof)
                                     : "describes the points within their SEs";
    if (a.assessed && a.scatter_computed && !f.misfit && a.scatter_low > 0) reading = "scatter beyond the SEs, not a misfit at p = " + format::Sig(misfit_p);
    o << "| " << Cell(f.law) << " | " << f.n << " | " << (f.n - f.p) << " | " << Num(f.chi2_dof) << " | "
      << (a.assessed ? Num(a.p, 2) : std::string("n/a")) << " | " << sc << " | " << Cell(reading) << " |\n";
  }
  o << "\n| fit | n | p | chi2/dof | chi2 p-value | converged | identifiable | data | warnings | notes |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& f : fits) {
    o << "| " << Cell(f.law) << " | " << f.n << " | " << f.p << " | " << Num(f.chi2_dof) << " | "
      << (f.chi2_p ? Num(f.chi2_p, 2) + (f.misfit ? " MISFIT" : "") : std::string("n/a"))
      << " | " << (f.converged ? "yes" : "no") << " | " << (f.identifiable ? "yes" : "no") << " | "
      << Cell(f.provenance.empty() ? "-" : f.provenance) << " | " << Cell(Join(f.warnings))
      << " | " << Cell(Join(f.notes)) << " |\n";
  }
  bool any_outlier = false;
  for (const auto& f : fits) any_outlier = any_outlier || !f.outliers.empty();
  if (any_outlier) {
    o << "\nResiduals beyond the outlier limit:\n";
    for (const auto& f : fits) {
      constexpr std::size_t kShown = 8;  // all of them are in comparison.json and residuals.csv
      for (std::size_t k = 0; k < f.outliers.size() && k < kShown; ++k)
        o << "- " << f.law << ": " << f.outliers[k] << "\n";
      if (f.outliers.size() > kShown)
        o << "- " << f.law << ": " << f.outliers.size() - kShown << " more (residuals.csv)\n";
    }
  }
  if (!notes.empty()) {
    o << "\nNotes:\n";
    for (const auto& n : notes) o << "- " << n << "\n";
  }
  o << "\nVerdict from the printed interval: t = (fitted - paper)/sqrt((w/q)^2 + paper SE^2), w the "
       "CI half-width facing the paper value (the Student-t side where the profile is open: \"t side\"), "
       "q its t quantile on the interval's dof; z is the normal deviate with t's tail probability; agrees "
       "|z| <= 1.96 (the paper value in the CI when it has no SE), tension |z| <= 2.97 (99.7%), disagrees "
       "beyond. Holm: the same verdict on Holm's step-down adjusted p over every constant with a z. "
       "Law adequacy: the chi2 test of each law (misfit: p < 0.001; a staged law's chi2 counts its "
       "upstream fit's uncertainty; with *_se_dof columns p allows for the SEs' own dof) and the fractional scatter the law leaves beyond the SEs "
       "(Paule-Mandel estimate, Q-profile interval). ∞: a profile end that did not close.\n";
  if (!settings.empty()) {
    o << "Settings:";
    for (const auto& [k, v] : settings) o << " " << k << "=" << v << ";";
    o << "\n";
  }
  o << "Data: " << (provenance.empty() ? "(not recorded)" : provenance) << "\n";
  o << "Paper constants: " << paper_path << "\n";
  return o.str();
}

std::string ComparisonTable::Csv() const {
  std::ostringstream o;
  o << "name,law,value,se,ci_low,ci_high,ci_method,paper,paper_se,diff,z,verdict,n,chi2_dof,"
       "paper_source,ci_low_open,ci_high_open,dof,misfit,start,lower,upper,p_value,p_holm,verdict_holm,"
       "z_from_student_t\n";
  for (const auto& r : parameters) {
    o << CsvStr(r.name) << "," << CsvStr(r.law) << "," << CsvNum(r.value) << "," << CsvNum(r.se)
      << "," << (r.ci_low_open && !r.ci_low ? "-inf" : CsvNum(r.ci_low)) << ","
      << (r.ci_high_open && !r.ci_high ? "inf" : CsvNum(r.ci_high)) << "," << r.ci_method << ","
      << CsvNum(r.paper) << "," << CsvNum(r.paper_se) << "," << CsvNum(r.diff) << ","
      << CsvNum(r.z) << "," << CsvStr(r.verdict) << "," << r.n << "," << CsvNum(r.chi2_dof)
      << "," << CsvStr(r.paper_source) << "," << r.ci_low_open << "," << r.ci_high_open << ","
      << CsvNum(r.dof) << "," << r.misfit << "," << CsvNum(r.start) << "," << CsvNum(r.lower)
      << "," << CsvNum(r.upper) << "," << CsvNum(r.p_value) << "," << CsvNum(r.p_holm) << ","
      << CsvStr(r.verdict_holm) << "," << r.z_from_student_t << "\n";
  }
  return o.str();
}

std::string ComparisonTable::CovarianceCsv() const {
  std::ostringstream o;
  o << "law,row,column,covariance,correlation\n";
  for (const auto& f : fits)
    for (std::size_t a = 0; a < f.parameter_names.size(); ++a)
      for (std::size_t b = 0; b < f.parameter_names.size(); ++b) {
        const bool in = Eigen::Index(a) < f.covariance.rows() && Eigen::Index(b) < f.covariance.cols();
        o << CsvStr(f.law) << "," << CsvStr(f.parameter_names[a]) << "," << CsvStr(f.parameter_names[b])
          << "," << (in ? CsvNum(Finite(f.covariance(a, b))) : "") << ","
          << (in && f.correlation.rows() == f.covariance.rows() ? CsvNum(Finite(f.correlation(a, b))) : "")
          << "\n";
      }
  return o.str();
}

std::string ComparisonTable::ResidualsCsv() const {
  std::ostringstream o;
  o << "law,source,I,C,K,aux,y,model,sigma,residual,standardized\n";
  for (const auto& f : fits)
    for (const auto& r : f.residuals)
      o << CsvStr(f.law) << "," << CsvStr(r.source) << "," << CsvNum(r.I) << "," << CsvNum(r.C) << ","
        << CsvNum(r.K) << "," << CsvNum(r.aux) << "," << CsvNum(r.y) << "," << CsvNum(r.model) << ","
        << CsvNum(r.sigma) << "," << CsvNum(r.residual) << "," << CsvNum(Finite(r.standardized)) << "\n";
  return o.str();
}

std::string ComparisonTable::Json() const {
  std::ostringstream o;
  o << "{\n  \"settings\": {";
  for (std::size_t k = 0; k < settings.size(); ++k)
    o << (k ? ", " : "") << JsonStr(settings[k].first) << ": " << JsonStr(settings[k].second);
  o << "},\n  \"parameters\": [";
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    const auto& r = parameters[k];
    o << (k ? "," : "") << "\n    {\"name\": " << JsonStr(r.name) << ", \"law\": " << JsonStr(r.law)
      << ", \"value\": " << JsonNum(r.value) << ", \"se\": " << JsonNum(r.se) << ", \"ci95\": ";
    if ((r.ci_low || r.ci_low_open) && (r.ci_high || r.ci_high_open))
      o << "[" << JsonNum(r.ci_low) << ", " << JsonNum(r.ci_high) << "]";
    else
      o << "null";
    o << ", \"ci_low_open\": " << (r.ci_low_open ? "true" : "false")
      << ", \"ci_high_open\": " << (r.ci_high_open ? "true" : "false")
      << ", \"ci_method\": " << JsonStr(r.ci_method) << ", \"dof\": " << JsonNum(r.dof)
      << ", \"paper\": " << JsonNum(r.paper) << ", \"paper_se\": " << JsonNum(r.paper_se)
      << ", \"diff\": " << JsonNum(r.diff) << ", \"z\": " << JsonNum(r.z)
      << ", \"verdict\": " << JsonStr(r.verdict) << ", \"misfit\": " << (r.misfit ? "true" : "false")
      << ", \"start\": " << JsonNum(r.start) << ", \"bounds\": [" << JsonNum(r.lower) << ", "
      << JsonNum(r.upper) << "], \"p_value\": " << JsonNum(r.p_value) << ", \"p_holm\": " << JsonNum(r.p_holm)
      << ", \"verdict_holm\": " << JsonStr(r.verdict_holm)
      << ", \"z_from_student_t\": " << (r.z_from_student_t ? "true" : "false") << "}";
  }
  o << "\n  ],\n  \"fits\": [";
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const auto& f = fits[k];
    o << (k ? "," : "") << "\n    {\"law\": " << JsonStr(f.law) << ", \"n\": " << f.n
      << ", \"p\": " << f.p << ", \"dof\": " << (f.n - f.p) << ", \"chi2\": " << JsonNum(f.chi2)
      << ", \"chi2_dof\": " << JsonNum(f.chi2_dof) << ", \"chi2_p\": " << JsonNum(f.chi2_p)
      << ", \"misfit\": " << (f.misfit ? "true" : "false") << ", \"s2\": " << JsonNum(f.s2)
      << ", \"aic\": " << JsonNum(f.aic) << ", \"bic\": " << JsonNum(f.bic)
      << ", \"weighted\": " << (f.weighted ? "true" : "false")
      << ", \"covariance_method\": " << JsonStr(f.covariance_method)
      << ", \"converged\": " << (f.converged ? "true" : "false")
      << ", \"identifiable\": " << (f.identifiable ? "true" : "false")
      << ", \"parameters\": " << JsonStrList(f.parameter_names)
      << ", \"covariance\": " << JsonMatrix(f.covariance)
      << ", \"correlation\": " << JsonMatrix(f.correlation) << ", \"fixed\": {";
    for (std::size_t w = 0; w < f.fixed.size(); ++w)
      o << (w ? ", " : "") << JsonStr(f.fixed[w].first) << ": " << JsonNum(f.fixed[w].second);
    o << "}, \"outliers\": " << JsonStrList(f.outliers) << ", \"warnings\": " << JsonStrList(f.warnings)
      << ", \"notes\": " << JsonStrList(f.notes) << ", \"provenance\": " << JsonStr(f.provenance)
      << ", \"chi2_conditional\": " << JsonNum(f.chi2_conditional) << ", \"adequacy\": {\"assessed\": "
      << (f.adequacy.assessed ? "true" : "false") << ", \"p\": " << JsonNum(f.adequacy.p)
      << ", \"scatter\": " << JsonNum(f.adequacy.scatter) << ", \"scatter_ci\": [" << JsonNum(f.adequacy.scatter_low)
      << ", " << JsonNum(f.adequacy.scatter_high) << "], \"scatter_high_open\": "
      << (f.adequacy.scatter_high_open ? "true" : "false") << ", \"text\": " << JsonStr(f.adequacy.Text()) << "}}";
  }
  o << "\n  ],\n  \"joint\": {\"k\": " << joint.k << ", \"names\": " << JsonStrList(joint.names)
    << ", \"chi2\": " << JsonNum(joint.chi2) << ", \"p\": " << JsonNum(joint.p) << ", \"verdict\": "
    << JsonStr(joint.verdict) << ", \"expected_non_agree\": " << JsonNum(joint.expected_non_agree)
    << ", \"p_any_non_agree\": " << JsonNum(joint.p_any_non_agree) << "}";
  o << ",\n  \"notes\": " << JsonStrList(notes) << ",\n  \"provenance\": " << JsonStr(provenance)
    << ",\n  \"paper_file\": " << JsonStr(paper_path) << "\n}\n";
  return o.str();
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  std::string tmp_name = ".";
  tmp_name += target.filename().string();
  tmp_name += ".tmp.";
  tmp_name += std::to_string(::getpid());
  const std::filesystem::path tmp = target.parent_path() / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::filesystem::remove(tmp);
      throw std::runtime_error("write failed: " + tmp.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path + ": " + ec.message());
  }
}

void WriteComparisonFiles(const ComparisonTable& table, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory " + dir + ": " + ec.message());
  const std::filesystem::path d(dir);
  // Render everything first, so a rendering failure leaves no files.
  const std::pair<const char*, std::string> files[] = {
      {"comparison.md", table.Markdown()},       {"comparison.csv", table.Csv()},
      {"comparison.json", table.Json()},         {"covariance.csv", table.CovarianceCsv()},
      {"residuals.csv", table.ResidualsCsv()}};
  for (const auto& [name, text] : files) WriteFileAtomically((d / name).string(), text);
}

}  // namespace granrheo::fitting
