// The rows of the law registry and the laws' data-driven starting values.
#include "fitting/law_table.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "fitting/laws.hpp"

namespace granrheo::fitting {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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
      const double W = EnergyNumber(x[i]);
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

double Fixed(const StartInput& in, const char* k, double def) {
  const auto it = in.fixed.find(k);
  return it == in.fixed.end() ? def : it->second;
}

// Least-squares slope of (y - intercept) against u(x), through the origin.
template <class U>
double SlopeThrough(const StartInput& in, double intercept, U u) {
  double sab = 0, saa = 0;
  for (std::size_t i = 0; i < in.y.size(); ++i) {
    sab += u(in.x[i]) * (in.y[i] - intercept);
    saa += u(in.x[i]) * u(in.x[i]);
  }
  return saa > 0 ? sab / saa : 0.0;
}

// Linear least squares y = sum_k c_k basis_k(x).
template <int M, class B>
Eigen::VectorXd Linear(const StartInput& in, B basis) {
  const int n = static_cast<int>(in.y.size());
  Eigen::MatrixXd A(n, M);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    const std::array<double, M> row = basis(in.x[i]);
    for (int k = 0; k < M; ++k) A(i, k) = row[k];
    b(i) = in.y[i];
  }
  return LinearFit(A, b);
}

std::vector<double> StartMuDLaw(const StartInput& in) {
  const auto s = StartMuD(in.x, in.y);
  return {s[0], s[1], s[2]};
}

std::vector<double> StartMu(const StartInput& in) {
  // mu_d from the non-cohesive points when there are enough of them.
  std::vector<ModelPoint> x0;
  std::vector<double> y0;
  for (std::size_t i = 0; i < in.y.size(); ++i)
    if (in.x[i].C == 0) {
      x0.push_back(in.x[i]);
      y0.push_back(in.y[i]);
    }
  auto mud = x0.size() >= 3 ? StartMuD(x0, y0) : StartMuD(in.x, in.y);
  mud = {Fixed(in, "mu0", mud[0]), Fixed(in, "mu2", mud[1]), Fixed(in, "I0", mud[2])};
  const auto g = StartG(in.x, in.y, mud);
  return {mud[0], mud[1], mud[2], g[0], g[1]};
}

std::vector<double> StartPhi(const StartInput& in) {
  // (phi0 - bphi I)(1 - cphi C) ~ phi0 - bphi I - phi0 cphi C.
  if (in.y.size() < 3) return {in.y.empty() ? 0.8 : in.y[0], 0.0, 0.0};
  const auto c = Linear<3>(in, [](const ModelPoint& p) { return std::array<double, 3>{1, p.I, p.C}; });
  return {c(0), -c(1), c(0) != 0 ? -c(2) / c(0) : 0.0};
}

std::vector<double> StartF0(const StartInput& in) {
  return {SlopeThrough(in, 1.0, [](const ModelPoint& p) { return p.C; })};
}

std::vector<double> StartQuasiStatic(const StartInput& in) {
  if (in.y.size() < 2) return {in.y.empty() ? 0.0 : in.y[0], 0.0};
  const auto c = Linear<2>(in, [](const ModelPoint& p) { return std::array<double, 2>{1, p.C}; });
  return {c(0), c(1)};
}

std::vector<double> StartAcceleration(const StartInput& in) {
  return {SlopeThrough(in, 0.0, [](const ModelPoint& p) { return p.I; })};
}

std::vector<double> StartKappa(const StartInput& in) {
  const double f0 = Fixed(in, "F0", 1.0);
  return {f0, SlopeThrough(in, f0, [](const ModelPoint& p) { return p.aux; })};
}

template <class F>
Model Make(std::string name) {
  return laws::MakeModel<F>(std::move(name));
}

}  // namespace

