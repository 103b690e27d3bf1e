// Steady-state statistics on synthetic series with known answers.
#include <cstdio>
#include <cmath>
#include <random>
#include <vector>

#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include "dem/steady_state.hpp"

namespace gd = granrheo::dem;

namespace {

// Stationary AR(1) with unit variance: x_t = a x_{t-1} + sqrt(1 - a^2) e_t.
std::vector<double> Ar1(std::size_t n, double a, std::uint64_t seed, double mean = 0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(n);
  double v = g(rng);
  const double s = std::sqrt(1 - a * a);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = mean + v;
    v = a * v + s * g(rng);
  }
  return x;
}

// Exact SE of the mean of n samples of the unit-variance AR(1):
// Var = (1/n) [ (1+a)/(1-a) - 2 a (1 - a^n) / (n (1-a)^2) ].
double Ar1TrueSE(std::size_t n, double a) {
  const double nn = static_cast<double>(n);
  const double v = ((1 + a) / (1 - a) - 2 * a * (1 - std::pow(a, nn)) / (nn * (1 - a) * (1 - a))) / nn;
  return std::sqrt(v);
}

struct Scores {
  double mean_ratio = 0;   // average of se_estimate / se_true
  double coverage = 0;     // fraction with |mean - truth| < 1.96 se_estimate
  double naive_ratio = 0;
  double naive_coverage = 0;
  double plateau_fraction = 0;
};

Scores ScoreAr1(std::size_t n, double a, int series, std::uint64_t seed0) {
  Scores s;
  const double truth = Ar1TrueSE(n, a);
  for (int k = 0; k < series; ++k) {
    const auto x = Ar1(n, a, seed0 + k);
    const auto b = gd::BlockAverageSeries(x);
    s.mean_ratio += b.se / truth;
    s.naive_ratio += b.naive_se / truth;
    s.coverage += std::abs(b.mean) < 1.96 * b.se;
    s.naive_coverage += std::abs(b.mean) < 1.96 * b.naive_se;
    s.plateau_fraction += b.plateau_found;
  }
  s.mean_ratio /= series;
  s.naive_ratio /= series;
  s.coverage /= series;
  s.naive_coverage /= series;
  s.plateau_fraction /= series;
  return s;
}

}  // namespace

// Tolerances (400 series): the coverage of a correct 95% interval has binomial
// SD sqrt(.95 .05 / 400) = 1.1%, so [0.91, 0.985] is ~3.5 SD around 0.95 minus
// the small under-coverage that an estimated SE (m >= 8 blocks, Student-t
// rather than normal) legitimately causes. The mean SE ratio has SD ~0.5%
// (per-series SE uncertain by 1/sqrt(2(m-1)) <= 10% at the plateaus reached
// here); the remaining allowance is the known downward blocking bias at
// finite block size b, -(a/(1-a^2)) (2/b) relative in the variance, which
// is < 8% in the SE once b >= 8 tau_int.
TEST(BlockAverage, Ar1StandardErrorMatchesAnalytic) {
  for (double a : {0.5, 0.9}) {
    SCOPED_TRACE(a);
    const auto s = ScoreAr1(1 << 14, a, 400, 1000);
    EXPECT_GT(s.mean_ratio, 0.90);
    EXPECT_LT(s.mean_ratio, 1.06);
    EXPECT_GT(s.coverage, 0.91);
    EXPECT_LT(s.coverage, 0.985);
    EXPECT_GT(s.plateau_fraction, 0.9);
    // The naive SE fails the same checks (it is sqrt((1-a)/(1+a)) too small).
    EXPECT_LT(s.naive_ratio, 0.8);
    EXPECT_LT(s.naive_coverage, 0.80);
  }
}

// A run-sized series: 1500 samples (strain 15 at 0.01) with tau_int ~ 10.
TEST(BlockAverage, Ar1ShortSeriesStillCovers) {
  const auto s = ScoreAr1(1500, 0.9, 400, 5000);
  EXPECT_GT(s.mean_ratio, 0.85);  // larger blocking bias at smaller plateau blocks
  EXPECT_LT(s.mean_ratio, 1.10);
  EXPECT_GT(s.coverage, 0.89);
  EXPECT_LT(s.coverage, 0.985);
  EXPECT_LT(s.naive_coverage, 0.6);
}

