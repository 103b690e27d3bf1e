// Ceres fit of one law (or a generic Model): one residual block per point,
// covariance from ceres::Covariance on an equilibrated problem, s^2 scaling,
// Student-t and profile-likelihood intervals, and flags for bounds and
// identifiability. Statistical choices are documented in fitting/README.md.
#include "fitting/fit.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include "common/format.hpp"
#include "fitting/ceres_solve.hpp"
#include "fitting/law_table.hpp"
#include "fitting/laws.hpp"
#include "fitting/profile.hpp"
#include "fitting/statistics.hpp"

namespace granrheo::fitting {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Points {
  std::vector<ModelPoint> x;
  std::vector<double> y;
  std::vector<double> w;  // 1/sigma, or 1 when unweighted
  bool weighted = false;
};

// Free parameters of one solve: theta = base, with theta[free[k]] = q[k] * scale[k].
struct Layout {
  std::vector<double> base;
  std::vector<int> free;
  std::vector<double> scale;
  void Fill(const double* q, double* theta) const {
    std::copy(base.begin(), base.end(), theta);
    for (size_t k = 0; k < free.size(); ++k) theta[free[k]] = q[k] * scale[k];
  }
};

class PointCost final : public ceres::CostFunction {
 public:
  PointCost(const Model* model, std::shared_ptr<const Layout> layout, ModelPoint x, double y,
            double w)
      : model_(model), layout_(std::move(layout)), x_(x), y_(y), w_(w) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(layout_->free.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const size_t p = layout_->base.size();
    double theta[64];
    double grad[64];
    if (p > 64) return false;
    layout_->Fill(parameters[0], theta);
    const bool want = jacobians != nullptr && jacobians[0] != nullptr;
    const double f = model_->eval(theta, x_, want ? grad : nullptr);
    if (!std::isfinite(f)) return false;
    residuals[0] = (y_ - f) * w_;
    if (want) {
      for (size_t k = 0; k < layout_->free.size(); ++k) {
        const double g = grad[layout_->free[k]];
        if (!std::isfinite(g)) return false;
        jacobians[0][k] = -g * layout_->scale[k] * w_;
      }
    }
    return true;
  }

