#include "app/workflow/plan_cost.hpp"

#include <algorithm>
#include <ctime>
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
  std::vector<std::size_t> todo = PlanRuns(cost.cases, all, false, false).todo;
  PlanCost totals = CostOf(std::move(cost.cases), std::move(todo));
  totals.series = std::move(cost.series);
  return totals;
}

PlanCost CostOf(std::vector<SweepCase> cases, std::vector<std::size_t> todo) {
  PlanCost cost;
  cost.cases = std::move(cases);
  cost.todo = std::move(todo);
  for (const SweepCase& c : cost.cases) cost.particle_steps += c.cost;
  for (const std::size_t k : cost.todo) {
    cost.particle_steps_to_run += cost.cases[k].cost;
    cost.longest_to_run = std::max(cost.longest_to_run, cost.cases[k].cost);
  }
  return cost;
}

std::string DescribeCost(const PlanCost& cost, const StepRate& rate, int cores, const fs::path& runs) {
  using format::Duration;
  using format::Sig;
  const double ns = rate.ns_per_particle_step * 1e-9;
  const double cpu = cost.particle_steps_to_run * ns;
  std::string s;
  s.append("  ").append(std::to_string(cost.cases.size())).append(" cases, ").append(Sig(cost.particle_steps, 3));
  s.append(" particle-steps; ").append(std::to_string(cost.cases.size() - cost.todo.size()));
  s.append(" already answered by a run file in ").append(runs.string()).append(", ");
  s.append(std::to_string(cost.todo.size())).append(" to run (").append(Sig(cost.particle_steps_to_run, 3));
  s.append(" particle-steps)\n  step rate here: ").append(Sig(rate.ns_per_particle_step, 3));
  s.append(" ns per particle-step on one thread (").append(std::to_string(rate.grains)).append(" grains, ");
  s.append(std::to_string(rate.steps)).append(" steps; ").append(ProcessorModel()).append(")\n");
  s.append("  expected: ").append(Duration(cpu)).append(" of CPU; wall time on ").append(std::to_string(cores));
  s.append(" cores at least ").append(Duration(std::max(cpu / std::max(cores, 1), cost.longest_to_run * ns)));
  s.append(" (the longest case alone ").append(Duration(cost.longest_to_run * ns));
  s.append("), more on a loaded machine; the cost model counts the preparation (nominal compression, least shear) and window + least transient strain, over dt\n");
  return s;
}

namespace {

// This thread's CPU time: a rate measured on a loaded machine stays the
// machine's own (wall time would count the other processes' share).
double ThreadCpuSeconds() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

StepRate MeasureStepRate(const CaseRequest& like, double seconds, int max_grains) {
  dem::Scene scene = like.params.scene;
  scene.grains = std::min(scene.grains, max_grains);
  dem::SimulationOptions options = like.params.simulation;
  options.threads = 1;
  const double t0 = ThreadCpuSeconds();
  dem::Simulation sim(scene, options);
  sim.Prepare();
  const double t1 = ThreadCpuSeconds();
  const std::int64_t steps0 = sim.steps();
  while (ThreadCpuSeconds() - t1 < seconds) sim.Advance(0.01);
  const double cpu = ThreadCpuSeconds() - t1;
  StepRate r;
  r.grains = scene.grains;
  r.steps = sim.steps() - steps0;
  r.prepare_seconds = t1 - t0;
  r.ns_per_particle_step = r.steps > 0 ? cpu * 1e9 / (static_cast<double>(r.steps) * scene.grains) : 0;
  return r;
}


}  // namespace granrheo::workflow