TEST(BlockAverage, WhiteNoiseKeepsNaiveSE) {
  const std::size_t n = 4096;
  const auto x = Ar1(n, 0.0, 7, 3.0);
  const auto b = gd::BlockAverageSeries(x);
  EXPECT_TRUE(b.plateau_found);
  EXPECT_NEAR(b.mean, 3.0, 4.0 / std::sqrt(double(n)));
  // Se within 4 of its own errors of 1/sqrt(n); tau_int ~ 0.5 for white noise.
  EXPECT_NEAR(b.se, 1.0 / std::sqrt(double(n)), 4 * b.se_error);
  EXPECT_NEAR(b.correlation_time, 0.5, 0.2);
  EXPECT_NEAR(b.effective_samples, double(n), 0.4 * double(n));
}

TEST(BlockAverage, EffectiveSamplesOfAr1) {
  // n_eff = n (1-a)/(1+a) for the AR(1); tau_int = (1+a)/(2(1-a)).
  const double a = 0.8;
  double tau = 0;
  const int series = 50;
  for (int k = 0; k < series; ++k) tau += gd::BlockAverageSeries(Ar1(1 << 15, a, 300 + k)).correlation_time;
  tau /= series;
  EXPECT_NEAR(tau, (1 + a) / (2 * (1 - a)), 0.15 * (1 + a) / (2 * (1 - a)));
}

TEST(BlockAverage, TooShortForItsCorrelationTimeSaysSo) {
  // tau_int ~ 1000 samples in 4096: no level can be uncorrelated.
  const auto b = gd::BlockAverageSeries(Ar1(4096, 0.999, 11));
  EXPECT_FALSE(b.plateau_found);
  EXPECT_NE(b.Summary().find("NO PLATEAU"), std::string::npos);
}

TEST(BlockAverage, RejectsBadInput) {
  std::vector<double> few(10, 1.0);
  EXPECT_THROW(gd::BlockAverageSeries(few), std::invalid_argument);
  std::vector<double> nan(100, 1.0);
  nan[42] = NAN;
  try {
    gd::BlockAverageSeries(nan);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("42"), std::string::npos);
  }
}

TEST(BlockAverage, ConstantSeriesHasZeroError) {
  std::vector<double> c(64, 2.5);
  const auto b = gd::BlockAverageSeries(c);
  EXPECT_DOUBLE_EQ(b.mean, 2.5);
  EXPECT_EQ(b.se, 0.0);
}

// ------------------------------------------------------- spectral estimate

namespace {

// Sum of independent stationary AR(1) components (coefficient a, variance v):
// fast noise plus a slow excursion, the shape of mu in slow cohesive flows.
struct Component {
  double a, v;
};

std::vector<double> Mixture(std::size_t n, const std::vector<Component>& cs, std::uint64_t seed) {
  std::vector<double> x(n, 0.0);
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const auto c = Ar1(n, cs[k].a, seed * 7919 + k);
    for (std::size_t i = 0; i < n; ++i) x[i] += std::sqrt(cs[k].v) * c[i];
  }
  return x;
}

// Exact SE of the mean: the components' exact variances add.
double MixtureTrueSE(std::size_t n, const std::vector<Component>& cs) {
  double v = 0;
  for (const auto& c : cs) v += c.v * Ar1TrueSE(n, c.a) * Ar1TrueSE(n, c.a);
  return std::sqrt(v);
}

// sqrt(mean(se^2)) / truth over `series` series: the ratio a replica check
// measures (spread of the means against the rms reported SE).
struct RmsRatios {
  double blocking = 0, spectral_raw = 0, spectral = 0;
};