 private:
  const Model* model_;
  std::shared_ptr<const Layout> layout_;
  ModelPoint x_;
  double y_, w_;
};

ceres::LossFunction* MakeLoss(const FitOptions& o) {
  switch (o.loss) {
    case LossKind::kTrivial: return nullptr;
    case LossKind::kHuber: return new ceres::HuberLoss(o.loss_scale);
    case LossKind::kCauchy: return new ceres::CauchyLoss(o.loss_scale);
  }
  return nullptr;
}

// Builds the problem for `layout`; q holds the free values (scaled).
void BuildProblem(ceres::Problem* problem, const Model& model, const Points& pts,
                  const std::shared_ptr<const Layout>& layout, const FitOptions& o,
                  std::vector<double>* q) {
  for (size_t i = 0; i < pts.y.size(); ++i) {
    problem->AddResidualBlock(new PointCost(&model, layout, pts.x[i], pts.y[i], pts.w[i]),
                              MakeLoss(o), q->data());
  }
}

struct SolveResult {
  std::vector<double> theta;
  double objective = kNaN;  // 2 * cost
  bool converged = false;
  bool usable = false;
  int iterations = 0;
  std::string message;
};

double Objective(const Model& model, const Points& pts, const std::vector<double>& theta,
                 const FitOptions& o) {
  // 2 * Ceres cost, including the loss, evaluated directly.
  std::unique_ptr<ceres::LossFunction> loss(MakeLoss(o));
  double s = 0;
  for (size_t i = 0; i < pts.y.size(); ++i) {
    const double r = (pts.y[i] - model.eval(theta.data(), pts.x[i], nullptr)) * pts.w[i];
    if (loss) {
      double rho[3];
      loss->Evaluate(r * r, rho);
      s += rho[0];
    } else {
      s += r * r;
    }
  }
  return s;
}

SolveResult Solve(const Model& model, const Points& pts, const std::vector<double>& theta0,
                  const std::vector<int>& free, const std::vector<double>& lower,
                  const std::vector<double>& upper, const FitOptions& o) {
  SolveResult res;
  res.theta = theta0;
  if (free.empty()) {
    res.objective = Objective(model, pts, theta0, o);
    res.converged = res.usable = std::isfinite(res.objective);
    res.message = "no free parameters";
    return res;
  }
  auto layout = std::make_shared<Layout>();
  layout->base = theta0;
  layout->free = free;
  std::vector<double> q(free.size());
  for (size_t k = 0; k < free.size(); ++k) {
    const double v = theta0[free[k]];
    layout->scale.push_back(o.scale_parameters && v != 0 && std::isfinite(v) ? std::abs(v)
                                                                              : 1.0);
    q[k] = v / layout->scale[k];
  }
  ceres::Problem problem;
  BuildProblem(&problem, model, pts, layout, o, &q);
  for (size_t k = 0; k < free.size(); ++k) {
    const double s = layout->scale[k];
    if (std::isfinite(lower[free[k]])) problem.SetParameterLowerBound(q.data(), k, lower[free[k]] / s);
    if (std::isfinite(upper[free[k]])) problem.SetParameterUpperBound(q.data(), k, upper[free[k]] / s);
  }
  const ceres::Solver::Options so = SolverOptionsFor(o);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  layout->Fill(q.data(), res.theta.data());
  res.objective = 2.0 * summary.final_cost;
  res.converged = summary.termination_type == ceres::CONVERGENCE;
  res.usable = summary.IsSolutionUsable() && std::isfinite(res.objective);
  // Warm-started profile refits of linear laws start at the minimum.
  if (std::isfinite(summary.final_cost) && StalledAtMinimum(summary)) res.converged = res.usable = true;
  res.iterations = static_cast<int>(summary.iterations.size());
  res.message = summary.message;
  return res;
}

// The factor V in Cov = V (J^T J)^-1 of an M-estimator (Huber 1981, Sec. 7.6):
//   V = kappa^2 [sum psi^2/(n - p)] / [sum psi'/n]^2,
//   kappa = 1 + (p/n) var(psi')/mean(psi')^2,
// psi(r) = rho'(r^2) r the influence of a weighted residual r (Ceres's
// rho(s), s = r^2). The trivial loss gives V = chi2/(n - p), the usual s^2.
// With absolute sigma the moments are expectations under r ~ N(0, 1)
// (V = 1 for the trivial loss). ceres::Covariance applies the loss's
// curvature instead, which on clean data under-states the SE (Huber -8%,
// Cauchy -21%).
struct VarianceScale {
  double factor = 1;     // V
  double mean_dpsi = 1;  // mean psi', the curvature the profile objective sees
  std::string note;
};

VarianceScale ScaleOfCovariance(const std::vector<double>& r, int n, int p, const FitOptions& o) {
  VarianceScale v;
  std::unique_ptr<ceres::LossFunction> loss(MakeLoss(o));
  if (!loss) {
    if (!o.absolute_sigma) {
      double chi2 = 0;
      for (double x : r) chi2 += x * x;
      v.factor = chi2 / (n - p);
    }
    return v;
  }
  double m2 = 0, m1 = 0, m11 = 0, wsum = 0;
  auto add = [&](double x, double w) {
    double rho[3];
    loss->Evaluate(x * x, rho);
    const double psi = rho[1] * x, dpsi = rho[1] + 2 * x * x * rho[2];
    m2 += w * psi * psi;
    m1 += w * dpsi;
    m11 += w * dpsi * dpsi;
    wsum += w;
  };
  if (o.absolute_sigma) {
    // E over N(0,1) by Simpson's rule on [-12, 12].
    const int k = 4800;
    const double h = 24.0 / k;
    for (int i = 0; i <= k; ++i) {
      const double x = -12 + i * h;
      add(x, (i == 0 || i == k ? 1 : (i % 2 ? 4 : 2)) * std::exp(-0.5 * x * x));
    }
    m2 /= wsum;
  } else {
    for (double x : r) add(x, 1.0);
    m2 /= (n - p);
  }
  m1 /= wsum;
  m11 /= wsum;
  if (!(m1 > 0)) {
    v.factor = v.mean_dpsi = std::numeric_limits<double>::quiet_NaN();
    v.note = "robust loss: mean psi' <= 0 at the solution (most residuals beyond the loss "
             "scale), the M-estimator covariance is undefined";
    return v;
  }
  const double kappa = 1 + double(p) / n * (m11 - m1 * m1) / (m1 * m1);
  v.factor = kappa * kappa * m2 / (m1 * m1);
  v.mean_dpsi = m1;
  return v;
}

struct CovResult {
  bool ok = false;
  Eigen::MatrixXd cov;  // unscaled (J^T J)^-1 over `free`, in theta units
  std::string method = "none";
  std::vector<std::string> notes;
};

CovResult Covariance(const Model& model, const Points& pts, const std::vector<double>& theta,
                     const std::vector<int>& free, const FitOptions& o) {
  CovResult out;
  const int p = static_cast<int>(free.size());
  if (p == 0) return out;
  auto layout = std::make_shared<Layout>();
  layout->base = theta;
  layout->free = free;
  // Equilibrate: scale each Jacobian column to unit norm, so the SVD sees
  // the conditioning of the problem rather than of its units.
  std::vector<double> colnorm(p, 0.0), grad(theta.size());
  for (size_t i = 0; i < pts.y.size(); ++i) {
    model.eval(theta.data(), pts.x[i], grad.data());
    for (int k = 0; k < p; ++k) colnorm[k] += std::pow(grad[free[k]] * pts.w[i], 2);
  }
  std::vector<double> q(p);
  for (int k = 0; k < p; ++k) {
    const double c = std::sqrt(colnorm[k]);
    layout->scale.push_back(o.scale_parameters && c > 0 && std::isfinite(c) ? 1.0 / c : 1.0);
    q[k] = theta[free[k]] / layout->scale[k];
  }
  ceres::Problem problem;
  BuildProblem(&problem, model, pts, layout, o, &q);

  const ceres::CovarianceAlgorithmType algorithms[] = {ceres::DENSE_SVD, ceres::SPARSE_QR};
  for (auto algorithm : algorithms) {
    ceres::Covariance::Options co;
    co.algorithm_type = algorithm;
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks{{q.data(), q.data()}};
    const char* name = algorithm == ceres::DENSE_SVD ? "DENSE_SVD" : "SPARSE_QR";
    if (!covariance.Compute(blocks, &problem)) {
      out.notes.push_back(std::string(name) + " refused the covariance (rank deficient or "
                          "reciprocal condition number below 1e-14)");
      continue;
    }
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cq(p, p);
    covariance.GetCovarianceBlock(q.data(), q.data(), cq.data());
    out.cov.resize(p, p);
    for (int a = 0; a < p; ++a)
      for (int b = 0; b < p; ++b) out.cov(a, b) = cq(a, b) * layout->scale[a] * layout->scale[b];
    if (!out.cov.allFinite()) {
      out.notes.push_back(std::string(name) + " returned a non-finite covariance");
      continue;
    }
    out.ok = true;
    out.method = name;
    return out;
  }
  return out;
}

Points Prepare(const LawData& d) {
  const size_t n = d.y.size();
  auto check_len = [&](const std::vector<double>& v, const char* field) {
    if (!v.empty() && v.size() != n) {
      throw std::invalid_argument("LawData: field '" + std::string(field) + "' has " +
                                  std::to_string(v.size()) + " values but y has " +
                                  std::to_string(n));
    }
  };
  check_len(d.I, "I");
  check_len(d.C, "C");
  check_len(d.K, "K");
  check_len(d.aux, "aux");
  check_len(d.W, "W");
  check_len(d.sigma, "sigma");
  auto check_finite = [&](const std::vector<double>& v, const char* field) {
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) {
        throw std::invalid_argument("LawData: point " + std::to_string(i) + ": field '" + field +
                                    "' is not finite (" + format::Sig(v[i]) + ")");
      }
    }
  };
  check_finite(d.I, "I");
  check_finite(d.C, "C");
  check_finite(d.K, "K");
  check_finite(d.aux, "aux");
  check_finite(d.W, "W");
  check_finite(d.y, "y");
  check_finite(d.sigma, "sigma");
  Points pts;
  pts.weighted = !d.sigma.empty();
  for (size_t i = 0; i < n; ++i) {
    if (pts.weighted && !(d.sigma[i] > 0)) {
      throw std::invalid_argument("LawData: point " + std::to_string(i) +
                                  ": field 'sigma' must be > 0, got " + format::Sig(d.sigma[i]));
    }
    ModelPoint x;
    if (!d.I.empty()) x.I = d.I[i];
    if (!d.C.empty()) x.C = d.C[i];
    if (!d.K.empty()) x.K = d.K[i];
    if (!d.aux.empty()) x.aux = d.aux[i];
    if (!d.W.empty()) x.W = d.W[i];
    pts.x.push_back(x);
    pts.y.push_back(d.y[i]);
    pts.w.push_back(pts.weighted ? 1.0 / d.sigma[i] : 1.0);
  }
  return pts;
}

