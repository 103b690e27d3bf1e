// The low-pass filtered acceleration behind Sample::A_filtered
// (EngineConfig::accel_filter_time): the filter's exact step response, an
// independent filter run beside the engine (grains followed by id across
// spatial re-sorts), the instantaneous limit, and that it never changes the
// trajectory.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dem/engine.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/run.hpp"
#include "dem/observers.hpp"
#include "dem/simulation.hpp"

using namespace granrheo::dem;

namespace {

SimulationOptions Quick(double tau) {
  SimulationOptions opt;
  opt.threads = 1;
  opt.prepare_min_strain = 0.1;
  opt.prepare_max_strain = 0.2;
  opt.accel_filter_time = tau;
  return opt;
}

Simulation Prepared(double tau, double C = 1.0) {
  Scene scene;
  scene.grains = 150;
  scene.I = 0.1;
  scene.C = C;
  scene.seed = 5;
  Simulation sim(scene, Quick(tau));
  sim.Prepare();
  return sim;
}

}  // namespace

TEST(AccelFilter, StepResponseOfAFreeGrainIsOneMinusExponential) {
  // Two grains far apart, at rest; a constant force switched on at t = 0.
  ParticleArrays p;
  p.x = {2.0, 8.0};
  p.y = {5.0, 5.0};
  p.radius = {0.5, 0.5};
  EngineConfig cfg;
  cfg.dt = 1e-3;
  cfg.accel_filter_time = 0.05;
  Engine eng(cfg, p, LeesEdwardsBox{10, 10, 0, 0});
  ASSERT_EQ(eng.particles().afx.size(), 2u);
  EXPECT_EQ(eng.particles().afx[0], 0.0);
  const double f = 0.3;
  eng.SetExternalForces({f, 0.0}, {0.0, -2 * f});
  const double m = M_PI * 0.25;
  for (int k = 1; k <= 200; ++k) {
    eng.Step();
    const double want = 1 - std::exp(-k * cfg.dt / cfg.accel_filter_time);
    const auto& q = eng.particles();
    for (int i = 0; i < 2; ++i) {
      const int id = q.id[i];
      const double ax = id == 0 ? f / m : 0.0, ay = id == 1 ? -2 * f / m : 0.0;
      ASSERT_NEAR(q.afx[i], ax * want, 1e-12) << "step " << k;
      ASSERT_NEAR(q.afy[i], ay * want, 1e-12) << "step " << k;
    }
  }
}

TEST(AccelFilter, MatchesAnIndependentFilterOfEachGrainFollowedById) {
  // A dense sheared cell re-sorted at every rebuild: the engine's filtered
  // accelerations must follow their grains through the permutations.
  Simulation sim = Prepared(0.2);
  Engine eng = sim.engine();
  eng.mutable_config().sort_every = 1;
  const double tau = eng.config().accel_filter_time, dt = eng.config().dt;
  ASSERT_EQ(tau, 0.2);
  const int n = eng.size();
  std::vector<double> fx(n), fy(n);
  auto by_id = [&](const ParticleArrays& q, const std::vector<double>& v, std::vector<double>& out) {
    for (int i = 0; i < n; ++i) out[q.id[i]] = v[i];
  };
  by_id(eng.particles(), eng.particles().afx, fx);
  by_id(eng.particles(), eng.particles().afy, fy);
  const double c = 1 - std::exp(-dt / tau);
  const std::int64_t rebuilds0 = eng.rebuilds();
  for (int k = 0; k < 3000; ++k) {
    eng.Step();
    const auto& q = eng.particles();
    for (int i = 0; i < n; ++i) {
      const int id = q.id[i];
      fx[id] += c * (q.fx[i] * q.inv_mass[i] - fx[id]);
      fy[id] += c * (q.fy[i] * q.inv_mass[i] - fy[id]);
    }
  }
  ASSERT_GT(eng.rebuilds(), rebuilds0 + 3) << "no re-sort happened: the test would not test it";
  const auto& q = eng.particles();
  double scale = 0;
  for (int i = 0; i < n; ++i) scale = std::max(scale, std::abs(fx[q.id[i]]));
  ASSERT_GT(scale, 0);
  for (int i = 0; i < n; ++i) {
    ASSERT_NEAR(q.afx[i], fx[q.id[i]], 1e-9 * scale) << "grain " << q.id[i];
    ASSERT_NEAR(q.afy[i], fy[q.id[i]], 1e-9 * scale) << "grain " << q.id[i];
  }
}

TEST(AccelFilter, VanishingFilterTimeIsTheInstantaneousAAndOffIsNaN) {
  Simulation tiny = Prepared(1e-12);
  tiny.Advance(0.05);
  const Sample s = tiny.Observe();
  EXPECT_GT(s.A, 0);
  EXPECT_NEAR(s.A_filtered, s.A, 1e-12 * s.A);

  Simulation off = Prepared(0.0);
  off.Advance(0.05);
  EXPECT_TRUE(off.engine().particles().afx.empty());
  EXPECT_TRUE(std::isnan(off.Observe().A_filtered));
}

TEST(AccelFilter, FilteredAIsSmallerThanTheInstantaneousAndNeverChangesTheFlow) {
  Simulation on = Prepared(0.5), off = Prepared(0.0);
  on.Advance(0.2);
  off.Advance(0.2);
  const auto &p = on.engine().particles(), &q = off.engine().particles();
  EXPECT_EQ(p.x, q.x);
  EXPECT_EQ(p.vx, q.vx);
  EXPECT_EQ(p.fy, q.fy);
  const Sample s = on.Observe();
  // A low-pass filter can only remove variance (exponential kernel, |H| <= 1).
  EXPECT_GT(s.A_filtered, 0);
  EXPECT_LT(s.A_filtered, s.A);
}

TEST(AccelFilter, OffRunsToTheEndWithANaNEstimateAndEmptyCsvCells) {
  Scene scene;
  scene.grains = 150;
  scene.I = 0.3;
  RunOptions ro;
  ro.window_strain = 0.5;
  ro.steady.min_transient_strain = 0.5;
  const RunResult r = RunSteadyShear(scene, Quick(0.0), ro);
  EXPECT_TRUE(std::isnan(r.measurements.A_filtered.mean));
  EXPECT_TRUE(std::isnan(r.measurements.A_filtered.se));
  EXPECT_GT(r.measurements.A.mean, 0);
  const std::string header = io::MeasurementsCsvHeader(), row = io::MeasurementsCsvRow(r.measurements);
  // The cells under A_filtered and A_filtered_se are empty.
  auto cell = [](const std::string& line, std::size_t k) {
    std::size_t from = 0;
    for (std::size_t i = 0; i < k; ++i) from = line.find(',', from) + 1;
    return line.substr(from, line.find(',', from) - from);
  };
  std::size_t k = 0, found = 0;
  for (std::size_t from = 0;; ++k) {
    const std::string name = cell(header, k);
    if (name == "A_filtered" || name == "A_filtered_se") {
      EXPECT_EQ(cell(row, k), "") << name;
      ++found;
    }
    from = header.find(',', from);
    if (from == std::string::npos) break;
    ++from;
  }
  EXPECT_EQ(found, 2u);
}
