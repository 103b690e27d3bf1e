// Coverage of the Student-t intervals (profile_intervals = false): over 1000
// seeded datasets per law, the 95% intervals cover the truth 95% +- 3% for
// every parameter (binomial SD at 1000 trials: 0.7%). The profile-likelihood
// intervals (the default) are checked the same way in test_coverage_slow.cpp.
#include "tests/fitting/coverage_common.hpp"

namespace gf = granrheo::fitting;
namespace gt = granrheo::fitting::testing;
using gf::Law;

namespace {
constexpr int kTrials = 1000;
}

class StudentTCoverage : public ::testing::TestWithParam<Law> {};

TEST_P(StudentTCoverage, NinetyFivePercent) {
  const Law law = GetParam();
  const auto cov = gt::RunCoverage(law, kTrials, false, 7000 + static_cast<unsigned>(law));
  gt::ExpectCoverage(law, cov, false);
}

INSTANTIATE_TEST_SUITE_P(AllLaws, StudentTCoverage,
                         ::testing::Values(Law::kMuD, Law::kMuCohesive, Law::kMuJoint, Law::kPhi,
                                           Law::kF0, Law::kQuasiStatic, Law::kAcceleration,
                                           Law::kKappa),
                         [](const auto& info) { return gf::LawName(info.param); });

TEST(StudentTCoverage, NaiveNormalIntervalUnderCoversSmallFits) {
  // The check has power: alphac is fitted on 6 points (5 dof), where
  // +-1.96 SE covers only P(|t_5| < 1.96) ~ 0.89.
  const auto cov = gt::RunCoverage(Law::kF0, kTrials, false, 7100);
  const double naive = double(cov.naive.at("alphac")) / cov.trials;
  EXPECT_LT(naive, 0.92);
  EXPECT_NEAR(double(cov.reported.at("alphac")) / cov.trials, 0.95, 0.03);
}
