// FitLaw core behaviour: input validation, flags (too few points, bounds,
// singular covariance), covariance against closed-form linear regression,
// profile == Student-t for linear models, the DENSE_SVD -> SPARSE_QR
// fallback, and per-point robust losses.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include "fitting/fit.hpp"
#include "fitting/statistics.hpp"
#include "tests/fitting/synthetic_truth.hpp"

namespace gf = granrheo::fitting;
using gf::Law;

namespace {

// Quasi-static line data y = a + s C + noise.
gf::LawData LineData(int n, double a, double s, double sigma, unsigned seed, double cmax = 10) {
  gf::LawData d;
  d.C = gf::testing::LinSpaced(0, cmax, n);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  for (double c : d.C) d.y.push_back(a + s * c + sigma * normal(rng));
  return d;
}

// Closed-form weighted linear regression y = X beta: beta, (X^T W X)^-1.
struct Ols {
  Eigen::VectorXd beta;
  Eigen::MatrixXd xtwx_inv;
  double chi2;
};
Ols LinearRegression(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::VectorXd& w) {
  // Solve by centring-free normal equations in long double to be an independent path.
  const int p = static_cast<int>(X.cols());
  Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> A(p, p);
  Eigen::Matrix<long double, Eigen::Dynamic, 1> b(p);
  A.setZero();
  b.setZero();
  for (int i = 0; i < X.rows(); ++i) {
    const long double wi = (long double)w(i) * w(i);
    for (int a = 0; a < p; ++a) {
      b(a) += wi * X(i, a) * y(i);
      for (int c = 0; c < p; ++c) A(a, c) += wi * X(i, a) * X(i, c);
    }
  }
  const auto Ainv = A.inverse();
  Ols o;
  o.beta = (Ainv * b).cast<double>();
  o.xtwx_inv = Ainv.cast<double>();
  o.chi2 = 0;
  for (int i = 0; i < X.rows(); ++i) o.chi2 += std::pow((y(i) - X.row(i).dot(o.beta)) * w(i), 2);
  return o;
}

}  // namespace

TEST(FitValidation, LengthMismatchNamesField) {
  gf::LawData d;
  d.I = {0.01, 0.02, 0.05};
  d.y = {0.3, 0.31};
  try {
    gf::FitLaw(Law::kMuD, d, {});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'I'"), std::string::npos) << e.what();
  }
}

TEST(FitValidation, NaNNamesIndexAndField) {
  gf::LawData d;
  d.I = {0.01, 0.02, 0.05, 0.1};
  d.y = {0.3, 0.31, NAN, 0.4};
  try {
    gf::FitLaw(Law::kMuD, d, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("point 2"), std::string::npos) << w;
    EXPECT_NE(w.find("'y'"), std::string::npos) << w;
  }
}

TEST(FitValidation, NonPositiveSigmaNamesIndex) {
  gf::LawData d;
  d.I = {0.01, 0.02, 0.05, 0.1};
  d.y = {0.3, 0.31, 0.35, 0.4};
  d.sigma = {0.01, 0.0, 0.01, 0.01};
  try {
    gf::FitLaw(Law::kMuD, d, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("point 1"), std::string::npos) << w;
    EXPECT_NE(w.find("'sigma'"), std::string::npos) << w;
  }
}

TEST(FitValidation, OutOfDomainNamesIndexAndField) {
  gf::LawData d;
  d.I = {0.01, 0.02, -0.05, 0.1};
  d.y = {0.3, 0.31, 0.35, 0.4};
  EXPECT_THROW(gf::FitLaw(Law::kMuD, d, {}), std::invalid_argument);
  try {
    gf::FitLaw(Law::kMuD, d, {});
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("point 2"), std::string::npos) << w;
    EXPECT_NE(w.find("'I'"), std::string::npos) << w;
  }
  gf::LawData f;
  f.C = {0, 1, -2};
  f.y = {1, 1.2, 1.5};
  EXPECT_THROW(gf::FitLaw(Law::kF0, f, {}), std::invalid_argument);
  gf::LawData missing;  // mu needs C and K
  missing.I = {0.01, 0.02};
  missing.y = {0.3, 0.3};
  gf::FitOptions o;
  o.fixed = {{"mu0", 0.3}, {"mu2", 0.8}, {"I0", 0.03}};
  EXPECT_THROW(gf::FitLaw(Law::kMuCohesive, missing, o), std::invalid_argument);
}

