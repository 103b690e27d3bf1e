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
//   SE targets set and window >= the window they committed to  (targets), or
//   strain >= max_transient_strain + window_strain           (cap: steady state not
//                                                              reached in time).
// The steady start is re-detected at every check (dem/steady_state.hpp).
//
// SE targets are two-stage (after Stein 1945): at the first check with a
// window >= min_window_strain (the pilot) the run commits to the window that
// brings each targeted SE to its target (SE ~ W^-1/2) with at least
// kTargetEffectiveSamples effective samples, and then runs to it whatever the
// SE does on the way. Stopping at the first check where the SE looks small
// enough picks the windows whose SE happens to be low: on AR(1) series with
// tau ~ 50 samples the spread of such means was 1.3-1.7x their reported SE,
// against 0.98 for the committed window (tests/dem/test_run_target.cpp).

#include <csignal>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dem/io/snapshot.hpp"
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
  const Sample* sample = nullptr;  // the latest sample, valid during the call (a thermo line's numbers)
  std::int64_t steps = 0, neighbour_rebuilds = 0;  // of the simulation so far
};

struct RunOptions {
  double sample_strain = 0.01;   // strain between samples
  double window_strain = 15.0;   // averaging window (paper: 15)
  // Give up waiting for steady state after this much strain (the run then
  // ends at max_transient_strain + window_strain, flagged not steady).
  double max_transient_strain = 20.0;
  // Stop early at the window these targets ask for, from the pilot window
  // (see the stopping rule above; never beyond window_strain); 0 (default) =
  // no target: average over window_strain. The result says whether each was
  // met, which needs >= 10 effective samples (var / SE^2) besides the SE.
  double target_mu_rel_se = 0.0;  // SE(mu) / mu
  double target_phi_se = 0.0;     // SE(phi), absolute
  double min_window_strain = 3.0;
  double check_strain = 0.5;     // re-detect the steady start this often
  // Velocity-profile slabs for the banding check; > 0 overrides
  // SimulationOptions::profile_bins, 0 keeps it (0 there = no check).
  int profile_bins = 10;
  SteadyStateOptions steady;     // MSER, minimum transient strain, safety factor
  BlockingOptions blocking;      // block averaging of every quantity
  BandingOptions banding;        // banded-flow criterion
  // Keep a snapshot frame (grains and contact forces, dem/io/snapshot.hpp)
  // at strain 0 and every this much strain, and the final one; 0 = none.
  // A frame of 1,000 grains is ~100 KB in memory and in the run file.
  double frame_every_strain = 0;
  // Called after every sample (throttle on the receiving side). May be empty.
  std::function<void(const RunProgress&)> progress;

  // True when valid; otherwise false, with "field = value: reason" for the
  // first bad field in *why (unless why is null).
  bool IsValid(std::string* why) const;
};

// Everything the run loop carries from one sample to the next besides the
// Simulation's own state. A run continued from a Simulation::Load() and this
// ends bit-identically to one that was never stopped (same thread count).
struct RunLoopState {
  std::vector<Sample> samples;  // the series so far, from the start of shear
  double base_strain = 0;       // strain of samples.front()
  double next_check = 0;        // next steady-state re-detection
  double planned = 0;           // current estimate of the final strain
  double steady_strain = 0;     // current estimate of the steady start
  double prepare_seconds = 0;   // wall time, for the record only
  double elapsed_seconds = 0;   // wall time of the run so far (all sessions)
  std::vector<io::SnapshotFrame> frames;  // kept so far (RunOptions::frame_every_strain)
  double next_frame = 0;        // strain of the next frame
  double target_window = 0;     // committed window of the SE targets (0: none yet)
};

struct RunResult {
  Scene scene;
  SimulationOptions simulation_options;  // as used (profile_bins filled in)
  RunOptions options;                    // progress callback cleared

  std::vector<Sample> samples;   // the full series, from the start of shear
  std::vector<io::SnapshotFrame> frames;  // RunOptions::frame_every_strain
  std::size_t steady_index = 0;  // first sample of the averaging window
  double steady_strain = 0;
  SteadyStart steady;            // detection details at the final check
  // false when the cap max_transient_strain + window_strain was hit before the
  // window completed after a detected steady start.
  bool steady_state_reached = false;
  bool stopped_on_target = false;  // ended at the window the SE targets asked for
  double target_window_strain = 0; // that window (0: no target, or no pilot yet)
  // Each target as judged on the final measurements (true when not set).
  bool target_mu_met = true;
  bool target_phi_met = true;

  Measurements measurements;     // over samples[steady_index, end)
  double wall_seconds = 0;       // preparation + shear
  double prepare_seconds = 0;
  std::int64_t steps = 0;
  std::int64_t neighbour_rebuilds = 0;
  std::vector<std::string> warnings;

  // The final state, for RunFile output (Simulation::Save). Null when the
  // result was not produced by RunSteadyShear.
  std::shared_ptr<const Simulation> simulation;
  // The loop's state after the last sample, for the run file's /loop, from
  // which `simulate --extend` goes on. Its samples and frames are left out:
  // they are `samples` and the first `loop_frames` of `frames` (the end frame
  // the run adds is not the loop's). elapsed_seconds = wall_seconds.
  RunLoopState final_loop;
  std::size_t loop_frames = 0;