int IndexOf(const Model& m, const std::string& name, const char* what) {
  const auto it = std::find(m.parameter_names.begin(), m.parameter_names.end(), name);
  if (it == m.parameter_names.end()) {
    std::string known;
    for (const auto& n : m.parameter_names) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument(std::string(what) + ": '" + name + "' is not a parameter of " +
                                m.name + " (parameters: " + known + ")");
  }
  return static_cast<int>(it - m.parameter_names.begin());
}


}  // namespace

std::string LawName(Law law) { return Spec(law).name; }

std::vector<std::string> ParameterNames(Law law) { return Spec(law).fitted; }

std::string IntervalMethodName(IntervalMethod m) {
  return m == IntervalMethod::kProfileLikelihood ? "profile" : "student-t";
}

Model LawModel(Law law) {
  const LawSpec& spec = Spec(law);
  Model m = spec.make_model(spec.name);
  for (const auto& [name, v] : spec.lower_bounds) m.lower[IndexOf(m, name, "LawSpec::lower_bounds")] = v;
  return m;
}

void ValidateLawData(Law law, const LawData& d) {
  Prepare(d);  // lengths, NaN, sigma
  const size_t n = d.y.size();
  for (const DomainRule& rule : Spec(law).domain) {
    const std::string field = rule.field;
    const std::vector<double>& v = field == "I" ? d.I : field == "C" ? d.C : field == "K" ? d.K : d.aux;
    const std::string shown = field == "aux" ? "aux (A)" : field;
    if (n > 0 && v.size() != n) {
      throw std::invalid_argument("LawData for " + LawName(law) + ": field '" + shown +
                                  "' is required (" + std::to_string(n) + " values), got " +
                                  std::to_string(v.size()));
    }
    for (size_t i = 0; i < v.size(); ++i) {
      if (rule.strictly_positive ? !(v[i] > 0) : !(v[i] >= 0)) {
        throw std::invalid_argument("LawData for " + LawName(law) + ": point " + std::to_string(i) +
                                    ": field '" + shown + "' must be " +
                                    (rule.strictly_positive ? "> 0" : ">= 0") + ", got " + format::Sig(v[i]));
      }
    }
  }
}

