#pragma once
// The measurements schema: one row per steady-flow run. Named once, here; the
// DEM writes it (CSV row and HDF5 /measurements group) and the fitter reads it.
// Header-only so that dem/ can include it without linking the fitter.
//
// CSV: a header line with these names (readers match by name, ignore extra
// columns). HDF5: group "/measurements" holding one 1-D dataset per column,
// all of the same length (one entry per run); doubles, except `banded`, `short_window`,
// `grains` and `seed`, which may also be stored as integers.
//
// All values are dimensionless (d = rho = P = 1). "_se" columns are standard
// errors of the steady-state mean, by the run's SE method (spectral by
// default, see dem/MEASUREMENTS.md); "_se_dof" columns their degrees of
// freedom (dem::SeDegreesOfFreedom): an SE from few effective samples is
// itself uncertain, and the fitter's misfit test allows for it.
// `short_window` marks a run whose window was too short for the correlation
// of one of the fitted quantities (dem::ShortWindow).

#include <array>
#include <string_view>

namespace granrheo {

// X(name, unit, meaning, value): one row per CSV column. `value` is an
// expression of the DEM's `const dem::Measurements& m` (dem/io/
// measurements_csv.cpp); the fitter only reads names, units and meanings.
// Units as in dem/observables.hpp ("1": a pure number).
#define GRANRHEO_MEASUREMENT_COLUMNS(X)                                                                  \
  X(I, "1", "inertial number gammadot d sqrt(rho/P)", m.I)                                               \
  X(C, "1", "cohesion number f0/(P d)", m.C)                                                             \
  X(K, "1", "stiffness number P/k", m.K)                                                                 \
  X(W, "1", "cohesion energy number sqrt(2 w0/(P d^2))/I as run (constant law: C sqrt(K)/I)", m.W)      \
  X(mu, "1", "friction coefficient tau/sigma_yy (ratio of the mean stresses)", m.mu.mean)               \
  X(mu_se, "1", "standard error of mu", m.mu.se)                                                         \
  X(phi, "1", "solid fraction", m.phi.mean)                                                              \
  X(phi_se, "1", "standard error of phi", m.phi.se)                                                      \
  X(Z, "1", "coordination number 2 N_c/N", m.Z.mean)                                                     \
  X(Z_se, "1", "standard error of Z", m.Z.se)                                                            \
  X(nc, "d^-2", "contact density 2 N_c d^2/area (contact ends per area)", m.nc.mean)                     \
  X(nc_se, "d^-2", "standard error of nc", m.nc.se)                                                      \
  X(F, "P d", "force fluctuation std(f^y)/(P d)", m.F.mean)                                              \
  X(F_se, "P d", "standard error of F", m.F.se)                                                          \
  X(corr, "1", "correlation of f^y and l^x", m.corr.mean)                                                \
  X(alpha_l, "d", "std(l^x)/d, l the centre-to-contact branch vector", m.alpha_l.mean)                   \
  X(A, "d/t_i^2", "acceleration fluctuation std(a)/(d/t_i^2)", m.A.mean)                                 \
  X(A_se, "d/t_i^2", "standard error of A", m.A.se)                                                      \
  X(syy, "P", "mean normal stress sigma_yy/P", m.syy.mean)                                               \
  X(syy_se, "P", "standard error of syy", m.syy.se)                                                      \
  X(grains, "1", "number of grains N", m.grains)                                                         \
  X(strain, "1", "averaging strain window", m.window_strain)                                             \
  X(seed, "1", "random seed", m.seed)                                                                    \
  X(banded, "1", "1 if the velocity profile was flagged inhomogeneous, else 0", m.banded ? 1 : 0)       \
  X(alpha_l_cc, "d", "std(b^x)/d, b the centre-to-centre branch vector (the paper's alpha_l, ~0.71)",    \
    m.alpha_l_cc.mean)                                                                                   \
  X(A_filtered, "d/t_i^2", "A of the accelerations low-pass filtered over accel_filter_time (rigid-grain)", \
    m.A_filtered.mean)                                                                                   \
  X(A_filtered_se, "d/t_i^2", "standard error of A_filtered", m.A_filtered.se)                          \
  X(beta, "1", "mean of the per-sample beta = nc alpha_l corr (mu = beta F for the contact stress)", m.beta.mean) \
  X(beta_se, "1", "standard error of beta", m.beta.se)                                                   \
  X(corr_se, "1", "standard error of corr", m.corr.se)                                                   \
  X(Z_touching, "1", "2 N_t/N over the pairs in contact (Z counts a ranged law's pairs across a gap too)", \
    m.Z_touching.mean)                                                                                    \
  X(Z_touching_se, "1", "standard error of Z_touching", m.Z_touching.se)                                 \
  X(mu_se_dof, "1", "degrees of freedom of mu_se (effective samples / 2; t intervals use it)",             \
    dem::SeDegreesOfFreedom(m.mu))                                                                        \
  X(phi_se_dof, "1", "degrees of freedom of phi_se", dem::SeDegreesOfFreedom(m.phi))                     \
  X(Z_se_dof, "1", "degrees of freedom of Z_se", dem::SeDegreesOfFreedom(m.Z))                           \
  X(nc_se_dof, "1", "degrees of freedom of nc_se", dem::SeDegreesOfFreedom(m.nc))                        \
  X(F_se_dof, "1", "degrees of freedom of F_se", dem::SeDegreesOfFreedom(m.F))                           \
  X(A_se_dof, "1", "degrees of freedom of A_se", dem::SeDegreesOfFreedom(m.A))                           \
  X(Z_touching_se_dof, "1", "degrees of freedom of Z_touching_se", dem::SeDegreesOfFreedom(m.Z_touching))   \
  X(short_window, "1", "1 if mu, phi, Z, nc, F or A has fewer than ~4 effective samples (se_dof < 2), else 0", \
    dem::ShortWindowQuantities(m).empty() ? 0 : 1)

struct MeasurementColumn {
  std::string_view name;
  std::string_view unit;
  std::string_view meaning;
};

inline constexpr std::array kMeasurementColumns{
#define GRANRHEO_SCHEMA_ENTRY(name, unit, meaning, value) MeasurementColumn{#name, unit, meaning},
    GRANRHEO_MEASUREMENT_COLUMNS(GRANRHEO_SCHEMA_ENTRY)
#undef GRANRHEO_SCHEMA_ENTRY
};

}  // namespace granrheo
