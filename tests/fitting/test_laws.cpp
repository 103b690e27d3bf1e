// The laws as written in the paper (hand-coded here independently of
// fitting/laws.hpp), their limits, and the autodiff gradients against
// central finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "fitting/fit.hpp"
#include "fitting/laws.hpp"
#include "tests/fitting/synthetic_truth.hpp"

namespace gf = granrheo::fitting;
namespace gt = granrheo::fitting::testing;
using gf::Law;

TEST(Laws, MatchPaperFormulas) {
  const auto c = gt::PaperConstants();
  const double mu0 = c.at("mu0"), mu2 = c.at("mu2"), I0 = c.at("I0"), b = c.at("b"), I1 = c.at("I1");
  for (double I : {5e-3, 0.03, 0.3}) {
    for (double C : {0.0, 1.0, 10.0}) {
      for (double K : {1e-5, 1e-3}) {
        const gf::ModelPoint x{I, C, K, 2.0};
        const double mud = mu0 + (mu2 - mu0) / (1 + I0 / I);
        const double W = C * std::sqrt(K) / I;
        const double g = 1 + b * W / (1 + I1 / I);
        const double t5[5] = {mu0, mu2, I0, b, I1};
        EXPECT_NEAR(gf::laws::MuD::Eval(t5, x), mud, 1e-15);
        EXPECT_NEAR(gf::laws::MuCohesive::Eval(t5, x), mud * g, 1e-14);
        const double tp[3] = {c.at("phi0"), c.at("bphi"), c.at("cphi")};
        EXPECT_NEAR(gf::laws::Phi::Eval(tp, x), (tp[0] - tp[1] * I) * (1 - tp[2] * C), 1e-15);
        const double ta[1] = {c.at("alphac")};
        EXPECT_NEAR(gf::laws::F0::Eval(ta, x), 1 + ta[0] * C, 1e-15);
        const double tq[2] = {c.at("qs_a"), c.at("qs_s")};
        EXPECT_NEAR(gf::laws::QuasiStatic::Eval(tq, x), tq[0] + tq[1] * C, 1e-15);
        const double tA[1] = {c.at("aA")};
        EXPECT_NEAR(gf::laws::Acceleration::Eval(tA, x), tA[0] * I, 1e-15);
        const double tk[2] = {1.3, 0.4};
        EXPECT_NEAR(gf::laws::Kappa::Eval(tk, x), 1.3 + 0.4 * 2.0, 1e-15);
      }
    }
  }
}

TEST(Laws, PaperLimitsOfG) {
  // g(I << I1) -> 1 + b C sqrt(K)/I1;  g(I >> I1) -> 1 + b W  (paper eqs. after eq:g).
  const double t5[5] = {0.3, 0.8, 0.03, 0.5, 0.06};
  const double C = 4, K = 1e-3;
  const gf::ModelPoint small{1e-7, C, K, 0}, large{1e5, C, K, 0};
  auto g = [&](const gf::ModelPoint& x) {
    return gf::laws::MuCohesive::Eval(t5, x) / gf::laws::MuD::Eval(t5, x);
  };
  EXPECT_NEAR(g(small), 1 + t5[3] * C * std::sqrt(K) / t5[4], 1e-4);
  EXPECT_NEAR(g(large), 1 + t5[3] * C * std::sqrt(K) / 1e5, 1e-9);
  // mu_d(0) = mu0, mu_d(inf) = mu2.
  EXPECT_NEAR(gf::laws::MuD::Eval(t5, gf::ModelPoint{1e-12, 0, 0, 0}), t5[0], 1e-9);
  EXPECT_NEAR(gf::laws::MuD::Eval(t5, gf::ModelPoint{1e12, 0, 0, 0}), t5[1], 1e-9);
}

TEST(Laws, AutodiffGradientsMatchFiniteDifferences) {
  for (Law law : {Law::kMuD, Law::kMuJoint, Law::kPhi, Law::kF0, Law::kQuasiStatic,
                  Law::kAcceleration, Law::kKappa}) {
    const auto m = gf::LawModel(law);
    const auto truth = gt::Truth(m, {{"F0", 2.0}, {"kappa", 0.5}});
    const gf::ModelPoint x{0.02, 3.0, 1e-4, 0.2};
    std::vector<double> grad(truth.size());
    m.eval(truth.data(), x, grad.data());
    for (size_t k = 0; k < truth.size(); ++k) {
      auto tp = truth, tm = truth;
      const double h = 1e-6 * std::max(1e-3, std::abs(truth[k]));
      tp[k] += h;
      tm[k] -= h;
      const double fd = (m.eval(tp.data(), x, nullptr) - m.eval(tm.data(), x, nullptr)) / (2 * h);
      EXPECT_NEAR(grad[k], fd, 1e-6 * std::max(1.0, std::abs(fd))) << gf::LawName(law) << " " << m.parameter_names[k];
    }
  }
}

TEST(Laws, NamesAndModelsAgree) {
  for (Law law : {Law::kMuD, Law::kMuCohesive, Law::kMuJoint, Law::kPhi, Law::kF0,
                  Law::kQuasiStatic, Law::kAcceleration, Law::kKappa}) {
    const auto m = gf::LawModel(law);
    EXPECT_EQ(m.name, gf::LawName(law));
    for (const auto& n : gf::ParameterNames(law)) {
      EXPECT_NE(std::find(m.parameter_names.begin(), m.parameter_names.end(), n), m.parameter_names.end())
          << gf::LawName(law) << " " << n;
    }
  }
  // Every fitted name the paper reports is in data/paper/constants.csv.
  const auto c = gt::PaperConstants();
  for (Law law : {Law::kMuD, Law::kMuCohesive, Law::kPhi, Law::kF0, Law::kQuasiStatic, Law::kAcceleration}) {
    for (const auto& n : gf::ParameterNames(law)) EXPECT_TRUE(c.count(n)) << n;
  }
}
