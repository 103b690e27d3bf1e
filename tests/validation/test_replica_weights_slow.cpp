// Weights from estimated SEs (issue 22, item 2): replicas of one case, each
// with its own SE estimated on few dof, must not be weighted by those SEs.
// 400 synthetic mu_d datasets: 8 values of I, 12 replicas each, true sigma
// 2% of mu, each row's SE drawn as sigma sqrt(chi2_nu / nu) on nu = 5 (the
// dof the issue saw on 24 real seeds at I = 0.01, C = 10, K = 1e-3, where
// chi2/dof about the weighted mean was 1.71). Expected without pooling:
// E[sigma^2 / s^2] = nu / (nu - 2) = 1.67. With the SEs pooled over the
// replicas (PipelineOptions::pool_replica_se): chi^2/dof ~ 1 and the mu0
// interval covers, and the estimate is more precise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "fitting/pipeline.hpp"

using namespace granrheo::fitting;

namespace {

constexpr double kMu0 = 0.30, kMu2 = 0.95, kI0 = 0.05, kNu = 5;

Dataset Replicas(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z;
  std::chi_squared_distribution<double> chi(kNu);
  Dataset ds;
  SourceFile src{"replicas", "synthetic", {}, 0};
  src.columns = {"I", "C", "K", "mu", "mu_se", "mu_se_dof", "grains", "seed"};
  for (const auto& c : src.columns) ds.columns[c];
  for (int k = 0; k < 8; ++k) {
    const double I = 1e-3 * std::pow(300.0, k / 7.0);
    const double mu = kMu0 + (kMu2 - kMu0) / (1 + kI0 / I), sigma = 0.02 * mu;
    for (int r = 0; r < 12; ++r) {
      ds.columns["I"].push_back(I);
      ds.columns["C"].push_back(0);
      ds.columns["K"].push_back(1e-3);
      ds.columns["mu"].push_back(mu + sigma * z(rng));
      ds.columns["mu_se"].push_back(sigma * std::sqrt(chi(rng) / kNu));
      ds.columns["mu_se_dof"].push_back(kNu);
      ds.columns["grains"].push_back(400);
      ds.columns["seed"].push_back(r + 1);
      ds.row_file.push_back(0);
      ds.row_line.push_back(static_cast<int>(ds.row_line.size() + 2));
    }
  }
  src.rows = ds.row_file.size();
  ds.files.push_back(src);
  return ds;
}

struct Score {
  double chi2_dof = 0, coverage = 0, sd = 0;
  int fits = 0;
};

Score Campaign(bool pool) {
  Score s;
  double sum = 0, sum2 = 0;
  const int sets = 400;
  for (int k = 1; k <= sets; ++k) {
    PipelineOptions po;
    po.laws = {"mu_d"};
    po.pool_replica_se = pool;
    po.intrinsic_scatter = false;
    po.fit.profile_intervals = false;
    const PipelineResult res = RunPipeline(Replicas(5000 + k), po);
    if (res.fits.empty()) continue;
    const FitSummary& f = res.fits.front().summary;
    const ParameterEstimate* mu0 = f.Find("mu0");
    if (!f.converged || !mu0) continue;
    ++s.fits;
    s.chi2_dof += f.chi2_dof;
    s.coverage += mu0->ci_low <= kMu0 && kMu0 <= mu0->ci_high;
    sum += mu0->value;
    sum2 += mu0->value * mu0->value;
  }
  s.chi2_dof /= s.fits;
  s.coverage /= s.fits;
  s.sd = std::sqrt(std::max(0.0, sum2 / s.fits - (sum / s.fits) * (sum / s.fits)));
  return s;
}

}  // namespace

TEST(ReplicaWeights, PooledSEsReadAsChiSquareAndCover) {
  const Score own = Campaign(false), pooled = Campaign(true);
  std::printf("own SEs:    chi2/dof %.3f, mu0 coverage %.3f, sd(mu0) %.5f (%d fits)\n", own.chi2_dof, own.coverage,
              own.sd, own.fits);
  std::printf("pooled SEs: chi2/dof %.3f, mu0 coverage %.3f, sd(mu0) %.5f (%d fits)\n", pooled.chi2_dof,
              pooled.coverage, pooled.sd, pooled.fits);
  ASSERT_GE(pooled.fits, 390);
  EXPECT_NEAR(pooled.chi2_dof, 1.0, 0.06);
  EXPECT_GE(pooled.coverage, 0.93);
  EXPECT_LE(pooled.coverage, 0.97);
  EXPECT_LT(pooled.sd, own.sd);       // 1/s^2 weights waste information
  EXPECT_GT(own.chi2_dof, 1.4);       // the symptom the pooling removes
  EXPECT_LT(own.coverage, 0.90);
}
