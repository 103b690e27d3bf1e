// Coverage of the reported 95% interval, mean +- t_{0.975, se_dof} SE, on
// series whose true mean and true SE are known exactly: white noise, AR(1)
// at windows of 10-80 integrated correlation times, and a fast + slow
// mixture. Scored by coverage (how often the truth falls inside) and the
// median SE ratio, not by the rms ratio, which the SE's right tail dominates.
//
// 2000 series per case: a correct 95% interval's coverage then has binomial
// SD 0.5%, so the band [0.93, 0.975] is the 95 +- 2% widened by one SD.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dem/steady_state.hpp"

namespace gd = granrheo::dem;

namespace {

struct Component {
  double a;    // AR(1) coefficient (0: white)
  double var;  // stationary variance
};

// Exact variance of the mean of n samples of a sum of independent AR(1).
double TrueSE(std::size_t n, const std::vector<Component>& cs) {
  const double nn = static_cast<double>(n);
  double v = 0;
  for (const Component c : cs) {
    const double a = c.a;
    v += c.var * ((1 + a) / (1 - a) - 2 * a * (1 - std::pow(a, nn)) / (nn * (1 - a) * (1 - a))) / nn;
  }
  return std::sqrt(v);
}

struct Score {
  double coverage = 0;        // t interval on se_dof
  double normal_coverage = 0; // +-1.96 SE, the SE taken as exact
  double median_ratio = 0;    // median SE / true SE
  double short_fraction = 0;  // flagged ShortWindow
};

Score ScoreSeries(std::size_t n, const std::vector<Component>& cs, int reps, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  const double truth = TrueSE(n, cs);
  Score s;
  std::vector<double> ratios;
  std::vector<double> x(n);
  for (int r = 0; r < reps; ++r) {
    std::fill(x.begin(), x.end(), 0.0);
    for (const Component c : cs) {
      const double sd = std::sqrt(c.var), kick = sd * std::sqrt(1 - c.a * c.a);
      double v = sd * g(rng);
      for (double& xi : x) {
        xi += v;
        v = c.a * v + kick * g(rng);
      }
    }
    const gd::Estimate e = gd::EstimateMean(x);
    s.coverage += std::abs(e.mean) <= gd::Interval95(e);
    s.normal_coverage += std::abs(e.mean) <= 1.959963984540054 * e.se;
    s.short_fraction += gd::ShortWindow(e);
    ratios.push_back(e.se / truth);
  }
  std::nth_element(ratios.begin(), ratios.begin() + reps / 2, ratios.end());
  s.median_ratio = ratios[reps / 2];
  s.coverage /= reps;
  s.normal_coverage /= reps;
  s.short_fraction /= reps;
  return s;
}

double TauInt(double a) { return (1 + a) / (2 * (1 - a)); }

}  // namespace

TEST(SeCoverage, WhiteNoise) {
  for (std::size_t n : {400, 4000}) {
    const Score s = ScoreSeries(n, {{0.0, 1.0}}, 2000, 7);
    std::printf("white n %zu: coverage %.3f (normal %.3f), median SE ratio %.3f\n", n, s.coverage,
                s.normal_coverage, s.median_ratio);
    EXPECT_GE(s.coverage, 0.93);
    EXPECT_LE(s.coverage, 0.975);
    EXPECT_NEAR(s.median_ratio, 1.0, 0.03);  // the plain max over levels gave 1.04
    EXPECT_EQ(s.short_fraction, 0.0);
  }
}

// Measured (AMD EPYC, seed 11): coverage 0.938-0.972, median SE ratio
// 0.99-1.07, where +-1.96 SE covers 0.88-0.96. The plain maximum over levels
// without the AR(1) bias correction: 0.92-0.977, median 0.84-1.08. Windows of
// 10 tau_int (5 effective samples) are flagged short in about half the series.
TEST(SeCoverage, Ar1Windows) {
  for (double a : {0.9, 0.98, 0.99}) {
    for (double w : {10.0, 20.0, 40.0, 80.0}) {
      const std::size_t n = static_cast<std::size_t>(w * TauInt(a));
      const Score s = ScoreSeries(n, {{a, 1.0}}, 2000, 11);
      std::printf("a %.2f window %2.0f tau (n %5zu): coverage %.3f (normal %.3f), median SE ratio %.3f, "
                  "short %.3f\n", a, w, n, s.coverage, s.normal_coverage, s.median_ratio, s.short_fraction);
      SCOPED_TRACE("a " + std::to_string(a) + " window " + std::to_string(w));
      EXPECT_GE(s.coverage, w >= 20 ? 0.93 : 0.915);
      EXPECT_LE(s.coverage, 0.975);
      EXPECT_GT(s.median_ratio, w >= 20 ? 0.95 : 0.88);
      EXPECT_LT(s.median_ratio, 1.08);  // conservative by at most ~6% (was 8%)
      if (w >= 40) EXPECT_LT(s.short_fraction, 0.02);
      // The SE taken as exact under-covers on short windows.
      if (w <= 20) EXPECT_LT(s.normal_coverage, s.coverage - 0.02);
    }
  }
}

// Fast noise (tau 1.5) plus a slow component (tau 49.5) with 30% of the
// variance and 90% of the long-run variance. At 20 slow tau (n 1000) the SE
// is ~18% low and covers 0.89 (the plain maximum over levels: 0.90); from 40
// slow tau on, within the band. Not fixed: a slow part this faint is seen
// only through block means of few blocks, whose AR fits are biased low.
TEST(SeCoverage, FastPlusSlowMixture) {
  for (std::size_t n : {1000, 2000, 4000}) {
    const Score s = ScoreSeries(n, {{0.5, 1.0}, {0.98, 0.3}}, 2000, 13);
    std::printf("mixture n %zu: coverage %.3f (normal %.3f), median SE ratio %.3f\n", n, s.coverage,
                s.normal_coverage, s.median_ratio);
    EXPECT_GE(s.coverage, n >= 2000 ? 0.93 : 0.885);
    EXPECT_LE(s.coverage, 0.975);
    EXPECT_GT(s.median_ratio, n >= 2000 ? 0.93 : 0.80);
  }
}

// A drift as slow as the window (AR(1) with tau_int ~ n): the SE cannot be
// known from the window; it must be flagged, and its t interval is wide.
TEST(SeCoverage, DriftAsSlowAsTheWindowIsFlagged) {
  for (std::size_t n : {400, 2000}) {
    const double a = 1 - 1.0 / static_cast<double>(n);
    const Score s = ScoreSeries(n, {{a, 1.0}}, 2000, 17);
    std::printf("drift n %zu: short %.3f, coverage %.3f (normal %.3f), median SE ratio %.3f\n", n,
                s.short_fraction, s.coverage, s.normal_coverage, s.median_ratio);
    EXPECT_GT(s.short_fraction, 0.8);
    EXPECT_GT(s.coverage, s.normal_coverage + 0.15);
  }
}