std::vector<double> DefaultInitial(Law law, const LawData& data) { return DefaultInitial(law, data, {}); }

std::vector<double> DefaultInitial(Law law, const LawData& data,
                                   const std::map<std::string, double>& fixed) {
  const Points pts = Prepare(data);
  return Spec(law).start(StartInput{pts.x, pts.y, fixed});
}

namespace {

// Stage 1 of FitModel: the starting point, bounds and free parameters.
struct Setup {
  std::vector<double> theta, start, lower, upper;
  std::vector<int> free;
};

Setup SetUp(const Model& model, const FitOptions& o, const std::vector<double>& initial, FitSummary* s) {
  const int P = static_cast<int>(model.parameter_names.size());
  if (!model.eval) throw std::invalid_argument("FitModel: model '" + model.name + "' has no eval");
  if (static_cast<int>(initial.size()) != P || P > 64) {
    throw std::invalid_argument("FitModel: model '" + model.name + "' has " + std::to_string(P) +
                                " parameters but " + std::to_string(initial.size()) +
                                " initial values");
  }
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("FitOptions: " + why);
  Setup u;
  u.theta = initial;
  u.lower = model.lower.empty() ? std::vector<double>(P, -kInf) : model.lower;
  u.upper = model.upper.empty() ? std::vector<double>(P, kInf) : model.upper;
  for (const auto& [k, v] : o.lower_bounds) u.lower[IndexOf(model, k, "FitOptions::lower_bounds")] = v;
  for (const auto& [k, v] : o.upper_bounds) u.upper[IndexOf(model, k, "FitOptions::upper_bounds")] = v;
  for (const auto& [k, v] : o.initial) u.theta[IndexOf(model, k, "FitOptions::initial")] = v;
  std::vector<bool> is_fixed(P, false);
  for (const auto& [k, v] : o.fixed) {
    const int j = IndexOf(model, k, "FitOptions::fixed");
    u.theta[j] = v;
    is_fixed[j] = true;
    s->fixed[k] = v;
  }
  for (int j = 0; j < P; ++j) {
    if (is_fixed[j]) continue;
    if (u.lower[j] > u.upper[j]) {
      throw std::invalid_argument("bounds of '" + model.parameter_names[j] + "' are empty (" +
                                  format::Sig(u.lower[j]) + " > " + format::Sig(u.upper[j]) + ")");
    }
    u.theta[j] = std::clamp(u.theta[j], u.lower[j], u.upper[j]);  // Ceres needs a feasible start
    u.free.push_back(j);
  }
  u.start = u.theta;
  return u;
}

// Estimates without error bars (no points, or n <= p), with the reason.
void ReportWithoutErrors(const Model& model, const Setup& u, const std::string& why, FitSummary* s) {
  const int p = static_cast<int>(u.free.size());
  for (int j : u.free) {
    ParameterEstimate e;
    e.name = model.parameter_names[j];
    e.value = s->n > 0 ? u.theta[j] : kNaN;
    e.se = e.ci_low = e.ci_high = e.t_low = e.t_high = kNaN;
    e.lower = u.lower[j];
    e.upper = u.upper[j];
    e.start = u.start[j];
    s->parameters.push_back(e);
  }
  s->covariance = Eigen::MatrixXd::Constant(p, p, kNaN);
  s->correlation = Eigen::MatrixXd::Constant(p, p, kNaN);
  s->warnings.push_back(why);
}

// Stage 2: the least-squares solve, then residuals and chi^2 at the solution.
void SolveStage(const Model& model, const Points& pts, const FitOptions& o, Setup* u, FitSummary* s) {
  const SolveResult fit = Solve(model, pts, u->theta, u->free, u->lower, u->upper, o);
  u->theta = fit.theta;
  s->converged = fit.converged && fit.usable;
  s->iterations = fit.iterations;
  s->solver_message = fit.message;
  s->objective = fit.objective;
  if (!s->converged) s->warnings.push_back(model.name + ": the solver did not converge (" + fit.message + ")");
  s->chi2 = 0;
  for (int i = 0; i < s->n; ++i) {
    const double r = (pts.y[i] - model.eval(u->theta.data(), pts.x[i], nullptr)) * pts.w[i];
    s->residuals.push_back(r);
    s->chi2 += r * r;
  }
  s->chi2_dof = s->n > s->p ? s->chi2 / (s->n - s->p) : kNaN;
}

// Stage 3: parameters on a bound are held there (Ceres's covariance ignores
// bounds; a linearised SE at a bound is meaningless), the others get
// V (J^T J)^-1 with V from ScaleOfCovariance. Returns the at-bound flags.
std::vector<bool> CovarianceStage(const Model& model, const Points& pts, const FitOptions& o,
                                  const Setup& u, VarianceScale* vs, FitSummary* s) {
  const int P = static_cast<int>(model.parameter_names.size());
  const int p = s->p;
  std::vector<bool> at_bound(P, false);
  std::vector<int> cov_free;
  for (int j : u.free) {
    const double tol = 1e-10 * std::max(1.0, std::abs(u.theta[j]));
    const bool low = std::isfinite(u.lower[j]) && u.theta[j] - u.lower[j] <= tol;
    const bool high = std::isfinite(u.upper[j]) && u.upper[j] - u.theta[j] <= tol;
    if (low || high) {
      at_bound[j] = true;
      s->warnings.push_back(model.parameter_names[j] + " ended at its " + (low ? "lower" : "upper") +
                            " bound " + format::Sig(low ? u.lower[j] : u.upper[j]) +
                            ": its SE and interval are not reported; the others are conditional on it");
    } else {
      cov_free.push_back(j);
    }
  }
  *vs = ScaleOfCovariance(s->residuals, s->n, p, o);
  s->s2 = vs->factor;
  if (!vs->note.empty()) s->warnings.push_back(vs->note);
  // (J^T J)^-1 of the plain weighted residuals; the loss enters through s2.
  FitOptions plain = o;
  plain.loss = LossKind::kTrivial;
  const CovResult cov = Covariance(model, pts, u.theta, cov_free, plain);
  s->covariance_method = cov.method;
  const bool cov_ok = (cov.ok || cov_free.empty()) && std::isfinite(s->s2);
  if (cov.ok && cov.method != "DENSE_SVD") {
    for (const auto& note : cov.notes) s->warnings.push_back("covariance: " + note + "; used " + cov.method);
  }
  s->identifiable = cov_ok && !cov_free.empty();
  if (!cov_ok) {
    s->warnings.push_back(model.name + ": singular covariance (" +
                          (cov.notes.empty() ? std::string("unknown") : cov.notes.back()) +
                          "): the parameters are not identifiable from these points; SEs and "
                          "intervals are not reported");
  }
  s->covariance = Eigen::MatrixXd::Constant(p, p, kNaN);
  auto index = [&](int j) { return static_cast<int>(std::find(u.free.begin(), u.free.end(), j) - u.free.begin()); };
  for (size_t a = 0; cov.ok && a < cov_free.size(); ++a)
    for (size_t b = 0; b < cov_free.size(); ++b)
      s->covariance(index(cov_free[a]), index(cov_free[b])) = s->s2 * cov.cov(a, b);
  s->correlation = Eigen::MatrixXd::Constant(p, p, kNaN);
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < p; ++b)
      s->correlation(a, b) = s->covariance(a, b) / std::sqrt(s->covariance(a, a) * s->covariance(b, b));
  return at_bound;
}

