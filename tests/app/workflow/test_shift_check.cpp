// Shift check statistics against known truths: exact shifts of constructed
// replicas, the pooled shift's SE against the spread of many synthetic
// campaigns, and the power's normal approximation against its Monte Carlo.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/workflow/shift_check.hpp"

namespace gw = granrheo::workflow;

namespace {

// Case `key`: n replicas per set, values base + sd_unit * (+-1 alternating)
// in the reference set and the same plus `shift` in the new one.
void Constructed(const std::string& key, int n, double base, double sd_unit, double shift,
                 std::vector<gw::ShiftValue>* v) {
  for (int k = 0; k < n; ++k) {
    const double x = base + sd_unit * (k % 2 ? 1.0 : -1.0);
    v->push_back({key, false, x, sd_unit});
    v->push_back({key, true, x + shift, sd_unit});
  }
}

// `cases` cases of n Gaussian replicas per set (case c: mean c, sd
// 0.01 (1 + c % 3)), the new set shifted by `shift` of that sd.
std::vector<gw::ShiftValue> Synthetic(int cases, int n, double shift, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  std::vector<gw::ShiftValue> v;
  for (int c = 0; c < cases; ++c) {
    const double sd = 0.01 * (1 + c % 3);
    for (int k = 0; k < n; ++k) {
      v.push_back({"case" + std::to_string(c), false, c + sd * g(rng), sd});
      v.push_back({"case" + std::to_string(c), true, c + sd * (shift + g(rng)), sd});
    }
  }
  return v;
}

// Hedges' J at 22 dof, written out: Gamma(11) / (sqrt(11) Gamma(10.5)).
double J22() { return std::tgamma(11.0) / (std::sqrt(11.0) * std::tgamma(10.5)); }

}  // namespace

// 12 values +-1 per set: s = sqrt(24 / 22); a shift of 0.5 is 0.5 / s run SEs.
TEST(ShiftCheck, ExactShiftOfConstructedReplicas) {
  std::vector<gw::ShiftValue> v;
  Constructed("a", 12, 3.0, 1.0, 0.5, &v);
  const gw::ShiftResult r = gw::CheckShift(v, {});
  ASSERT_EQ(r.cases.size(), 1u);
  const gw::ShiftRow& c = r.cases[0];
  const double s = std::sqrt(24.0 / 22.0), raw = 0.5 / s, d = J22() * raw;
  EXPECT_NEAR(J22(), 1 - 3.0 / 87, 1e-3);
  EXPECT_EQ(c.n_ref, 12);
  EXPECT_EQ(c.n_new, 12);
  EXPECT_DOUBLE_EQ(c.mean_ref, 3.0);
  EXPECT_DOUBLE_EQ(c.mean_new, 3.5);
  EXPECT_NEAR(c.run_sd, s, 1e-12);
  EXPECT_NEAR(c.rms_se, 1.0, 1e-12);
  EXPECT_NEAR(c.shift, d, 1e-12);
  EXPECT_NEAR(c.shift_se, std::sqrt(J22() * J22() * 1.1 * (2.0 / 12 + d * d) - d * d), 1e-12);
  EXPECT_NEAR(c.t, raw / std::sqrt(2.0 / 12), 1e-12);
  EXPECT_NEAR(r.pooled.shift, d, 1e-12);  // one case: the pooled row is that case
  EXPECT_FALSE(r.pooled.pass);            // 0.46 > 0.3
  EXPECT_TRUE(c.pass);                    // t = 1.17, far inside the band
  EXPECT_FALSE(r.pass);
}

// Six cases: a shift of 0.1 s in each passes; a case shifted alone by 2.5 s
// (pooled 0.40) fails the pooled test; one of 12 cases shifted by 2 s pools
// to 0.16 and passes it, but its t = 4.9 lies beyond the Bonferroni band.
TEST(ShiftCheck, PooledLimitAndPerCaseBand) {
  const double s = std::sqrt(24.0 / 22.0);
  std::vector<gw::ShiftValue> small;
  for (int c = 0; c < 6; ++c) Constructed("c" + std::to_string(c), 12, c, 1.0, 0.1 * s, &small);
  const gw::ShiftResult ok = gw::CheckShift(small, {});
  const double j = J22(), d = 0.1 * j;
  EXPECT_NEAR(ok.pooled.shift, d, 1e-12);
  EXPECT_NEAR(ok.pooled.shift_se, std::sqrt(j * j * 1.1 * (2.0 / 12 + d * d) - d * d) / std::sqrt(6.0), 1e-12);
  EXPECT_TRUE(ok.pass);

  std::vector<gw::ShiftValue> one;
  for (int c = 0; c < 6; ++c) Constructed("c" + std::to_string(c), 12, c, 1.0, c == 0 ? 2.5 * s : 0.0, &one);
  const gw::ShiftResult pooled_fail = gw::CheckShift(one, {});
  EXPECT_NEAR(pooled_fail.pooled.shift, j * 2.5 / 6, 1e-12);  // fixed weights: the shifted case is not discounted
  EXPECT_FALSE(pooled_fail.pooled.pass);

  std::vector<gw::ShiftValue> alone;
  for (int c = 0; c < 12; ++c) Constructed("c" + std::to_string(c), 12, c, 1.0, c == 3 ? 2.0 * s : 0.0, &alone);
  const gw::ShiftResult band_fail = gw::CheckShift(alone, {});
  EXPECT_NEAR(band_fail.pooled.shift, j * 2.0 / 12, 1e-12);
  EXPECT_TRUE(band_fail.pooled.pass);
  EXPECT_FALSE(band_fail.cases[3].pass) << band_fail.cases[3].t << " band " << band_fail.cases[3].bound;
  EXPECT_GT(band_fail.cases[3].bound, 3.5);  // t_{1 - 0.01/24}(22) = 3.8
  EXPECT_LT(band_fail.cases[3].bound, 4.2);
  EXPECT_FALSE(band_fail.pass);
}

