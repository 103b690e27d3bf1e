#pragma once
// Contact-law pieces. Each slot (normal, damping, friction, adhesion) is a
// small value type; an absent piece has `enabled = false` and costs nothing
// inside ContactLaw (contact/law.hpp). A new adhesion model (DMT, JKR,
// capillary) is a new type here, satisfying AdhesionPiece, plus one row in
// contact/adhesion_table.hpp; the engine and the integrator never change.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <numbers>

namespace granrheo::dem::contact {

// What a piece sees of one pair (i, j): built per pair in the force loop and
// inlined away, so a field no piece reads costs nothing.
struct ContactContext {
  double delta;         // overlap r_i + r_j - |r_ij|: > 0 touching, < 0 a gap of -delta
  double ri, rj;        // radii
  double nx, ny;        // unit normal (r_i - r_j)/|r_i - r_j|
  double vn, vt;        // normal and tangential relative velocity (see ContactLaw::Evaluate)
  double reduced_mass;  // m_i m_j / (m_i + m_j)
  double Gap() const { return -delta; }
  double ReducedRadius() const { return ri * rj / (ri + rj); }  // computed only if read
};

// The parameters an adhesion row may read (EngineConfig fills them).
struct AdhesionParameters {
  double f0 = 0;     // the law's force scale (pull-off force), C in units of P d
  double range = 0;  // the law's interaction range beyond touching (gap), where it has one
};

// Every law below shares the Hookean repulsion k delta and pulls with -f0
// while the grains overlap, so its pull-off force is f0 and the contact part
// of its work of separation is f0^2 / 2k (the paper's law, w0 = f0^2/2k). The
// laws differ beyond touching: a force across a gap adds its integral to w0.
// Each piece says how: Work(f0, k, range) is w0, RangeForWork its inverse
// (the range that gives a chosen w0 >= f0^2/2k; negative when w0 is below).
inline double ContactWork(double f0, double k) { return f0 * f0 / (2 * k); }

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

// An adhesion piece (one row of contact/adhesion_table.hpp):
//  - Force(ctx): its normal force on i along n (attraction < 0);
//  - ranged: false when it acts only in contact (delta > 0): then the touch
//    test is exactly today's |r_ij| < r_i + r_j and nothing else is computed;
//    true when it acts up to a gap Range(r_i, r_j) > 0 beyond touching, which
//    widens the touch test, the neighbour list and its skin (Range must not
//    decrease with either radius: the list uses Range(r_max, r_max));
//  - history_width: the per-pair history it needs beyond friction's: 0, or 1
//    for a bond that forms on touching and breaks beyond Range (hysteretic);
//  - Make(parameters), and Vanishes(parameters): true when the law is zero
//    at these parameters, so that the engine runs NoAdhesion (C = 0 pays nothing);
//  - Work(f0, k, range): its work of separation w0 from rest in contact, and
//    RangeForWork(f0, k, w0), the range that gives a chosen w0.
template <class A>
concept AdhesionPiece = requires(const A a, const ContactContext& c, const AdhesionParameters& p, double r) {
  { A::enabled } -> std::convertible_to<bool>;
  { A::ranged } -> std::convertible_to<bool>;
  { A::history_width } -> std::convertible_to<int>;
  { a.Force(c) } -> std::same_as<double>;
  { a.Range(r, r) } -> std::same_as<double>;
  { A::Make(p) } -> std::same_as<A>;
  { A::Vanishes(p) } -> std::same_as<bool>;
  { A::Work(r, r, r) } -> std::same_as<double>;
  { A::RangeForWork(r, r, r) } -> std::same_as<double>;
};

// Constant adhesion -f0 while the grains overlap (delta > 0): the paper's law.
struct ConstantAdhesion {
  static constexpr bool enabled = true;
  static constexpr bool ranged = false;
  static constexpr int history_width = 0;
  double f0 = 0;
  double Force(const ContactContext& /*c*/) const { return -f0; }
  double Range(double, double) const { return 0; }
  static ConstantAdhesion Make(const AdhesionParameters& p) { return {p.f0}; }
  static bool Vanishes(const AdhesionParameters& p) { return !(p.f0 > 0); }
  static double Work(double f0, double k, double /*range*/) { return ContactWork(f0, k); }
  static double RangeForWork(double f0, double k, double w0) { return w0 == ContactWork(f0, k) ? 0.0 : -1.0; }
};

// DMT-like: a surface force reaching beyond contact. -f0 in contact and,
// across a gap g, -f0 (1 - g/range) down to zero at g = range; no history
// (approaching grains feel it as separating ones do).
// w0 = f0^2/2k + f0 range / 2.
struct DmtAdhesion {
  static constexpr bool enabled = true;
  static constexpr bool ranged = true;
  static constexpr int history_width = 0;
  double f0 = 0;
  double range = 0;
  double inv_range = 0;
  double Force(const ContactContext& c) const {
    return c.delta > 0 ? -f0 : -f0 * (1.0 + c.delta * inv_range);  // c.delta = -gap
  }
  double Range(double, double) const { return range; }
  static DmtAdhesion Make(const AdhesionParameters& p) {
    return {p.f0, p.range, p.range > 0 ? 1.0 / p.range : 0.0};
  }
  static bool Vanishes(const AdhesionParameters& p) { return !(p.f0 > 0); }
  static double Work(double f0, double k, double range) { return ContactWork(f0, k) + 0.5 * f0 * range; }
  static double RangeForWork(double f0, double k, double w0) { return 2 * (w0 - ContactWork(f0, k)) / f0; }
};

// JKR-like: hysteretic. No force across a gap until the grains touch; the
// bond then formed holds -f0 while they overlap and across a gap up to
// g = range (the pull-off separation), where it breaks. History: the bond.
// w0 = f0^2/2k + f0 range.
struct JkrAdhesion {
  static constexpr bool enabled = true;
  static constexpr bool ranged = true;
  static constexpr int history_width = 1;  // bonded (1) or not (0)
  double f0 = 0;
  double range = 0;
  double Force(const ContactContext& /*c*/) const { return -f0; }
  double Range(double, double) const { return range; }
  static JkrAdhesion Make(const AdhesionParameters& p) { return {p.f0, p.range}; }
  static bool Vanishes(const AdhesionParameters& p) { return !(p.f0 > 0); }
  static double Work(double f0, double k, double range) { return ContactWork(f0, k) + f0 * range; }
  static double RangeForWork(double f0, double k, double w0) { return (w0 - ContactWork(f0, k)) / f0; }
};

// A 2D capillary bridge: forms when the grains touch, pulls with -f0 while
// they overlap and -f0 exp(-g / lambda) across a gap g, and ruptures at
// g = range. In 2D the rupture distance of a bridge of liquid area A is
// sqrt(A) (Lian's s_c = V^(1/3) at zero contact angle, one dimension down),
// so range = sqrt(A); the decay length is lambda = range / 2 (a fixed shape:
// the bridge loses e^-2 = 86% of its force before it breaks).
// w0 = f0^2/2k + f0 lambda (1 - e^-2). History: the bridge.
struct CapillaryAdhesion {
  static constexpr bool enabled = true;
  static constexpr bool ranged = true;
  static constexpr int history_width = 1;  // bridged (1) or not (0)
  static constexpr double kDecayPerRange = 2.0;  // range / lambda
  double f0 = 0;
  double range = 0;
  double inv_lambda = 0;
  double Force(const ContactContext& c) const {
    return c.delta > 0 ? -f0 : -f0 * std::exp(c.delta * inv_lambda);  // c.delta = -gap
  }
  double Range(double, double) const { return range; }
  static CapillaryAdhesion Make(const AdhesionParameters& p) {
    return {p.f0, p.range, p.range > 0 ? kDecayPerRange / p.range : 0.0};
  }
  static bool Vanishes(const AdhesionParameters& p) { return !(p.f0 > 0); }
  static double GapWorkPerRange() { return (1 - std::exp(-kDecayPerRange)) / kDecayPerRange; }
  static double Work(double f0, double k, double range) {
    return ContactWork(f0, k) + f0 * range * GapWorkPerRange();
  }
  static double RangeForWork(double f0, double k, double w0) {
    return (w0 - ContactWork(f0, k)) / (f0 * GapWorkPerRange());
  }
};

// Test only (not exposed to the scene or the CLI): a constant attraction -f0
// acting in contact and across a gap up to `range`, the simplest law whose
// force reaches beyond touching (tests/dem/test_adhesion_table.cpp).
struct RangedConstantAdhesionForTests {
  static constexpr bool enabled = true;
  static constexpr bool ranged = true;
  static constexpr int history_width = 0;
  double f0 = 0;
  double range = 0;
  double Force(const ContactContext& /*c*/) const { return -f0; }
  double Range(double, double) const { return range; }
  static RangedConstantAdhesionForTests Make(const AdhesionParameters& p) { return {p.f0, p.range}; }
  static bool Vanishes(const AdhesionParameters& p) { return !(p.f0 > 0); }
  // The JKR-like law's force curve without its bond: the same w0.
  static double Work(double f0, double k, double range) { return JkrAdhesion::Work(f0, k, range); }
  static double RangeForWork(double f0, double k, double w0) { return JkrAdhesion::RangeForWork(f0, k, w0); }
};

struct NoAdhesion {
  static constexpr bool enabled = false;
  static constexpr bool ranged = false;
  static constexpr int history_width = 0;
  double Force(const ContactContext&) const { return 0; }
  double Range(double, double) const { return 0; }
  static NoAdhesion Make(const AdhesionParameters&) { return {}; }
  static bool Vanishes(const AdhesionParameters&) { return true; }
  static double Work(double, double, double) { return 0; }
  static double RangeForWork(double, double, double) { return 0; }
};
static_assert(AdhesionPiece<NoAdhesion>);

}  // namespace granrheo::dem::contact
