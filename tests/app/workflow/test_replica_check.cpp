// Replica check statistics against known truths: normal replicas whose true
// SE is known, and the chi-square interval against tabulated quantiles.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/workflow/replica_check.hpp"

namespace gw = granrheo::workflow;

namespace {

// `cases` cases of `n` replicas each, values N(case, sigma); method "right"
// reports sigma, method "low" reports 0.7 sigma.
std::vector<gw::ReplicaValue> Replicas(int cases, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<gw::ReplicaValue> v;
  for (int c = 0; c < cases; ++c) {
    const double sigma = 0.01 * (1 + c % 5);
    for (int k = 0; k < n; ++k)
      v.push_back({"case" + std::to_string(c), c + sigma * g(rng), {sigma, 0.7 * sigma}});
  }
  return v;
}

gw::ReplicaCheckOptions Options() {
  gw::ReplicaCheckOptions o;
  o.methods = {"right", "low"};
  return o;
}

}  // namespace

// Pooled over 40 x 12 replicas (440 dof) the ratio is known to ~3.4% (1 SD).
TEST(ReplicaCheck, PooledRatioFindsTheLowMethodAndPassesTheRightOne) {
  const auto rows = gw::CheckReplicas(Replicas(40, 12, 1), Options());
  ASSERT_EQ(rows.size(), 41u);
  const auto& pooled = rows.back();
  EXPECT_EQ(pooled.case_key, "");
  EXPECT_EQ(pooled.dof, 440);
  EXPECT_NEAR(pooled.by_method[0].ratio, 1.0, 0.11);  // 3.2 SD
  EXPECT_EQ(pooled.by_method[0].verdict, "consistent");
  EXPECT_NEAR(pooled.by_method[1].ratio, 1 / 0.7, 0.12);
  EXPECT_EQ(pooled.by_method[1].verdict, "SE low");
  EXPECT_LT(pooled.by_method[0].low, pooled.by_method[0].ratio);
  EXPECT_GT(pooled.by_method[0].high, pooled.by_method[0].ratio);
  EXPECT_LT(pooled.by_method[0].high - pooled.by_method[0].low, 0.15);  // ~ +-1.645 x 3.4%
}

// A right SE: the 90% interval on each case's ratio covers 1 about 90% of the time.
TEST(ReplicaCheck, PerCaseIntervalsCoverAtTheirConfidence) {
  const auto rows = gw::CheckReplicas(Replicas(1000, 6, 2), Options());
  int covered = 0, cases = 0;
  for (const auto& r : rows) {
    if (r.case_key.empty()) continue;
    ++cases;
    covered += r.by_method[0].low <= 1 && 1 <= r.by_method[0].high;
  }
  ASSERT_EQ(cases, 1000);
  EXPECT_NEAR(covered / 1000.0, 0.90, 0.03);  // binomial SD ~0.95%
}

// 11 replicas: the interval is ratio * sqrt(10 / chi2), with the tabulated
// chi2(10) quantiles 18.307 (0.95) and 3.940 (0.05).
TEST(ReplicaCheck, IntervalUsesChiSquareQuantiles) {
  std::vector<gw::ReplicaValue> v;
  for (int k = 0; k < 11; ++k) v.push_back({"a", double(k), {2.0}});
  gw::ReplicaCheckOptions o;
  o.methods = {"m"};
  const auto rows = gw::CheckReplicas(v, o);
  const auto& r = rows.front();
  EXPECT_EQ(r.replicas, 11);
  EXPECT_DOUBLE_EQ(r.mean, 5.0);
  EXPECT_NEAR(r.sd, std::sqrt(11.0), 1e-12);  // sum (k - 5)^2 / 10 = 11
  EXPECT_NEAR(r.by_method[0].ratio, std::sqrt(11.0) / 2, 1e-12);
  EXPECT_NEAR(r.by_method[0].low, r.by_method[0].ratio * std::sqrt(10 / 18.307), 2e-4);
  EXPECT_NEAR(r.by_method[0].high, r.by_method[0].ratio * std::sqrt(10 / 3.940), 2e-4);
}

