// The synthetic generator: the paper's sampling, the laws written out here
// independently, the stated noise, and determinism per seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "fitting/paper.hpp"
#include "fitting/synthetic.hpp"

using namespace granrheo::fitting;

namespace {

SyntheticOptions Opts(std::uint64_t seed) {
  auto o = SyntheticOptions::FromPaper(ReadPaperConstants(DefaultPaperConstantsPath()),
                                       ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath())));
  o.seed = seed;
  return o;
}

}  // namespace

TEST(SyntheticDataset, FollowsThePapersSampling) {
  const auto sampling = ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath()));
  const Dataset ds = MakeSyntheticDataset(Opts(1));
  const auto& I = ds.Column("I");
  const auto& C = ds.Column("C");
  const auto& K = ds.Column("K");
  EXPECT_NEAR(*std::min_element(I.begin(), I.end()), sampling.Get("I").min, 1e-15);
  EXPECT_NEAR(*std::max_element(I.begin(), I.end()), sampling.Get("I").max, 1e-12);
  EXPECT_EQ(*std::min_element(C.begin(), C.end()), sampling.Get("C").min);
  EXPECT_EQ(*std::max_element(C.begin(), C.end()), sampling.Get("C").max);
  EXPECT_EQ(*std::min_element(K.begin(), K.end()), sampling.Get("K").min);
  EXPECT_EQ(*std::max_element(K.begin(), K.end()), sampling.Get("K").max);
  // W = C sqrt(K)/I spans the paper's range.
  const auto& W = ds.Column("W");
  EXPECT_NEAR(*std::max_element(W.begin(), W.end()), sampling.Get("W").max, 0.5);
  // Non-cohesive points only at the main K; cohesive ones at every K.
  for (std::size_t r = 0; r < ds.rows(); ++r)
    if (C[r] == 0) EXPECT_EQ(K[r], sampling.Get("K").max);
  EXPECT_EQ(ds.files.size(), 1u);
  EXPECT_EQ(ds.files[0].rows, ds.rows());
  EXPECT_NE(ds.Provenance().find("seed=1"), std::string::npos);
}

TEST(SyntheticDataset, ValuesAreTheLawsPlusNoiseOfTheStatedSize) {
  const auto o = Opts(11);
  const Dataset ds = MakeSyntheticDataset(o);
  const auto& t = o.truth;
  double sum[4] = {0, 0, 0, 0}, sum2[4] = {0, 0, 0, 0};
  const std::size_t n = ds.rows();
  for (std::size_t r = 0; r < n; ++r) {
    const double I = ds.Column("I")[r], C = ds.Column("C")[r], K = ds.Column("K")[r];
    const double mud = t.at("mu0") + (t.at("mu2") - t.at("mu0")) / (1 + t.at("I0") / I);
    const double mu = mud * (1 + t.at("b") * C * std::sqrt(K) / I / (1 + t.at("I1") / I));
    const double phi = (t.at("phi0") - t.at("bphi") * I) * (1 - t.at("cphi") * C);
    const double A = t.at("aA") * I;
    const double F = 1 + t.at("alphac") * C + t.at("kappa") * A;
    const double truth[4] = {mu, phi, F, A};
    const double rel[4] = {o.rel_noise_mu, o.rel_noise_phi, o.rel_noise_F, o.rel_noise_A};
    const char* y[4] = {"mu", "phi", "F", "A"};
    const char* se[4] = {"mu_se", "phi_se", "F_se", "A_se"};
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(ds.Column(se[k])[r], rel[k] * truth[k], 1e-12 * truth[k]) << se[k];
      const double z = (ds.Column(y[k])[r] - truth[k]) / ds.Column(se[k])[r];
      sum[k] += z;
      sum2[k] += z * z;
    }
  }
  // Pulls ~ N(0,1): mean within 4/sqrt(n), variance within 4 sqrt(2/n) of 1.
  for (int k = 0; k < 4; ++k) {
    const double mean = sum[k] / n, var = sum2[k] / n - mean * mean;
    EXPECT_LT(std::fabs(mean), 4 / std::sqrt(double(n))) << k;
    EXPECT_LT(std::fabs(var - 1), 4 * std::sqrt(2.0 / n)) << k;
  }
}

TEST(SyntheticDataset, DeterministicPerSeed) {
  const Dataset a = MakeSyntheticDataset(Opts(5)), b = MakeSyntheticDataset(Opts(5));
  const Dataset c = MakeSyntheticDataset(Opts(6));
  EXPECT_EQ(a.Column("mu"), b.Column("mu"));
  EXPECT_NE(a.Column("mu"), c.Column("mu"));
  EXPECT_EQ(a.Column("I"), c.Column("I"));
}

TEST(SyntheticDataset, WithoutSeColumnsAndBadOptions) {
  auto o = Opts(1);
  o.write_se = false;
  const Dataset ds = MakeSyntheticDataset(o);
  EXPECT_FALSE(ds.columns.count("mu_se"));
  EXPECT_FALSE(ds.HasColumn("phi_se"));
  o.truth.erase("b");
  EXPECT_THROW(MakeSyntheticDataset(o), std::invalid_argument);
  auto e = Opts(1);
  e.I.clear();
  EXPECT_THROW(MakeSyntheticDataset(e), std::invalid_argument);
}
