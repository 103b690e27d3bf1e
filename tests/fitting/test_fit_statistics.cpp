// Quantiles (GSL gsl_cdf_*) against closed forms, and the profile root
// finder on objectives whose crossing points are known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include <gsl/gsl_cdf.h>

#include "fitting/gsl_errors.hpp"
#include "fitting/profile.hpp"
#include "fitting/statistics.hpp"

namespace gf = granrheo::fitting;

TEST(Statistics, StudentTClosedForms) {
  // t_1 is Cauchy: q = tan(pi (p - 1/2)); t_2: q = (2p - 1) / sqrt(2 p (1 - p)).
  for (double p : {0.6, 0.9, 0.975, 0.995}) {
    EXPECT_NEAR(gf::StudentTQuantile(p, 1), std::tan(M_PI * (p - 0.5)), 1e-9);
    EXPECT_NEAR(gf::StudentTQuantile(p, 2), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-9);
  }
  // Large dof tends to the normal quantile; two-sided at 95%.
  EXPECT_NEAR(gf::StudentTTwoSided(0.95, INFINITY), gf::NormalQuantile(0.975), 1e-15);
  EXPECT_NEAR(gf::StudentTTwoSided(0.95, 1e7), gf::NormalQuantile(0.975), 1e-6);
  EXPECT_NEAR(gf::StudentTTwoSided(0.95, 1), std::tan(M_PI * 0.475), 1e-9);
}

TEST(Statistics, ChiSquareAndFClosedForms) {
  // chi2_2: -2 ln(1 - p); chi2_1 = z^2; F(1, d) = t_d^2 at (1 + p)/2.
  for (double p : {0.5, 0.9, 0.95, 0.99}) {
    EXPECT_NEAR(gf::ChiSquareQuantile(p, 2), -2 * std::log(1 - p), 1e-9);
    EXPECT_NEAR(gf::ChiSquareQuantile(p, 1), std::pow(gf::NormalQuantile(0.5 * (1 + p)), 2), 1e-9);
    for (double d : {1.0, 3.0, 7.0, 30.0}) {
      EXPECT_NEAR(gf::FQuantile(p, 1, d), std::pow(gf::StudentTQuantile(0.5 * (1 + p), d), 2),
                  1e-8 * gf::FQuantile(p, 1, d));
    }
  }
}

