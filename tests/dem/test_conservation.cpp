// Conservation laws of the contact forces and the integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "dem/engine.hpp"
#include "dem/simulation.hpp"

using namespace granrheo::dem;

namespace {

// A dense, sheared configuration (small, prepared quickly).
Engine ShearedEngine(double C = 0.0, int threads = 1) {
  Scene scene;
  scene.grains = 200;
  scene.I = 0.1;
  scene.C = C;
  SimulationOptions opt;
  opt.threads = threads;
  opt.prepare_min_strain = 0.2;
  opt.prepare_max_strain = 0.4;
  Simulation sim(scene, opt);
  sim.Prepare();
  sim.Advance(0.2);
  return sim.engine();
}

}  // namespace

TEST(Conservation, ContactForcesAndTorquesSumToZero) {
  // Two threads: each writes its own grains' forces and queues the rest; the
  // per-grain gather below catches a lost or doubled contribution.
  for (const auto& [C, threads] : {std::pair{0.0, 1}, {2.0, 1}, {0.0, 2}, {2.0, 2}}) {
    SCOPED_TRACE(testing::Message() << "C = " << C << ", threads = " << threads);
    Engine eng = ShearedEngine(C, threads);
    eng.Refresh();  // forces from the current state, as Contacts() recomputes them
    const auto& p = eng.particles();
    const ContactSnapshot c = eng.Contacts();
    ASSERT_GT(c.size(), 100u);
    double sfx = 0, sfy = 0, scale = 0, storque = 0, tscale = 0;
    for (int i = 0; i < p.size(); ++i) {
      sfx += p.fx[i];
      sfy += p.fy[i];
      storque += p.torque[i];
      scale += std::abs(p.fx[i]) + std::abs(p.fy[i]);
      tscale += std::abs(p.torque[i]);
    }
    // Angular momentum: grain torques plus the moments r_ij x f_i of the pair forces.
    double moment = 0;
    std::vector<double> gx(p.size(), 0.0), gy(p.size(), 0.0), gt(p.size(), 0.0);
    for (std::size_t k = 0; k < c.size(); ++k) {
      moment += c.dx[k] * c.fy[k] - c.dy[k] * c.fx[k];
      gx[c.i[k]] += c.fx[k];
      gy[c.i[k]] += c.fy[k];
      gx[c.j[k]] -= c.fx[k];
      gy[c.j[k]] -= c.fy[k];
      gt[c.i[k]] -= c.ai[k] * c.ft[k];
      gt[c.j[k]] -= c.aj[k] * c.ft[k];
    }
    EXPECT_LT(std::abs(sfx), 1e-13 * scale);
    EXPECT_LT(std::abs(sfy), 1e-13 * scale);
    EXPECT_GT(tscale, 0);
    EXPECT_LT(std::abs(storque + moment), 1e-12 * (tscale + std::abs(moment)));
    // The per-grain gather equals the pairwise forces.
    for (int i = 0; i < p.size(); ++i) {
      EXPECT_NEAR(p.fx[i], gx[i], 1e-10 * (1 + std::abs(gx[i])));
      EXPECT_NEAR(p.fy[i], gy[i], 1e-10 * (1 + std::abs(gy[i])));
      EXPECT_NEAR(p.torque[i], gt[i], 1e-10 * (1 + std::abs(gt[i])));
    }
  }
}

// Also while the cell height changes (a fixed rate here, the barostat in a
// run): the stretch of y carries the mean flow, so the peculiar momentum about
// mid-height follows the same law. Stretching the flow about y = 0 instead
// shifts it by gammadot dh/2 per unit mass and fails the height-changing case.
class PeculiarMomentum : public ::testing::TestWithParam<double> {};

