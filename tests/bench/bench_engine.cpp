// Our engine's side of the bench: prepare a scene once, freeze it in an
// in-memory HDF5 checkpoint, and time Advance() from that state.

#include <H5Cpp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "dem/sample.hpp"
#include "dem/scene.hpp"
#include "dem/simulation.hpp"
#include "bench_common.hpp"

namespace granrheo::bench {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

dem::Scene MakeScene(const Options& o, int grains, double C) {
  dem::Scene s;
  s.I = o.I;
  s.K = o.K;
  s.C = C;
  s.grains = grains;
  s.seed = o.seed;
  if (o.steps_per_collision > 0) s.steps_per_collision = o.steps_per_collision;
  return s;
}

dem::SimulationOptions MakeOptions(const Options& o, int threads) {
  dem::SimulationOptions so;
  // The bench times steps, not means: a tiled start (off in simulate by
  // default, reports/2026-12-24-tiling) prepares 100,000 grains in seconds.
  so.prepare_tile_above = 50000;
  so.threads = threads;
  so.skin = o.skin;
  so.prepare_min_strain = o.prepare_min_strain;
  so.prepare_max_strain = o.prepare_max_strain;
  return so;
}

// A uniquely named in-memory file (core driver, never written to disk).
std::shared_ptr<H5::H5File> MemoryFile() {
  static int counter = 0;
  H5::FileAccPropList fapl;
  fapl.setCore(64 << 20, false);
  const std::string name = "granrheo_bench_checkpoint_" + std::to_string(counter++) + ".h5";
  return std::make_shared<H5::H5File>(name, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, fapl);
}

}  // namespace

long DefaultSteps(int grains, bool quick) {
  long steps = std::clamp<long>(std::lround(2e7 / std::max(1, grains)), 500, 10000);
  if (quick) steps = std::max<long>(100, steps / 4);
  return steps;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

PreparedScene PrepareScene(const Options& o, int grains, double C, int threads) {
  PreparedScene out;
  out.grains = grains;
  out.C = C;
  out.prepare_threads = threads;
  dem::Simulation sim(MakeScene(o, grains, C), MakeOptions(o, threads));
  const auto t0 = Clock::now();
  sim.Prepare();
  const auto t1 = Clock::now();
  out.prepare_steps = sim.steps();  // compression + shear under the barostat
  out.tile_steps = sim.tile_steps();  // prepare_tile_above: the tile's instead
  sim.Advance(o.warmup_strain);
  const auto t2 = Clock::now();
  out.prepare_seconds = Seconds(t0, t1);
  out.warmup_seconds = Seconds(t1, t2);
  const dem::Sample s = sim.Observe();
  out.phi = s.phi;
  out.Z = s.Z;
  out.mu = s.mu;
  out.syy = s.syy;
  out.checkpoint = MemoryFile();
  H5::Group g = out.checkpoint->createGroup("state");
  sim.Save(g);
  return out;
}

TimedRun TimeOurs(const Options& o, const PreparedScene& scene, int threads, long steps) {
  dem::Simulation sim(MakeScene(o, scene.grains, scene.C), MakeOptions(o, threads));
  sim.Load(scene.checkpoint->openGroup("state"));
  const double per_step = sim.parameters().shear_rate * sim.parameters().dt;
  // A few untimed steps: first touch of the freshly allocated work buffers.
  sim.Advance(10 * per_step);
  const std::int64_t s0 = sim.steps(), r0 = sim.neighbour_rebuilds();
  const auto t0 = Clock::now();
  sim.Advance(static_cast<double>(steps) * per_step);
  const auto t1 = Clock::now();
  TimedRun run;
  run.steps = sim.steps() - s0;
  run.rebuilds = sim.neighbour_rebuilds() - r0;
  if (run.steps <= 0) throw std::runtime_error("bench: Advance() took no steps");
  run.ns_per_particle_step =
      Seconds(t0, t1) * 1e9 / (static_cast<double>(scene.grains) * static_cast<double>(run.steps));
  return run;
}

}  // namespace granrheo::bench
