// Law adequacy (fitting/adequacy.hpp): the intrinsic scatter's estimate and
// Q-profile interval against a brute-force scan, its coverage over datasets
// with a known scatter, and the pipeline filling it for weighted fits only.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fitting/adequacy.hpp"
#include "fitting/paper.hpp"
#include "fitting/pipeline.hpp"
#include "fitting/statistics.hpp"
#include "fitting/synthetic.hpp"

using namespace granrheo::fitting;

namespace {

// y = a + s x with noise sigma_i and a fractional scatter `tau` of the line.
struct Line {
  std::vector<double> x, y, sigma;
};

Line MakeLine(int n, double tau, std::mt19937_64& rng) {
  std::normal_distribution<double> z;
  Line d;
  for (int i = 0; i < n; ++i) {
    const double x = i, m = 1.0 + 0.2 * x, sig = 0.02 * m * (1 + 0.5 * (i % 3));
    d.x.push_back(x);
    d.sigma.push_back(sig);
    d.y.push_back(m + std::hypot(sig, tau * m) * z(rng));
  }
  return d;
}

// Closed-form weighted least squares of the line: chi^2 at the minimum
// (sigma_i^2 + (s m_i)^2, m_i the fit at s = 0).
double LineChi2(const Line& d, const std::vector<double>& m, double s) {
  double S = 0, Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    const double w = 1 / (d.sigma[i] * d.sigma[i] + s * s * m[i] * m[i]);
    S += w;
    Sx += w * d.x[i];
    Sy += w * d.y[i];
    Sxx += w * d.x[i] * d.x[i];
    Sxy += w * d.x[i] * d.y[i];
  }
  const double det = S * Sxx - Sx * Sx, b = (S * Sxy - Sx * Sy) / det, a = (Sy - b * Sx) / S;
  double chi2 = 0;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    const double r = d.y[i] - a - b * d.x[i];
    chi2 += r * r / (d.sigma[i] * d.sigma[i] + s * s * m[i] * m[i]);
  }
  return chi2;
}

std::vector<double> ModelAtZero(const Line& d) {
  Line copy = d;
  double S = 0, Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    const double w = 1 / (d.sigma[i] * d.sigma[i]);
    S += w, Sx += w * d.x[i], Sy += w * d.y[i], Sxx += w * d.x[i] * d.x[i], Sxy += w * d.x[i] * d.y[i];
  }
  const double b = (S * Sxy - Sx * Sy) / (S * Sxx - Sx * Sx), a = (Sy - b * Sx) / S;
  std::vector<double> m;
  for (double x : d.x) m.push_back(a + b * x);
  return m;
}

// The smallest grid s at which chi2(s) <= target (grid step 1e-5).
double Scan(const Line& d, const std::vector<double>& m, double target) {
  for (double s = 0; s < 2; s += 1e-5)
    if (LineChi2(d, m, s) <= target) return s;
  return 2;
}

}  // namespace

TEST(Adequacy, ScatterAndItsIntervalMatchABruteForceScan) {
  std::mt19937_64 rng(3);
  const Line d = MakeLine(30, 0.05, rng);
  const auto m = ModelAtZero(d);
  const int dof = 28;
  const double chi2 = LineChi2(d, m, 0);
  const Adequacy a = AssessAdequacy(chi2, dof, [&](double s) { return std::optional<double>(LineChi2(d, m, s)); });
  ASSERT_TRUE(a.assessed && a.scatter_computed) << a.note;
  EXPECT_NEAR(a.p, ChiSquareSurvival(chi2, dof), 1e-12);
  EXPECT_NEAR(a.scatter, Scan(d, m, dof), 2e-5);
  EXPECT_NEAR(a.scatter_low, Scan(d, m, ChiSquareQuantile(0.975, dof)), 2e-5);
  EXPECT_NEAR(a.scatter_high, Scan(d, m, ChiSquareQuantile(0.025, dof)), 2e-5);
  EXPECT_GT(a.scatter_low, 0);
  EXPECT_NE(a.Text().find("beyond the SEs"), std::string::npos) << a.Text();
}

TEST(Adequacy, IntervalCoversTheTrueScatter) {
  // 400 datasets of 30 points with 4% scatter beyond SEs of 2-4%.
  std::mt19937_64 rng(17);
  int covered = 0, zero_excluded = 0;
  const int sets = 400;
  for (int k = 0; k < sets; ++k) {
    const Line d = MakeLine(30, 0.04, rng);
    const auto m = ModelAtZero(d);
    const Adequacy a = AssessAdequacy(LineChi2(d, m, 0), 28,
                                      [&](double s) { return std::optional<double>(LineChi2(d, m, s)); });
    ASSERT_TRUE(a.scatter_computed);
    covered += a.scatter_low <= 0.04 && 0.04 <= a.scatter_high;
    zero_excluded += a.scatter_low > 0;
  }
  const double coverage = double(covered) / sets;
  std::printf("coverage of 4%% scatter: %.3f; zero excluded in %.3f\n", coverage, double(zero_excluded) / sets);
  EXPECT_NEAR(coverage, 0.95, 0.033);
}

