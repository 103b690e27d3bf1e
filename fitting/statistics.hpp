#pragma once
// Quantiles used for intervals and profile thresholds, from GSL's gsl_cdf_*.
// Each throws std::invalid_argument naming a bad probability or dof.

namespace granrheo::fitting {

// Two-sided: the q with P(|T| <= q) = confidence, T ~ Student-t(dof).
// dof = +infinity gives the normal quantile.
double StudentTTwoSided(double confidence, double dof);

// Lower-tail quantiles: P(X <= x) = prob.
double NormalQuantile(double prob);
double StudentTQuantile(double prob, double dof);
double ChiSquareQuantile(double prob, double dof);
double FQuantile(double prob, double dof1, double dof2);  // dof2 = +infinity: chi2(dof1) / dof1

// The normal deviate with the same two-sided tail probability as t on dof
// (sign kept; t itself for infinite dof or tails beyond double range), so a
// t-scaled z reads on the familiar 1.96 / 3 scale.
double StudentTToNormal(double t, double dof);

// Upper tail P(X >= x), X ~ chi^2(dof): the p-value of a fit's chi^2.
double ChiSquareSurvival(double x, double dof);

// Increase of the least-squares objective S that bounds a profile-likelihood
// interval at `confidence`:
//   scaled covariance (sigma estimated): S_min/(n-p) * F^{-1}(conf; 1, n-p)
//   absolute sigma (sigma known):        chi2^{-1}(conf; 1)
double ProfileThreshold(double confidence, double s_min, int n, int p, bool absolute_sigma);

}  // namespace granrheo::fitting