// Stage 4b: the profile-likelihood interval of free parameter j, into e.
// An end that does not close stays open (+-inf); the one that closed is kept.
void ProfileInterval(const Model& model, const Points& pts, const FitOptions& o, const Setup& u, int j,
                     double threshold, ParameterEstimate* e, FitSummary* s) {
  std::vector<int> others;
  for (int f : u.free)
    if (f != j) others.push_back(f);
  std::vector<double> warm = u.theta;
  // Refits only need S(v) to a small fraction of the threshold; S is
  // quadratic near each refit's minimum, so looser tolerances suffice.
  FitOptions ro = o;
  ro.function_tolerance = std::max(o.function_tolerance, 1e-12);
  ro.parameter_tolerance = std::max(o.parameter_tolerance, 1e-10);
  bool lower_min = false;
  std::string refit_message;
  ProfileObjective objective = [&](double v, bool* ok) {
    warm[j] = v;
    const SolveResult r = Solve(model, pts, warm, others, u.lower, u.upper, ro);
    *ok = r.usable;
    if (!r.usable) refit_message = r.message;
    if (r.usable) warm = r.theta;
    if (r.usable && r.objective < s->objective - 1e-9 * std::max(1.0, s->objective)) lower_min = true;
    return r.objective;
  };
  ProfileOptions po;
  po.step = e->se;
  warm = u.theta;
  const ProfileEnd lo = FindProfileEnd(objective, e->value, s->objective, threshold, -1, u.lower[j], po);
  warm = u.theta;
  const ProfileEnd hi = FindProfileEnd(objective, e->value, s->objective, threshold, +1, u.upper[j], po);
  if (lower_min) {
    s->warnings.push_back("profile of " + e->name + " found a lower objective than the fit: "
                          "the fit may not be at the global minimum; Student-t interval kept");
    return;
  }
  // A failed refit is no evidence that the interval is open.
  if (lo.refit_failed || hi.refit_failed) {
    s->warnings.push_back("profile of " + e->name + ": " + (lo.refit_failed ? lo.note : hi.note) +
                          (refit_message.empty() ? "" : " (" + refit_message + ")") + "; Student-t interval kept");
    return;
  }
  e->ci_method = IntervalMethod::kProfileLikelihood;
  e->ci_low = lo.ok ? lo.value : -kInf;
  e->ci_high = hi.ok ? hi.value : kInf;
  e->ci_low_open = !lo.ok;
  e->ci_high_open = !hi.ok;
  if (lo.ok && hi.ok) {
    if (lo.at_bound || hi.at_bound)
      s->warnings.push_back("profile interval of " + e->name + " extends to its bound " +
                            format::Sig(lo.at_bound ? lo.value : hi.value));
    return;
  }
  const std::string side = !lo.ok && !hi.ok ? "both ends" : (!lo.ok ? "below" : "above");
  s->warnings.push_back("profile interval of " + e->name + " is open " + side + " (" +
                        (lo.ok ? hi.note : lo.note) + (refit_message.empty() ? "" : ": " + refit_message) +
                        "): written as unbounded");
}

