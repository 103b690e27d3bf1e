#pragma once
// The misfit statistic of a staged fit (mu with mu_d's mu0, mu2, I0 held
// fixed; kappa with F0 held fixed).
//
// Holding an upstream estimate u_hat fixed shares its error with every
// downstream point, so the conditional chi^2 of the downstream fit exceeds
// chi^2(n - p): on data drawn from the laws the staged mu was called a misfit
// in 10% of datasets at a nominal 0.1%. The statistic that is chi^2(n - p)
// is the downstream chi^2 with the upstream estimate free but tied to u_hat
// by its covariance Sigma_u:
//
//   chi2_u = min over theta, u of  sum_i ((y_i - f(x_i; theta, u))/sigma_i)^2
//                                  + (u - u_hat)^T Sigma_u^-1 (u - u_hat).
//
// For f linear in u this equals the generalised least-squares chi^2 with the
// residual covariance diag(sigma^2) + G Sigma_u G^T (G = df/du; Woodbury),
// and the increase of the joint chi^2 of both stages over the upstream
// fit's own minimum, which is chi^2(n - p) independent of the upstream chi^2.
// It has n - p dof: the m prior terms add m residuals and m parameters.
// Sigma_u is the upstream fit's unscaled (J^T J)^-1 (sigma taken as stated):
// the test asks whether the points agree with the law within their SEs.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fitting/fit.hpp"

namespace granrheo::fitting {

// Upstream values a staged law holds fixed, as a Gaussian prior on them.
struct UpstreamPrior {
  std::vector<std::string> names;  // parameters of the downstream law
  Eigen::VectorXd value;           // the upstream estimates
  Eigen::MatrixXd covariance;      // their covariance (unscaled)
  bool IsValid(std::string* why) const;  // sizes agree, finite, symmetric, PSD diagonal
};

struct PriorRefit {
  bool ok = false;     // the solve converged to a usable point
  double chi2 = 0;     // points' chi^2 plus the prior term at the minimum
  double prior_term = 0;
  std::map<std::string, double> values;  // every free parameter, upstream ones too
  std::string message;                   // the solver's, or why it did not run
};

// chi2_u above. `options.fixed` holds every parameter the staged fit held,
// the prior's names among them; `start` the staged estimates (missing names
// start at the fixed value). Weighted data only (sigma given). Never throws
// for a failed solve (ok = false, message says why); throws
// std::invalid_argument for an invalid prior or data.
PriorRefit RefitWithUpstreamPrior(Law law, const LawData& data, const FitOptions& options,
                                  const UpstreamPrior& prior, const std::map<std::string, double>& start);

}  // namespace granrheo::fitting