TEST(FitValidation, StagedMuNeedsFixedMuD) {
  gf::LawData d;
  d.I = {0.01, 0.02, 0.05};
  d.C = {1, 2, 3};
  d.K = {1e-3, 1e-3, 1e-3};
  d.y = {0.3, 0.31, 0.35};
  EXPECT_THROW(gf::FitLaw(Law::kMuCohesive, d, {}), std::invalid_argument);
  gf::FitOptions o;
  o.fixed = {{"nonsense", 1.0}};
  EXPECT_THROW(gf::FitLaw(Law::kMuD, d, o), std::invalid_argument);
}

TEST(FitFlags, TooFewPointsIsNotIdentifiable) {
  gf::LawData d;
  d.I = {0.01, 0.05, 0.2};
  d.y = {0.3, 0.4, 0.6};
  const auto s = gf::FitLaw(Law::kMuD, d, {});
  EXPECT_EQ(s.n, 3);
  EXPECT_EQ(s.p, 3);
  EXPECT_FALSE(s.identifiable);
  ASSERT_EQ(s.parameters.size(), 3u);
  for (const auto& e : s.parameters) EXPECT_TRUE(std::isnan(e.se)) << e.name;
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings.back().find("too few points"), std::string::npos);
  EXPECT_NE(s.FullReport().find("NO"), std::string::npos);

  gf::LawData empty;
  const auto e = gf::FitLaw(Law::kF0, empty, {});
  EXPECT_FALSE(e.identifiable);
  EXPECT_FALSE(e.warnings.empty());
}

TEST(FitFlags, ParameterAtBoundIsFlagged) {
  // True I0 = paper value; a lower bound above it forces I0 onto the bound.
  const auto model = gf::LawModel(Law::kMuD);
  const auto truth = gf::testing::Truth(model);
  gf::LawData d;
  d.I = gf::testing::LogSpaced(5e-3, 0.3, 15);
  std::mt19937_64 rng(7);
  gf::testing::AddNoise(model, truth, &d, std::vector<double>(15, 1e-3), &rng, true);
  gf::FitOptions o;
  o.lower_bounds["I0"] = 3 * truth[2];
  const auto s = gf::FitLaw(Law::kMuD, d, o);
  const auto* i0 = s.Find("I0");
  ASSERT_NE(i0, nullptr);
  EXPECT_TRUE(i0->at_bound);
  EXPECT_DOUBLE_EQ(i0->value, 3 * truth[2]);
  EXPECT_TRUE(std::isnan(i0->se));
  EXPECT_TRUE(std::isnan(i0->ci_low));
  EXPECT_FALSE(s.Find("mu0")->at_bound);
  EXPECT_TRUE(std::isfinite(s.Find("mu0")->se));
  bool warned = false;
  for (const auto& w : s.warnings) warned |= w.find("I0 ended at its lower bound") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_NE(s.BriefReport().find("AT BOUND"), std::string::npos);
}

