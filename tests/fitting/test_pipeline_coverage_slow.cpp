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
