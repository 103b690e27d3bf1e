#pragma once
// Cell-wide observables of the engine's current configuration (Observe()).

#include "dem/engine.hpp"
#include "dem/sample.hpp"

namespace granrheo::dem {

struct ObserveOptions {
  int profile_bins = 0;   // velocity-profile slabs; 0 = none
  double pressure = 1;    // P in F = std(f^y)/(P d)
  double diameter = 1;    // d (mean diameter)
};

// Stress convention (compression positive, tau > 0 for v_x = gammadot*y):
// with the Cauchy stress sigma = (1/A)[sum over contact ends f (x) l - sum m v' (x) v']
// (f: force on the grain, l: its centre -> contact point), normal components
// are -sigma_xx, -sigma_yy and shear components +sigma_xy, +sigma_yx, where
// sigma_ab = (1/A) sum f_a l_b. See dem/README.md.
// `scratch` (optional) holds the contact list between calls so that its
// buffers are reused.
Sample ObserveEngine(const Engine& engine, const ObserveOptions& options, ContactSnapshot* scratch = nullptr);

}  // namespace granrheo::dem