// Stage 4: per free parameter, SE, Student-t and profile intervals.
void IntervalStage(const Model& model, const Points& pts, const FitOptions& o, const Setup& u,
                   const std::vector<bool>& at_bound, const VarianceScale& vs, FitSummary* s) {
  const double dof = o.absolute_sigma ? kInf : static_cast<double>(s->n - s->p);
  const double tq = StudentTTwoSided(o.confidence, dof);
  // S(v) - S_min ~ mean(psi') q^2 Var/[(J^T J)^-1]_jj, which is the classic
  // S_min/(n-p) F(1, n-p) (or chi2_1) for the trivial loss.
  const double quantile = o.absolute_sigma ? ChiSquareQuantile(o.confidence, 1.0)
                                           : FQuantile(o.confidence, 1.0, s->n - s->p);
  const double threshold = quantile * vs.factor * vs.mean_dpsi;
  for (int k = 0; k < s->p; ++k) {
    const int j = u.free[k];
    ParameterEstimate e;
    e.name = model.parameter_names[j];
    e.value = u.theta[j];
    e.at_bound = at_bound[j];
    e.lower = u.lower[j];
    e.upper = u.upper[j];
    e.dof = dof;
    e.start = u.start[j];
    e.se = std::sqrt(s->covariance(k, k));
    e.t_low = e.value - tq * e.se;
    e.t_high = e.value + tq * e.se;
    e.ci_low = e.t_low;
    e.ci_high = e.t_high;
    e.ci_method = IntervalMethod::kStudentT;
    if (o.profile_intervals && s->identifiable && !e.at_bound && std::isfinite(e.se) && e.se > 0 &&
        threshold > 0)
      ProfileInterval(model, pts, o, u, j, threshold, &e, s);
    e.ClampToBounds();
    if (e.at_bound || !s->identifiable) e.se = e.ci_low = e.ci_high = e.t_low = e.t_high = kNaN;
    s->parameters.push_back(e);
  }
}

}  // namespace