TEST(FitFlags, CollinearDataIsNotIdentifiable) {
  // All points at one C: qs_a and qs_s cannot be separated.
  gf::LawData d;
  d.C = {2, 2, 2, 2, 2};
  d.y = {0.4, 0.41, 0.39, 0.4, 0.42};
  gf::FitOptions o;
  o.scale_parameters = false;
  const auto s = gf::FitLaw(Law::kQuasiStatic, d, o);
  EXPECT_FALSE(s.identifiable);
  for (const auto& e : s.parameters) EXPECT_TRUE(std::isnan(e.se));
  bool warned = false;
  for (const auto& w : s.warnings) warned |= w.find("singular covariance") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(FitCovariance, LinearLawMatchesClosedFormRegression) {
  for (bool weighted : {false, true}) {
    for (bool absolute : {false, true}) {
      gf::LawData d = LineData(9, 0.29, 0.066, 0.01, 11);
      if (weighted) {
        for (size_t i = 0; i < d.y.size(); ++i) d.sigma.push_back(0.005 + 0.002 * i);
      }
      gf::FitOptions o;
      o.absolute_sigma = absolute;
      o.profile_intervals = false;
      const auto s = gf::FitLaw(Law::kQuasiStatic, d, o);
      const int n = static_cast<int>(d.y.size());
      Eigen::MatrixXd X(n, 2);
      Eigen::VectorXd y(n), w(n);
      for (int i = 0; i < n; ++i) {
        X(i, 0) = 1;
        X(i, 1) = d.C[i];
        y(i) = d.y[i];
        w(i) = weighted ? 1 / d.sigma[i] : 1;
      }
      const Ols ref = LinearRegression(X, y, w);
      const double s2 = absolute ? 1.0 : ref.chi2 / (n - 2);
      ASSERT_TRUE(s.identifiable);
      EXPECT_NEAR(s.chi2, ref.chi2, 1e-10 * ref.chi2);
      for (int a = 0; a < 2; ++a) {
        EXPECT_NEAR(s.parameters[a].value, ref.beta(a), 1e-9 * std::abs(ref.beta(a)));
        for (int b = 0; b < 2; ++b) {
          const double c = s2 * ref.xtwx_inv(a, b);
          EXPECT_NEAR(s.covariance(a, b), c, 1e-8 * std::abs(c)) << weighted << absolute;
        }
      }
      EXPECT_NEAR(s.correlation(0, 1),
                  ref.xtwx_inv(0, 1) / std::sqrt(ref.xtwx_inv(0, 0) * ref.xtwx_inv(1, 1)), 1e-9);
      // Student-t on n - p (or normal for absolute sigma).
      const double q = absolute ? gf::NormalQuantile(0.975) : gf::StudentTQuantile(0.975, n - 2);
      const double se1 = std::sqrt(s2 * ref.xtwx_inv(1, 1));
      EXPECT_NEAR(s.parameters[1].ci_high - s.parameters[1].value, q * se1, 1e-8 * se1);
      EXPECT_EQ(s.parameters[1].ci_method, gf::IntervalMethod::kStudentT);
    }
  }
}

TEST(FitProfile, LinearLawProfileEqualsStudentT) {
  // For a linear model S is exactly quadratic, so the F(1, n-p) profile
  // threshold reproduces the Student-t interval: t_{n-p}^2 = F_{1,n-p}.
  for (bool absolute : {false, true}) {
    gf::LawData d = LineData(7, 0.29, 0.066, 0.02, 5);
    d.sigma.assign(d.y.size(), 0.02);
    gf::FitOptions o;
    o.absolute_sigma = absolute;
    const auto s = gf::FitLaw(Law::kQuasiStatic, d, o);
    for (const auto& e : s.parameters) {
      EXPECT_EQ(e.ci_method, gf::IntervalMethod::kProfileLikelihood) << e.name;
      EXPECT_NEAR(e.ci_low, e.t_low, 1e-6 * e.se) << e.name;
      EXPECT_NEAR(e.ci_high, e.t_high, 1e-6 * e.se) << e.name;
    }
  }
}

TEST(FitProfile, NonlinearProfileIsAsymmetricForI0) {
  // I0 enters nonlinearly; its profile interval should be skewed (longer
  // upwards) and differ from the symmetric Student-t one.
  const auto model = gf::LawModel(Law::kMuD);
  const auto truth = gf::testing::Truth(model);
  gf::LawData d;
  d.I = gf::testing::LogSpaced(5e-3, 0.3, 10);
  std::mt19937_64 rng(3);
  gf::testing::AddNoise(model, truth, &d, std::vector<double>(10, 0.01), &rng, true);
  const auto s = gf::FitLaw(Law::kMuD, d, {});
  const auto* i0 = s.Find("I0");
  ASSERT_EQ(i0->ci_method, gf::IntervalMethod::kProfileLikelihood) << s.FullReport();
  const double up = i0->ci_high - i0->value, down = i0->value - i0->ci_low;
  EXPECT_GT(up, 1.1 * down) << s.FullReport();
  EXPECT_LT(i0->ci_low, i0->value);
  EXPECT_GT(i0->ci_high, i0->value);
}

TEST(FitCovariance, BadlyScaledProblemFallsBackOrIsEquilibrated) {
  // qs line with C up to 1e8: Jacobian columns [1, C] differ by 1e8, so the
  // unscaled J has min/max singular value < 1e-7 and DENSE_SVD refuses.
  gf::LawData d = LineData(12, 0.3, 7e-10, 0.01, 21, 1e8);
  const int n = static_cast<int>(d.y.size());

  // Independent demonstration that DENSE_SVD refuses the raw problem.
  {
    double q[2] = {0.3, 7e-10};
    ceres::Problem problem;
    for (int i = 0; i < n; ++i) {
      struct Line {
        double c, y;
        bool operator()(const double* t, double* r) const {
          r[0] = y - t[0] - t[1] * c;
          return true;
        }
      };
      problem.AddResidualBlock(
          new ceres::NumericDiffCostFunction<Line, ceres::CENTRAL, 1, 2>(new Line{d.C[i], d.y[i]}),
          nullptr, q);
    }
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks{{q, q}};
    ASSERT_FALSE(cov.Compute(blocks, &problem)) << "problem is not badly scaled enough";
  }

  Eigen::MatrixXd X(n, 2);
  Eigen::VectorXd y(n), w = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i) {
    X(i, 0) = 1;
    X(i, 1) = d.C[i];
    y(i) = d.y[i];
  }
  const Ols ref = LinearRegression(X, y, w);
  const double s2 = ref.chi2 / (n - 2);
  for (bool scale : {false, true}) {
    gf::FitOptions o;
    o.scale_parameters = scale;
    o.profile_intervals = false;
    const auto s = gf::FitLaw(Law::kQuasiStatic, d, o);
    ASSERT_TRUE(s.identifiable) << s.FullReport();
    EXPECT_EQ(s.covariance_method, scale ? "DENSE_SVD" : "SPARSE_QR");
    if (!scale) {
      bool noted = false;
      for (const auto& m : s.warnings) noted |= m.find("DENSE_SVD refused") != std::string::npos;
      EXPECT_TRUE(noted);
    }
    for (int a = 0; a < 2; ++a) {
      EXPECT_NEAR(s.parameters[a].value, ref.beta(a), 1e-7 * std::abs(ref.beta(a)));
      for (int b = 0; b < 2; ++b) {
        const double c = s2 * ref.xtwx_inv(a, b);
        EXPECT_NEAR(s.covariance(a, b), c, 1e-6 * std::abs(c)) << "scale=" << scale;
      }
    }
  }
}

