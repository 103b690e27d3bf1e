// The misfit test's false-alarm rate on data drawn from the laws themselves
// (issue 22, item 1). Synthetic datasets from constants other than the
// paper's, with exact SEs, are run through the default pipeline (staged) and
// the joint mode; every law's chi^2 must read as chi^2(dof): the share of
// datasets called a misfit (p < 0.001) at most 0.2%, and the mean chi^2/dof
// within 1 +- 0.05.
//
// Before the staged chi^2 counted mu_d's uncertainty the staged mu law was a
// misfit in ~10% of datasets (mean chi^2/dof ~1.3) and kappa at C = 10 in
// several percent; this test then fails on both. (With kappa > 0 the F0
// law's points, F at the lowest I, sit kappa A(I_min) above 1 + alphac C:
// mean chi^2/dof 1.10 and 0.35% misfits here, a real bias of the paper's
// choice, so F0 is checked on data with kappa = 0.)
//
// Power and noise: with N datasets and a true rate of 0.1% the count is
// Poisson(N/1000); N = 4000 gives a 2% chance per law of exceeding 0.2% by
// luck (the seeds are fixed, so the test is reproducible), and the mean of
// chi^2/dof has an SE of sqrt(2/(dof N)) <= 0.009 for every law here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "fitting/compare.hpp"
#include "fitting/paper.hpp"
#include "fitting/pipeline.hpp"
#include "fitting/synthetic.hpp"

using namespace granrheo::fitting;

namespace {

constexpr int kSets = 4000;

SyntheticOptions OtherTruth(std::uint64_t seed, double kappa = 0.15) {
  const auto paper = ReadPaperConstants(DefaultPaperConstantsPath());
  const auto sampling = ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath()));
  SyntheticOptions o = SyntheticOptions::FromPaper(paper, sampling);
  // Not the paper's constants: a stiffer mu_d, weaker cohesion, more dilatancy.
  o.truth = {{"mu0", 0.30}, {"mu2", 0.95}, {"I0", 0.05},  {"b", 0.40},   {"I1", 0.08},  {"phi0", 0.80},
             {"bphi", 0.35}, {"cphi", 0.02}, {"alphac", 0.35}, {"aA", 8.0}, {"kappa", kappa}};
  o.seed = seed;
  return o;
}

// kappa_C2, kappa_C10, ... pool as one law.
std::string Family(const std::string& law) { return law.rfind("kappa_C", 0) == 0 ? "kappa" : law; }

struct Tally {
  int fits = 0, misfits = 0;
  double chi2_dof_sum = 0;
};

std::map<std::string, Tally> Campaign(MuMode mode, const std::vector<std::string>& laws, double kappa = 0.15) {
  const auto paper = ReadPaperConstants(DefaultPaperConstantsPath());
  std::map<std::string, Tally> tally;
  for (int s = 1; s <= kSets; ++s) {
    const Dataset ds = MakeSyntheticDataset(OtherTruth(1000000 + s, kappa));
    PipelineOptions po;
    po.mode = mode;
    po.laws = laws;
    po.intrinsic_scatter = false;       // the chi^2 does not depend on it
    po.fit.profile_intervals = false;   // nor on the intervals
    const PipelineResult res = RunPipeline(ds, po);
    const ComparisonTable t = Compare(res.fits, paper, {});
    for (const FitRecord& f : t.fits) {
      if (!f.chi2_dof || !f.chi2_p) continue;
      Tally& x = tally[Family(f.law)];
      ++x.fits;
      x.misfits += f.misfit;
      x.chi2_dof_sum += *f.chi2_dof;
    }
  }
  return tally;
}

void Check(const std::map<std::string, Tally>& tally, const char* mode) {
  for (const auto& [law, x] : tally) {
    const double rate = double(x.misfits) / x.fits, mean = x.chi2_dof_sum / x.fits;
    std::printf("%-7s %-14s fits %6d  misfit rate %.4f%%  mean chi2/dof %.4f\n", mode, law.c_str(), x.fits,
                100 * rate, mean);
    EXPECT_LE(rate, 0.002) << mode << " " << law << ": " << x.misfits << " of " << x.fits << " called misfit";
    EXPECT_NEAR(mean, 1.0, 0.05) << mode << " " << law;
  }
}

}  // namespace

TEST(MisfitCalibration, StagedLawsReadAsChiSquareOnDataFromTheLaws) {
  auto tally = Campaign(MuMode::kStaged, {});
  for (const char* law : {"mu_d", "mu", "phi", "F0", "quasi_static", "acceleration", "kappa"})
    EXPECT_TRUE(tally.count(law)) << law << " was not fitted";
  // F0 is F at the lowest I, which carries kappa A(I_min) = kappa aA I_min
  // beside 1 + alphac C: not the F0 law's data here (next test).
  tally.erase("F0");
  Check(tally, "staged");
}

TEST(MisfitCalibration, F0ReadsAsChiSquareWhenFAtTheLowestIIsF0) {
  // kappa = 0: F = 1 + alphac C at every I, so the F0 law is exact.
  const auto tally = Campaign(MuMode::kStaged, {"F0"}, 0.0);
  ASSERT_TRUE(tally.count("F0"));
  Check(tally, "kappa=0");
}

TEST(MisfitCalibration, JointMuReadsAsChiSquareOnDataFromTheLaws) {
  // phi, F0, quasi_static, acceleration and kappa are the same fits in both
  // modes; only mu differs.
  const auto tally = Campaign(MuMode::kJoint, {"mu"});
  ASSERT_TRUE(tally.count("mu_joint"));
  Check(tally, "joint");
}
