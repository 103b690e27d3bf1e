#include "fitting/gsl_fit.hpp"

#include "fitting/gsl_errors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

namespace granrheo::fitting {
namespace {

struct Context {
  const Model* model;
  std::vector<ModelPoint> x;
  std::vector<double> y;
  std::vector<double> theta;  // full vector; free entries overwritten
  std::vector<int> free;
  std::vector<double> grad;
};

void Fill(Context* c, const gsl_vector* q) {
  for (size_t k = 0; k < c->free.size(); ++k) c->theta[c->free[k]] = gsl_vector_get(q, k);
}

// GSL minimises sum w_i f_i^2 with f_i = model - y (weights applied by winit).
int F(const gsl_vector* q, void* params, gsl_vector* f) {
  auto* c = static_cast<Context*>(params);
  Fill(c, q);
  for (size_t i = 0; i < c->y.size(); ++i) {
    const double v = c->model->eval(c->theta.data(), c->x[i], nullptr);
    if (!std::isfinite(v)) return GSL_EDOM;
    gsl_vector_set(f, i, v - c->y[i]);
  }
  return GSL_SUCCESS;
}

int DF(const gsl_vector* q, void* params, gsl_matrix* J) {
  auto* c = static_cast<Context*>(params);
  Fill(c, q);
  for (size_t i = 0; i < c->y.size(); ++i) {
    c->model->eval(c->theta.data(), c->x[i], c->grad.data());
    for (size_t k = 0; k < c->free.size(); ++k) gsl_matrix_set(J, i, k, c->grad[c->free[k]]);
  }
  return GSL_SUCCESS;
}

}  // namespace

GslFitResult GslFitModel(const Model& model, const LawData& data, const std::vector<double>& initial,
                         const GslFitOptions& options) {
  DisableGslAbort();  // status codes are checked below
  const size_t P = model.parameter_names.size();
  if (initial.size() != P) throw std::invalid_argument("GslFitModel: initial has the wrong size");
  Context c;
  c.model = &model;
  c.theta = initial;
  c.grad.resize(P);
  const size_t n = data.y.size();
  for (size_t i = 0; i < n; ++i) {
    ModelPoint x;
    if (!data.I.empty()) x.I = data.I.at(i);
    if (!data.C.empty()) x.C = data.C.at(i);
    if (!data.K.empty()) x.K = data.K.at(i);
    if (!data.aux.empty()) x.aux = data.aux.at(i);
    if (!data.W.empty()) x.W = data.W.at(i);
    c.x.push_back(x);
    c.y.push_back(data.y[i]);
  }
  std::vector<bool> fixed(P, false);
  for (const auto& [k, v] : options.fixed) {
    const auto it = std::find(model.parameter_names.begin(), model.parameter_names.end(), k);
    if (it == model.parameter_names.end()) throw std::invalid_argument("GslFitModel: unknown fixed parameter " + k);
    fixed[it - model.parameter_names.begin()] = true;
    c.theta[it - model.parameter_names.begin()] = v;
  }
  GslFitResult r;
  for (size_t j = 0; j < P; ++j) {
    if (!fixed[j]) {
      c.free.push_back(static_cast<int>(j));
      r.names.push_back(model.parameter_names[j]);
    }
  }
  const size_t p = c.free.size();
  if (p == 0 || n <= p) {
    r.message = "needs n > p > 0";
    return r;
  }

  gsl_multifit_nlinear_fdf fdf;
  fdf.f = F;
  fdf.df = DF;
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = p;
  fdf.params = &c;
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  gsl_multifit_nlinear_workspace* w =
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p);
  gsl_vector* q0 = gsl_vector_alloc(p);
  gsl_vector* wts = gsl_vector_alloc(n);
  for (size_t k = 0; k < p; ++k) gsl_vector_set(q0, k, c.theta[c.free[k]]);
  for (size_t i = 0; i < n; ++i) {
    const double s = data.sigma.empty() ? 1.0 : data.sigma[i];
    gsl_vector_set(wts, i, 1.0 / (s * s));
  }
  int status = gsl_multifit_nlinear_winit(q0, wts, &fdf, w);
  int info = 0;
  if (status == GSL_SUCCESS) {
    status = gsl_multifit_nlinear_driver(options.max_iterations, options.xtol, options.gtol,
                                         options.ftol, nullptr, nullptr, &info, w);
  }
  r.message = gsl_strerror(status);
  r.iterations = static_cast<int>(gsl_multifit_nlinear_niter(w));
  r.ok = status == GSL_SUCCESS || status == GSL_ENOPROG;
  // The driver reports GSL_EMAXITER when its first iteration cannot improve
  // on the start, i.e. the start is already the minimum (e.g. the closed-form
  // start of a linear law).
  if (status == GSL_EMAXITER && r.iterations <= 1) {
    r.ok = true;
    r.message = "start is already the minimum (no progress on the first iteration)";
  }
  const gsl_vector* q = gsl_multifit_nlinear_position(w);
  for (size_t k = 0; k < p; ++k) r.values.push_back(gsl_vector_get(q, k));
  // Weighted residual vector: GSL stores sqrt(w) f.
  const gsl_vector* f = gsl_multifit_nlinear_residual(w);
  double chi2 = 0;
  gsl_blas_ddot(f, f, &chi2);
  r.chi2 = chi2;
  gsl_matrix* covar = gsl_matrix_alloc(p, p);
  const gsl_matrix* J = gsl_multifit_nlinear_jac(w);
  if (gsl_multifit_nlinear_covar(J, 0.0, covar) != GSL_SUCCESS) r.ok = false;
  const double s2 = options.absolute_sigma ? 1.0 : chi2 / static_cast<double>(n - p);
  r.covariance.resize(p, p);
  for (size_t a = 0; a < p; ++a)
    for (size_t b = 0; b < p; ++b) r.covariance(a, b) = s2 * gsl_matrix_get(covar, a, b);
  gsl_matrix_free(covar);
  gsl_vector_free(wts);
  gsl_vector_free(q0);
  gsl_multifit_nlinear_free(w);
  return r;
}

GslFitResult GslFitLaw(Law law, const LawData& data, const GslFitOptions& options) {
  ValidateLawData(law, data);
  std::vector<double> start = DefaultInitial(law, data, options.fixed);
  // Fixed values feed the starting values of the laws that depend on them.
  const Model model = LawModel(law);
  for (const auto& [k, v] : options.fixed) {
    const auto it = std::find(model.parameter_names.begin(), model.parameter_names.end(), k);
    if (it != model.parameter_names.end()) start[it - model.parameter_names.begin()] = v;
  }
  return GslFitModel(model, data, start, options);
}

}  // namespace granrheo::fitting
