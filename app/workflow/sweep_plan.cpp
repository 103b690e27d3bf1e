#include "app/workflow/sweep_plan.hpp"

#include <cmath>
#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>

#include "app/workflow/sweep_files.hpp"
#include "common/format.hpp"
#include "dem/io/run_file.hpp"

namespace fs = std::filesystem;
namespace gd = granrheo::dem;

namespace granrheo::workflow {

std::string SweepCase::Label() const {
  return "I = " + format::RoundTripG(I) + ", C = " + format::RoundTripG(C) + ", K = " + format::RoundTripG(K) +
         ", seed = " + std::to_string(seed);
}

double ExpectedCost(const CaseRequest& r) {
  const gd::Scene& scene = r.params.scene;
  const gd::SimulationOptions& o = r.params.simulation;
  const gd::PhysicalParameters p = gd::DeriveParameters(scene);
  // The preparation (dem/simulation.cpp): the compression at its nominal
  // rate, then its least shear; a warm start skips both.
  const double compress = std::log(o.prepare_final_fraction / o.prepare_loose_fraction) / o.prepare_compression_rate;
  const double prepare = r.warm_start_path.empty() ? compress / p.dt + o.prepare_min_strain / (p.shear_rate * p.dt) : 0;
  return scene.grains * ((r.params.run.window_strain + r.params.run.steady.min_transient_strain) /
                             (p.shear_rate * p.dt) + prepare);
}

std::vector<SweepCase> PlanCases(const SweepGrid& grid, const CaseRequest& base,
                                 const std::function<std::string(CaseRequest&)>& check) {
  std::vector<SweepCase> cases;
  std::map<std::string, std::string> label_of_name;
  for (double K : grid.K)
    for (double C : grid.C)
      for (double I : grid.I)
        for (std::uint64_t seed : grid.seeds) {
          SweepCase c;
          c.grid_index = cases.size();
          c.I = I, c.C = C, c.K = K, c.seed = seed;
          c.name = CaseFileName(I, C, K, seed);
          c.file = grid.dir / c.name;
          // Two values that print alike (6 digits) would share one run file.
          if (const auto [it, fresh] = label_of_name.emplace(c.name, c.Label()); !fresh)
            throw std::invalid_argument("cases " + it->second + " and " + c.Label() + " would both be written to " +
                                        c.name + " (file names keep 6 significant digits)");
          c.request = base;
          c.request.params.scene.I = I;
          c.request.params.scene.C = C;
          c.request.params.scene.K = K;
          c.request.params.scene.seed = seed;
          c.request.out_path = c.file.string();
          if (!grid.snapshot_dir.empty())
            c.request.snapshot_prefix = (grid.snapshot_dir / fs::path(c.name).stem()).string();
          if (const std::string bad = check(c.request); !bad.empty())
            throw std::invalid_argument("case " + c.Label() + " is refused: " + bad);
          c.cost = ExpectedCost(c.request);
          cases.push_back(std::move(c));
        }
  return cases;
}

void ChainWarmStarts(std::vector<SweepCase>& cases) {
  for (SweepCase& c : cases)
    for (std::size_t j = 0; j < cases.size(); ++j) {
      const SweepCase& d = cases[j];
      if (d.C != c.C || d.K != c.K || d.seed != c.seed || !(d.I > c.I)) continue;
      if (!c.donor || d.I < cases[*c.donor].I) c.donor = j;
    }
}

std::vector<std::size_t> ShardCases(const std::vector<SweepCase>& cases, std::size_t index, std::size_t count) {
  std::vector<std::size_t> by_cost(cases.size());
  std::iota(by_cost.begin(), by_cost.end(), std::size_t{0});
  std::stable_sort(by_cost.begin(), by_cost.end(),
                   [&](std::size_t a, std::size_t b) { return cases[a].cost > cases[b].cost; });
  std::vector<std::size_t> mine;
  for (std::size_t p = 0; p < by_cost.size(); ++p)
    if (p % count == index - 1) mine.push_back(by_cost[p]);
  return mine;
}

RunPlan PlanRuns(const std::vector<SweepCase>& cases, const std::vector<std::size_t>& mine, bool rerun,
                 bool rerun_changed) {
  RunPlan plan;
  for (const std::size_t k : mine) {
    const SweepCase& c = cases[k];
    if (!fs::exists(c.file) || rerun) {
      plan.todo.push_back(k);
      continue;
    }
    std::string diff;
    try {
      const gd::RunParameters& p = c.request.params;
      diff = gd::io::FirstParameterDifference(c.file, p.scene, p.simulation, p.run);
    } catch (const std::exception& e) {
      diff = e.what();
    }
    if (diff.empty()) {
      ++plan.kept;
    } else if (rerun_changed) {
      plan.rerun_changed.push_back("case " + c.name + ": run file differs from the request (" + diff +
                                   "); running it again");
      plan.todo.push_back(k);
    } else {
      plan.changed.push_back(c.file.string() + ": " + diff);
    }
  }
  return plan;
}

CaseRequest RequestToRun(const SweepCase& c, const std::vector<SweepCase>& cases) {
  CaseRequest r = c.request;
  r.quiet = true;
  r.log_path = kLogOnStdout;  // the runner keeps stdout and stderr in DIR/logs/<case>.log
  std::error_code ec;
  if (!r.checkpoint_path.empty() && fs::exists(r.checkpoint_path, ec)) r.resume = true;
  if (c.donor && fs::exists(cases[*c.donor].file, ec)) r.warm_start_path = cases[*c.donor].file.string();
  r.command_line = "granrheo simulate";
  for (const auto& w : CaseWords(r)) r.command_line += " " + w;
  return r;
}

}  // namespace granrheo::workflow
