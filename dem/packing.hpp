#pragma once
// Random loose packing: random sequential addition of non-overlapping disks
// in a periodic cell of width L and height h.

#include <random>

#include "dem/state.hpp"

namespace granrheo::dem {

struct PackingOptions {
  int grains = 1000;
  double polydispersity = 0.2;   // diameters uniform in [(1-p), (1+p)] (mean diameter 1)
  bool stratified_sizes = true;  // one draw per 1/N slice of that range (Scene::size_sampling)
  double solid_fraction = 0.4;   // area fraction of the loose packing
  double aspect = 2.0;           // h / L of the loose cell
  int max_attempts_per_grain = 10000;
};

struct Packing {
  ParticleArrays particles;
  double L = 0, h = 0;
};

// Throws std::runtime_error when the disks cannot be placed.
Packing RandomLoosePacking(const PackingOptions& options, std::mt19937_64& rng);

}  // namespace granrheo::dem
