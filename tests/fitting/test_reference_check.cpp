// The regression bands against a reference: identical runs pass with z = 0;
// runs that are independent draws of the same means fail no more often than
// the family-wise alpha (Monte Carlo, against the binomial); a shift of a few
// combined SE in one case fails and names it; a case missing on either side
// fails.
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "fitting/reference_check.hpp"

namespace gf = granrheo::fitting;

namespace {

struct Case {
  double I, C, mu, mu_se, phi, phi_se;
};

gf::Dataset Make(const std::vector<Case>& cases) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "I,C,K,seed,grains,strain,mu,mu_se,phi,phi_se\n";
  for (const auto& c : cases)
    csv << c.I << "," << c.C << ",0.001,1,300,3," << c.mu << "," << c.mu_se << "," << c.phi << "," << c.phi_se << "\n";
  std::istringstream in(csv.str());
  return gf::ReadCsvStream(in, "test.csv");
}

// 13 cases, as the smoke profile.
std::vector<Case> Reference() {
  std::vector<Case> v;
  for (double I : {0.01, 0.03, 0.1, 0.3})
    for (double C : {0.0, 2.0, 10.0}) v.push_back({I, C, 0.3 + I + 0.05 * C, 0.01, 0.8 - 0.2 * I, 0.002});
  v.push_back({0.1, 2, 0.5, 0.015, 0.77, 0.003});
  return v;
}

}  // namespace

TEST(ReferenceCheck, IdenticalRunsPassWithZeroDistance) {
  const auto ref = Make(Reference());
  const auto check = gf::CheckAgainstReference(ref, ref);
  EXPECT_TRUE(check.Passed()) << check.Markdown();
  EXPECT_EQ(check.comparisons.size(), 26u);
  for (const auto& c : check.comparisons) EXPECT_EQ(c.z, 0);
  // Bonferroni over 26 comparisons at alpha = 0.01: Phi^-1(1 - 0.01/52) = 3.5504
  // (Python: statistics.NormalDist().inv_cdf(1 - 0.01 / 52)).
  EXPECT_NEAR(check.z_max, 3.5504, 1e-4);
}

TEST(ReferenceCheck, IndependentDrawsFailAtMostAtTheFamilyAlpha) {
  // Both sides drawn around the same true means with their SEs: a correct
  // code after a trajectory-changing edit.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> z;
  const auto truth = Reference();
  const int trials = 4000;
  int failed = 0;
  for (int t = 0; t < trials; ++t) {
    auto a = truth, b = truth;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      a[k].mu += truth[k].mu_se * z(rng);
      a[k].phi += truth[k].phi_se * z(rng);
      b[k].mu += truth[k].mu_se * z(rng);
      b[k].phi += truth[k].phi_se * z(rng);
    }
    failed += !gf::CheckAgainstReference(Make(a), Make(b)).Passed();
  }
  // Bonferroni: P(fail) <= 0.01, and close to it for 26 nearly independent
  // tests (1 - (1 - 0.01/26)^26 = 0.00995). Binomial sd at 4000 trials: 0.0016.
  const double rate = double(failed) / trials;
  EXPECT_LT(rate, 0.0100 + 3 * 0.0016) << failed << " of " << trials;
  EXPECT_GT(rate, 0.0100 - 3 * 0.0016) << failed << " of " << trials << ": bands wider than derived";
}

TEST(ReferenceCheck, AShiftOfFiveCombinedSeFailsAndIsNamed) {
  const auto truth = Reference();
  auto shifted = truth;
  shifted[4].mu += 5 * std::sqrt(2.0) * truth[4].mu_se;  // 5 combined SE
  const auto check = gf::CheckAgainstReference(Make(shifted), Make(truth));
  EXPECT_FALSE(check.Passed());
  int failed = 0;
  for (const auto& c : check.comparisons) {
    if (c.pass) continue;
    ++failed;
    EXPECT_EQ(c.column, "mu");
    EXPECT_EQ(c.I, truth[4].I);
    EXPECT_EQ(c.C, truth[4].C);
    EXPECT_NEAR(c.z, 5, 1e-9);
  }
  EXPECT_EQ(failed, 1);
  EXPECT_NE(check.Markdown().find("**no**"), std::string::npos);
}

TEST(ReferenceCheck, ACaseMissingOnEitherSideFails) {
  const auto truth = Reference();
  auto fewer = truth;
  fewer.pop_back();
  const auto a = gf::CheckAgainstReference(Make(fewer), Make(truth));
  EXPECT_FALSE(a.Passed());
  ASSERT_EQ(a.unmatched.size(), 1u);
  EXPECT_NE(a.unmatched[0].find("was not run"), std::string::npos) << a.unmatched[0];
  const auto b = gf::CheckAgainstReference(Make(truth), Make(fewer));
  EXPECT_FALSE(b.Passed());
  ASSERT_EQ(b.unmatched.size(), 1u);
  EXPECT_NE(b.unmatched[0].find("has no reference case"), std::string::npos) << b.unmatched[0];
  EXPECT_THROW(gf::CheckAgainstReference(Make(truth), Make(truth), {{"Z"}, 0.01}), std::invalid_argument);
}

// The averaging window is the run's outcome (where the steady start was
// detected), not part of the case: a run whose window came out 4.5 is the
// reference's case all the same.
TEST(ReferenceCheck, TheMeasuredWindowIsNotPartOfTheCase) {
  const auto ref = Make(Reference());
  std::ostringstream csv;
  csv.precision(17);
  csv << "I,C,K,seed,grains,strain,mu,mu_se,phi,phi_se\n";
  for (const auto& c : Reference())
    csv << c.I << "," << c.C << ",0.001,1,300," << (c.I == 0.1 ? 4.51 : 3.0) << "," << c.mu << "," << c.mu_se << ","
        << c.phi << "," << c.phi_se << "\n";
  std::istringstream in(csv.str());
  const auto runs = gf::ReadCsvStream(in, "runs.csv");
  const auto check = gf::CheckAgainstReference(runs, ref);
  EXPECT_TRUE(check.unmatched.empty()) << check.Markdown();
  EXPECT_TRUE(check.Passed()) << check.Markdown();
  // Another seed is another case.
  std::istringstream other("I,C,K,seed,grains,strain,mu,mu_se,phi,phi_se\n0.01,0,0.001,2,300,3,0.3,0.01,0.8,0.002\n");
  EXPECT_FALSE(gf::CheckAgainstReference(gf::ReadCsvStream(other, "o.csv"), ref).unmatched.empty());
}

// IsValid: true for the defaults (leaving *why alone); else false with the
// reason, which CheckAgainstReference throws before comparing anything.
TEST(ReferenceCheck, OptionsNameWhatIsWrong) {
  gf::ReferenceCheckOptions o;
  std::string why = "untouched";
  EXPECT_TRUE(o.IsValid(&why));
  EXPECT_TRUE(o.IsValid(nullptr));
  EXPECT_EQ(why, "untouched");
  o.family_alpha = 1;
  EXPECT_FALSE(o.IsValid(nullptr));
  ASSERT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "family_alpha: must be in (0, 1), got 1");
  o = {};
  o.columns.clear();
  ASSERT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "columns: none given");
  const auto ref = Make(Reference());
  try {
    gf::CheckAgainstReference(ref, ref, o);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "reference check: columns: none given");
  }
}
