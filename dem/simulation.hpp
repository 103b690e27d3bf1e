#pragma once
// Simulation: one steady plane-shear experiment under Lees-Edwards boundaries
// at prescribed shear rate and normal stress. This header is the engine's
// public contract; the run driver (dem/run.hpp) and the CLI use only this.
//
// Typical use:
//   granrheo::dem::Simulation sim(scene, {});
//   sim.Prepare();                 // loose random packing, compressed to P
//   while (...) { sim.Advance(0.01); auto s = sim.Observe(); }

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "dem/sample.hpp"
#include "dem/scene.hpp"

namespace H5 { class Group; }

namespace granrheo::dem {

struct SimulationOptions {
  int threads = 0;           // OpenMP threads; 0 = all cores
  int profile_bins = 0;      // velocity-profile slabs in Observe(); 0 = none
  double skin = 0.3;         // Verlet skin, in units of d (tuned by the bench)
  // Stop with SimulationError when a contact overlap exceeds this (units of d).
  double max_overlap = 0.1;
};

// Thrown when the flow blows up (overlap beyond the limit, a NaN) or a scene
// is refused (e.g. a time step beyond the stability limit).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Simulation {
 public:
  // Throws std::invalid_argument naming the field when scene.Validate() fails.
  Simulation(const Scene& scene, const SimulationOptions& options);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Random loose packing, compression to P with the barostat, and a linear
  // initial velocity profile. Afterwards strain() == 0.
  void Prepare();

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

  // Read-only access to the particle arrays for tests and output.
  struct ParticleView {
    int n;
    const double *x, *y, *vx, *vy, *omega, *radius;
  };
  ParticleView particles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace granrheo::dem