TEST(FitRobust, OutlierDownWeightedPerPoint) {
  // A line plus one gross outlier. A per-point Huber/Cauchy loss should give
  // nearly the fit without that point, while the plain fit is pulled. The
  // inliers keep full weight, so their residuals match the outlier-free fit.
  gf::LawData d = LineData(15, 0.29, 0.066, 0.005, 9);
  d.y[7] += 1.0;  // 200 sigma
  gf::LawData dropped = d;
  dropped.C.erase(dropped.C.begin() + 7);
  dropped.y.erase(dropped.y.begin() + 7);
  gf::FitOptions plain;
  plain.profile_intervals = false;
  const auto s_ref = gf::FitLaw(Law::kQuasiStatic, dropped, plain);
  const auto s_plain = gf::FitLaw(Law::kQuasiStatic, d, plain);
  const double pulled = std::abs(s_plain.parameters[0].value - s_ref.parameters[0].value);
  EXPECT_GT(pulled, 0.03);
  for (auto loss : {gf::LossKind::kHuber, gf::LossKind::kCauchy}) {
    gf::FitOptions o = plain;
    o.loss = loss;
    const double a = 0.02;  // 4 sigma
    o.loss_scale = a;
    const auto s = gf::FitLaw(Law::kQuasiStatic, d, o);
    const double robust = std::abs(s.parameters[0].value - s_ref.parameters[0].value);
    EXPECT_LT(robust, 0.1 * pulled) << "loss " << static_cast<int>(loss);
    // Per-point M-estimator normal equations: sum_i psi(r_i) dr_i/dtheta = 0
    // with psi applied to each point's own residual. A loss on one block
    // holding all points would scale all residuals alike and fail this.
    double g0 = 0, g1 = 0;
    for (size_t i = 0; i < d.y.size(); ++i) {
      const double r = s.residuals[i];
      const double psi = loss == gf::LossKind::kHuber ? (std::abs(r) <= a ? r : a * (r > 0 ? 1 : -1))
                                                      : r / (1 + r * r / (a * a));
      g0 += psi;
      g1 += psi * d.C[i];
      if (i != 7 && loss == gf::LossKind::kHuber) EXPECT_LT(std::abs(r), a) << i;  // full weight
    }
    EXPECT_NEAR(g0, 0, 1e-8);
    EXPECT_NEAR(g1, 0, 1e-7);
    EXPECT_GT(std::abs(s.residuals[7]), 0.9);
  }
}

