#pragma once
// The measurements schema: one row per steady-flow run. Named once, here; the
// DEM writes it (CSV row and HDF5 /measurements group) and the fitter reads it.
// Header-only so that dem/ can include it without linking the fitter.
//
// CSV: a header line with these names (readers match by name, ignore extra
// columns). HDF5: group "/measurements" holding one 1-D dataset per column,
// all of the same length (one entry per run); doubles, except `banded`,
// `grains` and `seed`, which may also be stored as integers.
//
// All values are dimensionless (d = rho = P = 1). "_se" columns are standard
// errors of the steady-state mean, by the run's SE method (spectral by
// default, see dem/MEASUREMENTS.md).

#include <array>
#include <string_view>

namespace granrheo {

struct MeasurementColumn {
  std::string_view name;
  std::string_view meaning;
};

inline constexpr std::array<MeasurementColumn, 24> kMeasurementColumns{{
    {"I", "inertial number gammadot d sqrt(rho/P)"},
    {"C", "cohesion number f0/(P d)"},
    {"K", "stiffness number P/k"},
    {"W", "cohesion energy number C sqrt(K)/I"},
    {"mu", "friction coefficient tau/sigma_yy"},
    {"mu_se", "standard error of mu"},
    {"phi", "solid fraction"},
    {"phi_se", "standard error of phi"},
    {"Z", "coordination number 2 N_c/N"},
    {"Z_se", "standard error of Z"},
    {"nc", "contact density 2 N_c d^2/area"},
    {"nc_se", "standard error of nc"},
    {"F", "force fluctuation std(f^y)/(P d)"},
    {"F_se", "standard error of F"},
    {"corr", "correlation of f^y and l^x"},
    {"alpha_l", "std(l^x)/d"},
    {"A", "acceleration fluctuation std(a)/(d/t_i^2)"},
    {"A_se", "standard error of A"},
    {"syy", "mean normal stress sigma_yy/P"},
    {"syy_se", "standard error of syy"},
    {"grains", "number of grains N"},
    {"strain", "averaging strain window"},
    {"seed", "random seed"},
    {"banded", "1 if the velocity profile was flagged inhomogeneous, else 0"},
}};

}  // namespace granrheo