bool FitOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(confidence > 0 && confidence < 1)) return fail("confidence must be in (0, 1), got " + format::Sig(confidence));
  if (loss != LossKind::kTrivial && !(loss_scale > 0)) return fail("loss_scale must be > 0, got " + format::Sig(loss_scale));
  if (max_iterations <= 0) return fail("max_iterations must be > 0");
  if (!(function_tolerance > 0 && gradient_tolerance > 0 && parameter_tolerance > 0))
    return fail("tolerances must be > 0");
  for (const auto& [k, v] : fixed)
    if (!std::isfinite(v)) return fail("fixed: '" + k + "' is not finite");
  for (const auto& [k, v] : initial)
    if (!std::isfinite(v)) return fail("initial: '" + k + "' is not finite");
  for (const auto& [k, lo] : lower_bounds) {
    const auto it = upper_bounds.find(k);
    if (it != upper_bounds.end() && lo > it->second) return fail("bounds of '" + k + "' are empty");
  }
  return true;
}

// Set up, solve, covariance, intervals: each stage a function above.
FitSummary FitModel(const Model& model, const LawData& data, const FitOptions& o,
                    const std::vector<double>& initial) {
  FitSummary s;
  s.model = model.name;
  s.provenance = data.provenance;
  s.confidence = o.confidence;
  s.weighted = !data.sigma.empty();
  Setup u = SetUp(model, o, initial, &s);
  const Points pts = Prepare(data);
  s.n = static_cast<int>(pts.y.size());
  s.p = static_cast<int>(u.free.size());
  if (o.absolute_sigma && !pts.weighted)
    s.warnings.push_back("absolute_sigma requested but no sigma given: unit sigma assumed");
  if (s.n == 0) {
    s.chi2 = s.chi2_dof = kNaN;
    ReportWithoutErrors(model, u, model.name + ": no points; nothing was fitted", &s);
    return s;
  }
  SolveStage(model, pts, o, &u, &s);
  if (s.n <= s.p) {
    // The solver's values fit the points, but are not estimates with errors.
    ReportWithoutErrors(model, u,
                        model.name + ": too few points to identify the law (n = " + std::to_string(s.n) +
                            " <= p = " + std::to_string(s.p) +
                            " free parameters); standard errors and intervals are not reported",
                        &s);
    return s;
  }
  VarianceScale vs;
  const std::vector<bool> at_bound = CovarianceStage(model, pts, o, u, &vs, &s);
  IntervalStage(model, pts, o, u, at_bound, vs, &s);
  return s;
}

FitSummary FitLaw(Law law, const LawData& data, const FitOptions& options) {
  ValidateLawData(law, data);
  const LawSpec& spec = Spec(law);
  for (const auto& k : spec.must_fix) {
    if (!options.fixed.count(k)) {
      throw std::invalid_argument(LawName(law) + ": FitOptions::fixed must give '" + k + "' (" +
                                  spec.must_fix_why + ")");
    }
  }
  FitSummary s = FitModel(LawModel(law), data, options, DefaultInitial(law, data, options.fixed));
  s.law = law;
  return s;
}

// Student-t ends are linear and may cross a bound (I0 >= 0); the profile
// cannot, but clamp it too so no printed interval leaves the domain. An open
// end with a finite bound becomes the bound (still flagged open).
void ParameterEstimate::ClampToBounds() {
  for (double* v : {&t_low, &t_high, &ci_low, &ci_high})
    if (!std::isnan(*v)) *v = std::clamp(*v, lower, upper);
}

const ParameterEstimate* FitSummary::Find(const std::string& name) const {
  for (const auto& e : parameters)
    if (e.name == name) return &e;
  return nullptr;
}

std::string FitSummary::BriefReport() const {
  std::ostringstream out;
  out << (model.empty() ? LawName(law) : model) << ": n = " << n << ", p = " << p
      << ", chi2/dof = " << format::Sig(chi2_dof, 4);
  for (const auto& e : parameters) {
    out << ", " << e.name << " = " << format::Sig(e.value) << " +- " << format::Sig(e.se, 3);
    if (e.at_bound) out << " (AT BOUND)";
  }
  if (!converged) out << " [NOT CONVERGED]";
  if (!identifiable) out << " [NOT IDENTIFIABLE]";
  if (!warnings.empty()) out << " [" << warnings.size() << " warning(s)]";
  return out.str();
}

