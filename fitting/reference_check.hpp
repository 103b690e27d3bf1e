#pragma once
// Regression bands against committed reference measurements
// (data/reference/<profile>/measurements.csv): each run's mean of a column
// (mu, phi) against the reference run of the same case (I, C, K, seed,
// grains; not the averaging window the run measured, which moves with the
// trajectory), in units of their combined standard error,
//   z = (x - x_ref) / sqrt(se^2 + se_ref^2).
// With unchanged code and machine the runs repeat exactly (z = 0). After a
// change that alters trajectories, the two are independent estimates of the
// same mean, and z is standard normal if the SEs hold (the replica check:
// app/workflow/replica_check.hpp). The band is Bonferroni over all m comparisons, so
// that a correct code fails with probability at most `family_alpha`:
//   |z| <= z_max = Phi^-1(1 - family_alpha / (2 m)).
// The bands are derived, not tuned: widen family_alpha only with a reason.

#include <cstdint>
#include <string>
#include <vector>

#include "fitting/dataset.hpp"

namespace granrheo::fitting {

struct ReferenceCheckOptions {
  std::vector<std::string> columns = {"mu", "phi"};  // each needs a column + "_se"
  double family_alpha = 0.01;  // false-alarm probability of the whole check
  // True when valid, else false with what is wrong in *why (unless why is null).
  bool IsValid(std::string* why) const;
};

struct ReferenceComparison {
  double I = 0, C = 0, K = 0;
  std::uint64_t seed = 0;
  std::string column;
  double value = 0, se = 0, reference = 0, reference_se = 0, z = 0;
  bool pass = true;
};

struct ReferenceCheck {
  double z_max = 0;
  std::vector<ReferenceComparison> comparisons;
  std::vector<std::string> unmatched;  // runs without a reference case, and reference cases not run
  bool Passed() const;                 // every |z| <= z_max and nothing unmatched
  std::string Markdown() const;        // the table and the verdict
};

// Throws std::invalid_argument when a column is missing from either dataset
// or the options are invalid.
ReferenceCheck CheckAgainstReference(const Dataset& runs, const Dataset& reference,
                                     const ReferenceCheckOptions& options = {});

}  // namespace granrheo::fitting
