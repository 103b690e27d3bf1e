#pragma once
// The files a sweep directory holds besides its run files, shared by
// `granrheo sweep` and `granrheo merge`:
//
//   DIR/sweep.json         the plan: the grid lists, the simulate options, the
//                          shard, every case of the grid and this shard's cases
//   DIR/measurements.csv   one row per run file in DIR (header line only, no
//                          comment: loads with pandas/csv/numpy defaults)
//   DIR/measurements.json  its sidecar: which run file each row comes from,
//                          granrheo version, time written
//
// The JSON files are written by granrheo with one key per line; ReadPlan reads
// that layout back (it is not a general JSON parser).

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace granrheo::workflow {

// "I0.1_C0_K0.001_s1.h5": the run file name of one grid point.
std::string CaseFileName(double I, double C, double K, std::uint64_t seed);

struct SweepPlan {
  std::vector<double> I, C, K;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> simulate_options;  // words given to every simulate run
  std::size_t shard_index = 1, shard_count = 1;  // shard i of n, 1-based
  std::vector<std::string> grid;   // every case's run file name, in grid order
  std::vector<std::string> cases;  // this shard's cases, in grid order

  // Empty when `other` is a shard of the same sweep (everything but the shard
  // index and its cases equal; the simulate options in any order); otherwise the first field that differs, with
  // both values, e.g. "simulate_options: [...] vs [...]".
  std::string Difference(const SweepPlan& other) const;
};

void WritePlan(const std::filesystem::path& dir, const SweepPlan& plan);  // DIR/sweep.json
// Throws std::runtime_error naming the file and the bad line.
SweepPlan ReadPlan(const std::filesystem::path& dir);

// Run files (*.h5 whose root attribute format is "granrheo-run") in `dir`:
// those named in `grid` first, in its order, then the others by name. Other
// .h5 files are named on `notes` and left out.
std::vector<std::filesystem::path> RunFilesIn(const std::filesystem::path& dir,
                                              const std::vector<std::string>& grid, std::ostream& notes);

// Rewrites DIR/measurements.csv and DIR/measurements.json from every run file
// in DIR (RunFilesIn), listed and written under the CSV's lock, so that
// concurrent writers (shards of one sweep sharing a directory) cannot drop a
// row. Returns the number of rows; throws std::runtime_error.
std::size_t WriteDataset(const std::filesystem::path& dir, const std::vector<std::string>& grid,
                         std::ostream& notes);

}  // namespace granrheo::workflow
