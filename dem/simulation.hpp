#pragma once
// Simulation: one steady plane-shear experiment under Lees-Edwards boundaries
// at prescribed shear rate and normal stress. This header is the engine's
// public contract; the run driver (dem/run.hpp) and the CLI use only this.
//
// Typical use:
//   granrheo::dem::Simulation sim(scene, {});
//   sim.Prepare();                 // loose random packing, compressed to P
//   while (...) { sim.Advance(0.01); auto s = sim.Observe(); }

#include <csignal>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "dem/sample.hpp"
#include "dem/scene.hpp"
#include "dem/simulation_error.hpp"

namespace H5 { class Group; }

namespace granrheo::dem {

// Threads for SimulationOptions::threads = 0: all cores from this many
// grains, else one. Two threads pay from about 10,000 grains (1.67x at
// 10,000, tests/bench); below, the per-step barriers cost more than they
// save, and on a loaded machine the spinning threads can make a small run
// hundreds of times slower (measured: 100 grains at load 5, 117 s on two
// threads against 0.3 s on one).
inline constexpr int kThreadsPayFromGrains = 10000;
int AutoThreads(int grains);


// The blow-up threshold on overlaps when SimulationOptions::max_overlap = 0:
// max(0.1, 20 K) d. A contact carrying f overlaps by K f/(P d) d, and the
// largest forces of a dense sheared cell reach ~10 P d: at K = 1e-2 a fixed
// 0.1 d stopped healthy runs within two time units (reports/stability.md).
// In the paper's range (K <= 1e-3) it is 0.1 d.
double AutoMaxOverlap(double K);

// The default filter time of the rigid-grain acceleration, t_i units (chosen
// in dem/MEASUREMENTS.md, "Acceleration fluctuation").
inline constexpr double kDefaultAccelFilterTime = 0.1;

class Engine;  // dem/engine.hpp

struct SimulationOptions {
  int threads = 0;           // OpenMP threads; 0 = AutoThreads(grains)
  int profile_bins = 0;      // velocity-profile slabs in Observe(); 0 = none
  double skin = 0.3;         // Verlet skin, in units of d (tuned by the bench)
  // Time constant of the low-pass filter behind Sample::A_filtered, in units
  // of t_i = d sqrt(rho/P); 0 = off (A_filtered is NaN). See dem/MEASUREMENTS.md.
  double accel_filter_time = kDefaultAccelFilterTime;
  // Stop with SimulationError when a contact overlap exceeds this (units of
  // d); 0 = AutoMaxOverlap(K).
  double max_overlap = 0;

  // Preparation (Prepare()): random sequential addition at prepare_loose_fraction
  // in a cell of height prepare_final_fraction/prepare_loose_fraction times its
  // width; affine compression in y at prepare_compression_rate (per unit time
  // d sqrt(rho/P)) up to prepare_final_fraction; then shear under the barostat
  // until the mean syy over a prepare_window strain window is within
  // prepare_tolerance of P (after at least prepare_min_strain, at most
  // prepare_max_strain). strain() is reset to 0 afterwards.
  double prepare_loose_fraction = 0.4;
  double prepare_final_fraction = 0.75;
  double prepare_compression_rate = 0.5;
  double prepare_min_strain = 0.5;
  double prepare_max_strain = 20;
  double prepare_window = 0.1;
  double prepare_tolerance = 0.05;
  // Scenes of more than prepare_tile_above grains (0 = never) are prepared
  // by tiling: one tile of about prepare_tile_grains grains is prepared as
  // above and repeated k x k times, each row shifted by the tile's
  // Lees-Edwards offset, so that the copy is the tile's own periodic image;
  // surplus grains are removed at random. The tangential springs restart
  // at zero, as on a fresh packing. Off by default: at 50,000 grains a tiled
  // start's mu, phi and A agree with an untiled one's, but at C = 0 its Z is
  // 0.3% high and F 0.4% low (3-5 combined SE) through strain 10, while the
  // untiled preparation costs only 8-13 s there (reports/2026-12-24-tiling).
  int prepare_tile_above = 0;
  int prepare_tile_grains = 2500;
  // Spatial re-sort of the grains every this many neighbour-list rebuilds (0 = never).
  int sort_every = 8;
  // Scenes with fewer steps per collision are refused. Only the stability
  // envelope (app/workflow/stability.hpp) lowers it, to find where runs blow up.
  int min_steps_per_collision = kMinStepsPerCollision;

  // True when these options can run `scene` (scene.IsValid() included);
  // otherwise false, with "field = value: reason" for the first bad one in
  // *why (unless why is null).
  bool IsValid(const Scene& scene, std::string* why) const;
  // max_overlap, or AutoMaxOverlap(scene.K) when it is 0.
  double MaxOverlapFor(const Scene& scene) const;
};


class Simulation {
 public:
  // Throws std::invalid_argument naming the field when options.IsValid(scene) fails.
  Simulation(const Scene& scene, const SimulationOptions& options);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Random loose packing, compression to P with the barostat, and a linear
  // initial velocity profile. Afterwards strain() == 0. When `stop` is given
  // and becomes nonzero (a signal handler's flag) it returns false within a
  // few thousand steps, unprepared: an untiled preparation of 40,000 grains takes ~10 s, and
  // Ctrl-C or a cluster's SIGTERM must not wait for it.
  bool Prepare(const volatile std::sig_atomic_t* stop = nullptr);
  // The tile's steps (prepare_tile_above), which steps() does not count.
  std::int64_t tile_steps() const;

  // Shear by `strain` (gammadot * elapsed time), whole time steps.
  void Advance(double strain);

  // Instantaneous observables; computes the diagnostics only when called.
  Sample Observe() const;

  double strain() const;
  double time() const;
  std::int64_t steps() const;
  std::int64_t neighbour_rebuilds() const;
  const Scene& scene() const;
  const PhysicalParameters& parameters() const;

  // Whole state (particles, contact histories, height, strain, RNG), so that
  // a run can be checkpointed and resumed exactly.
  void Save(H5::Group& group) const;
  void Load(const H5::Group& group);
  // Warm start: the saved state of a finished run of another I (same grains,
  // C and K; a run file's /state group) as this run's prepared start, instead
  // of Prepare(). Velocities relative to the mean flow and spins are scaled by
  // I / I_donor, so the start already has this run's shear rate; strain and
  // time restart at 0. Returns I_donor. Throws std::invalid_argument when the
  // grains, C or K differ.
  double WarmStart(const H5::Group& group);

  // Read-only access to the particle arrays for tests and output.
  struct ParticleView {
    int n;
    const double *x, *y, *vx, *vy, *omega, *radius;
  };
  // Positions are wrapped into [0,L) x [0,h) (vx consistently); arrays are in
  // the engine's current (spatially sorted) order, see particle_ids().
  ParticleView particles() const;
  const std::int32_t* particle_ids() const;  // original index of each grain in particles()

  // The engine underneath, for tests and diagnostics (dem/engine.hpp).
  const Engine& engine() const;
  bool prepared() const;

 private:
  // Prepare()'s two routes: from a random loose packing, or by tiling.
  bool PrepareFromPacking(const volatile std::sig_atomic_t* stop);
  bool PrepareByTiling(const volatile std::sig_atomic_t* stop);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace granrheo::dem
