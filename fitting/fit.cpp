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
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  layout->Fill(q.data(), res.theta.data());
  res.objective = 2.0 * summary.final_cost;
  res.converged = summary.termination_type == ceres::CONVERGENCE;
  res.usable = summary.IsSolutionUsable() && std::isfinite(res.objective);
  // A start that is already the minimum to rounding (warm-started profile
  // refits of linear laws) gives no model decrease, which Ceres counts as
  // invalid steps and reports as FAILURE. The point is still the minimum.
  if (summary.termination_type == ceres::FAILURE && std::isfinite(summary.final_cost) &&
      summary.final_cost <= summary.initial_cost &&
      summary.message.find("invalid steps") != std::string::npos && !summary.iterations.empty() &&
      summary.iterations.back().gradient_max_norm <= 1e-8 * std::max(1.0, summary.initial_cost)) {
    res.converged = res.usable = true;
  }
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

std::string Fmt(double v, int prec = 6) {
  std::ostringstream s;
  s << std::setprecision(prec) << v;
  return s.str();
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
  check_len(d.sigma, "sigma");
  auto check_finite = [&](const std::vector<double>& v, const char* field) {
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) {
        throw std::invalid_argument("LawData: point " + std::to_string(i) + ": field '" + field +
                                    "' is not finite (" + Fmt(v[i]) + ")");
      }
    }
  };
  check_finite(d.I, "I");
  check_finite(d.C, "C");
  check_finite(d.K, "K");
  check_finite(d.aux, "aux");
  check_finite(d.y, "y");
  check_finite(d.sigma, "sigma");
  Points pts;
  pts.weighted = !d.sigma.empty();
  for (size_t i = 0; i < n; ++i) {
    if (pts.weighted && !(d.sigma[i] > 0)) {
      throw std::invalid_argument("LawData: point " + std::to_string(i) +
                                  ": field 'sigma' must be > 0, got " + Fmt(d.sigma[i]));
    }
    ModelPoint x;
    if (!d.I.empty()) x.I = d.I[i];
    if (!d.C.empty()) x.C = d.C[i];
    if (!d.K.empty()) x.K = d.K[i];
    if (!d.aux.empty()) x.aux = d.aux[i];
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

// Small dense least squares for starting values: min |A c - y|.
Eigen::VectorXd LinearFit(const Eigen::MatrixXd& A, const Eigen::VectorXd& y) {
  return A.colPivHouseholderQr().solve(y);
}

// Best (mu0, mu2) for a given I0 is linear; scan I0 on a log grid.
std::array<double, 3> StartMuD(const std::vector<ModelPoint>& x, const std::vector<double>& y) {
  const int n = static_cast<int>(y.size());
  std::array<double, 3> best{0.3, 0.8, 0.03};
  if (n == 0) return best;
  double imin = kInf, imax = 0;
  for (const auto& p : x) {
    imin = std::min(imin, p.I);
    imax = std::max(imax, p.I);
  }
  if (n < 2) {
    best = {y[0], y[0], std::sqrt(imin * imax)};
    return best;
  }
  double best_ss = kInf;
  const double lo = std::log(imin / 10), hi = std::log(imax * 10);
  for (int g = 0; g <= 60; ++g) {
    const double I0 = std::exp(lo + (hi - lo) * g / 60.0);
    Eigen::MatrixXd A(n, 2);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      const double u = x[i].I / (x[i].I + I0);
      A(i, 0) = 1 - u;
      A(i, 1) = u;
      b(i) = y[i];
    }
    const Eigen::VectorXd c = LinearFit(A, b);
    const double ss = (A * c - b).squaredNorm();
    if (std::isfinite(ss) && ss < best_ss) {
      best_ss = ss;
      best = {c(0), c(1), I0};
    }
  }
  return best;
}

