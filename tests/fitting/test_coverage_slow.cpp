// Coverage of the intervals FitSummary reports by default (profile
// likelihood, Student-t fallback): over 1000 seeded datasets per law, the 95%
// intervals cover the truth 95% +- 3% for every parameter. Slow (~40 s in all).
#include "tests/fitting/coverage_common.hpp"

namespace gf = granrheo::fitting;
namespace gt = granrheo::fitting::testing;
using gf::Law;

namespace {
constexpr int kTrials = 1000;
}

class ProfileCoverage : public ::testing::TestWithParam<Law> {};

TEST_P(ProfileCoverage, NinetyFivePercent) {
  const Law law = GetParam();
  const auto cov = gt::RunCoverage(law, kTrials, true, 9000 + static_cast<unsigned>(law));
  gt::ExpectCoverage(law, cov, true);
  // The profile is what is reported, except for rare documented fallbacks.
  for (const auto& [name, n] : cov.profiled) EXPECT_GE(n, 0.99 * kTrials) << name;
}

INSTANTIATE_TEST_SUITE_P(AllLaws, ProfileCoverage,
                         ::testing::Values(Law::kMuD, Law::kMuCohesive, Law::kMuJoint, Law::kPhi,
                                           Law::kF0, Law::kQuasiStatic, Law::kAcceleration,
                                           Law::kKappa),
                         [](const auto& info) { return gf::LawName(info.param); });