RmsRatios ScoreMixture(std::size_t n, const std::vector<Component>& cs, int series, std::uint64_t seed0) {
  double b2 = 0, r2 = 0, s2 = 0;
  for (int k = 0; k < series; ++k) {
    const auto x = Mixture(n, cs, seed0 + k);
    const double b = gd::BlockAverageSeries(x).se, r = gd::SpectralSE(x).se, s = gd::MultiLevelSpectralSE(x).se;
    b2 += b * b;
    r2 += r * r;
    s2 += s * s;
  }
  const double t = MixtureTrueSE(n, cs);
  return {std::sqrt(b2 / series) / t, std::sqrt(r2 / series) / t, std::sqrt(s2 / series) / t};
}

}  // namespace

// 400 series each: the rms ratio is then known to ~2-3%. Measured (seed 42
// runs of 1000 series): white 1.08; AR(1) n = 400, tau_int 9.5 / 19.5 /
// 39.5: 1.11 / 1.08 / 1.03 against blocking's 0.85 / 0.71 / 0.54.
TEST(SpectralSE, ShortAr1SeriesAreNotLow) {
  for (double a : {0.9, 0.95}) {
    SCOPED_TRACE(a);
    const auto r = ScoreMixture(400, {{a, 1.0}}, 400, 2000);
    EXPECT_GT(r.spectral, 0.95);
    // rms, so the right tail: the AR(1) bias correction lifts it to ~1.23
    // while the median ratio is 0.99-1.06 (tests/validation/test_se_coverage_slow.cpp).
    EXPECT_LT(r.spectral, 1.30);
    EXPECT_GT(r.spectral_raw, 0.90);  // one AR fit suffices for a pure AR(1)
    // Blocking at this length is low by more than the 10% allowed.
    EXPECT_LT(r.blocking, 0.88);
  }
}

TEST(SpectralSE, WhiteNoiseIsOnlySlightlyConservative) {
  const auto r = ScoreMixture(400, {{0.0, 1.0}}, 400, 3000);
  EXPECT_GT(r.spectral, 0.97);
  EXPECT_LT(r.spectral, 1.15);  // the price of the max over levels (~8%)
  EXPECT_NEAR(r.spectral_raw, 1.0, 0.05);
  EXPECT_NEAR(r.blocking, 1.0, 0.05);
}

// Fast noise (tau 1.5) plus a slow component of 30% of the variance and
// tau 49.5, which carries 90% of the long-run variance: the AIC-chosen AR fit
// to the raw series misses it (0.66 measured), the block-mean levels see it.
TEST(SpectralSE, SlowComponentOfSmallVarianceIsSeenThroughBlockMeans) {
  const auto r = ScoreMixture(1000, {{0.5, 1.0}, {0.98, 0.3}}, 400, 4000);
  EXPECT_GT(r.spectral, 0.90);
  EXPECT_LT(r.spectral, 1.20);
  EXPECT_LT(r.spectral_raw, 0.80);
  EXPECT_LT(r.blocking, 0.80);
}

TEST(SpectralSE, ConstantAndBadInput) {
  const std::vector<double> c(64, 2.5);
  EXPECT_EQ(gd::SpectralSE(c).se, 0.0);
  EXPECT_DOUBLE_EQ(gd::SpectralSE(c).mean, 2.5);
  EXPECT_THROW(gd::SpectralSE(std::vector<double>(10, 1.0)), std::invalid_argument);
  std::vector<double> nan(100, 1.0);
  nan[17] = NAN;
  try {
    gd::SpectralSE(nan);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("17"), std::string::npos);
  }
}

TEST(SpectralSE, EstimateMeanReportsTheChosenMethodAndKeepsBoth) {
  const auto x = Ar1(400, 0.95, 77);
  gd::BlockingOptions o;
  const auto spectral = gd::EstimateMean(x, o);
  o.se_method = gd::SeMethod::kBlocking;
  const auto blocking = gd::EstimateMean(x, o);
  EXPECT_EQ(spectral.se, spectral.se_spectral);
  EXPECT_EQ(blocking.se, blocking.se_blocking);
  EXPECT_EQ(spectral.se_blocking, blocking.se_blocking);
  EXPECT_EQ(spectral.se_spectral, blocking.se_spectral);
  EXPECT_EQ(spectral.se_spectral, gd::MultiLevelSpectralSE(x).se);
  EXPECT_EQ(gd::ParseSeMethod("blocking"), gd::SeMethod::kBlocking);
  EXPECT_THROW(gd::ParseSeMethod("batch"), std::invalid_argument);
}

