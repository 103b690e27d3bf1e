// Synthetic recovery: one seeded dataset per law, drawn from the laws with the
// paper's constants over the paper's sampling with Gaussian noise of known
// sigma. Every fitted constant is within 3 SE of the truth, and the fit's
// chi2/dof is consistent with the known noise.
#include <gtest/gtest.h>

#include <cmath>

#include "fitting/fit.hpp"
#include "fitting/statistics.hpp"
#include "tests/fitting/paper_designs.hpp"

namespace gf = granrheo::fitting;
namespace gt = granrheo::fitting::testing;
using gf::Law;

class SyntheticRecovery : public ::testing::TestWithParam<Law> {};

TEST_P(SyntheticRecovery, WithinThreeStandardErrors) {
  const Law law = GetParam();
  const gt::Design design = gt::MakeDesign(law);
  std::mt19937_64 rng(1000 + static_cast<int>(law));
  for (bool absolute : {false, true}) {
    const gf::LawData data = gt::Draw(design, &rng);
    gf::FitOptions o = design.options;
    o.absolute_sigma = absolute;
    const auto s = gf::FitLaw(law, data, o);
    ASSERT_TRUE(s.converged && s.identifiable) << s.FullReport();
    EXPECT_TRUE(s.warnings.empty()) << s.FullReport();
    for (const auto& e : s.parameters) {
      const double truth = gt::TruthOf(design, e.name);
      EXPECT_LT(std::abs(e.value - truth), 3 * e.se)
          << gf::LawName(law) << " " << e.name << " = " << e.value << " +- " << e.se
          << ", truth " << truth;
      EXPECT_LE(e.ci_low, e.value);
      EXPECT_GE(e.ci_high, e.value);
    }
    // chi2 ~ chi2(n - p): outside the 0.1%..99.9% band means wrong residuals/weights.
    const int dof = s.n - s.p;
    EXPECT_GT(s.chi2, gf::ChiSquareQuantile(0.001, dof)) << s.FullReport();
    EXPECT_LT(s.chi2, gf::ChiSquareQuantile(0.999, dof)) << s.FullReport();
  }
}

INSTANTIATE_TEST_SUITE_P(AllLaws, SyntheticRecovery,
                         ::testing::Values(Law::kMuD, Law::kMuCohesive, Law::kMuJoint, Law::kPhi,
                                           Law::kF0, Law::kQuasiStatic, Law::kAcceleration,
                                           Law::kKappa),
                         [](const auto& info) { return gf::LawName(info.param); });