const std::vector<LawSpec>& LawTable() {
  // I0 and I1 are inertial-number scales: negative values make 1 + I0/I vanish.
  static const std::vector<LawSpec> table = {
      {.law = Law::kMuD, .name = "mu_d", .make_model = Make<laws::MuD>, .fitted = {"mu0", "mu2", "I0"},
       .y_column = "mu", .columns = {"I", "C", "mu"}, .domain = {{"I", true}}, .lower_bounds = {{"I0", 0.0}},
       .start = StartMuDLaw, .rows = RowSelection::kNonCohesive},
      {.law = Law::kMuCohesive, .name = "mu", .aliases = {"g"}, .make_model = Make<laws::MuCohesive>,
       .fitted = {"b", "I1"}, .must_fix = {"mu0", "mu2", "I0"},
       .must_fix_why = "staged fit: mu_d from the C = 0 fit; use kMuJoint to fit all five", .y_column = "mu",
       .energy_column = "W", .columns = {"I", "C", "K", "mu"}, .domain = {{"I", true}, {"C", false}, {"K", false}},
       .lower_bounds = {{"I0", 0.0}, {"I1", 0.0}}, .start = StartMu, .rows = RowSelection::kCohesive,
       .upstream = Upstream::kMuD},
      {.law = Law::kMuJoint, .name = "mu_joint", .make_model = Make<laws::MuCohesive>,
       .fitted = {"mu0", "mu2", "I0", "b", "I1"}, .y_column = "mu", .energy_column = "W",
       .columns = {"I", "C", "K", "mu"},
       .domain = {{"I", true}, {"C", false}, {"K", false}}, .lower_bounds = {{"I0", 0.0}, {"I1", 0.0}},
       .start = StartMu, .rows = RowSelection::kAll, .default_use = DefaultUse::kOnRequest,
       .note = "joint: mu0, mu2, I0, b, I1 fitted together on all points"},
      {.law = Law::kPhi, .name = "phi", .make_model = Make<laws::Phi>, .fitted = {"phi0", "bphi", "cphi"},
       .y_column = "phi", .columns = {"I", "C", "phi"}, .domain = {{"I", false}, {"C", false}}, .start = StartPhi,
       .rows = RowSelection::kAll},
      {.law = Law::kF0, .name = "F0", .make_model = Make<laws::F0>, .fitted = {"alphac"}, .y_column = "F",
       .columns = {"I", "C", "K", "F"}, .domain = {{"C", false}}, .start = StartF0,
       .rows = RowSelection::kLowestIPerC},
      {.law = Law::kQuasiStatic, .name = "quasi_static", .make_model = Make<laws::QuasiStatic>,
       .fitted = {"qs_a", "qs_s"}, .y_column = "mu", .columns = {"I", "C", "K", "mu"}, .domain = {{"C", false}},
       .start = StartQuasiStatic, .rows = RowSelection::kLowestIPerC, .default_use = DefaultUse::kWhereColumnsExist},
      {.law = Law::kAcceleration, .name = "acceleration", .make_model = Make<laws::Acceleration>, .fitted = {"aA"},
       .y_column = "A", .columns = {"I", "K", "A"}, .domain = {{"I", true}}, .start = StartAcceleration,
       .rows = RowSelection::kAtFigureK, .default_use = DefaultUse::kWhereColumnsExist},
      {.law = Law::kKappa, .name = "kappa", .make_model = Make<laws::Kappa>, .fitted = {"kappa"},
       .must_fix = {"F0"}, .must_fix_why = "F0(C) = 1 + alphac C at this C", .y_column = "F", .aux_column = "A",
       .columns = {"I", "C", "K", "F", "A"}, .domain = {{"aux", false}}, .start = StartKappa,
       .rows = RowSelection::kPerC, .upstream = Upstream::kF0, .default_use = DefaultUse::kWhereColumnsExist},
      {.law = Law::kAccelerationFiltered, .name = "acceleration_filtered",
       .make_model = Make<laws::AccelerationFiltered>, .fitted = {"aA_f"}, .y_column = "A_filtered",
       .columns = {"I", "K", "A_filtered"}, .domain = {{"I", true}}, .start = StartAcceleration,
       .rows = RowSelection::kAtFigureK, .default_use = DefaultUse::kWhereColumnsExist,
       .note = "A low-pass filtered over accel_filter_time: the rigid-grain limit (dem/MEASUREMENTS.md)"},
  };
  return table;
}

const LawSpec& Spec(Law law) {
  for (const auto& s : LawTable())
    if (s.law == law) return s;
  throw std::logic_error("law " + std::to_string(static_cast<int>(law)) + " has no row in LawTable()");
}

const LawSpec* FindSpec(const std::string& name) {
  for (const auto& s : LawTable())
    if (name == s.name || std::find(s.aliases.begin(), s.aliases.end(), name) != s.aliases.end())
      return &s;
  return nullptr;
}

}  // namespace granrheo::fitting