// --------------------------------------------------------------- transients

namespace {

// x_i = amplitude exp(-s_i / tau) + AR(1) noise, s_i = ds i.
std::vector<double> WithTransient(std::size_t n, double ds, double amplitude, double tau, double a,
                                  std::uint64_t seed) {
  auto x = Ar1(n, a, seed);
  for (std::size_t i = 0; i < n; ++i) x[i] += amplitude * std::exp(-ds * double(i) / tau);
  return x;
}

// Bias of the mean of samples [d, n) left by the transient.
double ResidualBias(std::size_t d, std::size_t n, double ds, double amplitude, double tau) {
  double s = 0;
  for (std::size_t i = d; i < n; ++i) s += amplitude * std::exp(-ds * double(i) / tau);
  return s / double(n - d);
}

}  // namespace

// Transient of amplitude 10 sigma decaying over tau = 1 strain, 30 strain of
// samples every 0.01 with tau_int ~ 5 samples (a = 0.8).
//  - MSER alone balances bias against variance: what it keeps is biased by
//    about one SE (< 1.5 SE required), where the untruncated mean is biased
//    by ~6 SE (checked, so the bound can fail);
//  - DetectSteadyStart (safety factor 2) leaves a bias below 1/2 SE;
//  - neither throws steady data away needlessly: both cut before the
//    transient has decayed to 1/20 of the SE of the kept mean.
TEST(SteadyState, MserFindsExponentialTransient) {
  const std::size_t n = 3000;
  const double ds = 0.01, amplitude = 10, tau = 1, a = 0.8;
  const double se = Ar1TrueSE(n / 2, a);
  EXPECT_GT(ResidualBias(0, n, ds, amplitude, tau), 3 * se);
  const double late = tau * std::log(amplitude / (0.05 * se));
  gd::SteadyStateOptions opt;
  opt.min_transient_strain = 0;
  std::vector<double> strain(n);
  for (std::size_t i = 0; i < n; ++i) strain[i] = ds * double(i);
  for (int seed = 0; seed < 40; ++seed) {
    SCOPED_TRACE(seed);
    const auto x = WithTransient(n, ds, amplitude, tau, a, 900 + seed);
    const std::size_t d = gd::MserTruncation(x, opt);
    EXPECT_LT(ResidualBias(d, n, ds, amplitude, tau), 1.5 * Ar1TrueSE(n - d, a));
    EXPECT_LT(ds * double(d), late);
    EXPECT_EQ(d % 5, 0u);
    const auto start = gd::DetectSteadyStart(strain, {x}, opt);
    EXPECT_LT(ResidualBias(start.index, n, ds, amplitude, tau), 0.5 * Ar1TrueSE(n - start.index, a));
    EXPECT_LT(start.strain, late);
    EXPECT_GE(start.index, d);
  }
}

TEST(SteadyState, StationarySeriesKeepsMostData) {
  // With no transient MSER may still cut noise; on average it keeps most data.
  gd::SteadyStateOptions opt;
  opt.min_transient_strain = 0;
  double kept = 0;
  for (int seed = 0; seed < 40; ++seed) {
    const auto x = Ar1(2000, 0.5, 50 + seed);
    kept += 1.0 - double(gd::MserTruncation(x, opt)) / 2000.0;
  }
  EXPECT_GT(kept / 40, 0.75);
}

