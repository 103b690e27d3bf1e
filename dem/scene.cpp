#include "dem/scene.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "dem/field_error.hpp"

namespace granrheo::dem {

const char* CoulombBaseName(CoulombBase b) { return b == CoulombBase::kTotal ? "total" : "repulsive"; }

const char* SizeSamplingName(SizeSampling s) { return s == SizeSampling::kRandom ? "random" : "stratified"; }

bool Scene::IsValid(std::string* why, int min_steps_per_collision) const {
  auto fail = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  if (!(I > 0) || !std::isfinite(I)) return fail(FieldError("I", I, "must be > 0"));
  if (!(C >= 0) || !std::isfinite(C)) return fail(FieldError("C", C, "must be >= 0"));
  if (!(K > 0) || !(K < 0.1)) return fail(FieldError("K", K, "must satisfy 0 < K < 0.1"));
  if (grains < 100) return fail(FieldError("grains", grains, "must be >= 100"));
  if (!(polydispersity >= 0) || !(polydispersity < 1))
    return fail(FieldError("polydispersity", polydispersity, "must satisfy 0 <= p < 1"));
  if (!(restitution > 0) || !(restitution <= 1))
    return fail(FieldError("restitution", restitution, "must satisfy 0 < e_n <= 1"));
  if (!(friction >= 0) || !std::isfinite(friction)) return fail(FieldError("friction", friction, "must be >= 0"));
  if (!(kt_over_k >= 0) || !std::isfinite(kt_over_k))
    return fail(FieldError("kt_over_k", kt_over_k, "must be >= 0"));
  // Velocity Verlet needs omega*dt < 2 (n > pi/2 for a lone pair); dense
  // packings have faster modes, so the limit is measured (kMinStepsPerCollision).
  if (steps_per_collision < min_steps_per_collision) {
    const std::string reason = "must be >= " + std::to_string(min_steps_per_collision) +
                               " (the stability limit with its margin, reports/stability.md)";
    return fail(FieldError("steps_per_collision", steps_per_collision, reason.c_str()));
  }
  if (!(barostat_gain > 0) || !std::isfinite(barostat_gain))
    return fail(FieldError("barostat_gain", barostat_gain, "must be > 0"));
  if (!(barostat_max_rate > 0) || !std::isfinite(barostat_max_rate))
    return fail(FieldError("barostat_max_rate", barostat_max_rate, "must be > 0"));
  return true;
}

PhysicalParameters DeriveParameters(const Scene& scene) {
  PhysicalParameters p{};
  // d = rho = P = 1: I = gammadot d sqrt(rho/P) gives gammadot = I.
  p.shear_rate = scene.I;
  p.k_n = 1.0 / scene.K;
  p.k_t = scene.kt_over_k * p.k_n;
  p.f0 = scene.C;
  p.d_min = 1.0 - scene.polydispersity;
  p.d_max = 1.0 + scene.polydispersity;
  // Lightest pair: two smallest disks, reduced mass m/2 with m = rho pi d^2/4.
  const double m_small = std::numbers::pi * p.d_min * p.d_min / 4.0;
  const double m_red = 0.5 * m_small;
  const double log_e = std::log(scene.restitution);
  const double pi = std::numbers::pi;
  // Damping ratio from restitution; t_c from the damped frequency.
  const double omega0 = std::sqrt(p.k_n / m_red);
  const double zeta = -log_e / std::sqrt(pi * pi + log_e * log_e);
  const double omega_d = omega0 * std::sqrt(1.0 - zeta * zeta);
  p.collision_time = pi / omega_d;
  p.dt = p.collision_time / scene.steps_per_collision;
  return p;
}

}  // namespace granrheo::dem
