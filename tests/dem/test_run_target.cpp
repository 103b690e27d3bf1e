// SE targets (RunOptions::target_*): the two-stage rule the run loop uses
// (pilot window, then the committed window TargetWindowFactor gives) against
// stopping at the first check where the SE looks small enough, on synthetic
// AR(1) series whose mean is known exactly (0). The replica check of the
// stopped means: rms(error) / rms(reported SE) must stay near 1.
//
// The protocol mirrors dem/run.cpp: checks every kCheck samples, a pilot of
// kPilot samples, the window never past kMax. ~2 s.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "dem/run.hpp"
#include "dem/steady_state.hpp"

namespace gd = granrheo::dem;

namespace {

constexpr std::size_t kPilot = 300, kCheck = 100, kMax = 4000;

std::vector<double> Ar1(std::size_t n, double a, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(n);
  double v = g(rng) / std::sqrt(1 - a * a);
  for (auto& xi : x) {
    xi = v;
    v = a * v + g(rng);
  }
  return x;
}

gd::Estimate Head(const std::vector<double>& x, std::size_t n) {
  return gd::EstimateMean(std::span<const double>(x.data(), n));
}

struct Score {
  double ratio = 0;     // rms(mean - 0) / rms(reported SE)
  double mean_n = 0;    // average window, samples
};

// rule: true = two-stage (committed window), false = first check with
// SE <= target and >= 10 effective samples (the rule before).
Score Replicas(double a, bool two_stage, int replicas) {
  // Target: the exact SE of a 1000-sample mean (~10 effective samples at a = 0.98).
  const double target = std::sqrt(1.0 / ((1 - a) * (1 - a)) / 1000.0);
  std::mt19937_64 rng(7);
  double err2 = 0, se2 = 0, n_sum = 0;
  for (int rep = 0; rep < replicas; ++rep) {
    const auto x = Ar1(kMax, a, rng);
    std::size_t stop = kMax;
    if (two_stage) {
      const double w = gd::CommittedTargetWindow(kPilot, gd::TargetWindowFactor(Head(x, kPilot), target), kCheck);
      stop = std::min(kMax, static_cast<std::size_t>(std::ceil(w / kCheck - 1e-9)) * kCheck);
    } else {
      for (std::size_t n = kPilot; n <= kMax; n += kCheck) {
        const gd::Estimate e = Head(x, n);
        if (e.se <= target && e.effective_samples >= 10) {
          stop = n;
          break;
        }
      }
    }
    const gd::Estimate e = Head(x, stop);
    err2 += e.mean * e.mean;
    se2 += e.se * e.se;
    n_sum += static_cast<double>(stop);
  }
  return {std::sqrt(err2 / se2), n_sum / replicas};
}

}  // namespace

TEST(TargetWindowFactor, ScalesTheSEAndTheEffectiveSamplesWithTheWindow) {
  gd::Estimate e;
  e.se = 0.02;
  e.effective_samples = 40;
  EXPECT_DOUBLE_EQ(gd::TargetWindowFactor(e, 0.01), 4.0);         // SE ~ W^-1/2
  EXPECT_DOUBLE_EQ(gd::TargetWindowFactor(e, 0.04), 1.0);         // met: never shrinks
  e.effective_samples = 5;
  EXPECT_DOUBLE_EQ(gd::TargetWindowFactor(e, 0.04), 4.0);         // 20 effective samples
  EXPECT_DOUBLE_EQ(gd::TargetWindowFactor(e, 0.04, 10), 2.0);
  EXPECT_DOUBLE_EQ(gd::TargetWindowFactor(e, 0.0), 1.0);          // no target
}

// At tau ~ 50 samples the first-passage rule stops on windows whose SE came
// out low (measured 1.2-1.3); the committed window's means scatter as their
// SE says (0.98 in a 600-replica scratch run). 400 replicas: the ratio's own
// noise is ~4%.
TEST(TargetWindowFactor, TwoStageStopsOnAnSEThatPassesTheReplicaCheck) {
  const Score two = Replicas(0.98, true, 400);
  const Score first = Replicas(0.98, false, 400);
  std::printf("a = 0.98: two-stage ratio %.3f (mean window %.0f), first passage %.3f (%.0f)\n", two.ratio, two.mean_n,
              first.ratio, first.mean_n);
  EXPECT_LT(two.ratio, 1.1) << "two-stage, mean window " << two.mean_n;
  EXPECT_GT(two.ratio, 0.8) << "two-stage, mean window " << two.mean_n;
  EXPECT_GT(first.ratio, 1.15) << "first passage (the check's power), mean window " << first.mean_n;
  EXPECT_LT(two.mean_n, 0.75 * kMax) << "the target should save work";
}

// Fast decorrelation (tau ~ 1 sample): the pilot's SE is sharp, and the rule
// must not overshoot: the window is about the one the target needs (1000).
TEST(TargetWindowFactor, TwoStageWindowMatchesTheNeedOnAFastSeries) {
  const Score two = Replicas(0.5, true, 200);
  std::printf("a = 0.5: two-stage ratio %.3f (mean window %.0f)\n", two.ratio, two.mean_n);
  EXPECT_LT(two.ratio, 1.1);
  EXPECT_GT(two.mean_n, 800);
  EXPECT_LT(two.mean_n, 1400);
}

// The committed window is at least one check past the pilot: the SE that
// decided to stop is never the one reported. AR(1) a = 0.9 with a loose
// target (the exact SE of a 100-sample mean, so a third of the pilot): with
// the factor alone 13% of 1600 runs stopped at the pilot and +-1.96 SE
// covered 0.924; with the increment none stops there and it covers >= 0.93.
TEST(CommittedTargetWindow, NeverStopsAtThePilotAndCoversOnALooseTarget) {
  EXPECT_DOUBLE_EQ(gd::CommittedTargetWindow(3, 1.0, 0.5), 3.5);  // met at the pilot: one increment more
  EXPECT_DOUBLE_EQ(gd::CommittedTargetWindow(3, 2.0, 0.5), 6.0);
  EXPECT_DOUBLE_EQ(gd::CommittedTargetWindow(3, 0.5, 0.5), 3.5);  // a factor below 1 never shrinks it
  const double a = 0.9, target = std::sqrt((1 + a) / (1 - a) / 100.0);
  std::mt19937_64 rng(7);
  const int reps = 1600;
  int covered = 0, covered_old = 0, at_pilot_old = 0;
  for (int r = 0; r < reps; ++r) {
    const auto x = Ar1(kMax, a, rng);
    const double f = gd::TargetWindowFactor(Head(x, kPilot), target);
    const auto round_up = [](double w) {
      return std::min(kMax, std::max(kPilot, static_cast<std::size_t>(std::ceil(w / kCheck - 1e-9)) * kCheck));
    };
    const std::size_t stop = round_up(gd::CommittedTargetWindow(kPilot, f, kCheck)), old = round_up(kPilot * f);
    ASSERT_GT(stop, kPilot);
    at_pilot_old += old == kPilot;
    const gd::Estimate e = Head(x, stop), o = Head(x, old);
    covered += std::fabs(e.mean) <= gd::Interval95(e);
    covered_old += std::fabs(o.mean) <= gd::Interval95(o);
  }
  std::printf("coverage %.3f (factor alone: %.3f, %.0f%% at the pilot)\n", double(covered) / reps,
              double(covered_old) / reps, 100.0 * at_pilot_old / reps);
  EXPECT_GE(double(covered) / reps, 0.93);
  EXPECT_GT(at_pilot_old, reps / 20) << "the case must stop at the pilot often enough to matter";
}