TEST(SteadyState, SafetyFactorNeverDiscardsMoreThanHalf) {
  // Stationary series: whatever MSER cuts, the safety factor may not push the
  // start beyond max_truncation_fraction (1/2) of the series.
  const std::size_t n = 1000;
  std::vector<double> strain(n);
  for (std::size_t i = 0; i < n; ++i) strain[i] = 0.01 * double(i);
  gd::SteadyStateOptions opt;
  opt.min_transient_strain = 0;
  opt.transient_safety_factor = 4;
  for (int seed = 0; seed < 40; ++seed) {
    const auto x = Ar1(n, 0.9, 700 + seed);
    const auto st = gd::DetectSteadyStart(strain, {x}, opt);
    EXPECT_LE(st.strain, 0.5 * strain.back() + 0.01);
    EXPECT_GE(st.index, st.mser_index[0]);
  }
}

TEST(SteadyState, StartIsLatestSeriesAndRespectsMinimum) {
  const std::size_t n = 3000;  // long enough that 2x the slow cut stays below half
  const double ds = 0.01;
  std::vector<double> strain(n);
  for (std::size_t i = 0; i < n; ++i) strain[i] = ds * double(i);
  const auto fast = WithTransient(n, ds, 10, 0.3, 0.5, 1);
  const auto slow = WithTransient(n, ds, 10, 1.5, 0.5, 2);
  gd::SteadyStateOptions opt;
  opt.min_transient_strain = 0;
  opt.transient_safety_factor = 1.0;
  const auto start = gd::DetectSteadyStart(strain, {fast, slow}, opt);
  ASSERT_EQ(start.mser_index.size(), 2u);
  EXPECT_LT(start.mser_index[0], start.mser_index[1]);
  EXPECT_EQ(start.index, start.mser_index[1]);
  opt.transient_safety_factor = 2.0;
  const auto safer = gd::DetectSteadyStart(strain, {fast, slow}, opt);
  EXPECT_NEAR(safer.strain, 2 * start.strain, ds);
  EXPECT_DOUBLE_EQ(start.strain, strain[start.index]);

  opt.transient_safety_factor = 1.0;
  opt.min_transient_strain = 8.0;  // later than either transient
  const auto late = gd::DetectSteadyStart(strain, {fast, slow}, opt);
  EXPECT_NEAR(late.strain, 8.0, ds);
}

TEST(SteadyState, RejectsTooShortSeries) {
  std::vector<double> x(12, 1.0);
  EXPECT_THROW(gd::MserTruncation(x), std::invalid_argument);
}

// ------------------------------------------------------------- measurements

namespace {

std::vector<gd::Sample> SyntheticRun(std::size_t n, double mean_sxy, double sd_sxy, double mean_syy,
                                     double sd_syy, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<gd::Sample> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& x = s[i];
    x.strain = 0.01 * double(i);
    x.sxy = mean_sxy + sd_sxy * g(rng);
    x.syy = mean_syy + sd_syy * g(rng);
    x.mu = x.sxy / x.syy;
    x.phi = 0.77 + 0.01 * g(rng);
    x.Z = 3.0 + 0.1 * g(rng);
    x.F = 1.0 + 0.05 * g(rng);
    x.corr = 0.3;
    x.alpha_l = 0.7;
    x.nc = 2.0;
    x.beta = x.nc * x.alpha_l * x.corr;
    x.sxy_contact = x.sxy;
    x.identity_residual = x.sxy_contact - x.beta * x.F;
  }
  return s;
}

}  // namespace

