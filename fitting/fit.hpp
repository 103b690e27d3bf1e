#pragma once
// Fit one of the paper's laws to points by (weighted) nonlinear least squares
// with Ceres, and report estimates with standard errors, intervals and
// diagnostics. This header is the contract between the numerical core
// (fitting/fit.cpp, fitting/laws.hpp) and the dataset/comparison pipeline.
//
//   granrheo::fitting::LawData data;        // fill I, C, K, y, sigma
//   auto summary = granrheo::fitting::FitLaw(Law::kMuD, data, {});
//   std::cout << summary.FullReport();

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace granrheo::fitting {

enum class Law {
  kMuD,          // mu_d(I) = mu0 + (mu2 - mu0)/(1 + I0/I)            [mu0, mu2, I0]
  kMuCohesive,   // mu = mu_d(I) g, g = 1 + b W/(1 + I1/I), W = C sqrt(K)/I
                 //   staged: mu0, mu2, I0 fixed (FitOptions::fixed)   [b, I1]
  kMuJoint,      // same law, all five free                           [mu0, mu2, I0, b, I1]
  kPhi,          // phi = (phi0 - bphi I)(1 - cphi C)                  [phi0, bphi, cphi]
  kF0,           // F0(C) = 1 + alphac C   (y = F at lowest I per C)   [alphac]
  kQuasiStatic,  // mu(I_min, C) = a + s C                             [qs_a, qs_s]
  kAcceleration, // A = aA I                                           [aA]
  kKappa,        // F = F0 + kappa A at one C; aux = A, F0 fixed       [kappa]
  kAccelerationFiltered,  // A_filtered = aA_f I (rigid-grain A)      [aA_f]
};

std::string LawName(Law law);             // "mu_d", "mu", "mu_joint", "phi", ...
std::vector<std::string> ParameterNames(Law law);

// Points for one law. Inputs that a law does not use may be left empty.
struct LawData {
  std::vector<double> I, C, K;
  std::vector<double> aux;    // extra input (kKappa: A)
  std::vector<double> W;      // cohesion energy number; empty => C sqrt(K)/I
  std::vector<double> y;
  std::vector<double> sigma;  // per-point standard error; empty => unweighted
  // Degrees of freedom of each sigma (an SE estimated from few effective
  // samples is itself uncertain); empty => sigma taken as exact. Only the
  // misfit test reads it (fitting/adequacy.hpp).
  std::vector<double> sigma_dof;
  std::string provenance;     // free text carried into reports
  std::vector<std::string> source;  // per point, e.g. "runs.csv:12" (optional)
};

enum class LossKind { kTrivial, kHuber, kCauchy };

struct FitOptions {
  // false (default): covariance scaled by s^2 = chi^2/(n - p), as scipy
  // curve_fit(absolute_sigma=False) and lmfit. true: sigma taken as absolute.
  bool absolute_sigma = false;

  LossKind loss = LossKind::kTrivial;  // one residual block per point
  double loss_scale = 1.0;             // in units of the (weighted) residual

  // Profile-likelihood intervals at `confidence` (F-test threshold on n - p).
  bool profile_intervals = true;
  double confidence = 0.95;

  // Parameters held fixed at the given value (e.g. staged mu_d for kMuCohesive,
  // F0 = {"F0": value} for kKappa).
  std::map<std::string, double> fixed;

  // Starting values; missing entries get the law's data-driven default.
  std::map<std::string, double> initial;

  int max_iterations = 500;

  // --- additions (fitcore) ---
  // Bounds by parameter name; they override the law's defaults (I0 >= 0,
  // I1 >= 0). A parameter that ends on a bound is flagged (at_bound).
  std::map<std::string, double> lower_bounds, upper_bounds;

  // Solve and compute the covariance in equilibrated parameters (each column
  // of the Jacobian scaled to unit norm), so that DENSE_SVD does not refuse
  // badly scaled problems. false is for testing the SPARSE_QR fallback.
  bool scale_parameters = true;

  // Ceres convergence tolerances (tight: the NIST checks need 6+ digits).
  double function_tolerance = 1e-15;
  double gradient_tolerance = 1e-15;
  double parameter_tolerance = 1e-13;

  // false with the reason when an option is out of range (confidence,
  // loss_scale, iterations, tolerances, non-finite fixed/initial values,
  // empty bounds). FitModel checks it and throws std::invalid_argument.
  bool IsValid(std::string* why) const;
};

enum class IntervalMethod { kProfileLikelihood, kStudentT };

struct ParameterEstimate {
  std::string name;
  double value = 0;
  double se = 0;                 // sqrt of the (scaled) covariance diagonal
  double ci_low = 0, ci_high = 0;
  IntervalMethod ci_method = IntervalMethod::kStudentT;
  bool at_bound = false;         // ended on a bound: se/ci not trustworthy
  // --- additions (fitcore) ---
  double t_low = 0, t_high = 0;  // Student-t interval (always computed)
  // A profile end that did not close is unbounded (-inf / +inf) and flagged;
  // the end that closed is kept. Intervals never leave [lower, upper].
  bool ci_low_open = false, ci_high_open = false;
  double lower = -std::numeric_limits<double>::infinity();  // the parameter's bounds
  double upper = std::numeric_limits<double>::infinity();
  // Degrees of freedom of the interval's quantile: n - p, +inf with absolute
  // sigma, or a Welch-Satterthwaite value when upstream variance was added.
  double dof = std::numeric_limits<double>::infinity();
  double start = 0;  // the value the solver started from

  void ClampToBounds();  // every interval end into [lower, upper]
};

struct FitSummary {
  Law law{};
  std::string provenance;
  int n = 0;                     // points
  int p = 0;                     // free parameters
  double chi2 = 0;               // sum of squared (weighted) residuals
  double chi2_dof = 0;           // chi2 / (n - p)
  bool converged = false;
  bool identifiable = false;     // false: too few points / singular covariance
  std::vector<ParameterEstimate> parameters;
  Eigen::MatrixXd covariance;    // scaled unless absolute_sigma
  Eigen::MatrixXd correlation;
  std::vector<double> residuals; // (y - model)/sigma, or y - model unweighted
  std::vector<std::string> warnings;  // bound hits, identifiability, ...

  // --- additions (fitcore) ---
  std::string model;             // LawName(law), or the generic Model's name
  bool weighted = false;         // sigma given: residuals are (y - model)/sigma
  std::map<std::string, double> fixed;  // parameters held fixed, with values
  double s2 = 1;                 // covariance scale applied (chi2/(n-p) or 1)
  double objective = 0;          // 2 * Ceres cost (= chi2 with trivial loss)
  int iterations = 0;
  std::string covariance_method; // "DENSE_SVD", "SPARSE_QR" or "none"
  std::string solver_message;    // Ceres's termination message
  double confidence = 0.95;      // of the intervals

  const ParameterEstimate* Find(const std::string& name) const;
  std::string BriefReport() const;  // one line
  // Estimates, correlation, chi2/dof, AIC/BIC and residuals; given the fit's
  // points (as many as residuals), each residual is labelled by its source
  // (file:line), I, C and K, one per line.
  std::string FullReport(const LawData* points = nullptr) const;
};

// lmfit's criteria from a fit's chi2 over n points and p free parameters:
// aic = n ln(chi2/n) + 2 p, bic = n ln(chi2/n) + ln(n) p. Unset when chi2
// is not finite and > 0 (a perfect or failed fit).
struct InformationCriteria {
  double aic = 0, bic = 0;
};
std::optional<InformationCriteria> InformationCriteriaOf(const FitSummary& s);

// Throws std::invalid_argument naming the problem for inconsistent inputs
// (length mismatch, non-positive sigma, NaN).
FitSummary FitLaw(Law law, const LawData& data, const FitOptions& options);

// --- additions (fitcore) ---

// Inputs of one point, as a model sees them (unused ones are 0).
struct ModelPoint {
  double I = 0, C = 0, K = 0, aux = 0;
  // Cohesion energy number sqrt(2 w0/(P d^2))/I; NaN: the constant law's
  // C sqrt(K)/I (the paper's). A law acting across a gap has another.
  double W = std::numeric_limits<double>::quiet_NaN();
};

inline double EnergyNumber(const ModelPoint& x) {
  return std::isnan(x.W) ? x.C * std::sqrt(x.K) / x.I : x.W;
}

// A model y = f(theta; x) for the generic engine that FitLaw uses too. The
// paper's laws are built by MakeModel<Functor>() in fitting/laws.hpp (Ceres
// autodiff); tests use it for the NIST StRD models (x passed in I).
struct Model {
  std::string name;
  std::vector<std::string> parameter_names;
  // Per-parameter bounds; empty means unbounded. +-infinity for "none".
  std::vector<double> lower, upper;
  // Returns f(theta; x); fills df/dtheta (size p) when grad is not null.
  std::function<double(const double* theta, const ModelPoint& x, double* grad)> eval;
};

// Fits `model` from `initial` (one value per parameter; options.initial and
// options.fixed override by name). Validates lengths, NaN and sigma only.
FitSummary FitModel(const Model& model, const LawData& data, const FitOptions& options,
                    const std::vector<double>& initial);

// The law as a generic Model (all its parameters, including those FitLaw
// requires fixed), and FitLaw's data-driven starting values for it.
Model LawModel(Law law);
std::vector<double> DefaultInitial(Law law, const LawData& data);
// Same, given the fixed values (the staged mu start uses the fixed mu_d).
std::vector<double> DefaultInitial(Law law, const LawData& data,
                                   const std::map<std::string, double>& fixed);

// FitLaw's input checks (lengths, NaN, sigma > 0, the law's domain); throws
// std::invalid_argument naming the point index and field.
void ValidateLawData(Law law, const LawData& data);

std::string IntervalMethodName(IntervalMethod m);  // "profile", "student-t"

}  // namespace granrheo::fitting
