#pragma once
// What a reproduce plan will cost before it runs (`granrheo reproduce
// --dry-run`): its cases, each once, with their expected particle-steps
// (ExpectedCost), which finished run files already answer them, and this
// machine's step rate measured on one small cell of the plan's scene.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "app/workflow/reproduce_plan.hpp"
#include "common/processor.hpp"
#include "app/workflow/sweep_plan.hpp"

namespace granrheo::workflow {

struct PlanCost {
  struct Series {
    std::string name;
    std::size_t cases = 0, new_cases = 0;  // new: not already in an earlier series
  };
  std::vector<Series> series;
  std::vector<SweepCase> cases;  // every case once, in series order
  std::vector<std::size_t> todo;  // of `cases`: no run file answers it yet
  double particle_steps = 0, particle_steps_to_run = 0;
  double longest_to_run = 0;  // particle-steps of the longest case to run
};

// The cost of `cases` (each once) of which `todo` (indices) are to run.
PlanCost CostOf(std::vector<SweepCase> cases, std::vector<std::size_t> todo);

// The plan's cases into `runs`, each series' grid over `base` (simulate's
// request from the plan's words: ReproducePlan::SimulateWords). Reads the
// finished run files there, runs nothing. Throws std::invalid_argument as
// PlanCases does.
PlanCost EstimatePlan(const ReproducePlan& plan, const CaseRequest& base, const std::filesystem::path& runs);

struct StepRate {
  double ns_per_particle_step = 0;  // CPU time of Advance() / (grains x steps), one thread
  int grains = 0;
  std::int64_t steps = 0;
  double prepare_seconds = 0;
};

// Prepares `like`'s scene at min(grains, max_grains) grains on one thread
// and shears it for about `seconds` of this thread's CPU time. Throws what
// Simulation throws.
StepRate MeasureStepRate(const CaseRequest& like, double seconds = 1.0, int max_grains = 2000);

using granrheo::ProcessorModel;  // common/processor.hpp

// What a dry run says of a cost, indented lines: cases and particle-steps,
// those already answered by a run file in `runs`, this machine's step rate
// and processor, and the CPU and wall time expected on `cores`.
std::string DescribeCost(const PlanCost& cost, const StepRate& rate, int cores, const std::filesystem::path& runs);

}  // namespace granrheo::workflow