// Given mu_d, y/mu_d - 1 = b W I/(I + I1) is linear in b; scan I1.
std::array<double, 2> StartG(const std::vector<ModelPoint>& x, const std::vector<double>& y,
                             const std::array<double, 3>& mud) {
  std::array<double, 2> best{0.5, 0.06};
  const int n = static_cast<int>(y.size());
  if (n == 0) return best;
  double imin = kInf, imax = 0;
  for (const auto& p : x) {
    imin = std::min(imin, p.I);
    imax = std::max(imax, p.I);
  }
  double best_ss = kInf;
  const double lo = std::log(imin / 10), hi = std::log(imax * 10);
  for (int g = 0; g <= 60; ++g) {
    const double I1 = std::exp(lo + (hi - lo) * g / 60.0);
    double sab = 0, saa = 0;
    std::vector<double> a(n), t(n);
    for (int i = 0; i < n; ++i) {
      const double m = laws::MuD::Eval(mud.data(), x[i]);
      const double W = x[i].C * std::sqrt(x[i].K) / x[i].I;
      a[i] = m * W * x[i].I / (x[i].I + I1);
      t[i] = y[i] - m;
      sab += a[i] * t[i];
      saa += a[i] * a[i];
    }
    const double b = saa > 0 ? sab / saa : 0.0;
    double ss = 0;
    for (int i = 0; i < n; ++i) ss += std::pow(t[i] - b * a[i], 2);
    if (std::isfinite(ss) && ss < best_ss) {
      best_ss = ss;
      best = {b, I1};
    }
  }
  return best;
}

std::vector<double> StartFor(Law law, const Points& pts, const std::map<std::string, double>& fixed) {
  const auto& x = pts.x;
  const auto& y = pts.y;
  const int n = static_cast<int>(y.size());
  auto get = [&](const char* k, double def) {
    const auto it = fixed.find(k);
    return it == fixed.end() ? def : it->second;
  };
  switch (law) {
    case Law::kMuD: {
      const auto s = StartMuD(x, y);
      return {s[0], s[1], s[2]};
    }
    case Law::kMuCohesive:
    case Law::kMuJoint: {
      // mu_d from the non-cohesive points when there are enough of them.
      std::vector<ModelPoint> x0;
      std::vector<double> y0;
      for (int i = 0; i < n; ++i) {
        if (x[i].C == 0) {
          x0.push_back(x[i]);
          y0.push_back(y[i]);
        }
      }
      auto mud = x0.size() >= 3 ? StartMuD(x0, y0) : StartMuD(x, y);
      mud = {get("mu0", mud[0]), get("mu2", mud[1]), get("I0", mud[2])};
      const auto g = StartG(x, y, mud);
      return {mud[0], mud[1], mud[2], g[0], g[1]};
    }
    case Law::kPhi: {
      if (n < 3) return {n ? y[0] : 0.8, 0.0, 0.0};
      Eigen::MatrixXd A(n, 3);
      Eigen::VectorXd b(n);
      for (int i = 0; i < n; ++i) {
        A(i, 0) = 1;
        A(i, 1) = x[i].I;
        A(i, 2) = x[i].C;
        b(i) = y[i];
      }
      const Eigen::VectorXd c = LinearFit(A, b);
      const double phi0 = c(0);
      return {phi0, -c(1), phi0 != 0 ? -c(2) / phi0 : 0.0};
    }
    case Law::kF0: {
      double sab = 0, saa = 0;
      for (int i = 0; i < n; ++i) {
        sab += x[i].C * (y[i] - 1);
        saa += x[i].C * x[i].C;
      }
      return {saa > 0 ? sab / saa : 0.0};
    }
    case Law::kQuasiStatic: {
      if (n < 2) return {n ? y[0] : 0.0, 0.0};
      Eigen::MatrixXd A(n, 2);
      Eigen::VectorXd b(n);
      for (int i = 0; i < n; ++i) {
        A(i, 0) = 1;
        A(i, 1) = x[i].C;
        b(i) = y[i];
      }
      const Eigen::VectorXd c = LinearFit(A, b);
      return {c(0), c(1)};
    }
    case Law::kAcceleration: {
      double sab = 0, saa = 0;
      for (int i = 0; i < n; ++i) {
        sab += x[i].I * y[i];
        saa += x[i].I * x[i].I;
      }
      return {saa > 0 ? sab / saa : 0.0};
    }
    case Law::kKappa: {
      const double f0 = get("F0", 1.0);
      double sab = 0, saa = 0;
      for (int i = 0; i < n; ++i) {
        sab += x[i].aux * (y[i] - f0);
        saa += x[i].aux * x[i].aux;
      }
      return {f0, saa > 0 ? sab / saa : 0.0};
    }
  }
  return {};
}

}  // namespace

