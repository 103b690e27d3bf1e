#pragma once
// The table of observables: one row per quantity, from which the Sample
// fields, the run files' time series, the steady-state estimates and their
// HDF5 groups follow (the measurements CSV's columns are a table of their
// own, fitting/measurement_schema.hpp). A new diagnostic is one row in
// GRANRHEO_SAMPLE_FIELDS (plus its computation in dem/observers.cpp), one
// in GRANRHEO_ESTIMATES if its steady mean is wanted, and one in the CSV
// table if the fitter should see it.
//
// Units: all values are dimensionless with d = rho = P = 1 (d the nominal
// mean diameter, dem/MEASUREMENTS.md); the unit column says what a value is
// measured in: "1" (a pure number), "P", "d", "d^-2", "P d", "t_i"
// (t_i = d sqrt(rho/P) = I / gammadot, the inertial time), "d/t_i^2".
//
// Header-only, no includes: dem/ and the run-file readers expand it.

// X(name, unit, meaning): every scalar of a Sample, in the order of the
// run files' /timeseries group.
#define GRANRHEO_SAMPLE_FIELDS(X)                                                                  \
  X(strain, "1", "accumulated shear strain gammadot t since shear start")                         \
  X(time, "t_i", "time since shear start")                                                         \
  X(sxx, "P", "stress sigma_xx, contact + kinetic, compression positive")                         \
  X(syy, "P", "stress sigma_yy, contact + kinetic, compression positive")                         \
  X(sxy, "P", "shear stress sigma_xy, contact + kinetic (positive for v_x = gammadot y)")         \
  X(syx, "P", "shear stress sigma_yx, contact + kinetic")                                          \
  X(syy_contact, "P", "contact part of sigma_yy")                                                  \
  X(sxy_contact, "P", "contact part of sigma_xy")                                                  \
  X(mu, "1", "instantaneous friction sxy / syy")                                                   \
  X(phi, "1", "solid (area) fraction")                                                             \
  X(Z, "1", "coordination number 2 N_c / N, N_c the interacting pairs (a ranged law's across a gap too)") \
  X(Z_touching, "1", "2 N_t / N, N_t the pairs in contact (overlap > 0); Z for a law acting in contact only") \
  X(nc, "d^-2", "contact density 2 N_c / area: contact ends per unit area")                        \
  X(F, "P d", "force fluctuation std(f^y) over contact ends / (P d)")                              \
  X(corr, "1", "correlation of f^y and l^x over contact ends (l: centre to contact point)")        \
  X(alpha_l, "d", "std(l^x) over contact ends, l the centre-to-contact branch vector")             \
  X(alpha_l_cc, "d", "std(b^x) over contacts, b the centre-to-centre branch vector")              \
  X(beta, "1", "nc alpha_l corr: mu = beta F for the contact stress (paper Eq. mu = beta F)")      \
  X(identity_residual, "P", "sxy_contact - beta F P: the antisymmetric contact stress, zero on average")  \
  X(A, "d/t_i^2", "acceleration fluctuation: std of one Cartesian component (x, y pooled)")        \
  X(A_magnitude, "d/t_i^2", "rms of |a - <a>|, sqrt(2) A for isotropic noise")                     \
  X(A_filtered, "d/t_i^2", "A of the accelerations low-pass filtered over accel_filter_time (rigid-grain limit)") \
  X(height, "d", "cell height h")                                                                  \
  X(width, "d", "cell width L")                                                                    \
  X(max_overlap, "d", "largest overlap delta / d among contacts")                                  \
  X(kinetic_energy, "P d^2", "peculiar translational + rotational kinetic energy per grain")

// X(name, sample_field): the steady-state estimates computed as the mean of
// one Sample field (mu itself is the ratio of the mean stresses, computed
// apart; its per-sample ratio is mu_instantaneous).
#define GRANRHEO_ESTIMATES(X)           \
  X(mu_instantaneous, mu)               \
  X(sxx, sxx)                           \
  X(syy, syy)                           \
  X(sxy, sxy)                           \
  X(syx, syx)                           \
  X(syy_contact, syy_contact)           \
  X(sxy_contact, sxy_contact)           \
  X(phi, phi)                           \
  X(Z, Z)                               \
  X(Z_touching, Z_touching)             \
  X(nc, nc)                             \
  X(F, F)                               \
  X(corr, corr)                         \
  X(alpha_l, alpha_l)                   \
  X(alpha_l_cc, alpha_l_cc)             \
  X(beta, beta)                         \
  X(A, A)                               \
  X(A_magnitude, A_magnitude)           \
  X(A_filtered, A_filtered)             \
  X(kinetic_energy, kinetic_energy)     \
  X(height, height)                     \
  X(max_overlap, max_overlap)           \
  X(identity_residual, identity_residual)
