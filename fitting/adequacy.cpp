#include "fitting/adequacy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fitting/statistics.hpp"

namespace granrheo::fitting {
namespace {

// A relative scatter of 1000% is no description; the search stops there.
constexpr double kScatterMax = 10.0;

struct Root {
  bool ok = false;    // a crossing was found (or s = 0 already satisfies it)
  bool open = false;  // still above the target at kScatterMax
  double s = 0;
  std::string why;
};

// The s >= 0 with chi2_at(s) = target, chi2_at decreasing in s; chi2_0 =
// chi2_at(0) is the fit's own. Bracketed by doubling, refined by bisection
// in log s to 1e-4 relative.
Root Solve(double chi2_0, double target, const ScatterChi2& chi2_at) {
  Root r;
  if (chi2_0 <= target) {
    r.ok = true;
    return r;
  }
  double lo = 0, hi = 1e-4;
  for (;; hi *= 2) {
    const auto c = chi2_at(hi);
    if (!c) {
      r.why = "refit failed at scatter " + std::to_string(hi);
      return r;
    }
    if (*c <= target) break;
    lo = hi;
    if (hi >= kScatterMax) {
      r.ok = r.open = true;
      r.s = kScatterMax;
      return r;
    }
  }
  if (lo == 0) lo = hi / 2;  // chi2_at(hi) <= target already at the first step
  for (int it = 0; it < 60 && hi / lo > 1 + 1e-4; ++it) {
    const double mid = std::sqrt(lo * hi);
    const auto c = chi2_at(mid);
    if (!c) {
      r.why = "refit failed at scatter " + std::to_string(mid);
      return r;
    }
    (*c > target ? lo : hi) = mid;
  }
  r.ok = true;
  r.s = std::sqrt(lo * hi);
  return r;
}

std::string Pct(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2g%%", 100 * s);
  return b;
}

}  // namespace

double MisfitPValue(const std::vector<double>& residuals, int dof, const std::vector<double>& nu) {
  double x = 0;
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    const double r = residuals[i];
    const bool estimated = i < nu.size() && std::isfinite(nu[i]);
    // t_nu -> the normal deviate of the same tail probability.
    const double u = estimated ? StudentTToNormal(r, nu[i]) : r;
    x += u * u;
  }
  return ChiSquareSurvival(x, dof);
}

Adequacy AssessAdequacy(double chi2, int dof, const ScatterChi2& chi2_at, double confidence,
                        const std::vector<double>& residuals, const std::vector<double>& sigma_dof) {
  Adequacy a;
  a.confidence = confidence;
  a.chi2 = chi2;
  a.dof = dof;
  if (dof <= 0 || !std::isfinite(chi2)) {
    a.note = dof <= 0 ? "no dof left" : "chi2 not finite";
    return a;
  }
  a.assessed = true;
  bool estimated = false;
  for (double v : sigma_dof) estimated = estimated || std::isfinite(v);
  a.p = estimated && residuals.size() == sigma_dof.size() ? MisfitPValue(residuals, dof, sigma_dof)
                                                          : ChiSquareSurvival(chi2, dof);
  if (estimated) a.note = "p allows for the SEs' own dof (t_nu residuals)";
  if (!chi2_at) return a;
  const double q_hi = ChiSquareQuantile(0.5 * (1 + confidence), dof);
  const double q_lo = ChiSquareQuantile(0.5 * (1 - confidence), dof);
  const Root est = Solve(chi2, dof, chi2_at);
  const Root low = Solve(chi2, q_hi, chi2_at);
  const Root high = Solve(chi2, q_lo, chi2_at);
  for (const Root* r : {&est, &low, &high})
    if (!r->ok) {
      a.note += (a.note.empty() ? "" : "; ") + std::string("intrinsic scatter not computed: ") + r->why;
      return a;
    }
  a.scatter_computed = true;
  a.scatter = est.s;
  a.scatter_low = low.s;
  a.scatter_high = high.s;
  a.scatter_high_open = high.open;
  if (chi2 < q_lo)
    a.note += std::string(a.note.empty() ? "" : "; ") + "the points scatter less than their SEs say (chi2 below its " +
              Pct(0.5 * (1 - confidence)) + " quantile)";
  return a;
}

std::string Adequacy::Text() const {
  if (!assessed) return note.empty() ? std::string("not assessed") : "not assessed: " + note;
  char b[160];
  std::snprintf(b, sizeof b, "chi2/dof %.3g on %d dof, p = %.2g", chi2 / dof, dof, p);
  std::string out;
  if (!scatter_computed) {
    out = std::string(b);
  } else if (scatter_low > 0) {
    out = "the law leaves " + Pct(scatter) + " [" + Pct(scatter_low) + ", " +
          (scatter_high_open ? std::string(">") + Pct(scatter_high) : Pct(scatter_high)) +
          "] scatter beyond the SEs (" + b + ")";
  } else {
    out = "describes the points within their SEs: intrinsic scatter " + Pct(scatter) + " [0, " +
          Pct(scatter_high) + "] (" + b + ")";
  }
  if (!note.empty()) out += "; " + note;
  return out;
}

}  // namespace granrheo::fitting