TEST_P(PeculiarMomentum, AcrossLeesEdwardsCrossings) {
  Engine eng = ShearedEngine();
  eng.SetBarostat(false);
  eng.SetFixedHeightRate(GetParam());
  const double h_start = eng.box().h;
  const double gd = eng.box().shear_rate, dt = eng.config().dt;
  auto momenta = [&](double& px_pec, double& py, double& px_lab) {
    const auto& p = eng.particles();
    const double h = eng.box().h;
    px_pec = py = px_lab = 0;
    for (int i = 0; i < p.size(); ++i) {
      const double m = 1.0 / p.inv_mass[i];
      px_pec += m * (p.vx[i] - gd * (p.y[i] - 0.5 * h));
      py += m * p.vy[i];
      px_lab += m * p.vx[i];
    }
  };
  double px0, py0, lab0;
  momenta(px0, py0, lab0);
  const auto rebuilds0 = eng.rebuilds();
  double lab_jumps = 0;
  for (int s = 1; s <= 4000; ++s) {
    double b0, b1, lab_before;
    momenta(b0, b1, lab_before);
    const auto r = eng.rebuilds();
    eng.Step();
    double px, py, lab;
    momenta(px, py, lab);
    if (eng.rebuilds() != r) lab_jumps += std::abs(lab - lab_before);
    // sum F = 0, so d/dt sum m v'_x = -gd sum m v_y (the grains move through
    // the mean flow; the stretch factor s - 1 <= 1e-4 per step adds < 1e-12).
    ASSERT_NEAR(px, px0 - s * gd * dt * py0, 1e-9) << "step " << s;
    ASSERT_NEAR(py, py0, 1e-10) << "step " << s;
  }
  EXPECT_GT(eng.rebuilds() - rebuilds0, 5);
  if (GetParam() != 0) {
    EXPECT_GT(std::abs(eng.box().h / h_start - 1), 0.01);  // the height did change
  }
  // Wrapping a grain changes its lab-frame vx by gd*h: the crossings happened.
  EXPECT_GT(lab_jumps, 1.0);
}

INSTANTIATE_TEST_SUITE_P(FixedAndChangingHeight, PeculiarMomentum, ::testing::Values(0.0, 0.01, -0.01));

TEST(Conservation, ElasticFrictionlessEnergyIsBounded) {
  Engine sheared = ShearedEngine();
  // Same grains, e = 1, mu_p = 0, no shear, fixed height.
  EngineConfig cfg = sheared.config();
  cfg.restitution = 1.0;
  cfg.friction = 0.0;
  cfg.shear_rate = 0.0;
  cfg.barostat = false;
  cfg.fixed_height_rate = 0;
  ParticleArrays p = sheared.particles();
  const double gd = sheared.box().shear_rate, h = sheared.box().h;
  for (int i = 0; i < p.size(); ++i) p.vx[i] -= gd * (p.y[i] - 0.5 * h);
  LeesEdwardsBox box = sheared.box();
  box.shear_rate = 0;
  Engine eng(cfg, p, box);
  auto energy = [&]() {
    const auto& q = eng.particles();
    double e = 0;
    for (int i = 0; i < q.size(); ++i)
      e += 0.5 * (q.vx[i] * q.vx[i] + q.vy[i] * q.vy[i]) / q.inv_mass[i] +
           0.5 * q.omega[i] * q.omega[i] / q.inv_inertia[i];
    for (double d : eng.Contacts().delta) e += 0.5 * cfg.k_n * d * d;
    return e;
  };
  const double e0 = energy();
  ASSERT_GT(e0, 0);
  double first = 0, last = 0, worst = 0;
  const int steps = 20000, block = 2000;
  for (int s = 0; s < steps; ++s) {
    eng.Step();
    const double e = energy();
    worst = std::max(worst, std::abs(e - e0) / e0);
    if (s < block) first += e / block;
    if (s >= steps - block) last += e / block;
  }
  EXPECT_LT(worst, 2e-2) << "energy fluctuation";
  EXPECT_LT(std::abs(last - first) / e0, 1e-3) << "energy drift";
}
