#pragma once
// Contact-law pieces. Each slot (normal, damping, friction, adhesion) is a
// small value type; an absent piece has `enabled = false` and costs nothing
// inside ContactLaw (contact/law.hpp). New adhesion models (DMT, JKR,
// capillary) are new types here plus one line in the dispatch; the integrator
// never changes.

#include <algorithm>
#include <cmath>
#include <numbers>

namespace granrheo::dem::contact {

// Hookean elastic repulsion k*delta.
struct HookeNormal {
  static constexpr bool enabled = true;
  double k = 0;
  double Force(double delta) const { return k * delta; }
};

// Normal dashpot -gamma*v_n with gamma set per pair from the restitution e
// and the pair's reduced mass, so every pair bounces with exactly e:
// gamma = -2 ln(e) sqrt(m k / (pi^2 + ln^2 e)) = coef * sqrt(m k).
struct RestitutionDamping {
  static constexpr bool enabled = true;
  double coef = 0;  // -2 ln e / sqrt(pi^2 + ln^2 e)
  double k = 0;
  static RestitutionDamping Make(double restitution, double k) {
    const double le = std::log(restitution);
    const double pi = std::numbers::pi;
    return {-2.0 * le / std::sqrt(pi * pi + le * le), k};
  }
  double Gamma(double reduced_mass) const { return coef * std::sqrt(k * reduced_mass); }
  double Force(double vn, double reduced_mass) const { return -Gamma(reduced_mass) * vn; }
};

// Cundall-Strack tangential spring k_t with Coulomb limit mu*f_base. In 2D the
// history is a scalar along the current tangent, so it rotates with the
// contact plane for free. TotalBase picks f_base at compile time (a flag
// tested per contact would keep the force loop from vectorising):
// false = the repulsive part (elastic + damping), true = the total including
// adhesion; both clamped at 0.
template <bool TotalBase>
struct CoulombFrictionOn {
  static constexpr bool enabled = true;
  static constexpr bool total_base = TotalBase;
  double kt = 0;
  double inv_kt = 0;  // 0 when kt == 0
  double mu = 0;
  static CoulombFrictionOn Make(double kt, double mu) { return {kt, kt > 0 ? 1.0 / kt : 0.0, mu}; }
};
using CoulombFriction = CoulombFrictionOn<false>;       // bounded by the repulsive force
using CoulombFrictionTotal = CoulombFrictionOn<true>;   // bounded by the total force
struct NoFriction {
  static constexpr bool enabled = false;
};

// Constant adhesion -f0 while the grains overlap (delta > 0).
struct ConstantAdhesion {
  static constexpr bool enabled = true;
  double f0 = 0;
  double Force(double /*delta*/) const { return -f0; }
};
struct NoAdhesion {
  static constexpr bool enabled = false;
  double Force(double) const { return 0; }
};

}  // namespace granrheo::dem::contact