std::string LawName(Law law) {
  switch (law) {
    case Law::kMuD: return "mu_d";
    case Law::kMuCohesive: return "mu";
    case Law::kMuJoint: return "mu_joint";
    case Law::kPhi: return "phi";
    case Law::kF0: return "F0";
    case Law::kQuasiStatic: return "quasi_static";
    case Law::kAcceleration: return "acceleration";
    case Law::kKappa: return "kappa";
  }
  return "unknown";
}

std::vector<std::string> ParameterNames(Law law) {
  switch (law) {
    case Law::kMuD: return {"mu0", "mu2", "I0"};
    case Law::kMuCohesive: return {"b", "I1"};
    case Law::kMuJoint: return {"mu0", "mu2", "I0", "b", "I1"};
    case Law::kPhi: return {"phi0", "bphi", "cphi"};
    case Law::kF0: return {"alphac"};
    case Law::kQuasiStatic: return {"qs_a", "qs_s"};
    case Law::kAcceleration: return {"aA"};
    case Law::kKappa: return {"kappa"};
  }
  return {};
}

std::string IntervalMethodName(IntervalMethod m) {
  return m == IntervalMethod::kProfileLikelihood ? "profile" : "student-t";
}

Model LawModel(Law law) {
  Model m;
  switch (law) {
    case Law::kMuD: m = laws::MakeModel<laws::MuD>(LawName(law)); break;
    case Law::kMuCohesive:
    case Law::kMuJoint: m = laws::MakeModel<laws::MuCohesive>(LawName(law)); break;
    case Law::kPhi: m = laws::MakeModel<laws::Phi>(LawName(law)); break;
    case Law::kF0: m = laws::MakeModel<laws::F0>(LawName(law)); break;
    case Law::kQuasiStatic: m = laws::MakeModel<laws::QuasiStatic>(LawName(law)); break;
    case Law::kAcceleration: m = laws::MakeModel<laws::Acceleration>(LawName(law)); break;
    case Law::kKappa: m = laws::MakeModel<laws::Kappa>(LawName(law)); break;
  }
  // I0 and I1 are inertial-number scales: negative values make 1 + I0/I vanish.
  for (size_t k = 0; k < m.parameter_names.size(); ++k) {
    if (m.parameter_names[k] == "I0" || m.parameter_names[k] == "I1") m.lower[k] = 0.0;
  }
  return m;
}

void ValidateLawData(Law law, const LawData& d) {
  Prepare(d);  // lengths, NaN, sigma
  const size_t n = d.y.size();
  auto require = [&](const std::vector<double>& v, const char* field, bool strictly_positive) {
    if (n > 0 && v.size() != n) {
      throw std::invalid_argument("LawData for " + LawName(law) + ": field '" + field +
                                  "' is required (" + std::to_string(n) + " values), got " +
                                  std::to_string(v.size()));
    }
    for (size_t i = 0; i < v.size(); ++i) {
      if (strictly_positive ? !(v[i] > 0) : !(v[i] >= 0)) {
        throw std::invalid_argument("LawData for " + LawName(law) + ": point " +
                                    std::to_string(i) + ": field '" + field + "' must be " +
                                    (strictly_positive ? "> 0" : ">= 0") + ", got " + Fmt(v[i]));
      }
    }
  };
  switch (law) {
    case Law::kMuD: require(d.I, "I", true); break;
    case Law::kMuCohesive:
    case Law::kMuJoint:
      require(d.I, "I", true);
      require(d.C, "C", false);
      require(d.K, "K", false);
      break;
    case Law::kPhi:
      require(d.I, "I", false);
      require(d.C, "C", false);
      break;
    case Law::kF0:
    case Law::kQuasiStatic: require(d.C, "C", false); break;
    case Law::kAcceleration: require(d.I, "I", true); break;
    case Law::kKappa: require(d.aux, "aux (A)", false); break;
  }
}

