// As test_pipeline_coverage.cpp, with the default profile-likelihood
// intervals (staged ones widened by the upstream variance and the
// Welch-Satterthwaite dof).
#include "tests/fitting/pipeline_coverage.hpp"

namespace gf = granrheo::fitting;
namespace gt = granrheo::fitting::testing;

TEST(PipelineCoverage, StagedProfile) {
  const auto c = gt::RunPipelineCoverage(gf::MuMode::kStaged, true, 1000, 70000);
  gt::ExpectPipelineCoverage(c, "staged-p", {}, 0.0);
}

TEST(PipelineCoverage, JointProfile) {
  const auto c = gt::RunPipelineCoverage(gf::MuMode::kJoint, true, 1000, 80000);
  gt::ExpectPipelineCoverage(c, "joint-p", {}, 0.0);
}

// A user who fixes one of mu_d's constants (fit --fix mu0=...): the staged
// pipeline then carries only mu2's and I0's uncertainty into b and I1
// (issue 21's --fix; not measured when it landed). mu_d's and g's free
// constants cover 95% +- 2% (the phi and F0 laws do not see mu0; the tests
// above score them). Without the propagation when a user fixes a mu_d
// constant, b covers 0.51 and I1 0.53 (SE ratios 0.38, 0.37).
TEST(PipelineCoverage, StagedProfileWithMu0Fixed) {
  auto c = gt::RunPipelineCoverage(gf::MuMode::kStaged, true, 1000, 90000, {"mu0"});
  EXPECT_EQ(c.hits.count("mu0"), 0u) << "a fixed parameter has no interval to score";
  for (auto it = c.hits.begin(); it != c.hits.end();)
    it = (it->first == "mu2" || it->first == "I0" || it->first == "b" || it->first == "I1") ? std::next(it)
                                                                                            : c.hits.erase(it);
  ASSERT_EQ(c.hits.size(), 4u);
  gt::ExpectPipelineCoverage(c, "staged-p-fix-mu0", {"b", "I1"}, 0.07);
}
