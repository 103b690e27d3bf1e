// Robust losses: the M-estimator (sandwich) covariance against replicas.
// On clean Gaussian data of known sigma, the SE reported with a Huber or
// Cauchy loss must match the spread of the estimates over 2000 seeded
// datasets (relative precision of that spread ~1.6%; band 5%), and the 95% intervals
// must cover. ceres::Covariance with the loss applied under-states the SE
// (Huber ~8%, Cauchy ~21%) and fails this.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "fitting/fit.hpp"
#include "tests/fitting/paper_designs.hpp"

namespace gf = granrheo::fitting;
namespace gt = granrheo::fitting::testing;
using gf::Law;

namespace {

struct Spread {
  double sd = 0, rms_se = 0, coverage = 0;
};

Spread Replicas(Law law, const char* name, gf::LossKind loss, bool absolute, int trials,
                unsigned seed) {
  const gt::Design design = gt::MakeDesign(law);
  std::mt19937_64 rng(seed);
  const double truth = gt::TruthOf(design, name);
  double sum = 0, sum2 = 0, se2 = 0;
  int hits = 0;
  for (int t = 0; t < trials; ++t) {
    gf::FitOptions o = design.options;
    o.loss = loss;
    o.loss_scale = 1.0;  // one sigma: most points feel the loss
    o.absolute_sigma = absolute;
    o.profile_intervals = false;
    const gf::FitSummary s = gf::FitLaw(law, gt::Draw(design, &rng), o);
    const auto* e = s.Find(name);
    sum += e->value;
    sum2 += e->value * e->value;
    se2 += e->se * e->se;
    hits += e->ci_low <= truth && truth <= e->ci_high;
  }
  const double n = trials, mean = sum / n;
  return {std::sqrt((sum2 / n - mean * mean) * n / (n - 1)), std::sqrt(se2 / n), hits / n};
}

// The SE must match the replicas where the asymptotics hold (b: ~150
// points); on the 6-point quasi-static line Huber's small-sample factor
// kappa^2 makes the SE conservative (measured +19% Huber, +29% Cauchy),
// so there only the coverage is checked.
void ExpectMatches(Law law, const char* name, gf::LossKind loss, bool absolute, unsigned seed,
                   bool check_se = true) {
  const Spread s = Replicas(law, name, loss, absolute, 2000, seed);
  std::printf("%-14s %-6s loss %d absolute %d: sd %.4g rms SE %.4g ratio %.3f coverage %.3f\n",
              gf::LawName(law).c_str(), name, static_cast<int>(loss), absolute, s.sd, s.rms_se,
              s.rms_se / s.sd, s.coverage);
  if (check_se) EXPECT_NEAR(s.rms_se / s.sd, 1.0, 0.05) << gf::LawName(law) << " " << name;
  EXPECT_NEAR(s.coverage, 0.95, 0.02) << gf::LawName(law) << " " << name;
}

}  // namespace

TEST(RobustCovariance, HuberMatchesReplicas) {
  ExpectMatches(Law::kQuasiStatic, "qs_s", gf::LossKind::kHuber, false, 1, false);
  ExpectMatches(Law::kMuCohesive, "b", gf::LossKind::kHuber, false, 2);
}

TEST(RobustCovariance, CauchyMatchesReplicas) {
  ExpectMatches(Law::kQuasiStatic, "qs_s", gf::LossKind::kCauchy, false, 3, false);
  ExpectMatches(Law::kMuCohesive, "b", gf::LossKind::kCauchy, false, 4);
}

TEST(RobustCovariance, AbsoluteSigmaUsesGaussianMoments) {
  ExpectMatches(Law::kMuCohesive, "b", gf::LossKind::kHuber, true, 5);
  ExpectMatches(Law::kMuCohesive, "b", gf::LossKind::kCauchy, true, 6);
}

TEST(RobustCovariance, TrivialLossUnchanged) {
  // The M-estimator factor reduces to chi2/(n - p) for the plain loss.
  ExpectMatches(Law::kMuCohesive, "b", gf::LossKind::kTrivial, false, 7);
}
