#pragma once
// Sample: instantaneous, cell-wide observables at one instant of a run.
// The simulation produces one Sample per fixed strain increment; the
// steady-state analysis (dem/steady_state.hpp) turns the series into means
// with standard errors. All values are dimensionless (d = rho = P = 1).
//
// Sign conventions: stresses are positive in compression. With the mean flow
// v_x = gammadot * y, the shear stress tau = sigma_xy is positive, so that
// mu = tau / sigma_yy > 0.

#include <vector>

#include "dem/observables.hpp"

namespace granrheo::dem {

struct Sample {
  // One double per row of the observables table (dem/observables.hpp: name,
  // unit, meaning). The force decomposition is the paper's mu = beta F over
  // contact ends; the paper's "standard deviation of grain acceleration" is
  // ambiguous, hence both A (one component) and A_magnitude.
#define GRANRHEO_SAMPLE_MEMBER(name, unit, meaning) double name = 0;
  GRANRHEO_SAMPLE_FIELDS(GRANRHEO_SAMPLE_MEMBER)
#undef GRANRHEO_SAMPLE_MEMBER

  // Mean x-velocity in `profile_bins` horizontal slabs, divided by gammadot*h
  // (so the homogeneous profile runs from -0.5 to 0.5). Empty when not requested.
  std::vector<double> velocity_profile;
};

}  // namespace granrheo::dem