TEST(ReplicaCheck, SingleReplicasAreSkippedAndBadInputNamed) {
  gw::ReplicaCheckOptions o;
  o.methods = {"m"};
  const auto rows = gw::CheckReplicas({{"a", 1, {0.1}}, {"b", 1, {0.1}}, {"b", 2, {0.1}}}, o);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].case_key, "b");
  EXPECT_THROW(gw::CheckReplicas({{"a", 1, {0.1, 0.2}}}, o), std::invalid_argument);
  std::string why = "untouched";
  EXPECT_TRUE(o.IsValid(&why));
  EXPECT_EQ(why, "untouched");
  o.methods.clear();
  EXPECT_FALSE(o.IsValid(nullptr));
  ASSERT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "methods: at least one SE method is needed");
  EXPECT_THROW(gw::CheckReplicas({}, o), std::invalid_argument);
}

// SEs that are estimates (SE^2 = sigma^2 chi2_4 / 4 per run, unbiased for
// sigma^2, as a run with few effective samples reports): the 90% interval on
// the ratio must still hold the true ratio 1 about 90% of the time. Taking
// rms(SE) as exact (the chi-square interval alone) covers less.
TEST(ReplicaCheck, IntervalCarriesTheNoiseOfTheSEs) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  std::chi_squared_distribution<double> chi4(4.0);
  std::vector<gw::ReplicaValue> v;
  const int cases = 1000, n = 8;
  for (int c = 0; c < cases; ++c)
    for (int k = 0; k < n; ++k) v.push_back({"c" + std::to_string(c), g(rng), {std::sqrt(chi4(rng) / 4)}});
  gw::ReplicaCheckOptions o;
  o.methods = {"estimated"};
  const auto rows = gw::CheckReplicas(v, o);
  int covered = 0, covered_chi2 = 0;
  for (const auto& r : rows) {
    if (r.case_key.empty()) continue;
    const auto& m = r.by_method[0];
    EXPECT_TRUE(std::isfinite(m.se_dof)) << r.case_key;
    covered += m.low <= 1 && 1 <= m.high;
    // The chi-square-only interval on n - 1 dof (tabulated chi2(7): 14.067, 2.167).
    covered_chi2 += m.ratio * std::sqrt(7 / 14.067) <= 1 && 1 <= m.ratio * std::sqrt(7 / 2.167);
  }
  std::printf("coverage of the true ratio: %.3f with the SEs' noise, %.3f without\n", covered / double(cases),
              covered_chi2 / double(cases));
  EXPECT_NEAR(covered / double(cases), 0.90, 0.03);
  EXPECT_LT(covered_chi2, covered);
}

// A case with a NaN SE adds neither to the pooled sum nor to its dof: the
// pooled ratio is the other case's.
TEST(ReplicaCheck, NanSeCasesAreLeftOutOfThePooledDof) {
  std::vector<gw::ReplicaValue> v;
  for (int k = 0; k < 5; ++k) v.push_back({"a", double(k), {1.0}});
  for (int k = 0; k < 9; ++k) v.push_back({"b", 3.0 * k, {k == 4 ? NAN : 1.0}});
  gw::ReplicaCheckOptions o;
  o.methods = {"m"};
  const auto rows = gw::CheckReplicas(v, o);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].by_method[0].verdict, "n/a");
  EXPECT_NEAR(rows[2].by_method[0].ratio, rows[0].by_method[0].ratio, 1e-12);
  EXPECT_NEAR(rows[2].by_method[0].low, rows[0].by_method[0].low, 1e-9);
}

// Leave-one-out coverage: 0.95 with the right SE, far below with 0.7 of it.
TEST(ReplicaCheck, CoverageScoresTheIntervalsOfEachRun) {
  const auto rows = gw::CheckReplicas(Replicas(200, 12, 3), Options());
  const auto& pooled = rows.back();
  ASSERT_TRUE(pooled.case_key.empty());
  std::printf("pooled coverage: right %.3f, low %.3f over %d runs\n", pooled.by_method[0].coverage,
              pooled.by_method[1].coverage, pooled.by_method[0].covered_runs);
  EXPECT_EQ(pooled.by_method[0].covered_runs, 2400);
  EXPECT_NEAR(pooled.by_method[0].coverage, 0.95, 0.015);
  EXPECT_LT(pooled.by_method[1].coverage, 0.88);
}
