#include "dem/replica_check.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace granrheo::dem {

namespace {

// Chi-square quantile by bisection on the regularised lower incomplete gamma
// (series; dof up to a few thousand here). Exact enough for an interval.
double LowerGammaP(double a, double x) {
  if (x <= 0) return 0;
  if (x > a + 1) {  // continued fraction for Q, Lentz
    double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
      const double an = -i * (i - a);
      b += 2;
      d = an * d + b;
      if (std::fabs(d) < 1e-300) d = 1e-300;
      c = b + an / c;
      if (std::fabs(c) < 1e-300) c = 1e-300;
      d = 1 / d;
      const double del = d * c;
      h *= del;
      if (std::fabs(del - 1) < 1e-15) break;
    }
    return 1 - std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
  }
  double sum = 1 / a, term = sum;
  for (int n = 1; n < 100000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (term < sum * 1e-16) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double ChiSquareQuantile(double p, double dof) {
  double lo = 0, hi = dof + 50 * std::sqrt(2 * dof) + 50;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (LowerGammaP(0.5 * dof, 0.5 * mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ReplicaRatio Ratio(double sd, double rms_se, double dof, const ReplicaCheckOptions& o) {
  ReplicaRatio r;
  r.rms_se = rms_se;
  if (!(rms_se > 0) || !(dof >= 1)) {
    r.verdict = "n/a";
    return r;
  }
  r.ratio = sd / rms_se;
  const double tail = 0.5 * (1 - o.confidence);
  // (dof) sd^2 / sigma^2 ~ chi2(dof): the true sigma / rms_se lies in
  // [ratio sqrt(dof / chi2_{1-tail}), ratio sqrt(dof / chi2_{tail})].
  r.low = r.ratio * std::sqrt(dof / ChiSquareQuantile(1 - tail, dof));
  r.high = r.ratio * std::sqrt(dof / ChiSquareQuantile(tail, dof));
  if (r.low > 1 / (1 - o.tolerance)) r.verdict = "SE low";
  else if (r.high < 1 / (1 + o.tolerance)) r.verdict = "SE high";
  else r.verdict = "consistent";
  return r;
}

}  // namespace

std::string ReplicaCheckOptions::IsValid() const {
  if (methods.empty()) return "methods: at least one SE method is needed";
  if (!(confidence > 0 && confidence < 1)) return "confidence: must be in (0, 1)";
  if (!(tolerance > 0 && tolerance < 1)) return "tolerance: must be in (0, 1)";
  return "";
}

std::vector<ReplicaRow> CheckReplicas(const std::vector<ReplicaValue>& values,
                                      const ReplicaCheckOptions& options) {
  if (const std::string bad = options.IsValid(); !bad.empty())
    throw std::invalid_argument("ReplicaCheckOptions::" + bad);
  const std::size_t M = options.methods.size();
  std::vector<std::string> order;
  std::map<std::string, std::vector<const ReplicaValue*>> groups;
  for (const auto& v : values) {
    if (v.se.size() != M)
      throw std::invalid_argument("replica of case '" + v.case_key + "' has " + std::to_string(v.se.size()) +
                                  " SEs for " + std::to_string(M) + " methods");
    if (!groups.count(v.case_key)) order.push_back(v.case_key);
    groups[v.case_key].push_back(&v);
  }
  std::vector<ReplicaRow> rows;
  double pooled_dof = 0;
  std::vector<double> pooled_num(M, 0.0);  // sum (n-1) sd^2 / rms_se^2
  for (const auto& key : order) {
    const auto& g = groups[key];
    if (g.size() < 2) continue;
    ReplicaRow row;
    row.case_key = key;
    row.replicas = static_cast<int>(g.size());
    row.dof = row.replicas - 1;
    for (const auto* v : g) row.mean += v->value;
    row.mean /= row.replicas;
    double ss = 0;
    for (const auto* v : g) ss += (v->value - row.mean) * (v->value - row.mean);
    row.sd = std::sqrt(ss / row.dof);
    for (std::size_t m = 0; m < M; ++m) {
      double s2 = 0;
      for (const auto* v : g) s2 += v->se[m] * v->se[m];
      const double rms = std::sqrt(s2 / row.replicas);
      row.by_method.push_back(Ratio(row.sd, rms, row.dof, options));
      if (rms > 0) pooled_num[m] += row.dof * row.sd * row.sd / (rms * rms);
    }
    pooled_dof += row.dof;
    rows.push_back(std::move(row));
  }
  if (pooled_dof > 0) {
    ReplicaRow pooled;
    pooled.dof = pooled_dof;
    for (const auto& r : rows) pooled.replicas += r.replicas;
    for (std::size_t m = 0; m < M; ++m) {
      // Expressed as a ratio with rms_se = 1: sd is the pooled ratio itself.
      pooled.by_method.push_back(Ratio(std::sqrt(pooled_num[m] / pooled_dof), 1.0, pooled_dof, options));
      pooled.by_method.back().rms_se = NAN;
    }
    pooled.mean = pooled.sd = NAN;
    rows.push_back(std::move(pooled));
  }
  return rows;
}

}  // namespace granrheo::dem
