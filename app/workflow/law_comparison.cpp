#include "app/workflow/law_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "fitting/statistics.hpp"

namespace granrheo::workflow {

bool LawComparisonOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (reference_law.empty()) return fail("reference_law is empty");
  if (quantities.empty()) return fail("no quantities to compare");
  if (!(alarm > 0 && alarm < 1)) return fail("alarm must satisfy 0 < alarm < 1");
  if (!(match_tolerance >= 0)) return fail("match_tolerance must be >= 0");
  return true;
}

std::string AdhesionRegime(double C, double W) {
  if (C < 1 || W < 1) return "non-cohesive";
  return C < W ? "cohesive-strength" : "cohesive-energy";
}

namespace {

bool Near(double a, double b, double tol) { return std::abs(a - b) <= tol * std::max(std::abs(a), std::abs(b)); }

// chi^2 of a set of z, and what it says at the level `alarm`.
LawVerdict Pool(const std::vector<double>& z, double alarm) {
  LawVerdict v;
  v.points = static_cast<int>(z.size());
  if (z.empty()) {
    v.verdict = "n/a";
    return v;
  }
  for (double x : z) {
    v.chi2 += x * x;
    v.mean_z += x / z.size();
    v.max_abs_z = std::max(v.max_abs_z, std::abs(x));
  }
  v.p = fitting::ChiSquareSurvival(v.chi2, v.points);
  v.verdict = v.p < alarm ? "differs" : "agrees";
  return v;
}

}  // namespace

LawComparison CompareLaws(const std::vector<LawRun>& runs, const LawComparisonOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("CompareLaws: " + why);
  LawComparison out;
  std::vector<std::string> laws;  // first-seen order, reference excluded
  for (const LawRun& r : runs) {
    if (r.law == o.reference_law) continue;
    if (std::find(laws.begin(), laws.end(), r.law) == laws.end()) laws.push_back(r.law);
    const LawRun* ref = nullptr;
    for (const LawRun& c : runs)
      if (c.law == o.reference_law && c.seed == r.seed && Near(c.I, r.I, o.match_tolerance) &&
          Near(c.C, r.C, o.match_tolerance) && (!o.match_W || Near(c.W, r.W, o.match_tolerance))) {
        ref = &c;
        break;
      }
    if (!ref) {
      out.unmatched.push_back(r.source + " (" + r.law + "): no " + o.reference_law + " run at its I, C, W and seed");
      continue;
    }
    for (const std::string& q : o.quantities) {
      const auto a = r.values.find(q), b = ref->values.find(q);
      if (a == r.values.end() || b == ref->values.end()) continue;
      LawDifference d;
      d.I = r.I, d.C = r.C, d.W = r.W, d.K = r.K, d.ref_K = ref->K;
      d.seed = r.seed;
      d.regime = AdhesionRegime(r.C, r.W);
      d.law = r.law;
      d.quantity = q;
      d.value = a->second.first, d.se = a->second.second;
      d.ref_value = b->second.first, d.ref_se = b->second.second;
      const double s = std::sqrt(d.se * d.se + d.ref_se * d.ref_se);
      if (!(s > 0) || !std::isfinite(s) || !std::isfinite(d.value) || !std::isfinite(d.ref_value)) continue;
      d.z = (d.value - d.ref_value) / s;
      out.differences.push_back(d);
    }
  }
  const double per_quantity = o.alarm / static_cast<double>(o.quantities.size());  // Bonferroni
  std::set<std::string> regimes;
  for (const auto& d : out.differences) regimes.insert(d.regime);
  for (const std::string& law : laws) {
    bool any_differs = false, any = false;
    double p_min = 1;
    for (const std::string& q : o.quantities) {
      std::vector<double> z;
      for (const auto& d : out.differences)
        if (d.law == law && d.quantity == q) z.push_back(d.z);
      LawVerdict v = Pool(z, per_quantity);
      v.law = law, v.quantity = q;
      if (v.points > 0) {
        any = true;
        any_differs = any_differs || v.verdict == "differs";
        p_min = std::min(p_min, v.p);
      }
      out.verdicts.push_back(v);
      for (const std::string& reg : regimes) {
        std::vector<double> zr;
        for (const auto& d : out.differences)
          if (d.law == law && d.quantity == q && d.regime == reg) zr.push_back(d.z);
        if (zr.empty()) continue;
        LawVerdict w = Pool(zr, per_quantity);
        w.law = law, w.quantity = q, w.regime = reg;
        out.by_regime.push_back(w);
      }
    }
    LawVerdict all;
    all.law = law;
    all.p = std::min(1.0, p_min * o.quantities.size());  // Bonferroni-adjusted smallest p
    all.verdict = !any ? "n/a" : any_differs ? "differs" : "agrees";
    for (const auto& d : out.differences)
      if (d.law == law) {
        ++all.points;
        all.max_abs_z = std::max(all.max_abs_z, std::abs(d.z));
      }
    out.verdicts.push_back(all);
  }
  return out;
}

}  // namespace granrheo::workflow