TEST(FitLaws, EveryLawRecoversNoiselessTruth) {
  // Noise-free data from each law: the fit must return the truth exactly
  // (up to solver tolerance), from the default starting values.
  const auto c = gf::testing::PaperConstants();
  const std::map<std::string, double> extra = {{"F0", 1 + c.at("alphac") * 4}, {"kappa", 0.5}};
  for (Law law : {Law::kMuD, Law::kMuCohesive, Law::kMuJoint, Law::kPhi, Law::kF0,
                  Law::kQuasiStatic, Law::kAcceleration, Law::kKappa}) {
    const auto model = gf::LawModel(law);
    const auto truth = gf::testing::Truth(model, extra);
    gf::LawData d;
    for (double I : gf::testing::LogSpaced(5e-3, 0.3, 8)) {
      for (double C : {0.0, 1.0, 4.0, 10.0}) {
        d.I.push_back(I);
        d.C.push_back(C);
        d.K.push_back(1e-3);
        d.aux.push_back(10 * I);
      }
    }
    std::mt19937_64 rng(1);
    gf::testing::AddNoise(model, truth, &d, std::vector<double>(d.I.size(), 0.0), &rng, false);
    gf::FitOptions o;
    if (law == Law::kMuCohesive) o.fixed = {{"mu0", truth[0]}, {"mu2", truth[1]}, {"I0", truth[2]}};
    if (law == Law::kKappa) o.fixed = {{"F0", truth[0]}};
    o.profile_intervals = false;
    const auto s = gf::FitLaw(law, d, o);
    EXPECT_TRUE(s.converged) << gf::LawName(law) << "\n" << s.FullReport();
    const auto names = gf::ParameterNames(law);
    ASSERT_EQ(s.parameters.size(), names.size());
    for (size_t k = 0; k < names.size(); ++k) {
      EXPECT_EQ(s.parameters[k].name, names[k]);
      const int j = std::find(model.parameter_names.begin(), model.parameter_names.end(), names[k]) -
                    model.parameter_names.begin();
      EXPECT_NEAR(s.parameters[k].value, truth[j], 1e-6 * std::abs(truth[j]))
          << gf::LawName(law) << " " << names[k];
    }
  }
}