TEST(Adequacy, NoScatterReadsAsDescribedAndAZeroLowerEnd) {
  std::mt19937_64 rng(5);
  int zero_low = 0;
  for (int k = 0; k < 200; ++k) {
    const Line d = MakeLine(30, 0.0, rng);
    const auto m = ModelAtZero(d);
    const Adequacy a = AssessAdequacy(LineChi2(d, m, 0), 28,
                                      [&](double s) { return std::optional<double>(LineChi2(d, m, s)); });
    zero_low += a.scatter_low == 0;
  }
  // The lower end is 0 whenever chi2 is below its 97.5% quantile: ~97.5%.
  EXPECT_GE(zero_low, 188);
}

TEST(Adequacy, PipelineAssessesWeightedFitsOnly) {
  const auto paper = ReadPaperConstants(DefaultPaperConstantsPath());
  const auto sampling = ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath()));
  auto so = SyntheticOptions::FromPaper(paper, sampling);
  PipelineOptions po;
  po.laws = {"mu_d", "mu", "phi"};
  const auto weighted = RunPipeline(MakeSyntheticDataset(so), po);
  for (const auto& f : weighted.fits) {
    EXPECT_TRUE(f.adequacy.assessed) << f.law;
    EXPECT_TRUE(f.adequacy.scatter_computed) << f.law << ": " << f.adequacy.note;
    EXPECT_NEAR(f.adequacy.p, ChiSquareSurvival(f.summary.chi2, f.summary.n - f.summary.p), 1e-12) << f.law;
  }
  so.write_se = false;
  const auto unweighted = RunPipeline(MakeSyntheticDataset(so), po);
  for (const auto& f : unweighted.fits) {
    EXPECT_FALSE(f.adequacy.assessed) << f.law;
    EXPECT_NE(f.adequacy.Text().find("unweighted"), std::string::npos) << f.adequacy.Text();
  }
}

// The misfit test on estimated SEs (issue 22, item 3): a true straight line
// of 48 points whose SEs are estimates on 6 dof (sigma_hat^2 = sigma^2
// chi2_6 / 6, as from windows of ~12 effective samples) and carry that dof.
// chi2(dof) calls the law a misfit far beyond its nominal 0.1%; the test
// that allows for the dof stays within 2x nominal.
TEST(Adequacy, MisfitTestAllowsForEstimatedSEs) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> z;
  std::chi_squared_distribution<double> chi6(6.0);
  const int sets = 2000;
  int misfit_dof = 0, misfit_chi2 = 0;
  for (int k = 0; k < sets; ++k) {
    LawData d;
    for (int i = 0; i < 48; ++i) {
      const double C = 10.0 * i / 47, m = 0.3 + 0.07 * C, sigma = 0.01;
      d.C.push_back(C);
      d.y.push_back(m + sigma * z(rng));
      d.sigma.push_back(sigma * std::sqrt(chi6(rng) / 6));
      d.sigma_dof.push_back(6);
    }
    FitOptions o;
    o.profile_intervals = false;
    const FitSummary s = FitLaw(Law::kQuasiStatic, d, o);
    misfit_dof += MisfitPValue(s.residuals, s.n - s.p, d.sigma_dof) < 0.001;
    misfit_chi2 += ChiSquareSurvival(s.chi2, s.n - s.p) < 0.001;
  }
  std::printf("misfit at p < 0.001: %.2f%% allowing for the dof, %.1f%% with chi2(dof)\n", 100.0 * misfit_dof / sets,
              100.0 * misfit_chi2 / sets);
  EXPECT_LE(misfit_dof, 4) << "2x nominal of 2000 is 4";
  EXPECT_GT(misfit_chi2, 100);
}

TEST(Adequacy, MisfitPValueIsChiSquareForExactSEsAndKeepsItsPower) {
  const std::vector<double> r = {1.5, -0.3, 2.2, -1.1, 0.4};
  double chi2 = 0;
  for (double x : r) chi2 += x * x;
  EXPECT_DOUBLE_EQ(MisfitPValue(r, 3, {}), ChiSquareSurvival(chi2, 3));
  EXPECT_DOUBLE_EQ(MisfitPValue(r, 3, std::vector<double>(5, INFINITY)), ChiSquareSurvival(chi2, 3));
  // A law that misses every point by 4 of its SEs (SEs on 6 dof), with one
  // point whose SE has 1 dof: still a misfit. (A null of sum t_nu^2 gave
  // p = 0.013 on the quick profile's phi, chi2/dof 148, for that reason.)
  std::vector<double> big(56, 4.0), nu(56, 6.0);
  nu[0] = 1;
  EXPECT_LT(MisfitPValue(big, 53, nu), 1e-6);
  // Estimated SEs weigh the same residual less than exact ones.
  EXPECT_GT(MisfitPValue(big, 53, nu), MisfitPValue(big, 53, {}));
}