// mu = mean(sxy)/mean(syy) with the delta-method SE: for independent white
// noise, SE^2 = (sd_xy^2 + mu^2 sd_yy^2) / (n mean_yy^2).
TEST(Measurements, MuRatioOfMeansDeltaMethod) {
  const std::size_t n = 2048;
  const double mxy = 0.4, sxy = 0.05, myy = 1.0, syy = 0.08;
  const double mu_true = mxy / myy;
  const double se_true = std::sqrt((sxy * sxy + mu_true * mu_true * syy * syy) / double(n)) / myy;
  gd::Scene scene;
  scene.I = 0.1;
  scene.C = 2;
  scene.K = 1e-4;
  double ratio = 0, cover = 0;
  const int runs = 200;
  for (int k = 0; k < runs; ++k) {
    const auto s = SyntheticRun(n, mxy, sxy, myy, syy, 77 + k);
    const auto m = gd::ComputeMeasurements(scene, s, 0, n);
    ratio += m.mu.se / se_true;
    cover += std::abs(m.mu.mean - mu_true) < 1.96 * m.mu.se;
    if (k == 0) {
      EXPECT_NEAR(m.W, 2 * std::sqrt(1e-4) / 0.1, 1e-12);
      EXPECT_EQ(m.samples, n);
      EXPECT_NEAR(gd::MuRelativeSE(s, 0, n), m.mu.se / m.mu.mean, 1e-12);
    }
  }
  // The default (spectral) SE is conservative on white noise by the max over
  // its block-mean levels: 1.11 at n = 2048 (SpectralSE tests); blocking is
  // unbiased here.
  EXPECT_GT(ratio / runs, 0.97);
  EXPECT_LT(ratio / runs, 1.16);
  EXPECT_GT(cover / runs, 0.91);
  EXPECT_LT(cover / runs, 0.99);
}

TEST(Measurements, IdentityResidualOfConsistentSamplesIsZero) {
  auto s = SyntheticRun(512, 0.4, 0.05, 1.0, 0.08, 3);
  for (auto& x : s) {
    x.sxy_contact = x.beta * x.F;
    x.identity_residual = x.sxy_contact - x.beta * x.F;
  }
  const auto m = gd::ComputeMeasurements(gd::Scene{}, s, 0, s.size());
  EXPECT_LT(m.identity_relative, 1e-14);
  // And a broken identity is seen: a 5% offset on every sample.
  for (auto& x : s) x.identity_residual = 0.05 * x.sxy_contact;
  const auto bad = gd::ComputeMeasurements(gd::Scene{}, s, 0, s.size());
  EXPECT_NEAR(bad.identity_relative, 0.05, 1e-9);
}

namespace {
void SetProfiles(std::vector<gd::Sample>& s, std::size_t bins, double noise, std::uint64_t seed,
                 double (*shape)(double)) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& x : s) {
    x.velocity_profile.resize(bins);
    for (std::size_t b = 0; b < bins; ++b) {
      const double y = (double(b) + 0.5) / double(bins) - 0.5;
      x.velocity_profile[b] = shape(y) + noise * g(rng);
    }
  }
}
}  // namespace

TEST(Measurements, LinearProfileIsNotBanded) {
  auto s = SyntheticRun(1024, 0.4, 0.05, 1.0, 0.08, 5);
  SetProfiles(s, 10, 0.05, 9, [](double y) { return y + 0.03; });  // drift offset is allowed
  const auto m = gd::ComputeMeasurements(gd::Scene{}, s, 0, s.size());
  ASSERT_TRUE(m.profile_measured);
  ASSERT_EQ(m.profile.size(), 10u);
  EXPECT_FALSE(m.banded);
  EXPECT_LT(m.profile_max_deviation, 0.02);
  EXPECT_NEAR(m.profile[0], -0.45 + 0.03, 0.01);
}

TEST(Measurements, ShearBandIsFlagged) {
  // All shear in the middle half, plug flow outside (a Lees-Edwards-compatible
  // band): velocity 2y for |y| < 1/4, +-1/2 beyond. Deviation from y: up to 1/4.
  auto s = SyntheticRun(1024, 0.4, 0.05, 1.0, 0.08, 6);
  SetProfiles(s, 10, 0.05, 10, [](double y) { return std::abs(y) < 0.25 ? 2 * y : (y > 0 ? 0.5 : -0.5); });
  const auto m = gd::ComputeMeasurements(gd::Scene{}, s, 0, s.size());
  EXPECT_TRUE(m.banded);
  // Bin centre y = -0.25 sits in the plug (-0.5): deviation 1/4, the maximum.
  EXPECT_NEAR(m.profile_max_deviation, 0.25, 0.01);
}