std::vector<double> DefaultInitial(Law law, const LawData& data) {
  return StartFor(law, Prepare(data), {});
}

std::vector<double> DefaultInitial(Law law, const LawData& data,
                                   const std::map<std::string, double>& fixed) {
  return StartFor(law, Prepare(data), fixed);
}

FitSummary FitModel(const Model& model, const LawData& data, const FitOptions& o,
                    const std::vector<double>& initial) {
  const int P = static_cast<int>(model.parameter_names.size());
  if (!model.eval) throw std::invalid_argument("FitModel: model '" + model.name + "' has no eval");
  if (static_cast<int>(initial.size()) != P || P > 64) {
    throw std::invalid_argument("FitModel: model '" + model.name + "' has " + std::to_string(P) +
                                " parameters but " + std::to_string(initial.size()) +
                                " initial values");
  }
  if (!(o.confidence > 0 && o.confidence < 1)) {
    throw std::invalid_argument("FitOptions::confidence must be in (0, 1), got " + Fmt(o.confidence));
  }
  if (o.loss != LossKind::kTrivial && !(o.loss_scale > 0)) {
    throw std::invalid_argument("FitOptions::loss_scale must be > 0, got " + Fmt(o.loss_scale));
  }
  const Points pts = Prepare(data);

  std::vector<double> theta = initial;
  std::vector<double> lower = model.lower.empty() ? std::vector<double>(P, -kInf) : model.lower;
  std::vector<double> upper = model.upper.empty() ? std::vector<double>(P, kInf) : model.upper;
  for (const auto& [k, v] : o.lower_bounds) lower[IndexOf(model, k, "FitOptions::lower_bounds")] = v;
  for (const auto& [k, v] : o.upper_bounds) upper[IndexOf(model, k, "FitOptions::upper_bounds")] = v;
  for (const auto& [k, v] : o.initial) theta[IndexOf(model, k, "FitOptions::initial")] = v;
  std::vector<bool> is_fixed(P, false);
  FitSummary s;
  s.model = model.name;
  s.provenance = data.provenance;
  s.confidence = o.confidence;
  s.weighted = !data.sigma.empty();
  for (const auto& [k, v] : o.fixed) {
    const int j = IndexOf(model, k, "FitOptions::fixed");
    if (!std::isfinite(v)) throw std::invalid_argument("FitOptions::fixed: '" + k + "' is not finite");
    theta[j] = v;
    is_fixed[j] = true;
    s.fixed[k] = v;
  }
  std::vector<int> free;
  for (int j = 0; j < P; ++j) {
    if (is_fixed[j]) continue;
    if (lower[j] > upper[j]) {
      throw std::invalid_argument("bounds of '" + model.parameter_names[j] + "' are empty (" +
                                  Fmt(lower[j]) + " > " + Fmt(upper[j]) + ")");
    }
    theta[j] = std::clamp(theta[j], lower[j], upper[j]);  // Ceres needs a feasible start
    free.push_back(j);
  }
  const std::vector<double> initial_theta = theta;
  const int n = static_cast<int>(pts.y.size());
  const int p = static_cast<int>(free.size());
  s.n = n;
  s.p = p;
  if (o.absolute_sigma && !pts.weighted) {
    s.warnings.push_back("absolute_sigma requested but no sigma given: unit sigma assumed");
  }

  auto nan_estimates = [&](const std::string& why) {
    for (int j : free) {
      ParameterEstimate e;
      e.name = model.parameter_names[j];
      e.value = n > 0 ? theta[j] : kNaN;
      e.se = e.ci_low = e.ci_high = e.t_low = e.t_high = kNaN;
      s.parameters.push_back(e);
    }
    s.covariance = Eigen::MatrixXd::Constant(p, p, kNaN);
    s.correlation = Eigen::MatrixXd::Constant(p, p, kNaN);
    s.warnings.push_back(why);
  };
  if (n == 0) {
    s.chi2 = s.chi2_dof = kNaN;
    nan_estimates(model.name + ": no points; nothing was fitted");
    return s;
  }

  const SolveResult fit = Solve(model, pts, theta, free, lower, upper, o);
  theta = fit.theta;
  s.converged = fit.converged && fit.usable;
  s.iterations = fit.iterations;
  s.solver_message = fit.message;
  s.objective = fit.objective;
  if (!s.converged) {
    s.warnings.push_back(model.name + ": the solver did not converge (" + fit.message + ")");
  }
  s.chi2 = 0;
  for (int i = 0; i < n; ++i) {
    const double r = (pts.y[i] - model.eval(theta.data(), pts.x[i], nullptr)) * pts.w[i];
    s.residuals.push_back(r);
    s.chi2 += r * r;
  }
  s.chi2_dof = n > p ? s.chi2 / (n - p) : kNaN;

  if (n <= p) {
    nan_estimates(model.name + ": too few points to identify the law (n = " + std::to_string(n) +
                  " <= p = " + std::to_string(p) +
                  " free parameters); standard errors and intervals are not reported");
    // Keep the solver's values: they fit the points, but are not estimates with errors.
    for (int k = 0; k < p; ++k) s.parameters[k].value = theta[free[k]];
    return s;
  }

  // Parameters on a bound are held there for the covariance (Ceres's
  // covariance ignores bounds; a linearised SE at a bound is meaningless).
  std::vector<bool> at_bound(P, false);
  std::vector<int> cov_free;
  for (int j : free) {
    const double tol = 1e-10 * std::max(1.0, std::abs(theta[j]));
    if ((std::isfinite(lower[j]) && theta[j] - lower[j] <= tol) ||
        (std::isfinite(upper[j]) && upper[j] - theta[j] <= tol)) {
      at_bound[j] = true;
      const bool low = std::isfinite(lower[j]) && theta[j] - lower[j] <= tol;
      s.warnings.push_back(model.parameter_names[j] + " ended at its " +
                           (low ? "lower" : "upper") + " bound " +
                           Fmt(low ? lower[j] : upper[j]) +
                           ": its SE and interval are not reported; the others are "
                           "conditional on it");
    } else {
      cov_free.push_back(j);
    }
  }

  const VarianceScale vs = ScaleOfCovariance(s.residuals, n, p, o);
  s.s2 = vs.factor;
  if (!vs.note.empty()) s.warnings.push_back(vs.note);
  // (J^T J)^-1 of the plain weighted residuals; the loss enters through s2.
  FitOptions plain = o;
  plain.loss = LossKind::kTrivial;
  const CovResult cov = Covariance(model, pts, theta, cov_free, plain);
  s.covariance_method = cov.method;
  const bool cov_ok = (cov.ok || cov_free.empty()) && std::isfinite(s.s2);
  if (cov.ok && cov.method != "DENSE_SVD") {
    for (const auto& note : cov.notes) s.warnings.push_back("covariance: " + note + "; used " + cov.method);
  }
  s.identifiable = cov_ok && !cov_free.empty();
  if (!cov_ok) {
    s.warnings.push_back(model.name + ": singular covariance (" +
                         (cov.notes.empty() ? std::string("unknown") : cov.notes.back()) +
                         "): the parameters are not identifiable from these points; SEs and "
                         "intervals are not reported");
  }

  s.covariance = Eigen::MatrixXd::Constant(p, p, kNaN);
  for (size_t a = 0; cov.ok && a < cov_free.size(); ++a) {
    for (size_t b = 0; b < cov_free.size(); ++b) {
      const int ia = static_cast<int>(std::find(free.begin(), free.end(), cov_free[a]) - free.begin());
      const int ib = static_cast<int>(std::find(free.begin(), free.end(), cov_free[b]) - free.begin());
      s.covariance(ia, ib) = s.s2 * cov.cov(a, b);
    }
  }
  s.correlation = Eigen::MatrixXd::Constant(p, p, kNaN);
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < p; ++b)
      s.correlation(a, b) = s.covariance(a, b) / std::sqrt(s.covariance(a, a) * s.covariance(b, b));

  const double dof = o.absolute_sigma ? kInf : static_cast<double>(n - p);
  const double tq = StudentTTwoSided(o.confidence, dof);
  // S(v) - S_min ~ mean(psi') q^2 Var/[(J^T J)^-1]_jj, which is the classic
  // S_min/(n-p) F(1, n-p) (or chi2_1) for the trivial loss.
  const double quantile = o.absolute_sigma ? ChiSquareQuantile(o.confidence, 1.0)
                                           : FQuantile(o.confidence, 1.0, n - p);
  const double threshold = quantile * vs.factor * vs.mean_dpsi;
  for (int k = 0; k < p; ++k) {
    const int j = free[k];
    ParameterEstimate e;
    e.name = model.parameter_names[j];
    e.value = theta[j];
    e.at_bound = at_bound[j];
    e.lower = lower[j];
    e.upper = upper[j];
    e.dof = dof;
    e.start = initial_theta[j];
    e.se = std::sqrt(s.covariance(k, k));
    e.t_low = e.value - tq * e.se;
    e.t_high = e.value + tq * e.se;
    e.ci_low = e.t_low;
    e.ci_high = e.t_high;
    e.ci_method = IntervalMethod::kStudentT;
    if (o.profile_intervals && s.identifiable && !e.at_bound && std::isfinite(e.se) && e.se > 0 &&
        threshold > 0) {
      std::vector<int> others;
      for (int f : free)
        if (f != j) others.push_back(f);
      std::vector<double> warm = theta;
      // Refits only need S(v) to a small fraction of the threshold; S is
      // quadratic near each refit's minimum, so looser tolerances suffice.
      FitOptions ro = o;
      ro.function_tolerance = std::max(o.function_tolerance, 1e-12);
      ro.parameter_tolerance = std::max(o.parameter_tolerance, 1e-10);
      bool lower_min = false;
      std::string refit_message;
      ProfileObjective objective = [&](double v, bool* ok) {
        warm[j] = v;
        const SolveResult r = Solve(model, pts, warm, others, lower, upper, ro);
        *ok = r.usable;
        if (!r.usable) refit_message = r.message;
        if (r.usable) warm = r.theta;
        if (r.usable && r.objective < s.objective - 1e-9 * std::max(1.0, s.objective)) lower_min = true;
        return r.objective;
      };
      ProfileOptions po;
      po.step = e.se;
      warm = theta;
      const ProfileEnd lo = FindProfileEnd(objective, e.value, s.objective, threshold, -1, lower[j], po);
      warm = theta;
      const ProfileEnd hi = FindProfileEnd(objective, e.value, s.objective, threshold, +1, upper[j], po);
      if (lower_min) {
        s.warnings.push_back("profile of " + e.name + " found a lower objective than the fit: "
                             "the fit may not be at the global minimum; Student-t interval kept");
      } else if (lo.ok && hi.ok) {
        e.ci_low = lo.value;
        e.ci_high = hi.value;
        e.ci_method = IntervalMethod::kProfileLikelihood;
        if (lo.at_bound || hi.at_bound) {
          s.warnings.push_back("profile interval of " + e.name + " extends to its bound " +
                               Fmt(lo.at_bound ? lo.value : hi.value));
        }
      } else {
        // Keep the end that closed; the other is unbounded, never a Student-t
        // end that may cross a bound.
        e.ci_low = lo.ok ? lo.value : -kInf;
        e.ci_high = hi.ok ? hi.value : kInf;
        e.ci_low_open = !lo.ok;
        e.ci_high_open = !hi.ok;
        e.ci_method = IntervalMethod::kProfileLikelihood;
        const std::string side = !lo.ok && !hi.ok ? "both ends" : (!lo.ok ? "below" : "above");
        s.warnings.push_back("profile interval of " + e.name + " is open " + side + " (" +
                             (lo.ok ? hi.note : lo.note) +
                             (refit_message.empty() ? "" : ": " + refit_message) +
                             "): written as unbounded");
      }
    }
    e.ClampToBounds();
    if (e.at_bound || !s.identifiable) {
      e.se = e.ci_low = e.ci_high = e.t_low = e.t_high = kNaN;
    }
    s.parameters.push_back(e);
  }
  return s;
}

