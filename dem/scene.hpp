#pragma once
// Scene: the paper's dimensionless numbers and contact choices that define one
// steady plane-shear experiment. Units: d = rho = P = 1 (2D: rho is mass per
// area, stresses are forces per unit length). See README "2D conventions".
//
// The Scene is a plain value; `IsValid()` names the first bad field.

#include <cstdint>
#include <string>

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
  double dt;
  double collision_time; // t_c of the lightest pair
  double d_min, d_max;
};

PhysicalParameters DeriveParameters(const Scene& scene);

}  // namespace granrheo::dem