std::optional<InformationCriteria> InformationCriteriaOf(const FitSummary& s) {
  if (!(s.n > 0 && s.chi2 > 0 && std::isfinite(s.chi2))) return std::nullopt;
  const double base = s.n * std::log(s.chi2 / s.n);
  return InformationCriteria{base + 2.0 * s.p, base + std::log(double(s.n)) * s.p};
}

namespace {

// One residual per line, labelled by where its point came from.
void LabelledResiduals(std::ostream& out, const std::vector<double>& residuals, const LawData& d) {
  std::size_t width = 6;
  for (const auto& s : d.source) width = std::max(width, s.size());
  out << "\n    " << std::left << std::setw(static_cast<int>(width)) << "source" << std::right << std::setw(11)
      << "I" << std::setw(9) << "C" << std::setw(9) << "K" << std::setw(12) << "residual\n";
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    const std::string src = i < d.source.size() ? d.source[i] : "#" + std::to_string(i + 1);
    out << "    " << std::left << std::setw(static_cast<int>(width)) << src << std::right << std::setw(11)
        << format::Sig(d.I[i], 4) << std::setw(9) << format::Sig(d.C[i], 4) << std::setw(9)
        << format::Sig(d.K[i], 3) << std::setw(11) << format::Sig(residuals[i], 4) << "\n";
  }
}

}  // namespace

std::string FitSummary::FullReport(const LawData* points) const {
  std::ostringstream out;
  out << "Fit of " << (model.empty() ? LawName(law) : model) << "\n";
  if (!provenance.empty()) out << "  data: " << provenance << "\n";
  out << "  n = " << n << " points, p = " << p << " free parameters, dof = " << (n - p) << "\n";
  out << "  chi2 = " << format::Sig(chi2) << ", chi2/dof = " << format::Sig(chi2_dof)
      << ", covariance scale s^2 = " << format::Sig(s2) << " (" << covariance_method << ")\n";
  if (const auto ic = InformationCriteriaOf(*this))
    out << "  AIC = " << format::Sig(ic->aic, 5) << ", BIC = " << format::Sig(ic->bic, 5)
        << " (lmfit's: n ln(chi2/n) + 2 p, + ln(n) p)\n";
  out << "  converged: " << (converged ? "yes" : "NO") << " after " << iterations
      << " iterations (" << solver_message << ")\n";
  out << "  identifiable: " << (identifiable ? "yes" : "NO") << "\n";
  for (const auto& [k, v] : fixed) out << "  fixed: " << k << " = " << format::Sig(v) << "\n";
  out << "\n  " << std::left << std::setw(10) << "parameter" << std::setw(16) << "value"
      << std::setw(14) << "se" << "interval\n";
  for (const auto& e : parameters) {
    out << "  " << std::setw(10) << e.name << std::setw(16) << format::Sig(e.value, 8) << std::setw(14)
        << format::Sig(e.se, 4) << "[" << format::Sig(e.ci_low) << ", " << format::Sig(e.ci_high) << "] "
        << IntervalMethodName(e.ci_method) << (e.at_bound ? "  AT BOUND" : "");
    if (e.ci_method == IntervalMethod::kProfileLikelihood) {
      out << "  (student-t [" << format::Sig(e.t_low) << ", " << format::Sig(e.t_high) << "])";
    }
    out << "\n";
  }
  out << std::right;
  if (p > 1) {
    out << "\n  correlation:\n";
    for (int a = 0; a < p; ++a) {
      out << "  " << std::setw(10) << std::left << parameters[a].name << std::right;
      for (int b = 0; b < p; ++b) out << std::setw(9) << format::Fixed(correlation(a, b), 4);
      out << "\n";
    }
  }
  out << "\n  residuals " << (weighted ? "(y - model)/sigma" : "y - model") << ":";
  const bool labelled = points && points->I.size() == residuals.size() && points->C.size() == residuals.size() &&
                        points->K.size() == residuals.size();
  if (labelled) {
    LabelledResiduals(out, residuals, *points);
  } else {
    for (size_t i = 0; i < residuals.size(); ++i) {
      if (i % 8 == 0) out << "\n   ";
      out << " " << std::setw(10) << format::Sig(residuals[i], 4);
    }
    out << "\n";
  }
  if (!warnings.empty()) {
    out << "\n  warnings:\n";
    for (const auto& w : warnings) out << "  - " << w << "\n";
  }
  return out.str();
}

}  // namespace granrheo::fitting