FitSummary FitLaw(Law law, const LawData& data, const FitOptions& options) {
  ValidateLawData(law, data);
  const Model model = LawModel(law);
  FitOptions o = options;
  auto need_fixed = [&](std::initializer_list<const char*> names, const char* why) {
    for (const char* k : names) {
      if (!o.fixed.count(k)) {
        throw std::invalid_argument(LawName(law) + ": FitOptions::fixed must give '" + k + "' (" +
                                    why + ")");
      }
    }
  };
  if (law == Law::kMuCohesive) {
    need_fixed({"mu0", "mu2", "I0"}, "staged fit: mu_d from the C = 0 fit; use kMuJoint to fit all five");
  }
  if (law == Law::kKappa) need_fixed({"F0"}, "F0(C) = 1 + alphac C at this C");
  const Points pts = Prepare(data);
  std::vector<double> start = StartFor(law, pts, o.fixed);
  FitSummary s = FitModel(model, data, o, start);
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
      << ", chi2/dof = " << Fmt(chi2_dof, 4);
  for (const auto& e : parameters) {
    out << ", " << e.name << " = " << Fmt(e.value) << " +- " << Fmt(e.se, 3);
    if (e.at_bound) out << " (AT BOUND)";
  }
  if (!converged) out << " [NOT CONVERGED]";
  if (!identifiable) out << " [NOT IDENTIFIABLE]";
  if (!warnings.empty()) out << " [" << warnings.size() << " warning(s)]";
  return out.str();
}

