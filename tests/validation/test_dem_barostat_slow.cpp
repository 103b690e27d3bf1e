// Barostat: the time-averaged syy over a window is within 1% of P, and the
// default gain does not ring (a ringing loop amplifies the syy fluctuations,
// so they must not exceed those at a four times smaller gain).
#include <gtest/gtest.h>

#include <cmath>

#include "dem/engine.hpp"
#include "dem/simulation.hpp"

using namespace granrheo::dem;

namespace {

struct Window {
  double mean = 0, std = 0;
};

Window RunWindow(Engine e, double gain, double transient, double window) {
  e.mutable_config().barostat_law.gain = gain;
  const double per_strain = 1.0 / (e.box().shear_rate * e.config().dt);
  e.Run(static_cast<std::int64_t>(transient * per_strain));
  const auto n = static_cast<std::int64_t>(window * per_strain);
  double sum = 0, sum2 = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    e.Step();
    const double s = e.barostat_syy();
    sum += s;
    sum2 += s * s;
  }
  Window w;
  w.mean = sum / n;
  w.std = std::sqrt(std::max(0.0, sum2 / n - w.mean * w.mean));
  return w;
}

class Barostat : public ::testing::TestWithParam<double> {};

}  // namespace

TEST_P(Barostat, MeanNormalStressWithinOnePercentWithoutRinging) {
  Scene scene;
  scene.grains = 300;
  scene.I = 0.1;
  scene.K = GetParam();
  scene.seed = 11;
  SimulationOptions opt;
  opt.threads = 1;
  Simulation sim(scene, opt);
  sim.Prepare();
  sim.Advance(0.5);
  const Window w = RunWindow(sim.engine(), scene.barostat_gain, 0.5, 4.0);
  EXPECT_NEAR(w.mean, 1.0, 0.01) << "K = " << scene.K;
  const Window soft = RunWindow(sim.engine(), scene.barostat_gain / 4, 0.5, 2.0);
  EXPECT_LE(w.std, 1.1 * soft.std) << "K = " << scene.K << ": gain amplifies fluctuations";
  // The Observe() stress agrees with the barostat's own measurement.
  const Sample s = sim.Observe();
  EXPECT_NEAR(s.syy, sim.engine().barostat_syy(), 0.02 * std::abs(s.syy) + 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Stiffness, Barostat, ::testing::Values(1e-3, 1e-5));
