// The law comparison's verdict (app/workflow/law_comparison.hpp) judged by
// its false-alarm rate on laws that are the reference in disguise (every
// run drawn from the same truth with its own SE), and by its power on a law
// shifted by one SE.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "app/workflow/law_comparison.hpp"

namespace gw = granrheo::workflow;

namespace {

// Nine points spanning the regimes, four laws, four quantities; each run's
// mean is truth + N(0, se), its SE the true one. `shift_mu` moves one law's
// mu by that many of its own SEs at every point.
std::vector<gw::LawRun> Synthetic(std::mt19937_64& rng, double shift_mu = 0) {
  std::normal_distribution<double> n01(0, 1);
  const double Is[] = {0.01, 0.05, 0.3}, Cs[] = {0.5, 4, 10};
  const char* laws[] = {"constant", "dmt", "jkr", "capillary"};
  const char* qs[] = {"mu", "phi", "Z", "F"};
  std::vector<gw::LawRun> runs;
  for (double I : Is)
    for (double C : Cs)
      for (const char* law : laws) {
        gw::LawRun r;
        r.law = law;
        r.I = I, r.C = C, r.K = std::string(law) == "constant" ? 1e-3 : 2.5e-4;
        r.W = C * std::sqrt(1e-3) / I;
        r.source = std::string(law) + ".h5";
        int k = 0;
        for (const char* q : qs) {
          const double truth = 0.5 + 0.1 * k + 0.01 * C - 0.2 * I, se = 0.01 * (1 + k) * (1 + 0.3 * I);
          double v = truth + se * n01(rng);
          if (shift_mu != 0 && std::string(law) == "jkr" && std::string(q) == "mu") v += shift_mu * se;
          r.values[q] = {v, se};
          ++k;
        }
        runs.push_back(r);
      }
  return runs;
}

}  // namespace

TEST(LawComparison, RegimesAreThePapers) {
  EXPECT_EQ(gw::AdhesionRegime(0.5, 3), "non-cohesive");
  EXPECT_EQ(gw::AdhesionRegime(4, 0.4), "non-cohesive");
  EXPECT_EQ(gw::AdhesionRegime(4, 12.6), "cohesive-strength");
  EXPECT_EQ(gw::AdhesionRegime(10, 6.3), "cohesive-energy");
}

// On laws drawn from the reference's truth, a law is called different in
// about `alarm` of the trials or fewer (Bonferroni over 4 quantities is
// slightly conservative): 3 laws x 3000 trials = 9000 verdicts at alarm 0.05.
TEST(LawComparison, FalseAlarmRateOnLawsDrawnFromTheReference) {
  std::mt19937_64 rng(20261223);
  gw::LawComparisonOptions o;
  o.alarm = 0.05;
  int verdicts = 0, alarms = 0;
  for (int t = 0; t < 3000; ++t) {
    const gw::LawComparison c = gw::CompareLaws(Synthetic(rng), o);
    ASSERT_TRUE(c.unmatched.empty());
    ASSERT_EQ(c.differences.size(), 9u * 3u * 4u);
    for (const auto& v : c.verdicts)
      if (v.quantity.empty()) {
        ++verdicts;
        alarms += v.verdict == "differs";
      }
  }
  ASSERT_EQ(verdicts, 9000);
  const double rate = static_cast<double>(alarms) / verdicts;
  // Binomial SE at 0.05: 0.0023. Bonferroni on 4 independent tests: 0.049.
  EXPECT_GT(rate, 0.040) << rate;
  EXPECT_LT(rate, 0.058) << rate;
  std::printf("false-alarm rate at alarm 0.05: %.4f (%d of %d verdicts)\n", rate, alarms, verdicts);
}

// A law whose mu sits two of its SEs above the reference's at every point
// (z shifted by sqrt 2) is found: chi^2 on 9 dof with non-centrality 18 passes
// its 0.0125 level (20.96) with probability 0.72 (simulated, 20,000 draws).
TEST(LawComparison, ALawShiftedByTwoSeIsFoundAndOnlyItself) {
  std::mt19937_64 rng(7);
  gw::LawComparisonOptions o;
  o.alarm = 0.05;
  int found = 0, others = 0;
  const int trials = 1000;
  for (int t = 0; t < trials; ++t) {
    const gw::LawComparison c = gw::CompareLaws(Synthetic(rng, 2.0), o);
    for (const auto& v : c.verdicts)
      if (v.quantity.empty()) {
        if (v.law == "jkr") found += v.verdict == "differs";
        else others += v.verdict == "differs";
      }
  }
  EXPECT_GT(found, 0.66 * trials) << found;
  EXPECT_LT(found, 0.78 * trials) << found;
  EXPECT_LT(others, 0.06 * 2 * trials) << others;
  std::printf("two-SE shift of mu found in %d of %d trials; other laws called different %d of %d\n", found, trials,
              others, 2 * trials);
}

TEST(LawComparison, RunsWithoutAReferenceAtTheirPointAreListed) {
  std::mt19937_64 rng(1);
  auto runs = Synthetic(rng);
  runs[1].W *= 1.01;  // the first point's dmt run, off the grid
  const gw::LawComparison c = gw::CompareLaws(runs, {});
  ASSERT_EQ(c.unmatched.size(), 1u);
  EXPECT_NE(c.unmatched[0].find("dmt.h5 (dmt): no constant run at its I, C, W and seed"), std::string::npos)
      << c.unmatched[0];
}