TEST(Statistics, RejectsBadArguments) {
  EXPECT_THROW(gf::StudentTQuantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(gf::StudentTQuantile(0.5, 0), std::invalid_argument);
  EXPECT_THROW(gf::FQuantile(0.5, 1, -1), std::invalid_argument);
  EXPECT_THROW(gf::ProfileThreshold(0.95, 1.0, 3, 3, false), std::invalid_argument);
}

TEST(Statistics, ProfileThresholdDefinitions) {
  // Scaled: S_min/(n-p) F(1, n-p); absolute: chi2_1.
  EXPECT_NEAR(gf::ProfileThreshold(0.95, 12.0, 10, 4, false), 2.0 * gf::FQuantile(0.95, 1, 6), 1e-12);
  EXPECT_NEAR(gf::ProfileThreshold(0.95, 12.0, 10, 4, true), gf::ChiSquareQuantile(0.95, 1), 1e-12);
}

TEST(Profile, QuadraticObjectiveCrossesAtKnownPoints) {
  // S(v) = S_min + (v - m)^2 / a^2 crosses S_min + T at m -+ a sqrt(T).
  const double m = 3.0, a = 0.2, smin = 5.0, T = 3.84;
  int calls = 0;
  gf::ProfileObjective f = [&](double v, bool* ok) {
    ++calls;
    *ok = true;
    return smin + (v - m) * (v - m) / (a * a);
  };
  gf::ProfileOptions o;
  o.step = 0.05;  // deliberately far from the answer (0.39)
  const auto lo = gf::FindProfileEnd(f, m, smin, T, -1, -INFINITY, o);
  const auto hi = gf::FindProfileEnd(f, m, smin, T, +1, INFINITY, o);
  ASSERT_TRUE(lo.ok && hi.ok);
  EXPECT_NEAR(lo.value, m - a * std::sqrt(T), 1e-8);
  EXPECT_NEAR(hi.value, m + a * std::sqrt(T), 1e-8);
  EXPECT_LT(calls, 80);
}

TEST(Profile, AsymmetricObjective) {
  // S(v) = S_min + (ln v - ln m)^2 / w^2: ends at m exp(-+ w sqrt(T)).
  const double m = 0.03, w = 0.4, T = 2.5;
  gf::ProfileObjective f = [&](double v, bool* ok) {
    *ok = v > 0;
    return *ok ? std::pow(std::log(v / m) / w, 2) : NAN;
  };
  gf::ProfileOptions o;
  o.step = 0.01;
  const auto lo = gf::FindProfileEnd(f, m, 0.0, T, -1, 0.0, o);
  const auto hi = gf::FindProfileEnd(f, m, 0.0, T, +1, INFINITY, o);
  ASSERT_TRUE(lo.ok) << lo.note;
  ASSERT_TRUE(hi.ok) << hi.note;
  EXPECT_NEAR(lo.value, m * std::exp(-w * std::sqrt(T)), 1e-9);
  EXPECT_NEAR(hi.value, m * std::exp(w * std::sqrt(T)), 1e-9);
}

TEST(Profile, ReportsBoundAndFailure) {
  // Flat objective: never crosses. With a bound the end is the bound;
  // without, the search gives up and says so.
  gf::ProfileObjective flat = [](double, bool* ok) {
    *ok = true;
    return 1.0;
  };
  const auto bounded = gf::FindProfileEnd(flat, 1.0, 1.0, 1.0, -1, 0.0, {});
  EXPECT_TRUE(bounded.ok);
  EXPECT_TRUE(bounded.at_bound);
  EXPECT_EQ(bounded.value, 0.0);
  const auto open = gf::FindProfileEnd(flat, 1.0, 1.0, 1.0, +1, INFINITY, {});
  EXPECT_FALSE(open.ok);
  EXPECT_FALSE(open.note.empty());
  gf::ProfileObjective failing = [](double, bool* ok) {
    *ok = false;
    return 0.0;
  };
  EXPECT_FALSE(gf::FindProfileEnd(failing, 1.0, 1.0, 1.0, +1, INFINITY, {}).ok);
}

TEST(Statistics, QuantilesConvergeForEveryDofUpTo20000) {
  // gsl_cdf_fdist_Pinv(0.95, 1, d) fails to converge from d = 271 on, and
  // GSL's default handler then aborted the program. Every dof a fit can have
  // must give a finite quantile that the forward CDF (an independent GSL
  // routine) maps back to the probability.
  int checked = 0;
  for (int d = 1; d <= 20000; d += (d < 400 ? 1 : 7)) {
    const double f = gf::FQuantile(0.95, 1, d);
    ASSERT_TRUE(std::isfinite(f)) << "dof " << d;
    ASSERT_NEAR(gsl_cdf_fdist_P(f, 1, d), 0.95, 1e-9) << "dof " << d;
    const double t = gf::StudentTTwoSided(0.95, d);
    ASSERT_NEAR(gsl_cdf_tdist_P(t, d) - gsl_cdf_tdist_P(-t, d), 0.95, 1e-9) << "dof " << d;
    ASSERT_TRUE(std::isfinite(gf::ProfileThreshold(0.95, 1.0 * d, d + 3, 3, false)));
    ++checked;
  }
  EXPECT_GT(checked, 3000);
  EXPECT_NEAR(gf::FQuantile(0.95, 1, 20000), std::pow(gf::NormalQuantile(0.975), 2), 1e-3);
}

TEST(Statistics, GslFailureIsANamedErrorNotAnAbort) {
  // A GSL inverse CDF that cannot converge returns NaN once the abort
  // handler is off; the wrapper turns it into NumericalError.
  gf::DisableGslAbort();
  EXPECT_TRUE(std::isnan(gsl_cdf_fdist_Pinv(0.95, 1, 271)) ||
              std::isfinite(gsl_cdf_fdist_Pinv(0.95, 1, 271)));  // returns, does not abort
  EXPECT_TRUE(std::isfinite(gf::FQuantile(0.95, 2, 271)));  // general path: GSL, then bisection
}

// F(2, d) has a closed form, d/2 ((1 - p)^(-2/d) - 1); gsl_cdf_fdist_Pinv
// fails for many large d (the replica check's SE dof reach thousands), and
// d = infinity is chi2(d1) / d1.
TEST(Statistics, FQuantileForLargeAndInfiniteDof) {
  for (double p : {0.05, 0.5, 0.95})
    for (double d : {5.0, 271.0, 1000.0, 5000.0, 1e5}) {
      const double exact = d / 2 * (std::pow(1 - p, -2 / d) - 1);
      EXPECT_NEAR(gf::FQuantile(p, 2, d), exact, 1e-9 * exact) << "p " << p << ", d " << d;
    }
  for (double d1 : {2.0, 5.0, 11.0})
    EXPECT_NEAR(gf::FQuantile(0.9, d1, INFINITY), gf::ChiSquareQuantile(0.9, d1) / d1, 1e-12);
  // gsl_cdf_fdist_Pinv(0.95, 3, 27140) is NaN (GSL 2.7); the CDF at the
  // quantile must still be 0.95, and it lies between d2 = 20000 and infinity.
  const double q = gf::FQuantile(0.95, 3, 27140);
  EXPECT_NEAR(gsl_cdf_fdist_P(q, 3, 27140), 0.95, 1e-10);
  EXPECT_LT(q, gf::FQuantile(0.95, 3, 20000));
  EXPECT_GT(q, gf::FQuantile(0.95, 3, INFINITY));
}

TEST(Statistics, ChiSquareQuantileConvergesForLargeDof) {
  // gsl_cdf_chisq_Pinv(0.975, 99997) returns NaN (it stopped `fit` on a
  // 100,000-row file once the adequacy table asked for it). The quantile
  // must map back through the forward CDF for every dof up to 1e6.
  for (double d : {1.0, 7.0, 271.0, 5000.0, 20000.0, 99997.0, 250000.0, 1e6})
    for (double p : {0.001, 0.025, 0.5, 0.975, 0.999}) {
      const double x = gf::ChiSquareQuantile(p, d);
      ASSERT_TRUE(std::isfinite(x)) << p << " " << d;
      EXPECT_NEAR(gsl_cdf_chisq_P(x, d), p, 1e-9) << p << " " << d;
    }
}