// 2000 synthetic campaigns of 6 cases x 12 + 12 Gaussian replicas, true shift
// 0.5: the pooled shift is unbiased (without Hedges' J, dividing by the
// estimated s would bias it by 3.5%, 5 of its SEs here), its reported SE
// matches its spread (the large-sample sqrt(v + d^2 / 2 nu) is 5% low at
// nu = 22), and +-1.96 SE covers 0.95 of the time.
TEST(ShiftCheck, PooledShiftAndItsSeAgainstManyCampaigns) {
  std::mt19937_64 rng(7);
  const int campaigns = 2000;
  double sum = 0, sum2 = 0, se2 = 0;
  int covered = 0;
  for (int k = 0; k < campaigns; ++k) {
    const gw::ShiftResult r = gw::CheckShift(Synthetic(6, 12, 0.5, rng), {});
    sum += r.pooled.shift, sum2 += r.pooled.shift * r.pooled.shift, se2 += r.pooled.shift_se * r.pooled.shift_se;
    covered += std::fabs(r.pooled.shift - 0.5) <= 1.96 * r.pooled.shift_se;
  }
  const double mean = sum / campaigns, sd = std::sqrt(sum2 / campaigns - mean * mean);
  EXPECT_NEAR(mean, 0.5, 3 * sd / std::sqrt(campaigns));
  EXPECT_NEAR(sd / std::sqrt(se2 / campaigns), 1.0, 0.035);
  EXPECT_NEAR(double(covered) / campaigns, 0.95, 0.015);
}

// The power of 6 cases x 12 + 12 seeds: SE at zero sqrt(J^2 1.1 / 6 / 6) =
// 0.171; a true shift at the limit fails half the time; the normal
// approximation agrees with the Monte Carlo within its noise.
TEST(ShiftCheck, PowerOfSixCornersOfTwelveSeeds) {
  const std::vector<std::pair<int, int>> counts(6, {12, 12});
  const gw::ShiftPower p = gw::PowerOfShiftCheck(counts, 0.3, 20000);
  EXPECT_NEAR(p.se_at_zero, J22() * std::sqrt(1.1 * 2.0 / 12 / 6), 1e-12);
  EXPECT_NEAR(p.false_alarm, 2 * 0.5 * std::erfc(0.3 / p.se_at_zero / std::sqrt(2.0)), 1e-9);
  EXPECT_NEAR(p.at_limit, 0.5, 0.01);
  EXPECT_GT(p.at_twice, 0.9);
  EXPECT_NEAR(p.false_alarm_mc, p.false_alarm, 0.012);
  EXPECT_NEAR(p.at_limit_mc, p.at_limit, 0.012);
  EXPECT_NEAR(p.at_twice_mc, p.at_twice, 0.02);
  EXPECT_GT(p.detect80, 0.3);
  EXPECT_LT(p.detect80, p.detect95);
  EXPECT_NEAR(p.detect80, 0.3 + 0.8416 * p.se_at_zero, 0.01);
}

TEST(ShiftCheck, RefusesBadOptionsAndCasesWithoutReplicasInBothSets) {
  gw::ShiftCheckOptions o;
  o.limit = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "limit: must be > 0");
  std::vector<gw::ShiftValue> v = {{"a", false, 1, 0.1}, {"a", false, 2, 0.1}, {"a", true, 1, 0.1}};
  EXPECT_THROW(gw::CheckShift(v, {}), std::invalid_argument);
  EXPECT_THROW(gw::PowerOfShiftCheck({{12, 1}}, 0.3), std::invalid_argument);
  EXPECT_THROW(gw::PowerOfShiftCheck({}, 0.3), std::invalid_argument);
}
