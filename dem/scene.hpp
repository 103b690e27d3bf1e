#pragma once
// Scene: the paper's dimensionless numbers and contact choices that define one
// steady plane-shear experiment. Units: d = rho = P = 1 (2D: rho is mass per
// area, stresses are forces per unit length). See README "2D conventions".
//
// The Scene is a plain value; `IsValid()` names the first bad field.

#include <cstdint>
#include <string>

#include "dem/contact/adhesion_table.hpp"

namespace granrheo::dem {

// Which normal force bounds the Coulomb friction |f_t| <= mu_p * f_n.
enum class CoulombBase {
  kRepulsive,  // f_n = k*delta + damping (adhesion excluded). Default.
  kTotal,      // f_n = repulsive - f0 (clamped at 0): adhesion weakens friction.
};
const char* CoulombBaseName(CoulombBase b);  // "repulsive", "total"

// How the grains' diameters are drawn from the uniform distribution.
enum class SizeSampling {
  // One draw in each of N equal slices of [(1-p) d, (1+p) d] (default): the
  // cell holds the distribution itself, and its mean d^2 varies between
  // seeds by O(N^-3/2) instead of O(N^-1/2). With iid draws at 400 grains
  // the mean d^2 differs by ~1% between seeds, and so do n_c and the other
  // per-area quantities: the replica check measured a seed-to-seed spread of
  // n_c three times the runs' own SE.
  kStratified,
  kRandom,  // N independent draws
};
const char* SizeSamplingName(SizeSampling s);  // "stratified", "random"

// The smallest accepted steps_per_collision (dt = t_c / n). Runs blow up at
// n = 2 for K = 1e-3 and 1e-2 and at n = 1 for K = 1e-5, C = 0 and 10
// (reports/stability.md, made by `granrheo stability`): 10 keeps a margin of
// at least 5, and over n = 10..100 mu and phi show no trend with dt.
inline constexpr int kMinStepsPerCollision = 10;

// The largest gap (in d) across which a scene's adhesion law may act.
inline constexpr double kMaxAdhesionRange = 0.5;

struct Scene {
  // --- Dimensionless control numbers (paper, Methods) ---
  double I = 0.1;   // inertial number, I = gammadot d sqrt(rho/P)
  double C = 0.0;   // cohesion number, C = f0/(P d)
  double K = 1e-3;  // stiffness number, K = P/k (0 < K < 0.1)

  // --- Grains ---
  int grains = 10000;            // N >= 100
  double polydispersity = 0.2;   // diameters uniform in [(1-p) d, (1+p) d]
  SizeSampling size_sampling = SizeSampling::kStratified;

  // --- Contact law ---
  double restitution = 0.5;      // normal e_n, exact per pair from reduced mass
  double friction = 0.5;         // mu_p
  double kt_over_k = 0.5;        // tangential stiffness k_t / k
  CoulombBase coulomb_base = CoulombBase::kRepulsive;
  // The adhesion law (a row of dem/contact/adhesion_table.hpp). Every law
  // pulls with f0 = C P d in contact; the laws differ across a gap.
  contact::AdhesionLaw adhesion_law = contact::AdhesionLaw::kConstant;
  // Cohesion energy number W = sqrt(2 w0 / (P d^2)) / I, w0 the work of
  // separation: the paper's W = C sqrt(K) / I for its law, whose w0 =
  // f0^2/2k is fixed by C and K (so W = 0 there means "its own"). A law
  // acting across a gap needs W >= C sqrt(K) / I: its range makes up the rest.
  double W = 0;
  // Or W through a stiffness: the law's w0 is the constant law's at stiffness
  // energy_K, w0 = f0^2 K_w / 2 (W = C sqrt(energy_K) / I), so a grid of I
  // and C at K = K_w / 4, say, matches the constant law's grid at K_w point by
  // point. 0: unused (W, or the law's own).
  double energy_K = 0;

  // --- Integration ---
  // dt = t_c(lightest pair) / steps_per_collision. 40: at six corners of the
  // paper's range (24 seeds each) no steady estimate moves from t_c/100's by
  // 0.3 of a run's SE; at 20, A moved by 0.45 (reports/2026-12-23-coarse-dt/).
  int steps_per_collision = 40;

  // --- Pressure control: hdot/h = gain * gammadot * (syy - P)/P, capped ---
  // Tuned on N = 300..1000, I = 0.1..0.3, K = 1e-3..1e-5 (dem/README.md): the
  // fluctuations of syy fall with the gain up to ~8 and grow again above (ringing);
  // 1 keeps a wide margin for larger (slower-responding) cells.
  double barostat_gain = 1.0;      // in units of gammadot
  double barostat_max_rate = 1.0;  // cap on |hdot/h| in units of gammadot (binds only if |syy-P| > P/gain)

  std::uint64_t seed = 1;

  // True when valid; otherwise false, with "field = value: reason" for the
  // first bad field in *why (unless why is null). `min_steps_per_collision`
  // is the refusal limit; only the stability envelope
  // (app/workflow/stability.hpp) lowers it, to find where runs blow up.
  bool IsValid(std::string* why, int min_steps_per_collision = kMinStepsPerCollision) const;
};

// Dimensional parameters derived once from a Scene (d = rho = P = 1).
struct PhysicalParameters {
  double shear_rate;     // gammadot = I (with d = rho = P = 1)
  double k_n;            // 1/K
  double k_t;
  double f0;             // C
  double w0;             // work of separation (P d^2): the law's, from W
  double adhesion_range; // gap (d) across which the law acts; 0 for the constant law
  double dt;
  double collision_time; // t_c of the lightest pair
  double d_min, d_max;
};

PhysicalParameters DeriveParameters(const Scene& scene);

// W of a scene: Scene::W; else C sqrt(energy_K) / I; else C sqrt(K) / I (the
// constant law's own).
double CohesionEnergyNumber(const Scene& scene);

}  // namespace granrheo::dem
