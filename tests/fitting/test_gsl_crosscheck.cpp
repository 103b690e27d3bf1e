// GSL cross-check: gsl_multifit_nlinear fits the same laws to the same data;
// parameters and covariance agree with the Ceres engine to 1e-6 relative
// (off-diagonal entries relative to sqrt(C_aa C_bb)).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fitting/fit.hpp"
#include "fitting/gsl_fit.hpp"
#include "fitting/laws.hpp"
#include "tests/fitting/nist_strd.hpp"
#include "tests/fitting/synthetic_truth.hpp"

namespace gf = granrheo::fitting;
namespace gt = granrheo::fitting::testing;
using gf::Law;

namespace {

constexpr double kRel = 1e-6;

// Points over the paper's sampling ranges (data/paper/sampling.csv).
gf::LawData PaperGrid(Law law) {
  const auto lo = gt::SamplingMin(), hi = gt::SamplingMax();
  gf::LawData d;
  const auto Is = gt::LogSpaced(lo.at("I"), hi.at("I"), 8);
  std::vector<double> Cs = gt::LinSpaced(lo.at("C"), hi.at("C"), 6);
  const std::vector<double> Ks = gt::LogSpaced(lo.at("K"), hi.at("K"), 3);
  if (law == Law::kMuD) Cs = {0.0};
  if (law == Law::kF0 || law == Law::kQuasiStatic) {
    for (double C : Cs) {
      d.I.push_back(lo.at("I"));
      d.C.push_back(C);
      d.K.push_back(hi.at("K"));
    }
    return d;
  }
  for (double I : Is)
    for (double C : Cs)
      for (double K : (law == Law::kMuCohesive || law == Law::kMuJoint) ? Ks : std::vector<double>{hi.at("K")}) {
        d.I.push_back(I);
        d.C.push_back(C);
        d.K.push_back(K);
        d.aux.push_back(10 * I);
      }
  return d;
}

void Compare(const gf::FitSummary& s, const gf::GslFitResult& g, const std::string& what) {
  ASSERT_TRUE(g.ok) << what << ": " << g.message;
  ASSERT_TRUE(s.converged && s.identifiable) << what << "\n" << s.FullReport();
  ASSERT_EQ(g.values.size(), s.parameters.size()) << what;
  EXPECT_NEAR(g.chi2, s.chi2, 1e-9 * s.chi2) << what;
  for (size_t a = 0; a < g.values.size(); ++a) {
    EXPECT_EQ(g.names[a], s.parameters[a].name);
    EXPECT_NEAR(g.values[a], s.parameters[a].value, kRel * std::abs(s.parameters[a].value))
        << what << " " << g.names[a];
    for (size_t b = 0; b < g.values.size(); ++b) {
      const double scale = std::sqrt(s.covariance(a, a) * s.covariance(b, b));
      EXPECT_NEAR(g.covariance(a, b), s.covariance(a, b), kRel * scale)
          << what << " cov(" << g.names[a] << ", " << g.names[b] << ")";
    }
  }
}

}  // namespace

TEST(GslCrossCheck, AllLawsWeightedAndUnweighted) {
  const auto c = gt::PaperConstants();
  const std::map<std::string, double> extra = {{"F0", 1 + c.at("alphac") * 4}, {"kappa", 0.5}};
  std::mt19937_64 rng(2024);
  for (Law law : {Law::kMuD, Law::kMuCohesive, Law::kMuJoint, Law::kPhi, Law::kF0,
                  Law::kQuasiStatic, Law::kAcceleration, Law::kKappa}) {
    const auto model = gf::LawModel(law);
    const auto truth = gt::Truth(model, extra);
    for (bool weighted : {false, true}) {
      for (bool absolute : {false, true}) {
        gf::LawData d = PaperGrid(law);
        std::vector<double> sigma;
        for (size_t i = 0; i < d.I.size(); ++i) {
          gf::ModelPoint x{d.I[i], d.C[i], d.K[i], d.aux.empty() ? 0.0 : d.aux[i]};
          // ~2% relative noise, varying per point when weighted.
          sigma.push_back(std::abs(model.eval(truth.data(), x, nullptr)) * (weighted ? 0.01 + 0.02 * (i % 3) : 0.02));
        }
        gt::AddNoise(model, truth, &d, sigma, &rng, weighted);
        gf::FitOptions o;
        o.absolute_sigma = absolute;
        o.profile_intervals = false;
        gf::GslFitOptions go;
        go.absolute_sigma = absolute;
        if (law == Law::kMuCohesive) {
          o.fixed = {{"mu0", truth[0]}, {"mu2", truth[1]}, {"I0", truth[2]}};
        }
        if (law == Law::kKappa) o.fixed = {{"F0", truth[0]}};
        go.fixed = o.fixed;
        const auto s = gf::FitLaw(law, d, o);
        const auto g = gf::GslFitLaw(law, d, go);
        Compare(s, g, gf::LawName(law) + (weighted ? " weighted" : " unweighted") +
                          (absolute ? " absolute" : " scaled"));
      }
    }
  }
}

TEST(GslCrossCheck, NistThurberAndRat42) {
  // The harder NIST sets through both solvers from NIST start 1.
  auto run = [](auto functor_tag, const std::string& name) {
    using F = decltype(functor_tag);
    const auto d = gt::ReadNist(name);
    const auto model = gf::laws::MakeModel<F>(name);
    gf::FitOptions o;
    o.profile_intervals = false;
    o.max_iterations = 1000;
    const auto s = gf::FitModel(model, gt::NistData(d), o, d.start1);
    const auto g = gf::GslFitModel(model, gt::NistData(d), d.start1, {});
    Compare(s, g, name);
  };
  run(gt::Rat42{}, "Rat42");
  run(gt::Thurber{}, "Thurber");
}
