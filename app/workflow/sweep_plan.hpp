#pragma once
// A sweep's plan: the grid's cases as typed requests, their expected cost,
// the warm-start chains, the shard a process runs, and which finished run
// files answer their case (the reuse policy). No printing, no running:
// app/cmd_sweep.cpp says what was planned, app/workflow/case_runners.* runs it.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "app/workflow/case_request.hpp"

namespace granrheo::workflow {

struct SweepCase {
  std::size_t grid_index = 0;  // position in the grid (K, C, I, seed nested)
  double I = 0, C = 0, K = 0;
  std::uint64_t seed = 0;
  std::string name;  // run file name, app::CaseFileName (6 significant digits)
  std::filesystem::path file;
  CaseRequest request;  // checked
  double cost = 0;      // expected, in grain-steps (ExpectedCost)
  // With warm starts: the case of the same C, K and seed at the next higher
  // I, whose final state this one starts from (none for the highest I).
  std::optional<std::size_t> donor;

  std::string Label() const;  // "I = 0.1, C = 0, K = 0.001, seed = 1", exact digits
};

struct SweepGrid {
  std::vector<double> I, C, K;
  std::vector<std::uint64_t> seeds;
  std::filesystem::path dir;           // run files go here
  std::filesystem::path snapshot_dir;  // each case's final configuration; empty: none
};

// Expected cost in grain-steps: the strain to run (window plus the least
// transient) over gammadot dt, plus the preparation (its nominal compression
// time over dt and its least shear) unless the request warm-starts (a
// sweep's warm-start chain is decided later: its cases are overestimated).
// Low I and stiff grains (small K) cost most.
double ExpectedCost(const CaseRequest& request);

// Every case of the grid, K, C, I and seed nested: `base` with the case's
// numbers and outputs, checked by `check` ("" or what is wrong, e.g.
// workflow::CheckCaseRequest). Throws std::invalid_argument naming the case:
// refused by `check`, or two cases that would share one file name.
std::vector<SweepCase> PlanCases(const SweepGrid& grid, const CaseRequest& base,
                                 const std::function<std::string(CaseRequest&)>& check);

// Warm-start chains: each case's donor is the case of the same C, K and
// seed at the smallest I above its own.
void ChainWarmStarts(std::vector<SweepCase>& cases);

// Shard `index` of `count` (1-based): the cases at positions index-1,
// index-1+count, ... of the longest-first order, so every shard gets a like
// share of long and short cases. Returned longest first.
std::vector<std::size_t> ShardCases(const std::vector<SweepCase>& cases, std::size_t index, std::size_t count);

// Which of `mine` to run: those without a run file, all with `rerun`, and
// with `rerun_changed` those whose file records other parameters. Without
// it such files are listed in `changed` and the sweep must stop.
struct RunPlan {
  std::vector<std::size_t> todo;  // in the order given (longest first)
  std::size_t kept = 0;           // finished files that answer their case
  std::vector<std::string> rerun_changed;  // "case X: run file differs (...)": run again
  std::vector<std::string> changed;        // "FILE: first differing parameter": refused
};
RunPlan PlanRuns(const std::vector<SweepCase>& cases, const std::vector<std::size_t>& mine, bool rerun,
                 bool rerun_changed);

// The request a case runs with now: quiet; resumed when an earlier sweep
// left its checkpoint; warm-started from its donor's run file when the donor
// ended well (one that failed wrote none, and the case starts cold).
CaseRequest RequestToRun(const SweepCase& c, const std::vector<SweepCase>& cases);

}  // namespace granrheo::workflow
