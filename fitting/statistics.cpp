#include "fitting/statistics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gsl/gsl_cdf.h>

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

}  // namespace

double NormalQuantile(double prob) {
  CheckProb(prob, "NormalQuantile");
  return gsl_cdf_ugaussian_Pinv(prob);
}

double StudentTQuantile(double prob, double dof) {
  CheckProb(prob, "StudentTQuantile");
  CheckDof(dof, "StudentTQuantile");
  if (std::isinf(dof)) return gsl_cdf_ugaussian_Pinv(prob);
  return gsl_cdf_tdist_Pinv(prob, dof);
}

double StudentTTwoSided(double confidence, double dof) {
  CheckProb(confidence, "StudentTTwoSided");
  return StudentTQuantile(0.5 * (1.0 + confidence), dof);
}

double ChiSquareQuantile(double prob, double dof) {
  CheckProb(prob, "ChiSquareQuantile");
  CheckDof(dof, "ChiSquareQuantile");
  return gsl_cdf_chisq_Pinv(prob, dof);
}

double FQuantile(double prob, double dof1, double dof2) {
  CheckProb(prob, "FQuantile");
  CheckDof(dof1, "FQuantile (dof1)");
  CheckDof(dof2, "FQuantile (dof2)");
  return gsl_cdf_fdist_Pinv(prob, dof1, dof2);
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
