#include "app/workflow/plan_cost.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <set>

#include "common/format.hpp"
#include "dem/simulation.hpp"

namespace fs = std::filesystem;

namespace granrheo::workflow {

PlanCost EstimatePlan(const ReproducePlan& plan, const CaseRequest& base, const fs::path& runs) {
  PlanCost cost;
  std::set<std::string> seen;
  const std::vector<std::uint64_t> seeds = plan.SeedValues();
  for (const PlanSeries& s : plan.series) {
    const SweepGrid grid{ReproducePlan::Values(s.I), ReproducePlan::Values(s.C), ReproducePlan::Values(s.K), seeds,
                         runs, {}};
    PlanCost::Series row{s.name};
    for (SweepCase& c : PlanCases(grid, base, [](CaseRequest&) { return std::string(); })) {
      ++row.cases;
      if (!seen.insert(c.name).second) continue;
      ++row.new_cases;
      c.grid_index = cost.cases.size();
      cost.cases.push_back(std::move(c));
    }
    cost.series.push_back(row);
  }
  std::vector<std::size_t> all(cost.cases.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
  cost.todo = PlanRuns(cost.cases, all, false, false).todo;
  for (const SweepCase& c : cost.cases) cost.particle_steps += c.cost;
  for (const std::size_t k : cost.todo) {
    cost.particle_steps_to_run += cost.cases[k].cost;
    cost.longest_to_run = std::max(cost.longest_to_run, cost.cases[k].cost);
  }
  return cost;
}

StepRate MeasureStepRate(const CaseRequest& like, double seconds, int max_grains) {
  dem::Scene scene = like.params.scene;
  scene.grains = std::min(scene.grains, max_grains);
  dem::SimulationOptions options = like.params.simulation;
  options.threads = 1;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  dem::Simulation sim(scene, options);
  sim.Prepare();
  const auto t1 = Clock::now();
  const std::int64_t steps0 = sim.steps();
  double sheared = 0;
  while (std::chrono::duration<double>(Clock::now() - t1).count() < seconds) {
    sim.Advance(0.01);
    sheared += 0.01;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t1).count();
  StepRate r;
  r.grains = scene.grains;
  r.steps = sim.steps() - steps0;
  r.prepare_seconds = std::chrono::duration<double>(t1 - t0).count();
  r.ns_per_particle_step = r.steps > 0 ? wall * 1e9 / (static_cast<double>(r.steps) * scene.grains) : 0;
  return r;
}

std::string ProcessorModel() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  return "unknown processor";
}

}  // namespace granrheo::workflow
