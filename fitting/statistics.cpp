#include "fitting/statistics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gsl/gsl_cdf.h>

#include "fitting/gsl_errors.hpp"

namespace granrheo::fitting {
namespace {

void CheckProb(double prob, const char* what) {
  if (!(prob > 0.0 && prob < 1.0)) {
    throw std::invalid_argument(std::string(what) + ": probability must be in (0, 1), got " +
                                std::to_string(prob));
  }
}

void CheckDof(double dof, const char* what) {
  if (!(dof > 0.0)) {
    throw std::invalid_argument(std::string(what) + ": degrees of freedom must be > 0, got " +
                                std::to_string(dof));
  }
}

// GSL's inverse CDFs return NaN (with the abort handler off) when their
// iteration does not converge: turn that into a named error.
double Checked(double v, const std::string& call) {
  if (!std::isfinite(v)) throw NumericalError(call + " did not converge (returned " + std::to_string(v) + ")");
  return v;
}

std::string Args(const char* f, double a, double b) {
  return std::string(f) + "(" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

}  // namespace

double NormalQuantile(double prob) {
  CheckProb(prob, "NormalQuantile");
  DisableGslAbort();
  return Checked(gsl_cdf_ugaussian_Pinv(prob), "gsl_cdf_ugaussian_Pinv(" + std::to_string(prob) + ")");
}

double StudentTQuantile(double prob, double dof) {
  CheckProb(prob, "StudentTQuantile");
  CheckDof(dof, "StudentTQuantile");
  if (std::isinf(dof)) return NormalQuantile(prob);
  DisableGslAbort();
  return Checked(gsl_cdf_tdist_Pinv(prob, dof), Args("gsl_cdf_tdist_Pinv", prob, dof));
}

double StudentTTwoSided(double confidence, double dof) {
  CheckProb(confidence, "StudentTTwoSided");
  return StudentTQuantile(0.5 * (1.0 + confidence), dof);
}

double ChiSquareQuantile(double prob, double dof) {
  CheckProb(prob, "ChiSquareQuantile");
  CheckDof(dof, "ChiSquareQuantile");
  DisableGslAbort();
  const double v = gsl_cdf_chisq_Pinv(prob, dof);
  if (std::isfinite(v)) return v;
  // gsl_cdf_chisq_Pinv does not converge for large dof (e.g. 1e5); its CDF
  // does. Bisection on P(x) from a bracket around Wilson-Hilferty's value.
  const double z = NormalQuantile(prob), k = 2.0 / (9.0 * dof);
  const double wh = dof * std::pow(std::max(1 - k + z * std::sqrt(k), 1e-3), 3);
  double lo = wh, hi = wh;
  while (lo > 0 && gsl_cdf_chisq_P(lo, dof) > prob) lo = lo > 1e-300 ? lo * 0.5 : 0;
  while (gsl_cdf_chisq_P(hi, dof) < prob) hi = hi * 2 + 1;
  for (int it = 0; it < 200 && hi - lo > 1e-14 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (gsl_cdf_chisq_P(mid, dof) < prob ? lo : hi) = mid;
  }
  return Checked(0.5 * (lo + hi), Args("gsl_cdf_chisq_Pinv", prob, dof) + " and the bisection");
}

double FQuantile(double prob, double dof1, double dof2) {
  CheckProb(prob, "FQuantile");
  CheckDof(dof1, "FQuantile (dof1)");
  CheckDof(dof2, "FQuantile (dof2)");
  if (std::isinf(dof2)) return ChiSquareQuantile(prob, dof1) / dof1;  // F(d1, inf) = chi2(d1) / d1
  // F(1, d) = t_d^2: the t quantile converges for every d, while
  // gsl_cdf_fdist_Pinv fails for many d > 270 (and aborted the program).
  if (dof1 == 1.0) return std::pow(StudentTQuantile(0.5 * (1.0 + prob), dof2), 2);
  DisableGslAbort();
  if (const double v = gsl_cdf_fdist_Pinv(prob, dof1, dof2); std::isfinite(v)) return v;
  // ... and for some d1 > 1 with large d2 too; its CDF converges: bisection.
  double lo = 0, hi = 1;
  while (gsl_cdf_fdist_P(hi, dof1, dof2) < prob && hi < 1e12) hi *= 2;
  for (int it = 0; it < 200 && hi - lo > 1e-14 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (gsl_cdf_fdist_P(mid, dof1, dof2) < prob ? lo : hi) = mid;
  }
  return Checked(0.5 * (lo + hi), Args("FQuantile bisection", dof1, dof2));
}

double StudentTToNormal(double t, double dof) {
  CheckDof(dof, "StudentTToNormal");
  if (!std::isfinite(t) || std::isinf(dof)) return t;
  DisableGslAbort();
  const double q = gsl_cdf_tdist_Q(std::fabs(t), dof);  // one tail
  if (!(q > 1e-300)) return t;                          // beyond double range: t is as good
  const double z = gsl_cdf_ugaussian_Qinv(q);
  if (!std::isfinite(z)) return t;
  return t < 0 ? -z : z;
}

double ChiSquareSurvival(double x, double dof) {
  CheckDof(dof, "ChiSquareSurvival");
  if (!(x >= 0)) throw std::invalid_argument("ChiSquareSurvival: x must be >= 0, got " + std::to_string(x));
  DisableGslAbort();
  const double q = gsl_cdf_chisq_Q(x, dof);
  if (!(q >= 0 && q <= 1)) throw NumericalError(Args("gsl_cdf_chisq_Q", x, dof) + " failed");
  return q;
}

double ProfileThreshold(double confidence, double s_min, int n, int p, bool absolute_sigma) {
  if (absolute_sigma) return ChiSquareQuantile(confidence, 1.0);
  if (n <= p) {
    throw std::invalid_argument("ProfileThreshold: needs n > p, got n = " + std::to_string(n) +
                                ", p = " + std::to_string(p));
  }
  return s_min / (n - p) * FQuantile(confidence, 1.0, n - p);
}

}  // namespace granrheo::fitting
