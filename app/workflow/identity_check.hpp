#pragma once
// mu = beta F in every run file. With beta = n_c alpha_l corr, beta F P is
// exactly the contact stress sigma_yx^c (forces sum to zero over contact
// ends), so sigma_xy^c - beta F P is the antisymmetric contact stress, which
// vanishes on average in a steady flow (torque balance, dem/MEASUREMENTS.md).
// Each run's steady mean residual is tested against its own SE, z = mean /
// se, with a Bonferroni band over the runs at a family-wise alpha (0.01, as
// the reference check): a correct code fails with that probability, a wrong
// n_c, alpha_l, corr, F or stress by far more. mu also carries the kinetic
// stress: mu_contact / mu is shown beside it.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace granrheo::workflow {

constexpr double kIdentityFamilyAlpha = 0.01;

struct IdentityRun {
  std::string name;  // the run file's name
  double I = 0, C = 0, K = 0;
  std::uint64_t seed = 0;
  double mean = 0, se = 0;  // steady mean of (sigma_xy^c - beta F P) / P and its SE
  double relative = 0;      // residual / sigma_xy^c
  double mu = 0, mu_contact = 0;
  std::string error;  // the file could not be read: why (the rest unset)

  double z() const;  // mean / se (0 when both vanish, inf when only se does)
};

struct IdentityCheck {
  double family_alpha = kIdentityFamilyAlpha;
  double z_max = 0;  // the Bonferroni band: |z| <= z_max
  std::vector<IdentityRun> runs;

  bool Holds(const IdentityRun& r) const;  // readable and within the band
  int Failed() const;                      // unreadable or outside the band
  bool Passed() const { return Failed() == 0; }
  double WorstZ() const;  // largest |z| of the readable runs
  std::string Markdown() const;  // the report's section
};

// Reads each regular file of `files` (others are skipped); an unreadable one
// is a failed run with its error, never an exception.
IdentityCheck CheckIdentity(const std::vector<std::filesystem::path>& files,
                            double family_alpha = kIdentityFamilyAlpha);

}  // namespace granrheo::workflow