std::string FitSummary::FullReport() const {
  std::ostringstream out;
  out << "Fit of " << (model.empty() ? LawName(law) : model) << "\n";
  if (!provenance.empty()) out << "  data: " << provenance << "\n";
  out << "  n = " << n << " points, p = " << p << " free parameters, dof = " << (n - p) << "\n";
  out << "  chi2 = " << Fmt(chi2) << ", chi2/dof = " << Fmt(chi2_dof)
      << ", covariance scale s^2 = " << Fmt(s2) << " (" << covariance_method << ")\n";
  out << "  converged: " << (converged ? "yes" : "NO") << " after " << iterations
      << " iterations (" << solver_message << ")\n";
  out << "  identifiable: " << (identifiable ? "yes" : "NO") << "\n";
  for (const auto& [k, v] : fixed) out << "  fixed: " << k << " = " << Fmt(v) << "\n";
  out << "\n  " << std::left << std::setw(10) << "parameter" << std::setw(16) << "value"
      << std::setw(14) << "se" << "interval\n";
  for (const auto& e : parameters) {
    out << "  " << std::setw(10) << e.name << std::setw(16) << Fmt(e.value, 8) << std::setw(14)
        << Fmt(e.se, 4) << "[" << Fmt(e.ci_low) << ", " << Fmt(e.ci_high) << "] "
        << IntervalMethodName(e.ci_method) << (e.at_bound ? "  AT BOUND" : "");
    if (e.ci_method == IntervalMethod::kProfileLikelihood) {
      out << "  (student-t [" << Fmt(e.t_low) << ", " << Fmt(e.t_high) << "])";
    }
    out << "\n";
  }
  out << std::right;
  if (p > 1) {
    out << "\n  correlation:\n";
    for (int a = 0; a < p; ++a) {
      out << "  " << std::setw(10) << std::left << parameters[a].name << std::right;
      for (int b = 0; b < p; ++b) out << std::setw(9) << std::fixed << std::setprecision(4) << correlation(a, b);
      out << std::defaultfloat << "\n";
    }
  }
  out << "\n  residuals " << (weighted ? "(y - model)/sigma" : "y - model") << ":";
  for (size_t i = 0; i < residuals.size(); ++i) {
    if (i % 8 == 0) out << "\n   ";
    out << " " << std::setw(10) << Fmt(residuals[i], 4);
  }
  out << "\n";
  if (!warnings.empty()) {
    out << "\n  warnings:\n";
    for (const auto& w : warnings) out << "  - " << w << "\n";
  }
  return out.str();
}

}  // namespace granrheo::fitting