  // RunControl::stop was raised: the run ended early at `interrupted_strain`
  // after a checkpoint; samples hold the series so far, nothing is analysed.
  bool interrupted = false;
  double interrupted_strain = 0;
  // ... during Prepare(): nothing was sheared and no checkpoint was written.
  bool interrupted_in_preparation = false;
  std::string warm_start;        // RunControl::warm_start_note when warm-started, else ""
  bool resumed = false;          // started from RunControl::resume_simulation
  double resumed_strain = 0;     // ... at this strain

  std::string Summary() const;  // a few readable lines
};

// SE targets: fewest effective samples the committed window must hold.
inline constexpr double kTargetEffectiveSamples = 20;

// The factor (>= 1) by which an averaging window must grow for `e` to reach
// SE <= target_se with >= min_effective effective samples, both taken to
// scale with the window (SE ~ W^-1/2, n_eff ~ W). target_se <= 0: 1.
double TargetWindowFactor(const Estimate& e, double target_se, double min_effective = kTargetEffectiveSamples);

// The window a pilot of `pilot_window` commits to: pilot x factor, and at
// least one increment past the pilot, so the reported SE is never the one
// that decided to stop. Stopping at the pilot (factor 1) reported the SE
// whose smallness stopped the run: on AR(1) a = 0.9, pilot 300 samples,
// target the exact SE of 100, 13% of runs stopped there and +-1.96 SE
// covered 0.924; one increment of 100 samples makes it 0.934 at 1.7% more
// samples (tests/dem/test_run_target.cpp).
double CommittedTargetWindow(double pilot_window, double factor, double increment);

// Checkpoints and interruption (all optional).
struct RunControl {
  // Checked between samples; when it is nonzero the run writes a checkpoint
  // and returns with RunResult::interrupted (e.g. a flag set by a signal handler).
  const volatile std::sig_atomic_t* stop = nullptr;
  // Write a checkpoint when this much wall time (s) / strain has passed since
  // the last one (0 = never); checked between samples, never before the first
  // sample of a session (Prepare() itself is not interruptible).
  double checkpoint_every_seconds = 0;
  double checkpoint_every_strain = 0;
  // Writes the checkpoint (atomically: temp file, then rename). Empty: no
  // checkpoints at all (stop still ends the run). An exception from it ends
  // the run, except for periodic checkpoints when `checkpoint_failed` is set:
  // it is told the message and the run goes on.
  std::function<void(const Simulation&, const RunLoopState&)> checkpoint;
  std::function<void(const std::string&)> checkpoint_failed;
  // Continue a run from a checkpoint instead of preparing a new one: a loaded
  // Simulation (Simulation::Load) and the loop state saved with it.
  std::shared_ptr<Simulation> resume_simulation;
  RunLoopState resume_state;
  // Start from this prepared Simulation (Simulation::WarmStart) instead of
  // Prepare(); warm_start_note says from what (recorded in the run file).
  std::shared_ptr<Simulation> start_simulation;
  std::string warm_start_note;
};

// The simulation options RunSteadyShear runs with (and records): profile_bins
// taken from run_options when it sets them, max_overlap resolved for the scene.
SimulationOptions SimulationOptionsAsUsed(const Scene& scene, const SimulationOptions& simulation_options,
                                          const RunOptions& run_options);

// Throws std::invalid_argument (bad scene or options, naming the field) and
// SimulationError (the flow blew up).
RunResult RunSteadyShear(const Scene& scene, const SimulationOptions& simulation_options,
                         const RunOptions& run_options);
RunResult RunSteadyShear(const Scene& scene, const SimulationOptions& simulation_options,
                         const RunOptions& run_options, const RunControl& control);

// The run loop's decisions replayed over a series, without a simulation:
// each sample from the first in turn, as RunSteadyShear takes it with
// options `o` (frames due, steady-state checks, the stopping rule). Over a
// run's own series it ends in that run's loop state; over it with a longer
// window it gives the state that longer run had at the same sample, from
// which it goes on (simulate --extend, app/workflow/extend_run.hpp).
struct LoopReplay {
  RunLoopState state;          // after the last sample taken (frames: none kept)
  std::size_t frames_due = 0;  // frames the loop kept over those samples
  // The sample at which the loop stops; samples.size() when it goes on.
  std::size_t stop_index = 0;
  bool stopped_on_target = false;  // ... at the window the SE targets asked for
};
// Throws std::invalid_argument when `samples` is empty or `o` is not valid.
LoopReplay ReplayRunLoop(const RunOptions& o, const std::vector<Sample>& samples);

// The analysis part of RunSteadyShear, for a series already in hand: detects
// the steady start and computes the measurements. `result.samples`,
// `result.scene` and `result.options` must be set.
void AnalyzeRun(RunResult& result);

}  // namespace granrheo::dem
