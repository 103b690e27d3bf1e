#include "dem/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "common/format.hpp"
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
  if (!contact::AdhesionLawOffered(adhesion_law) && adhesion_law != contact::AdhesionLaw::kRangedConstantForTests)
    return fail(FieldError("adhesion_law", static_cast<int>(adhesion_law), "is not a row of the adhesion table (contact/adhesion_table.hpp)"));
  if (!(W >= 0) || !std::isfinite(W)) return fail(FieldError("W_requested", W, "must be >= 0 (0: the constant law's C sqrt(K) / I)"));
  if (!(energy_K >= 0) || !(energy_K < 0.1))
    return fail(FieldError("energy_K", energy_K, "must satisfy 0 <= energy_K < 0.1 (0: unused)"));
  // Both given (a run file records both): they must agree.
  if (W > 0 && energy_K > 0 && std::abs(W - C * std::sqrt(energy_K) / I) > 1e-12 * W)
    return fail(FieldError("energy_K", energy_K, "sets W = C sqrt(energy_K) / I, not the W given: give one of them"));
  if (C > 0) {
    const double own = C * std::sqrt(K) / I;  // W of the contact part alone, w0 = f0^2/2k
    const std::string law = contact::AdhesionLawName(adhesion_law);
    const double Wx = CohesionEnergyNumber(*this);
    const char* field = energy_K > 0 ? "energy_K" : "W_requested";
    const double value = energy_K > 0 ? energy_K : W;
    if (!contact::AdhesionLawRanged(adhesion_law)) {
      if ((W != 0 || energy_K != 0) && std::abs(Wx - own) > 1e-12 * own) {
        const std::string reason = "the " + law + " law's W is C sqrt(K) / I = " + format::RoundTripG(own) +
                                   " (its w0 = f0^2/2k): leave W unset, or choose a law acting across a gap "
                                   "(--adhesion-law dmt, jkr or capillary)";
        return fail(FieldError(field, value, reason.c_str()));
      }
    } else {
      if ((W == 0 && energy_K == 0) || Wx < own * (1 - 1e-12)) {
        const std::string reason = "the " + law + " law needs W >= C sqrt(K) / I = " + format::RoundTripG(own) +
                                   " (the contact's own w0 = f0^2/2k; its range across a gap makes up the rest)" +
                                   (energy_K > 0 ? std::string(", i.e. energy_K >= K") : std::string());
        return fail(FieldError(field, value, reason.c_str()));
      }
      const double range = DeriveParameters(*this).adhesion_range;
      if (!(range <= kMaxAdhesionRange)) {
        const std::string reason = "gives the " + law + " law a range of " + format::RoundTripG(range) +
                                   " d across a gap, above " + format::RoundTripG(kMaxAdhesionRange) +
                                   " d (the neighbour list would grow with it): lower W or raise C";
        return fail(FieldError(field, value, reason.c_str()));
      }
    }
  } else if (W != 0 || energy_K != 0) {
    return fail(FieldError(W != 0 ? "W_requested" : "energy_K", W != 0 ? W : energy_K,
                           "needs C > 0 (without adhesion there is no energy to set)"));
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
  // W = sqrt(2 w0 / (P d^2)) / I with d = P = 1, so the w0 asked for is
  // (I W)^2 / 2; a law with a range gets the range that gives it, and w0 is
  // then the law's own at that range, as run.
  p.w0 = 0;
  p.adhesion_range = 0;
  if (scene.C > 0) {
    const double IW = scene.I * CohesionEnergyNumber(scene);
    if (contact::AdhesionLawRanged(scene.adhesion_law))
      p.adhesion_range = std::max(0.0, contact::AdhesionRangeForWork(scene.adhesion_law, p.f0, p.k_n, 0.5 * IW * IW));
    p.w0 = contact::AdhesionWork(scene.adhesion_law, p.f0, p.k_n, p.adhesion_range);
  }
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

double CohesionEnergyNumber(const Scene& scene) {
  if (scene.W > 0) return scene.W;
  return scene.C * std::sqrt(scene.energy_K > 0 ? scene.energy_K : scene.K) / scene.I;
}

}  // namespace granrheo::dem
