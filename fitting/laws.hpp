#pragma once
// The paper's laws as templated functors. One definition serves Ceres
// autodiff (T = ceres::Jet), plain evaluation (T = double) and, through
// MakeModel(), the GSL cross-check, which sees the same values and
// derivatives.
//
// Each functor names all of its parameters (kNames, in theta order) and
// evaluates y = f(theta; x) at one point.

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <ceres/jet.h>

#include "fitting/fit.hpp"

namespace granrheo::fitting::laws {

// mu_d(I) = mu0 + (mu2 - mu0)/(1 + I0/I)          (paper Eq. eq:mud)
struct MuD {
  static constexpr int kP = 3;
  static constexpr std::array<const char*, kP> kNames{"mu0", "mu2", "I0"};
  template <typename T>
  static T Eval(const T* t, const ModelPoint& x) {
    return t[0] + (t[1] - t[0]) / (1.0 + t[2] / x.I);
  }
};

// mu = mu_d(I) g, g = 1 + b W/(1 + I1/I), W = C sqrt(K)/I   (eq:musplit, eq:g)
// for the paper's constant law; the point's own W when it has one.
struct MuCohesive {
  static constexpr int kP = 5;
  static constexpr std::array<const char*, kP> kNames{"mu0", "mu2", "I0", "b", "I1"};
  template <typename T>
  static T Eval(const T* t, const ModelPoint& x) {
    const T mud = MuD::Eval(t, x);
    const double W = EnergyNumber(x);
    return mud * (1.0 + t[3] * W / (1.0 + t[4] / x.I));
  }
};

// phi = (phi0 - bphi I)(1 - cphi C)                (eq:phi, eq:phid)
struct Phi {
  static constexpr int kP = 3;
  static constexpr std::array<const char*, kP> kNames{"phi0", "bphi", "cphi"};
  template <typename T>
  static T Eval(const T* t, const ModelPoint& x) {
    return (t[0] - t[1] * x.I) * (1.0 - t[2] * x.C);
  }
};

// F0(C) = 1 + alphac C                             (eq:dF0)
struct F0 {
  static constexpr int kP = 1;
  static constexpr std::array<const char*, kP> kNames{"alphac"};
  template <typename T>
  static T Eval(const T* t, const ModelPoint& x) {
    return 1.0 + t[0] * x.C;
  }
};

// mu(I_min, C) = qs_a + qs_s C                     (Fig. 2b)
struct QuasiStatic {
  static constexpr int kP = 2;
  static constexpr std::array<const char*, kP> kNames{"qs_a", "qs_s"};
  template <typename T>
  static T Eval(const T* t, const ModelPoint& x) {
    return t[0] + t[1] * x.C;
  }
};

// A = aA I                                         (Fig. 5a)
struct Acceleration {
  static constexpr int kP = 1;
  static constexpr std::array<const char*, kP> kNames{"aA"};
  template <typename T>
  static T Eval(const T* t, const ModelPoint& x) {
    return t[0] * x.I;
  }
};

// A_filtered = aA_f I: the same law on the rigid-grain (filtered) acceleration
// fluctuation, so that both definitions are compared with the paper's 10.5.
struct AccelerationFiltered : Acceleration {
  static constexpr std::array<const char*, kP> kNames{"aA_f"};
};

// F = F0 + kappa A at one C (aux = A)               (eqn:df_A)
struct Kappa {
  static constexpr int kP = 2;
  static constexpr std::array<const char*, kP> kNames{"F0", "kappa"};
  template <typename T>
  static T Eval(const T* t, const ModelPoint& x) {
    return t[0] + t[1] * x.aux;
  }
};

// Value and (optionally) gradient of functor F by forward-mode autodiff.
template <class F>
double EvalWithGradient(const double* theta, const ModelPoint& x, double* grad) {
  if (grad == nullptr) return F::Eval(theta, x);
  using Jet = ceres::Jet<double, F::kP>;
  std::array<Jet, F::kP> t;
  for (int i = 0; i < F::kP; ++i) t[i] = Jet(theta[i], i);
  const Jet v = F::Eval(t.data(), x);
  for (int i = 0; i < F::kP; ++i) grad[i] = v.v[i];
  return v.a;
}

// Wraps functor F as the engine's runtime Model (unbounded by default).
template <class F>
Model MakeModel(std::string name) {
  Model m;
  m.name = std::move(name);
  for (const char* n : F::kNames) m.parameter_names.emplace_back(n);
  m.lower.assign(F::kP, -std::numeric_limits<double>::infinity());
  m.upper.assign(F::kP, std::numeric_limits<double>::infinity());
  m.eval = [](const double* theta, const ModelPoint& x, double* grad) {
    return EvalWithGradient<F>(theta, x, grad);
  };
  return m;
}

}  // namespace granrheo::fitting::laws
