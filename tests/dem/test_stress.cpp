// Observables against a hand-computed three-disk configuration.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/engine.hpp"
#include "dem/observers.hpp"

using namespace granrheo::dem;

namespace {

constexpr double kPi = std::numbers::pi;

}  // namespace

TEST(Stress, ThreeDisksByHand) {
  // A touches B along the compression axis (1,-1) and C horizontally; B and C
  // do not touch. Elastic, frictionless: every contact force is k delta n.
  const double k = 1000, gd = 0.1, L = 20, h = 20;
  EngineConfig cfg;
  cfg.k_n = k;
  cfg.k_t = 0;
  cfg.friction = 0;
  cfg.restitution = 1.0;
  cfg.shear_rate = gd;
  cfg.sort_every = 0;
  const double s2 = std::sqrt(2.0);
  const double rA = 0.5, rB = 0.5, rC = 0.45, dAB = 0.95, dAC = 0.9;
  ParticleArrays p;
  p.Resize(3);
  p.radius = {rA, rB, rC};
  p.x = {10, 10 + dAB / s2, 10 - dAC};
  p.y = {10.5, 10.5 - dAB / s2, 10.5};
  const double u[3][2] = {{0.02, -0.01}, {-0.03, 0.04}, {0.01, 0.02}};  // peculiar velocities
  for (int i = 0; i < 3; ++i) {
    p.vx[i] = gd * (p.y[i] - h / 2) + u[i][0];
    p.vy[i] = u[i][1];
  }
  p.omega = {0.1, -0.2, 0.3};
  LeesEdwardsBox box;
  box.L = L;
  box.h = h;
  box.shear_rate = gd;
  Engine eng(cfg, p, box);
  ObserveOptions opt;
  opt.profile_bins = 2;
  const Sample s = ObserveEngine(eng, opt);

  const double A = L * h;
  const double m[3] = {kPi * rA * rA, kPi * rB * rB, kPi * rC * rC};
  const double deltaAB = rA + rB - dAB, deltaAC = rA + rC - dAC;
  // Force on A from B: pushes A away from B, along (-1, 1)/sqrt2; from C along +x.
  const double fAB[2] = {-k * deltaAB / s2, k * deltaAB / s2};
  const double fAC[2] = {k * deltaAC, 0};
  // Cauchy stress (tension positive): sigma = -(1/A) sum_c f_i (x) (r_i - r_j) - (1/A) sum m u u.
  const double rAB[2] = {-dAB / s2, dAB / s2}, rAC[2] = {dAC, 0};
  double sig[2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      sig[a][b] = -(fAB[a] * rAB[b] + fAC[a] * rAC[b]) / A;
      for (int i = 0; i < 3; ++i) sig[a][b] -= m[i] * u[i][a] * u[i][b] / A;
    }
  // Contract: normal stresses positive in compression, tau = sigma_xy > 0 here.
  EXPECT_NEAR(s.sxx, -sig[0][0], 1e-12);
  EXPECT_NEAR(s.syy, -sig[1][1], 1e-12);
  EXPECT_NEAR(s.sxy, sig[0][1], 1e-12);
  EXPECT_NEAR(s.syx, sig[1][0], 1e-12);
  EXPECT_GT(s.syy, 0);
  EXPECT_GT(s.sxy, 0);  // a compressive contact along (1,-1) resists v_x = gd*y
  EXPECT_NEAR(s.syy_contact, (fAB[1] * rAB[1] + fAC[1] * rAC[1]) / A, 1e-12);
  EXPECT_NEAR(s.sxy_contact, -(fAB[0] * rAB[1] + fAC[0] * rAC[1]) / A, 1e-12);
  EXPECT_NEAR(s.mu, s.sxy / s.syy, 1e-12);

  EXPECT_NEAR(s.phi, kPi * (rA * rA + rB * rB + rC * rC) / A, 1e-12);
  EXPECT_NEAR(s.Z, 2.0 * 2 / 3, 1e-12);
  EXPECT_NEAR(s.nc, 2.0 * 2 / A, 1e-12);
  EXPECT_NEAR(s.max_overlap, std::max(deltaAB, deltaAC), 1e-12);

  // Contact ends: (f^y on the grain, l^x from its centre to the contact point).
  const double aA_AB = rA - deltaAB / 2, aB = rB - deltaAB / 2;
  const double aA_AC = rA - deltaAC / 2, aC = rC - deltaAC / 2;
  const double fy[4] = {fAB[1], -fAB[1], fAC[1], -fAC[1]};
  const double lx[4] = {aA_AB / s2, -aB / s2, -aA_AC, aC};
  double mf = 0, ml = 0;
  for (int e = 0; e < 4; ++e) { mf += fy[e] / 4; ml += lx[e] / 4; }
  double vf = 0, vl = 0, cov = 0;
  for (int e = 0; e < 4; ++e) {
    vf += (fy[e] - mf) * (fy[e] - mf) / 4;
    vl += (lx[e] - ml) * (lx[e] - ml) / 4;
    cov += (fy[e] - mf) * (lx[e] - ml) / 4;
  }
  EXPECT_NEAR(s.F, std::sqrt(vf), 1e-12);
  EXPECT_NEAR(s.alpha_l, std::sqrt(vl), 1e-12);
  // Centre to centre, each contact once (b and -b are one contact: mean 0).
  EXPECT_NEAR(s.alpha_l_cc, std::sqrt((rAB[0] * rAB[0] + rAC[0] * rAC[0]) / 2), 1e-12);
  EXPECT_NEAR(s.corr, cov / std::sqrt(vf * vl), 1e-12);
  EXPECT_NEAR(s.beta, s.nc * s.alpha_l * s.corr, 1e-12);
  EXPECT_GT(s.corr, 0);
  // Frictionless: the contact stress is symmetric and mu = beta F holds exactly.
  EXPECT_NEAR(s.identity_residual, 0.0, 1e-12);

  // Accelerations a = F/m, pooled x and y about their means.
  const double acc[3][2] = {{(fAB[0] + fAC[0]) / m[0], (fAB[1] + fAC[1]) / m[0]},
                            {-fAB[0] / m[1], -fAB[1] / m[1]},
                            {-fAC[0] / m[2], -fAC[1] / m[2]}};
  double var = 0;
  for (int c = 0; c < 2; ++c) {
    double mean = 0;
    for (int i = 0; i < 3; ++i) mean += acc[i][c] / 3;
    for (int i = 0; i < 3; ++i) var += (acc[i][c] - mean) * (acc[i][c] - mean);
  }
  EXPECT_NEAR(s.A, std::sqrt(var / 6), 1e-9);
  EXPECT_NEAR(s.A_magnitude, std::sqrt(var / 3), 1e-9);

  double ke = 0;
  for (int i = 0; i < 3; ++i)
    ke += 0.5 * m[i] * (u[i][0] * u[i][0] + u[i][1] * u[i][1]) +
          0.25 * m[i] * p.radius[i] * p.radius[i] * p.omega[i] * p.omega[i];
  EXPECT_NEAR(s.kinetic_energy, ke / 3, 1e-12);

  // Profile: B is in the lower half (y < 10), A and C in the upper half.
  ASSERT_EQ(s.velocity_profile.size(), 2u);
  EXPECT_NEAR(s.velocity_profile[0], p.vx[1] / (gd * h), 1e-12);
  EXPECT_NEAR(s.velocity_profile[1], 0.5 * (p.vx[0] + p.vx[2]) / (gd * h), 1e-12);
  EXPECT_NEAR(s.height, h, 0);
  EXPECT_NEAR(s.width, L, 0);
}
