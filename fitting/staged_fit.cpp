#include "fitting/staged_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>

#include "fitting/ceres_solve.hpp"

namespace granrheo::fitting {
namespace {

// theta (all law parameters) from the free values q.
struct Free {
  std::vector<double> base;
  std::vector<int> index;  // law parameter of each free value
  void Fill(const double* q, double* theta) const {
    std::copy(base.begin(), base.end(), theta);
    for (std::size_t k = 0; k < index.size(); ++k) theta[index[k]] = q[k];
  }
};

class PointResidual final : public ceres::CostFunction {
 public:
  PointResidual(const Model* m, const Free* f, ModelPoint x, double y, double w)
      : m_(m), f_(f), x_(x), y_(y), w_(w) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(f->index.size()));
  }
  bool Evaluate(double const* const* q, double* r, double** jac) const override {
    std::vector<double> theta(f_->base.size()), grad(f_->base.size());
    f_->Fill(q[0], theta.data());
    const bool want = jac && jac[0];
    const double v = m_->eval(theta.data(), x_, want ? grad.data() : nullptr);
    if (!std::isfinite(v)) return false;
    r[0] = (y_ - v) * w_;
    if (want)
      for (std::size_t k = 0; k < f_->index.size(); ++k) jac[0][k] = -grad[f_->index[k]] * w_;
    return true;
  }

 private:
  const Model* m_;
  const Free* f_;
  ModelPoint x_;
  double y_, w_;
};

// R (u - u_hat), R^T R = Sigma_u^-1: the prior as m residuals.
class PriorResidual final : public ceres::CostFunction {
 public:
  PriorResidual(Eigen::MatrixXd R, Eigen::VectorXd u_hat, std::vector<int> cols, int n_free)
      : R_(std::move(R)), u_hat_(std::move(u_hat)), cols_(std::move(cols)) {
    set_num_residuals(static_cast<int>(R_.rows()));
    mutable_parameter_block_sizes()->push_back(n_free);
  }
  bool Evaluate(double const* const* q, double* r, double** jac) const override {
    const int m = static_cast<int>(cols_.size());
    const int n_free = parameter_block_sizes()[0];
    Eigen::VectorXd d(m);
    for (int j = 0; j < m; ++j) d(j) = q[0][cols_[j]] - u_hat_(j);
    const Eigen::VectorXd out = R_ * d;
    for (int i = 0; i < R_.rows(); ++i) r[i] = out(i);
    if (jac && jac[0]) {
      std::fill(jac[0], jac[0] + R_.rows() * n_free, 0.0);
      for (int i = 0; i < R_.rows(); ++i)
        for (int j = 0; j < m; ++j) jac[0][i * n_free + cols_[j]] = R_(i, j);
    }
    return true;
  }

 private:
  Eigen::MatrixXd R_;
  Eigen::VectorXd u_hat_;
  std::vector<int> cols_;
};

}  // namespace

bool UpstreamPrior::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const auto m = static_cast<Eigen::Index>(names.size());
  if (m == 0) return fail("no upstream parameters");
  if (value.size() != m || covariance.rows() != m || covariance.cols() != m)
    return fail("sizes of names, value and covariance differ");
  if (!value.allFinite() || !covariance.allFinite()) return fail("non-finite value or covariance");
  for (Eigen::Index j = 0; j < m; ++j)
    if (!(covariance(j, j) > 0)) return fail("variance of '" + names[j] + "' is not > 0");
  return true;
}

