// Binary contacts against the analytic spring-dashpot solution, adhesion and
// Coulomb sliding.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/contact/law.hpp"
#include "dem/engine.hpp"

using namespace granrheo::dem;

namespace {

constexpr double kPi = std::numbers::pi;

double Mass(double r) { return kPi * r * r; }

// Analytic collision time of a Hookean spring-dashpot pair with exact e.
double CollisionTime(double k, double m_red, double e) {
  const double le = std::log(e);
  const double gamma = -2 * le * std::sqrt(m_red * k / (kPi * kPi + le * le));
  return kPi / std::sqrt(k / m_red - std::pow(gamma / (2 * m_red), 2));
}

EngineConfig BaseConfig(double k) {
  EngineConfig c;
  c.k_n = k;
  c.k_t = 0.5 * k;
  c.friction = 0.5;
  c.restitution = 0.5;
  c.shear_rate = 0;
  c.skin = 0.3;
  c.sort_every = 0;  // keep grain indices fixed
  c.max_overlap = 0.5;
  return c;
}

ParticleArrays Pair(double r1, double r2, double x1, double x2, double y) {
  ParticleArrays p;
  p.Resize(2);
  p.radius = {r1, r2};
  p.x = {x1, x2};
  p.y = {y, y};
  return p;
}

LeesEdwardsBox Box(double L, double h) {
  LeesEdwardsBox b;
  b.L = L;
  b.h = h;
  return b;
}

}  // namespace

