#pragma once
// Independent fit of the same Model with GSL's gsl_multifit_nlinear
// (Levenberg-Marquardt trust region, QR), used to cross-check the Ceres
// engine. Same residual definition ((y - f)/sigma), same covariance
// convention: (J^T W J)^-1 from gsl_multifit_nlinear_covar, scaled by
// chi2/(n - p) unless absolute_sigma. No bounds and no robust loss.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fitting/fit.hpp"

namespace granrheo::fitting {

struct GslFitOptions {
  bool absolute_sigma = false;
  std::map<std::string, double> fixed;  // held at these values
  int max_iterations = 1000;
  double xtol = 1e-12, gtol = 1e-12, ftol = 1e-14;  // gsl_multifit_nlinear_driver
};

struct GslFitResult {
  bool ok = false;                   // converged (or no further progress possible)
  std::vector<std::string> names;    // free parameters, in model order
  std::vector<double> values;
  Eigen::MatrixXd covariance;        // scaled unless absolute_sigma
  double chi2 = 0;
  int iterations = 0;
  std::string message;               // GSL status text
};

// `initial` holds one value per model parameter.
GslFitResult GslFitModel(const Model& model, const LawData& data, const std::vector<double>& initial,
                         const GslFitOptions& options);

// The law with FitLaw's validation, starting values and fixed parameters.
GslFitResult GslFitLaw(Law law, const LawData& data, const GslFitOptions& options);

}  // namespace granrheo::fitting
