// NIST StRD nonlinear regression: certified parameters (>= 6 significant
// digits) and certified standard deviations (>= 4) from both NIST starting
// points, through the same engine FitLaw uses (FitModel). Misra1d is also
// fitted as the paper's mu_d law (mu0 = 0, mu2 = b1, I0 = 1/b2).
#include <gtest/gtest.h>

#include <cstdio>

#include "fitting/fit.hpp"
#include "fitting/laws.hpp"
#include "tests/fitting/nist_strd.hpp"

namespace gf = granrheo::fitting;
namespace gt = granrheo::fitting::testing;

namespace {

template <class F>
void CheckNist(const std::string& name) {
  const gt::NistDataset d = gt::ReadNist(name);
  ASSERT_EQ(static_cast<int>(d.parameters.size()), F::kP);
  const gf::Model model = gf::laws::MakeModel<F>(name);
  for (int start = 1; start <= 2; ++start) {
    gf::FitOptions o;
    o.profile_intervals = false;
    o.max_iterations = 1000;
    const auto s = gf::FitModel(model, gt::NistData(d), o, start == 1 ? d.start1 : d.start2);
    ASSERT_TRUE(s.converged) << name << " start " << start << "\n" << s.FullReport();
    ASSERT_TRUE(s.identifiable) << name;
    EXPECT_GE(gt::Lre(s.chi2, d.rss), 6) << name << " RSS " << s.chi2;
    double min_lre_b = 15, min_lre_sd = 15;
    for (int k = 0; k < F::kP; ++k) {
      const double lre_b = gt::Lre(s.parameters[k].value, d.certified[k]);
      const double lre_sd = gt::Lre(s.parameters[k].se, d.certified_sd[k]);
      min_lre_b = std::min(min_lre_b, lre_b);
      min_lre_sd = std::min(min_lre_sd, lre_sd);
      EXPECT_GE(lre_b, 6) << name << " start " << start << " " << d.parameters[k] << " = "
                          << s.parameters[k].value << " vs " << d.certified[k];
      EXPECT_GE(lre_sd, 4) << name << " start " << start << " sd(" << d.parameters[k]
                           << ") = " << s.parameters[k].se << " vs " << d.certified_sd[k];
    }
    std::printf("NIST %-8s start %d: min LRE parameters %.1f, standard deviations %.1f (%s)\n",
                name.c_str(), start, min_lre_b, min_lre_sd, s.covariance_method.c_str());
  }
}

}  // namespace

TEST(Nist, Misra1a) { CheckNist<gt::Misra1a>("Misra1a"); }
TEST(Nist, Misra1d) { CheckNist<gt::Misra1d>("Misra1d"); }
TEST(Nist, Rat42) { CheckNist<gt::Rat42>("Rat42"); }
TEST(Nist, Thurber) { CheckNist<gt::Thurber>("Thurber"); }

TEST(Nist, Misra1dAsMuDLaw) {
  // b1 b2 x/(1 + b2 x) = mu0 + (mu2 - mu0)/(1 + I0/x) with mu0 = 0, mu2 = b1,
  // I0 = 1/b2; sd(b2) = sd(I0)/I0^2 (the linearised covariance transforms
  // exactly under reparametrisation at the optimum).
  const gt::NistDataset d = gt::ReadNist("Misra1d");
  for (int start = 1; start <= 2; ++start) {
    const auto& s0 = start == 1 ? d.start1 : d.start2;
    gf::FitOptions o;
    o.fixed = {{"mu0", 0.0}};
    o.initial = {{"mu2", s0[0]}, {"I0", 1.0 / s0[1]}};
    o.profile_intervals = false;
    const auto s = gf::FitLaw(gf::Law::kMuD, gt::NistData(d), o);
    ASSERT_TRUE(s.converged) << s.FullReport();
    const auto* mu2 = s.Find("mu2");
    const auto* i0 = s.Find("I0");
    ASSERT_NE(mu2, nullptr);
    ASSERT_NE(i0, nullptr);
    EXPECT_EQ(s.Find("mu0"), nullptr);  // fixed parameters are not estimates
    EXPECT_GE(gt::Lre(mu2->value, d.certified[0]), 6);
    EXPECT_GE(gt::Lre(1.0 / i0->value, d.certified[1]), 6);
    EXPECT_GE(gt::Lre(mu2->se, d.certified_sd[0]), 4);
    EXPECT_GE(gt::Lre(i0->se / (i0->value * i0->value), d.certified_sd[1]), 4);
  }
}
