// Coverage of the intervals FitSummary reports by default (profile
// likelihood, Student-t fallback): over 1000 seeded datasets per law, the 95%
// intervals cover the truth 95% +- 3% for every parameter. Slow (~40 s in all).
#include "tests/fitting/coverage_common.hpp"

#include <cstdio>
#include <map>
#include <random>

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

TEST(ProfileCoverage, WeaklyConstrainedI0AsInThePaper) {
  // Noise such that SE(I0)/I0 ~ 0.45, as the paper's I0 = 0.0316 +- 0.015:
  // the linearised (Student-t) interval of I0 under-covers (about 0.91 here),
  // the profile interval keeps 95% +- 3%.
  const gf::Model m = gf::LawModel(Law::kMuD);
  const auto truth = gt::Truth(m);
  const auto lo = gt::SamplingMin(), hi = gt::SamplingMax();
  std::mt19937_64 rng(11);
  std::map<std::string, int> reported, student;
  double se_rel = 0;
  for (int t = 0; t < kTrials; ++t) {
    gf::LawData d;
    d.I = gt::LogSpaced(lo.at("I"), hi.at("I"), 10);
    gt::AddNoise(m, truth, &d, std::vector<double>(10, 0.04), &rng, true);
    const auto s = gf::FitLaw(Law::kMuD, d, {});
    for (size_t k = 0; k < s.parameters.size(); ++k) {
      const auto& e = s.parameters[k];
      reported[e.name] += (e.ci_low <= truth[k] && truth[k] <= e.ci_high);
      student[e.name] += (e.t_low <= truth[k] && truth[k] <= e.t_high);
      if (e.name == "I0") se_rel += e.se / truth[k] / kTrials;
    }
  }
  std::printf("weak I0: mean SE(I0)/I0 = %.2f\n", se_rel);
  EXPECT_GT(se_rel, 0.3);
  for (const auto& [name, hits] : reported) {
    std::printf("weak I0 coverage %-4s profile %.3f, student-t %.3f\n", name.c_str(),
                double(hits) / kTrials, double(student[name]) / kTrials);
    EXPECT_NEAR(double(hits) / kTrials, 0.95, 0.03) << name;
  }
  EXPECT_GT(reported["I0"], student["I0"]);
}