class HeadOnCollision : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(HeadOnCollision, RestitutionAndDurationMatchAnalytic) {
  const auto [r1, r2] = GetParam();
  const double k = 1000, e = 0.5;
  const double m_red = Mass(r1) * Mass(r2) / (Mass(r1) + Mass(r2));
  const double tc = CollisionTime(k, m_red, e);
  EngineConfig cfg = BaseConfig(k);
  cfg.restitution = e;
  cfg.dt = tc / 400;
  ParticleArrays p = Pair(r1, r2, 10.0, 10.0 + r1 + r2 + 0.01, 10.0);
  const double v = 0.5;
  p.vx = {v, -v};
  Engine eng(cfg, p, Box(30, 30));
  double t_start = -1, t_end = -1, prev_gap = 0.01;
  for (int s = 0; s < 20000 && t_end < 0; ++s) {
    eng.Step();
    const auto& q = eng.particles();
    const double gap = std::abs(q.x[1] - q.x[0]) - (r1 + r2);
    // Interpolate the instants where the gap crosses zero.
    if (prev_gap >= 0 && gap < 0) t_start = eng.time() - cfg.dt * gap / (gap - prev_gap);
    if (prev_gap < 0 && gap >= 0) t_end = eng.time() - cfg.dt * gap / (gap - prev_gap);
    prev_gap = gap;
  }
  ASSERT_GT(t_start, 0);
  ASSERT_GT(t_end, 0);
  const auto& q = eng.particles();
  const double e_measured = (q.vx[1] - q.vx[0]) / (2 * v);
  EXPECT_NEAR(e_measured, e, 1e-3) << "r1=" << r1 << " r2=" << r2;
  EXPECT_NEAR((t_end - t_start) / tc, 1.0, 0.01);
  // Momentum is exchanged, not created.
  EXPECT_NEAR(Mass(r1) * q.vx[0] + Mass(r2) * q.vx[1], Mass(r1) * v - Mass(r2) * v, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(SizePairs, HeadOnCollision,
                         ::testing::Values(std::pair{0.4, 0.4}, std::pair{0.4, 0.6},
                                           std::pair{0.5, 0.5}, std::pair{0.6, 0.6},
                                           std::pair{0.45, 0.55}));

TEST(HeadOnCollision, DefaultTimeStepAlsoGivesRestitutionWithinTolerance) {
  // At the production step (Scene's default, t_c/40 of the lightest pair) the
  // measured e of the lightest pair must still be close to the target.
  const double r = 0.4, k = 1000, e = 0.5;
  const double tc = CollisionTime(k, Mass(r) / 2, e);
  EngineConfig cfg = BaseConfig(k);
  cfg.dt = tc / Scene{}.steps_per_collision;
  ParticleArrays p = Pair(r, r, 10.0, 10.0 + 2 * r + 0.01, 10.0);
  p.vx = {0.3, -0.3};
  Engine eng(cfg, p, Box(30, 30));
  eng.Run(2000);
  const auto& q = eng.particles();
  EXPECT_NEAR((q.vx[1] - q.vx[0]) / 0.6, e, 0.01);
}

TEST(Adhesion, PairAtRestSettlesAtEquilibriumOverlap) {
  const double k = 1000, f0 = 2.0;
  EngineConfig cfg = BaseConfig(k);
  cfg.f0 = f0;
  cfg.dt = CollisionTime(k, Mass(0.5) / 2, 0.5) / 50;
  // Start just touching (delta = 1e-4 d): adhesion pulls the pair in.
  ParticleArrays p = Pair(0.5, 0.5, 10.0, 11.0 - 1e-4, 10.0);
  Engine eng(cfg, p, Box(30, 30));
  eng.Run(20000);
  const auto& q = eng.particles();
  const double delta = 1.0 - (q.x[1] - q.x[0]);
  EXPECT_NEAR(delta, f0 / k, 1e-9 * f0 / k + 1e-12);
  EXPECT_LT(std::abs(q.vx[0]), 1e-9);
}

TEST(Adhesion, PullingApartTakesF0) {
  const double k = 1000, f0 = 2.0;
  EngineConfig cfg = BaseConfig(k);
  cfg.f0 = f0;
  const double tc = CollisionTime(k, Mass(0.5) / 2, 0.5);
  cfg.dt = tc / 50;
  ParticleArrays p = Pair(0.5, 0.5, 10.0, 11.0 - f0 / k, 10.0);
  Engine eng(cfg, p, Box(30, 30));
  // Ramp the pulling force slowly (quasi-static: ramp time >> t_c).
  const double ramp_time = 2000 * tc;
  double f_separation = -1;
  for (int s = 0; s < 400000; ++s) {
    const double f = 1.5 * f0 * std::min(1.0, eng.time() / ramp_time);
    eng.SetExternalForces({-f, f}, {0.0, 0.0});
    eng.Step();
    const auto& q = eng.particles();
    if (q.x[1] - q.x[0] > 1.0) {
      f_separation = f;
      break;
    }
  }
  ASSERT_GT(f_separation, 0) << "pair never separated";
  EXPECT_NEAR(f_separation / f0, 1.0, 0.01);
}

TEST(ContactLawPieces, AdhesiveNormalForceIsBoundedByF0) {
  using namespace contact;
  ContactLaw<HookeNormal, RestitutionDamping, NoFriction, ConstantAdhesion> law{
      {1000}, RestitutionDamping::Make(0.5, 1000), {}, {2.0}};
  double min_force = 1e300;
  for (double delta = 1e-7; delta < 0.01; delta *= 1.1)
    min_force = std::min(min_force, law.Evaluate(delta, 0, 0, 0.2, 0, 1e-3).fn);
  EXPECT_NEAR(min_force, -2.0, 1e-3);
  EXPECT_GE(min_force, -2.0);
  // Equilibrium where k delta = f0.
  EXPECT_NEAR(law.Evaluate(2.0 / 1000, 0, 0, 0.2, 0, 1e-3).fn, 0.0, 1e-12);
}

TEST(ContactLawPieces, CoulombLimitUsesTheChosenBase) {
  using namespace contact;
  const double k = 1000, f0 = 3.0, mu = 0.4, delta = 0.01;
  auto check = [&](bool total, const auto& law) {
    // Large tangential displacement: sliding.
    const auto f = law.Evaluate(delta, 0, 100.0, 0.2, 0.0, 1e-3);
    const double base = total ? k * delta - f0 : k * delta;
    EXPECT_NEAR(std::abs(f.ft), mu * base, 1e-12) << "total=" << total;
    EXPECT_LT(f.ft, 0);  // opposes the relative motion
    EXPECT_NEAR(std::abs(f.s), mu * base / (0.5 * k), 1e-15);
    // Small displacement: sticking, elastic.
    const auto g = law.Evaluate(delta, 0, 1e-4, 0.2, 0.0, 1e-3);
    EXPECT_NEAR(g.ft, -0.5 * k * 1e-7, 1e-15);
  };
  check(false, ContactLaw<HookeNormal, RestitutionDamping, CoulombFriction, ConstantAdhesion>{
                   {k}, RestitutionDamping::Make(0.5, k), CoulombFriction::Make(0.5 * k, mu), {f0}});
  check(true, ContactLaw<HookeNormal, RestitutionDamping, CoulombFrictionTotal, ConstantAdhesion>{
                  {k}, RestitutionDamping::Make(0.5, k), CoulombFrictionTotal::Make(0.5 * k, mu), {f0}});
}

TEST(SlidingContact, TangentialForceEqualsMuTimesNormal) {
  // A pair pressed together by external forces, one grain dragged along the
  // contact: while it slides, |f_t| = mu_p f_n at every step.
  const double k = 1000, mu = 0.5;
  for (double f0 : {0.0, 1.0}) {
    for (auto base : {CoulombBase::kRepulsive, CoulombBase::kTotal}) {
      EngineConfig cfg = BaseConfig(k);
      cfg.friction = mu;
      cfg.f0 = f0;
      cfg.coulomb_base = base;
      cfg.dt = CollisionTime(k, Mass(0.5) / 2, 0.5) / 50;
      const double press = 2.0;
      ParticleArrays p = Pair(0.5, 0.5, 10.0, 10.0, 10.0);
      p.y = {10.0, 11.0 - (press + f0) / k};  // grain 1 on top, near equilibrium
      p.vx = {0.0, 1.0};                       // grain 1 slides to the right
      Engine eng(cfg, p, Box(30, 30));
      eng.SetExternalForces({0.0, 0.0}, {press, -press});
      int sliding_checked = 0;
      bool sliding = true;
      double vt0 = 0;
      for (int s = 0; s < 200; ++s) {
        eng.Step();
        const auto& q = eng.particles();
        // Contact force on grain 0 as used in the step (total minus external).
        const double f0x = q.fx[0], f0y = q.fy[0] - press;
        double nx = q.x[0] - q.x[1], ny = q.y[0] - q.y[1];
        const double dist = std::hypot(nx, ny);
        nx /= dist;
        ny /= dist;
        const double fn = f0x * nx + f0y * ny;      // along n (repulsion > 0)
        const double ft = -f0x * ny + f0y * nx;     // along t = (-n_y, n_x)
        const double fn_base = base == CoulombBase::kTotal ? fn : fn + f0;
        // Slip velocity of the contact points along t (a ~ r for small overlap).
        const double a = 0.5 - 0.5 * (1.0 - dist);
        const double vt = -(q.vx[0] - q.vx[1]) * ny + (q.vy[0] - q.vy[1]) * nx -
                          a * (q.omega[0] + q.omega[1]);
        if (s == 0) vt0 = vt;
        // Only the first, uninterrupted sliding phase (before the slip first
        // slows below 0.05 or reverses) is certain to be at the Coulomb limit.
        if (std::abs(vt) < 0.05 || vt * vt0 < 0) sliding = false;
        if (s > 5 && sliding) {
          EXPECT_NEAR(std::abs(ft), mu * fn_base, 1e-9 * fn_base) << "step " << s << " f0=" << f0;
          ++sliding_checked;
        } else if (s > 5) {
          EXPECT_LE(std::abs(ft), mu * fn_base * (1 + 1e-12));
        }
      }
      EXPECT_GT(sliding_checked, 20);
    }
  }
}
