#include "app/workflow/shift_check.hpp"

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <utility>

#include "fitting/statistics.hpp"

namespace granrheo::workflow {

namespace {

struct Moments {
  int n = 0;
  double mean = 0, ss = 0;  // sum of squared deviations
};

Moments MomentsOf(const std::vector<double>& x) {
  Moments m;
  m.n = static_cast<int>(x.size());
  for (double v : x) m.mean += v;
  m.mean /= m.n;
  for (double v : x) m.ss += (v - m.mean) * (v - m.mean);
  return m;
}

// Hedges' correction J(nu): E[(mean difference) / s] = shift / J.
double HedgesJ(double nu) { return std::exp(std::lgamma(nu / 2) - std::lgamma((nu - 1) / 2)) / std::sqrt(nu / 2); }

// Variance of one case's d at a true shift `delta` (normal replicas).
double VarianceOfShift(double v, double nu, double delta) {
  const double j = HedgesJ(nu);
  return j * j * nu / (nu - 2) * (v + delta * delta) - delta * delta;
}

// One case's shift from its two sets' moments (the formulas of the header).
void FillShift(const Moments& r, const Moments& n, ShiftRow* row) {
  row->n_ref = r.n, row->n_new = n.n;
  row->mean_ref = r.mean, row->mean_new = n.mean;
  row->sd_ref = std::sqrt(r.ss / (r.n - 1)), row->sd_new = std::sqrt(n.ss / (n.n - 1));
  row->dof = r.n + n.n - 2;
  row->run_sd = std::sqrt((r.ss + n.ss) / row->dof);
  row->variance_at_zero = 1.0 / r.n + 1.0 / n.n;
  const double raw = row->run_sd > 0 ? (n.mean - r.mean) / row->run_sd : (n.mean == r.mean ? 0.0 : NAN);
  row->t = raw / std::sqrt(row->variance_at_zero);
  row->shift = HedgesJ(row->dof) * raw;
  // nu <= 2 (two runs per set): the variance is infinite.
  row->shift_se = row->dof > 2 ? std::sqrt(VarianceOfShift(row->variance_at_zero, row->dof, row->shift)) : INFINITY;
}

// The pooled row over `cases` (weights 1 / v_c).
ShiftRow Pool(const std::vector<ShiftRow>& cases) {
  ShiftRow p;
  double sw = 0, swd = 0, sw2se2 = 0, sw2v = 0;
  for (const auto& c : cases) {
    const double w = 1.0 / c.variance_at_zero;
    sw += w, swd += w * c.shift, sw2se2 += w * w * c.shift_se * c.shift_se, sw2v += w * w * c.variance_at_zero;
    p.n_ref += c.n_ref, p.n_new += c.n_new, p.dof += c.dof;
  }
  p.mean_ref = p.mean_new = p.sd_ref = p.sd_new = p.run_sd = p.rms_se = NAN;
  p.shift = swd / sw;
  p.shift_se = std::sqrt(sw2se2) / sw;
  p.variance_at_zero = sw2v / (sw * sw);
  p.t = p.shift / p.shift_se;
  return p;
}

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// P(pooled |d| >= limit) at a true shift `delta` (normal approximation).
double FailProbability(const std::vector<std::pair<int, int>>& counts, double limit, double delta) {
  double sw = 0, sw2var = 0;
  for (const auto& [nr, nn] : counts) {
    const double v = 1.0 / nr + 1.0 / nn, w = 1.0 / v;
    sw += w, sw2var += w * w * VarianceOfShift(v, nr + nn - 2, delta);
  }
  const double se = std::sqrt(sw2var) / sw;
  return NormalCdf((delta - limit) / se) + NormalCdf((-delta - limit) / se);
}

// The smallest delta >= limit with FailProbability >= p (bisection).
double Detectable(const std::vector<std::pair<int, int>>& counts, double limit, double p) {
  double lo = limit, hi = limit + 1;
  while (FailProbability(counts, limit, hi) < p) hi += 1;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (FailProbability(counts, limit, mid) < p ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

bool ShiftCheckOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  if (!(limit > 0) || !std::isfinite(limit)) return fail("limit: must be > 0");
  if (!(family_alpha > 0 && family_alpha < 1)) return fail("family_alpha: must be in (0, 1)");
  if (comparisons < 0) return fail("comparisons: must be >= 0 (0: the cases of the call)");
  return true;
}

ShiftResult CheckShift(const std::vector<ShiftValue>& values, const ShiftCheckOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw std::invalid_argument("ShiftCheckOptions::" + why);
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> ref, fresh;
  for (const auto& v : values) {
    if (!ref.count(v.case_key)) {  // both sets get every key
      order.push_back(v.case_key);
      ref[v.case_key], fresh[v.case_key];
    }
    (v.is_new ? fresh : ref)[v.case_key].push_back(v.value);
  }
  std::map<std::string, std::pair<double, int>> se2;  // sum of SE^2, count
  for (const auto& v : values) se2[v.case_key].first += v.se * v.se, ++se2[v.case_key].second;
  ShiftResult out;
  for (const auto& key : order) {
    if (ref[key].size() < 2 || fresh[key].size() < 2) continue;
    ShiftRow row;
    row.case_key = key;
    FillShift(MomentsOf(ref[key]), MomentsOf(fresh[key]), &row);
    row.rms_se = std::sqrt(se2[key].first / se2[key].second);
    out.cases.push_back(std::move(row));
  }
  if (out.cases.empty()) throw std::invalid_argument("no case has at least 2 replicas in both sets");
  const int M = options.comparisons > 0 ? options.comparisons : static_cast<int>(out.cases.size());
  for (auto& c : out.cases) {
    c.bound = fitting::StudentTQuantile(1 - options.family_alpha / (2.0 * M), c.dof);
    c.pass = std::isfinite(c.t) && std::fabs(c.t) < c.bound;
    out.pass = out.pass && c.pass;
  }
  out.pooled = Pool(out.cases);
  out.pooled.bound = options.limit;
  out.pooled.pass = std::isfinite(out.pooled.shift) && std::fabs(out.pooled.shift) < options.limit;
  out.pass = out.pass && out.pooled.pass;
  return out;
}

ShiftPower PowerOfShiftCheck(const std::vector<std::pair<int, int>>& counts, double limit, int draws,
                             std::uint64_t seed) {
  for (const auto& [nr, nn] : counts)
    if (nr < 2 || nn < 2 || nr + nn < 5)
      throw std::invalid_argument("PowerOfShiftCheck: every case needs >= 2 replicas per set, 5 in all");
  if (counts.empty()) throw std::invalid_argument("PowerOfShiftCheck: no case");
  ShiftPower p;
  double sw = 0, sw2var = 0;
  for (const auto& [nr, nn] : counts) {
    const double v = 1.0 / nr + 1.0 / nn;
    sw += 1 / v, sw2var += VarianceOfShift(v, nr + nn - 2, 0) / (v * v);
  }
  p.se_at_zero = std::sqrt(sw2var) / sw;
  p.false_alarm = FailProbability(counts, limit, 0);
  p.at_limit = FailProbability(counts, limit, limit);
  p.at_twice = FailProbability(counts, limit, 2 * limit);
  p.detect80 = Detectable(counts, limit, 0.80);
  p.detect95 = Detectable(counts, limit, 0.95);
  p.draws = draws;
  if (draws <= 0) return p;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double deltas[3] = {0, limit, 2 * limit};
  int fails[3] = {0, 0, 0};
  std::vector<double> r, n;
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < draws; ++d) {
      std::vector<ShiftRow> cases;
      for (const auto& [nr, nn] : counts) {
        r.resize(nr), n.resize(nn);
        for (auto& x : r) x = normal(rng);
        for (auto& x : n) x = deltas[k] + normal(rng);
        ShiftRow row;
        FillShift(MomentsOf(r), MomentsOf(n), &row);
        cases.push_back(row);
      }
      fails[k] += !(std::fabs(Pool(cases).shift) < limit);
    }
  p.false_alarm_mc = double(fails[0]) / draws;
  p.at_limit_mc = double(fails[1]) / draws;
  p.at_twice_mc = double(fails[2]) / draws;
  return p;
}

}  // namespace granrheo::workflow
