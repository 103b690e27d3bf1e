#pragma once
// A reproduction plan: which DEM cases `granrheo reproduce` runs, read from a
// plain-text file a user can edit (data/plans/<profile>.plan):
//
//   # comment
//   grains = 2000
//   strain = 15
//   seeds = 1
//   sweep_flags = --sample-strain 0.01      (any 'granrheo simulate' options)
//   identifies = mu0, mu2, I0, b, I1        (what the profile is meant to pin down)
//   [series cohesion]                       (one sweep grid I x C x K per series)
//   I = 0.005, 0.01, 0.3
//   C = 0, 1, 10
//   K = 1e-3
//
// Series share one run directory, so a case in two series runs once.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace granrheo::workflow {

struct PlanSeries {
  std::string name;
  std::string I, C, K;  // comma lists, as `granrheo sweep` takes them
};

struct ReproducePlan {
  std::string path;         // where it was read from
  std::string description;  // free text
  int grains = 0;
  double strain = 0;
  std::string seeds = "1";
  std::string sweep_flags;  // extra words for every sweep, split on spaces
  std::string identifies;   // free text: the constants this profile identifies
  std::vector<PlanSeries> series;

  // The words `granrheo sweep` gets for one series (without --dir, --jobs):
  // the series' grid and SimulateWords().
  std::vector<std::string> SweepWords(const PlanSeries& s) const;
  // The words every case's simulate gets: grains, strain, sweep_flags, and
  // --threads 1 unless sweep_flags sets --threads.
  std::vector<std::string> SimulateWords() const;
  // The plan as key = value lines (for the report).
  std::string Text() const;
  // A list of the plan's (I, C, K) as numbers, and the seeds: read checks
  // them, so these do not throw on a plan ReadReproducePlan returned.
  static std::vector<double> Values(const std::string& list);
  std::vector<std::uint64_t> SeedValues() const;
};

// Reads and validates a plan; throws std::invalid_argument naming the file,
// the line and the key ("quick.plan:7: grains: 'x' is not an integer >= 100").
ReproducePlan ReadReproducePlan(const std::filesystem::path& path);

// DataDirectory()/plans/<profile>.plan (common/data_dir.hpp); throws std::invalid_argument
// naming the profile and the known ones when there is no such file.
std::filesystem::path ProfilePlanPath(const std::string& profile);

}  // namespace granrheo::workflow
