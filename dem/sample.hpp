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

namespace granrheo::dem {

struct Sample {
  double strain = 0;   // accumulated shear strain gammadot * t since shear start
  double time = 0;

  // Full stress tensor, contact + kinetic (velocity relative to mean flow).
  double sxx = 0, syy = 0, sxy = 0, syx = 0;
  double syy_contact = 0, sxy_contact = 0;  // contact parts only
  double mu = 0;       // sxy / syy

  double phi = 0;      // solid (area) fraction
  double Z = 0;        // contacts per grain, 2 N_c / N
  double nc = 0;       // contact density 2 N_c / area (ends per area, d = 1)

  // Contact-force decomposition (paper Eq. mu = beta F), over contact ends:
  double F = 0;        // std(f^y) / (P d)
  double corr = 0;     // correlation of f^y and l^x
  double alpha_l = 0;  // std(l^x) / d
  double beta = 0;     // nc * alpha_l * corr (2D, d = 1)
  double identity_residual = 0;  // sxy_contact - beta * F  (should be ~0)

  // Acceleration fluctuation, in units of d / t_i^2 with t_i = I / gammadot.
  // The paper's "standard deviation of grain acceleration" is ambiguous:
  // A is the std of one Cartesian component (x and y pooled, about the mean);
  // A_magnitude is the rms of |a - <a>|, i.e. sqrt(2) * A for isotropic noise.
  double A = 0;
  double A_magnitude = 0;
  double height = 0;   // cell height h
  double width = 0;    // cell width L
  double max_overlap = 0;  // largest delta / d among contacts
  double kinetic_energy = 0;  // peculiar translational + rotational, per grain

  // Mean x-velocity in `profile_bins` horizontal slabs, divided by gammadot*h
  // (so the homogeneous profile runs from -0.5 to 0.5). Empty when not requested.
  std::vector<double> velocity_profile;
};

}  // namespace granrheo::dem
