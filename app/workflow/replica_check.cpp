#include "app/workflow/replica_check.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "fitting/statistics.hpp"

namespace granrheo::workflow {

namespace {

using fitting::FQuantile;  // the project's one set of quantiles (fitting/statistics.hpp)

ReplicaRatio Ratio(double sd, double rms_se, double dof, double se_dof, const ReplicaCheckOptions& o) {
  ReplicaRatio r;
  r.rms_se = rms_se;
  r.se_dof = se_dof;
  if (!(rms_se > 0) || !(dof >= 1) || !(se_dof > 0)) {
    r.verdict = "n/a";
    return r;
  }
  r.ratio = sd / rms_se;
  const double tail = 0.5 * (1 - o.confidence);
  // ratio^2 / true^2 ~ F(dof, se_dof): the true ratio lies in
  // [ratio / sqrt(F_{1-tail}), ratio / sqrt(F_{tail})].
  r.low = r.ratio / std::sqrt(FQuantile(1 - tail, dof, se_dof));
  r.high = r.ratio / std::sqrt(FQuantile(tail, dof, se_dof));
  if (r.low > 1 / (1 - o.tolerance)) r.verdict = "SE low";
  else if (r.high < 1 / (1 + o.tolerance)) r.verdict = "SE high";
  else r.verdict = "consistent";
  return r;
}

// rms(SE) over a case's replicas, and the dof of its square (moment
// matched: mean(SE^2) ~ E chi2_nu / nu with nu = 2 mean^2 / var(mean)).
// NaN rms when any replica's SE of this method is not finite.
struct SeSpread {
  double rms = NAN, dof = INFINITY;
};

SeSpread SpreadOfSe(const std::vector<const ReplicaValue*>& g, std::size_t m) {
  SeSpread out;
  const double n = static_cast<double>(g.size());
  double s2 = 0, s4 = 0;
  for (const auto* v : g) {
    if (!std::isfinite(v->se[m])) return out;
    s2 += v->se[m] * v->se[m];
    s4 += std::pow(v->se[m], 4);
  }
  const double mean = s2 / n, var = (s4 / n - mean * mean) * n / (n - 1);  // of one SE^2
  out.rms = std::sqrt(mean);
  if (var > 1e-12 * mean * mean) out.dof = 2 * mean * mean / (var / n);
  return out;
}

// Leave-one-out coverage of method m's intervals (see ReplicaRatio).
void ScoreCoverage(const std::vector<const ReplicaValue*>& g, std::size_t m, ReplicaRatio* r) {
  const std::size_t n = g.size();
  if (n < 3) return;
  int covered = 0, scored = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0, ss = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i) sum += g[j]->value;
    const double mean = sum / (n - 1);
    for (std::size_t j = 0; j < n; ++j)
      if (j != i) ss += (g[j]->value - mean) * (g[j]->value - mean);
    const double var_mean = ss / (n - 2) / (n - 1);
    const double se = g[i]->se[m];
    if (!std::isfinite(se)) continue;
    ++scored;
    covered += std::fabs(g[i]->value - mean) <= 1.959963984540054 * std::sqrt(se * se + var_mean);
  }
  r->covered_runs = scored;
  r->coverage = scored > 0 ? double(covered) / scored : NAN;
}

}  // namespace

bool ReplicaCheckOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  if (methods.empty()) return fail("methods: at least one SE method is needed");
  if (!(confidence > 0 && confidence < 1)) return fail("confidence: must be in (0, 1)");
  if (!(tolerance > 0 && tolerance < 1)) return fail("tolerance: must be in (0, 1)");
  return true;
}

std::vector<ReplicaRow> CheckReplicas(const std::vector<ReplicaValue>& values,
                                      const ReplicaCheckOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw std::invalid_argument("ReplicaCheckOptions::" + why);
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
  std::vector<double> pooled_dof(M, 0.0), pooled_num(M, 0.0);  // sum (n-1), sum (n-1) sd^2 / rms_se^2
  std::vector<double> pooled_inv_se_dof(M, 0.0);               // sum (n-1)^2 / se_dof
  std::vector<int> pooled_covered(M, 0), pooled_scored(M, 0);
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
      const SeSpread se = SpreadOfSe(g, m);
      ReplicaRatio r = Ratio(row.sd, se.rms, row.dof, se.dof, options);
      ScoreCoverage(g, m, &r);
      if (se.rms > 0 && std::isfinite(se.rms)) {
        pooled_num[m] += row.dof * row.sd * row.sd / (se.rms * se.rms);
        pooled_dof[m] += row.dof;
        pooled_inv_se_dof[m] += row.dof * row.dof / se.dof;
        pooled_covered[m] += r.covered_runs > 0 ? static_cast<int>(std::lround(r.coverage * r.covered_runs)) : 0;
        pooled_scored[m] += r.covered_runs;
      }
      row.by_method.push_back(r);
    }
    rows.push_back(std::move(row));
  }
  double any_dof = 0;
  for (double d : pooled_dof) any_dof = std::max(any_dof, d);
  if (any_dof > 0) {
    ReplicaRow pooled;
    pooled.dof = any_dof;
    for (const auto& r : rows) pooled.replicas += r.replicas;
    for (std::size_t m = 0; m < M; ++m) {
      // Expressed as a ratio with rms_se = 1: sd is the pooled ratio itself.
      const double D = pooled_dof[m];
      const double se_dof = pooled_inv_se_dof[m] > 0 ? D * D / pooled_inv_se_dof[m] : INFINITY;
      ReplicaRatio r = D > 0 ? Ratio(std::sqrt(pooled_num[m] / D), 1.0, D, se_dof, options) : ReplicaRatio{};
      if (!(D > 0)) r.verdict = "n/a";
      r.rms_se = NAN;
      r.covered_runs = pooled_scored[m];
      r.coverage = pooled_scored[m] > 0 ? double(pooled_covered[m]) / pooled_scored[m] : NAN;
      pooled.by_method.push_back(r);
    }
    pooled.mean = pooled.sd = NAN;
    rows.push_back(std::move(pooled));
  }
  return rows;
}

}  // namespace granrheo::workflow