TEST(Measurements, SmallButSignificantDeviationIsNotABand) {
  // A 3% wiggle, measured very precisely: significant but below max_deviation.
  auto s = SyntheticRun(1024, 0.4, 0.05, 1.0, 0.08, 7);
  SetProfiles(s, 10, 0.001, 11, [](double y) { return y + 0.03 * std::sin(2 * M_PI * y); });
  const auto m = gd::ComputeMeasurements(gd::Scene{}, s, 0, s.size());
  EXPECT_GT(m.profile_max_z, 10);
  EXPECT_FALSE(m.banded);
}

TEST(Measurements, NoProfileMeansNotMeasured) {
  const auto s = SyntheticRun(256, 0.4, 0.05, 1.0, 0.08, 8);
  const auto m = gd::ComputeMeasurements(gd::Scene{}, s, 0, s.size());
  EXPECT_FALSE(m.profile_measured);
  EXPECT_FALSE(m.banded);
  EXPECT_THROW(gd::ComputeMeasurements(gd::Scene{}, s, 10, 5), std::invalid_argument);
}

TEST(SeDegreesOfFreedom, StudentTOnThemCoversWhereTheNormalQuantileDoesNot) {
  // AR(1) windows of 10-40 correlation times (a = 0.9, 0.98, 0.99): mean +-
  // t_{nu} SE with nu = SeDegreesOfFreedom must cover the true mean 0 in
  // 92-98% of 2000 replicas; +-1.96 SE, the SE taken as exact, covers
  // 0.88-0.89 at the shortest windows here (n_eff 5-6). The full grid is in
  // tests/validation/test_se_coverage_slow.cpp.
  struct Case {
    double a;
    std::size_t n;
  };
  for (const Case c : {Case{0.9, 100}, Case{0.98, 500}, Case{0.99, 1000}, Case{0.98, 2000}}) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g;
    int t_cov = 0, z_cov = 0;
    const int reps = 2000;
    for (int r = 0; r < reps; ++r) {
      std::vector<double> x(c.n);
      double v = g(rng) / std::sqrt(1 - c.a * c.a);
      for (auto& xi : x) {
        xi = v;
        v = c.a * v + g(rng);
      }
      const gd::Estimate e = gd::EstimateMean(x);
      const double nu = gd::SeDegreesOfFreedom(e);
      ASSERT_GE(nu, 1.0);
      t_cov += std::fabs(e.mean) <= gsl_cdf_tdist_Pinv(0.975, nu) * e.se;
      z_cov += std::fabs(e.mean) <= 1.959963984540054 * e.se;
    }
    const double t = double(t_cov) / reps, z = double(z_cov) / reps;
    std::printf("a %.2f n %zu: coverage t %.3f, normal %.3f\n", c.a, c.n, t, z);
    EXPECT_GE(t, 0.92) << c.a << " " << c.n;
    EXPECT_LE(t, 0.98) << c.a << " " << c.n;
    if (c.n <= 500) EXPECT_LT(z, 0.90) << "the normal quantile should under-cover here";
  }
}

// se_error describes the SE that is reported: blocking's own when blocking
// is the method, SE / sqrt(2 nu) on the spectral SE's dof otherwise.
TEST(SeDegreesOfFreedom, SeErrorDescribesTheReportedSE) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  std::vector<double> x(2000);
  double v = 0;
  for (auto& xi : x) xi = v = 0.9 * v + g(rng);
  gd::BlockingOptions spectral, blocking;
  blocking.se_method = gd::SeMethod::kBlocking;
  const gd::Estimate s = gd::EstimateMean(x, spectral), b = gd::EstimateMean(x, blocking);
  EXPECT_DOUBLE_EQ(s.se, s.se_spectral);
  EXPECT_NEAR(s.se_error, s.se / std::sqrt(2 * gd::SeDegreesOfFreedom(s)), 1e-15);
  EXPECT_DOUBLE_EQ(b.se, b.se_blocking);
  EXPECT_DOUBLE_EQ(b.se_error, gd::BlockAverageSeries(x, blocking).se_error);
  EXPECT_NE(s.se_error, b.se_error);
}