PriorRefit RefitWithUpstreamPrior(Law law, const LawData& d, const FitOptions& o,
                                  const UpstreamPrior& prior, const std::map<std::string, double>& start) {
  std::string why;
  if (!prior.IsValid(&why)) throw std::invalid_argument("UpstreamPrior: " + why);
  if (d.sigma.size() != d.y.size() || d.y.empty())
    throw std::invalid_argument("RefitWithUpstreamPrior: weighted data (sigma for every point) required");
  ValidateLawData(law, d);
  const Model model = LawModel(law);
  const auto& names = model.parameter_names;
  const int P = static_cast<int>(names.size());

  Free f;
  f.base.assign(P, 0.0);
  std::vector<double> q, lower, upper;
  std::vector<int> prior_cols;
  for (int j = 0; j < P; ++j) {
    const auto fx = o.fixed.find(names[j]);
    const bool in_prior = std::find(prior.names.begin(), prior.names.end(), names[j]) != prior.names.end();
    if (fx != o.fixed.end()) f.base[j] = fx->second;
    if (fx != o.fixed.end() && !in_prior) continue;  // held, as in the staged fit
    const auto st = start.find(names[j]);
    double v = st != start.end() ? st->second : f.base[j];
    const double lo = model.lower.empty() ? -HUGE_VAL : model.lower[j];
    const double hi = model.upper.empty() ? HUGE_VAL : model.upper[j];
    f.index.push_back(j);
    q.push_back(std::clamp(v, lo, hi));
    lower.push_back(lo);
    upper.push_back(hi);
  }
  for (const auto& name : prior.names) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::invalid_argument("UpstreamPrior: '" + name + "' is not a parameter of " + model.name);
    const int j = static_cast<int>(it - names.begin());
    prior_cols.push_back(static_cast<int>(std::find(f.index.begin(), f.index.end(), j) - f.index.begin()));
  }

  // R with R^T R = Sigma_u^-1 from the eigen-decomposition (robust to a
  // nearly singular Sigma_u: eigenvalues floored at 1e-14 of the largest).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (prior.covariance + prior.covariance.transpose()));
  Eigen::VectorXd lam = es.eigenvalues();
  const double floor = 1e-14 * std::max(lam.maxCoeff(), 0.0);
  for (Eigen::Index k = 0; k < lam.size(); ++k) lam(k) = 1.0 / std::sqrt(std::max(lam(k), floor));
  const Eigen::MatrixXd R = lam.asDiagonal() * es.eigenvectors().transpose();

  PriorRefit out;
  ceres::Problem problem;
  for (std::size_t i = 0; i < d.y.size(); ++i) {
    ModelPoint x;
    x.I = d.I.empty() ? 0 : d.I[i];
    x.C = d.C.empty() ? 0 : d.C[i];
    x.K = d.K.empty() ? 0 : d.K[i];
    x.aux = d.aux.empty() ? 0 : d.aux[i];
    if (!d.W.empty()) x.W = d.W[i];
    problem.AddResidualBlock(new PointResidual(&model, &f, x, d.y[i], 1.0 / d.sigma[i]), nullptr, q.data());
  }
  problem.AddResidualBlock(new PriorResidual(R, prior.value, prior_cols, static_cast<int>(q.size())), nullptr,
                           q.data());
  for (std::size_t k = 0; k < q.size(); ++k) {
    if (std::isfinite(lower[k])) problem.SetParameterLowerBound(q.data(), static_cast<int>(k), lower[k]);
    if (std::isfinite(upper[k])) problem.SetParameterUpperBound(q.data(), static_cast<int>(k), upper[k]);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptionsFor(o), &problem, &summary);
  out.message = summary.message;
  // Started at the staged minimum, a step-free exit may be the minimum too.
  out.ok = std::isfinite(summary.final_cost) &&
           ((summary.IsSolutionUsable() && summary.termination_type == ceres::CONVERGENCE) || StalledAtMinimum(summary));
  out.chi2 = 2.0 * summary.final_cost;
  Eigen::VectorXd du(prior_cols.size());
  for (std::size_t j = 0; j < prior_cols.size(); ++j) du(j) = q[prior_cols[j]] - prior.value(j);
  out.prior_term = (R * du).squaredNorm();
  for (std::size_t k = 0; k < f.index.size(); ++k) out.values[names[f.index[k]]] = q[k];
  return out;
}

}  // namespace granrheo::fitting
