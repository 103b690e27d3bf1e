#pragma once
// The run driver: prepare, shear, sample every `sample_strain`, detect the
// steady state from the series, average over the window, and stop.
//
//   granrheo::dem::Scene scene;  scene.grains = 2000;
//   auto result = granrheo::dem::RunSteadyShear(scene, {}, {});
//   std::cout << result.Summary();
//
// Stopping rule: the run ends at the first check where
//   strain >= steady start + window_strain                   (window complete), or
//   target_mu_rel_se > 0, window >= min_window_strain and
//   SE(mu)/mu <= target_mu_rel_se                              (error target met), or
//   strain >= max_transient_strain + window_strain           (cap: steady state not
//                                                              reached in time).
// The steady start is re-detected at every check (dem/steady_state.hpp).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dem/sample.hpp"
#include "dem/scene.hpp"
#include "dem/simulation.hpp"
#include "dem/steady_state.hpp"

namespace granrheo::dem {

struct RunProgress {
  double strain = 0;          // strain sheared so far
  double planned_strain = 0;  // current estimate of the strain at which the run ends
  double steady_strain = 0;   // current estimate of the steady-state start
  double elapsed_seconds = 0;
  double eta_seconds = 0;     // from the strain rate so far; < 0 while unknown
};

struct RunOptions {
  double sample_strain = 0.01;   // strain between samples
  double window_strain = 15.0;   // averaging window (paper: 15)
  // Give up waiting for steady state after this much strain (the run then
  // ends at max_transient_strain + window_strain, flagged not steady).
  double max_transient_strain = 20.0;
  // Stop early once SE(mu)/mu <= this and the window is >= min_window_strain.
  // 0 (default) = off: always average over window_strain.
  double target_mu_rel_se = 0.0;
  double min_window_strain = 3.0;
  double check_strain = 0.5;     // re-detect the steady start this often
  // Velocity-profile slabs for the banding check; > 0 overrides
  // SimulationOptions::profile_bins, 0 keeps it (0 there = no check).
  int profile_bins = 10;
  SteadyStateOptions steady;     // MSER, minimum transient strain, safety factor
  BlockingOptions blocking;      // block averaging of every quantity
  BandingOptions banding;        // banded-flow criterion
  // Called after every sample (throttle on the receiving side). May be empty.
  std::function<void(const RunProgress&)> progress;

  // Empty when valid; otherwise "field: reason" for the first bad field.
  std::string Validate() const;
};

struct RunResult {
  Scene scene;
  SimulationOptions simulation_options;  // as used (profile_bins filled in)
  RunOptions options;                    // progress callback cleared

  std::vector<Sample> samples;   // the full series, from the start of shear
  std::size_t steady_index = 0;  // first sample of the averaging window
  double steady_strain = 0;
  SteadyStart steady;            // detection details at the final check
  // false when the cap max_transient_strain + window_strain was hit before the
  // window completed after a detected steady start.
  bool steady_state_reached = false;
  bool stopped_on_target = false;  // ended early on target_mu_rel_se

  Measurements measurements;     // over samples[steady_index, end)
  double wall_seconds = 0;       // preparation + shear
  double prepare_seconds = 0;
  std::int64_t steps = 0;
  std::int64_t neighbour_rebuilds = 0;
  std::vector<std::string> warnings;

  // The final state, for RunFile output (Simulation::Save). Null when the
  // result was not produced by RunSteadyShear.
  std::shared_ptr<const Simulation> simulation;

  std::string Summary() const;  // a few readable lines
};

// The simulation options RunSteadyShear runs with (and records): profile_bins
// taken from run_options when it sets them.
SimulationOptions SimulationOptionsAsUsed(const SimulationOptions& simulation_options,
                                          const RunOptions& run_options);

// Throws std::invalid_argument (bad scene or options, naming the field) and
// SimulationError (the flow blew up).
RunResult RunSteadyShear(const Scene& scene, const SimulationOptions& simulation_options,
                         const RunOptions& run_options);

// The analysis part of RunSteadyShear, for a series already in hand: detects
// the steady start and computes the measurements. `result.samples`,
// `result.scene` and `result.options` must be set.
void AnalyzeRun(RunResult& result);

}  // namespace granrheo::dem
