// The loose packing's grain sizes: stratified draws hold the distribution in
// every cell; iid draws let the mean d^2 (and every per-area quantity) vary
// between seeds by ~sqrt(var(d^2) / N). Checked against the analytic moments
// of the uniform distribution and by brute force over seeds.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "dem/packing.hpp"

namespace gd = granrheo::dem;

namespace {

std::vector<double> Diameters(bool stratified, int n, std::uint64_t seed) {
  gd::PackingOptions o;
  o.grains = n;
  o.stratified_sizes = stratified;
  std::mt19937_64 rng(seed);
  const auto pk = gd::RandomLoosePacking(o, rng);
  std::vector<double> d;
  for (double r : pk.particles.radius) d.push_back(2 * r);
  std::sort(d.begin(), d.end());
  return d;
}

double MeanSquare(const std::vector<double>& d) {
  double s = 0;
  for (double v : d) s += v * v;
  return s / static_cast<double>(d.size());
}

}  // namespace

TEST(Packing, StratifiedSizesFillEverySliceOfTheRange) {
  const int n = 400;
  const double p = gd::PackingOptions{}.polydispersity;
  const auto d = Diameters(true, n, 5);
  ASSERT_EQ(d.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(d[i], (1 - p) + 2 * p * i / n - 1e-12) << i;
    EXPECT_LE(d[i], (1 - p) + 2 * p * (i + 1.0) / n + 1e-12) << i;
  }
  // E[d^2] of the uniform distribution on [1-p, 1+p] is 1 + p^2/3.
  EXPECT_NEAR(MeanSquare(d), 1 + p * p / 3, 1e-4);
}

// sd over seeds of the cell's mean d^2: iid draws give sqrt(var(d^2)/N),
// var(d^2) = E[d^4] - E[d^2]^2 with E[d^4] = 1 + 2 p^2 + p^4/5; stratified
// draws give a far smaller spread.
TEST(Packing, StratifiedSizesRemoveTheSeedToSeedSpreadOfMeanSquareDiameter) {
  const int n = 400, seeds = 40;
  const double p = gd::PackingOptions{}.polydispersity;
  const double e2 = 1 + p * p / 3, e4 = 1 + 2 * p * p + std::pow(p, 4) / 5;
  const double iid_sd = std::sqrt((e4 - e2 * e2) / n);
  auto spread = [&](bool stratified) {
    std::vector<double> m;
    for (int s = 0; s < seeds; ++s) m.push_back(MeanSquare(Diameters(stratified, n, 100 + s)));
    double mean = 0, ss = 0;
    for (double v : m) mean += v;
    mean /= seeds;
    for (double v : m) ss += (v - mean) * (v - mean);
    return std::sqrt(ss / (seeds - 1));
  };
  const double random_sd = spread(false), stratified_sd = spread(true);
  // 40 seeds: the sample sd is within ~+-25% (2 SD) of the truth.
  EXPECT_GT(random_sd, 0.7 * iid_sd);
  EXPECT_LT(random_sd, 1.3 * iid_sd);
  EXPECT_LT(stratified_sd, 0.02 * iid_sd);
}