TEST(FitProfile, OpenEndIsUnboundedAndNoIntervalLeavesTheBounds) {
  // Noisy mu_d over a narrow range of I: as I0 -> infinity mu_d tends to a
  // straight line that fits about as well, so the upper profile end of I0
  // never closes. The closed lower end must be kept, the open one written
  // as +infinity (not a Student-t end), and nothing may go below I0 >= 0.
  gf::LawData d;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 8; ++i) {
    const double I = 0.03 + 0.01 * i;
    d.I.push_back(I);
    d.y.push_back(0.3 + 0.5 / (1 + 0.05 / I) + 0.02 * normal(rng));
    d.sigma.push_back(0.02);
  }
  const gf::FitSummary s = gf::FitLaw(Law::kMuD, d, {});
  const auto* I0 = s.Find("I0");
  ASSERT_NE(I0, nullptr);
  ASSERT_FALSE(I0->at_bound) << s.FullReport();
  EXPECT_EQ(I0->ci_method, gf::IntervalMethod::kProfileLikelihood) << s.FullReport();
  EXPECT_TRUE(I0->ci_high_open) << s.FullReport();
  EXPECT_TRUE(std::isinf(I0->ci_high) && I0->ci_high > 0) << s.FullReport();
  EXPECT_FALSE(I0->ci_low_open) << s.FullReport();
  EXPECT_TRUE(std::isfinite(I0->ci_low)) << s.FullReport();
  for (const auto& e : s.parameters) {
    for (double v : {e.ci_low, e.ci_high, e.t_low, e.t_high}) {
      EXPECT_GE(v, e.lower) << e.name << "\n" << s.FullReport();
      EXPECT_LE(v, e.upper) << e.name;
    }
  }
  EXPECT_GE(I0->t_low, 0.0) << "Student-t end crossed the bound I0 >= 0";
}

TEST(FitProfile, RefitFailureFallsBackToStudentTAndSaysSo) {
  // A line whose model cannot be evaluated for a > a_hat + 0.5 SE: the first
  // refit of the upper profile end of a fails. That says nothing about the
  // interval, so the parameter keeps its Student-t interval (not an open end)
  // and a warning names the failure.
  gf::LawData d = LineData(9, 0.29, 0.066, 0.02, 7);
  d.sigma.assign(d.y.size(), 0.02);
  gf::Model line;
  line.name = "line";
  line.parameter_names = {"a", "s"};
  double cutoff = HUGE_VAL;
  line.eval = [&cutoff](const double* t, const gf::ModelPoint& x, double* g) {
    if (t[0] > cutoff) return std::nan("");
    if (g) {
      g[0] = 1;
      g[1] = x.C;
    }
    return t[0] + t[1] * x.C;
  };
  const gf::FitSummary ok = gf::FitModel(line, d, {}, {0.3, 0.06});
  const auto* a0 = ok.Find("a");
  ASSERT_EQ(a0->ci_method, gf::IntervalMethod::kProfileLikelihood);
  cutoff = a0->value + 0.5 * a0->se;
  const gf::FitSummary s = gf::FitModel(line, d, {}, {0.3, 0.06});
  const auto* a = s.Find("a");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->ci_method, gf::IntervalMethod::kStudentT) << s.FullReport();
  EXPECT_FALSE(a->ci_low_open || a->ci_high_open) << s.FullReport();
  EXPECT_DOUBLE_EQ(a->ci_high, a->t_high);
  EXPECT_DOUBLE_EQ(a->ci_low, a->t_low);
  bool said = false;
  for (const auto& w : s.warnings) said = said || (w.find("refit failed") != std::string::npos &&
                                                   w.find("Student-t interval kept") != std::string::npos);
  EXPECT_TRUE(said) << s.FullReport();
}
