#include "dem/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "dem/field_error.hpp"

namespace granrheo::dem {

namespace {

// Below this many effective samples (var / SE^2) the SE itself is uncertain
// by more than ~30% whatever the estimator: the run says so.
constexpr double kFewEffectiveSamples = 10;

bool MuTargetMet(const Estimate& mu, const RunOptions& o) {
  return o.target_mu_rel_se <= 0 || (mu.effective_samples >= kFewEffectiveSamples && mu.mean != 0 &&
                                     std::abs(mu.se / mu.mean) <= o.target_mu_rel_se);
}
bool PhiTargetMet(const Estimate& phi, const RunOptions& o) {
  return o.target_phi_se <= 0 || (phi.effective_samples >= kFewEffectiveSamples && phi.se <= o.target_phi_se);
}
bool AnyTarget(const RunOptions& o) { return o.target_mu_rel_se > 0 || o.target_phi_se > 0; }

// The window every set target asks for, from the pilot samples[start, end).
double TargetWindow(const std::vector<Sample>& s, std::size_t start, double pilot_window, const RunOptions& o) {
  double factor = 1;
  if (o.target_mu_rel_se > 0) {
    const Estimate mu = MuEstimate(s, start, s.size(), o.blocking);
    factor = std::max(factor, TargetWindowFactor(mu, o.target_mu_rel_se * std::abs(mu.mean)));
  }
  if (o.target_phi_se > 0)
    factor = std::max(factor, TargetWindowFactor(FieldEstimate(s, start, s.size(), &Sample::phi, o.blocking),
                                                 o.target_phi_se));
  return CommittedTargetWindow(pilot_window, factor, o.check_strain);
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string Pm(const char* name, const Estimate& e) {
  char buf[200];
  if (!std::isfinite(e.se)) {
    std::snprintf(buf, sizeof buf, "%-8s %.5g (not measured)", name, e.mean);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%-8s %.5g +- %.2g (95%%: +- %.2g, t on %.3g dof; n_eff %.0f)%s", name, e.mean,
                e.se, Interval95(e), SeDegreesOfFreedom(e), e.effective_samples,
                ShortWindow(e) ? " SHORT WINDOW: the SE is a rough guess"
                : e.effective_samples >= kFewEffectiveSamples ? ""
                                                              : " (few independent samples: SE uncertain)");
  return buf;
}

// Whether a frame is due at the series' latest sample: a multiple of
// frame_every_strain reached (strain counted from the start of shear, as the
// samples'). Moves next_frame past it.
bool FrameDue(const RunOptions& o, RunLoopState& st) {
  if (!(o.frame_every_strain > 0)) return false;
  const double strain = st.samples.back().strain - st.base_strain;
  if (strain < st.next_frame - 0.5 * o.sample_strain) return false;
  while (st.next_frame <= strain + 0.5 * o.sample_strain) st.next_frame += o.frame_every_strain;
  return true;
}

void KeepFrameIfDue(const Simulation& sim, const RunOptions& o, RunLoopState& st) {
  if (FrameDue(o, st)) st.frames.push_back(io::CaptureFrame(sim.engine(), sim.strain(), sim.time()));
}

// The loop state at a run's first sample (st.samples holds it alone).
void StartLoop(const RunOptions& o, RunLoopState& st) {
  st.base_strain = st.samples.front().strain;  // 0 after Prepare()
  st.next_check = st.base_strain + o.check_strain;
  st.planned = st.base_strain + std::max(o.steady.min_transient_strain, 0.0) + o.window_strain;
  st.steady_strain = o.steady.min_transient_strain;
  st.next_frame = 0;
}

// Fewest samples before the steady start is first detected.
std::size_t MinForMser(const RunOptions& o) { return 4 * static_cast<std::size_t>(std::max(1, o.steady.batch_size)); }

}  // namespace

double CommittedTargetWindow(double pilot_window, double factor, double increment) {
  return std::max(pilot_window * std::max(1.0, factor), pilot_window + increment);
}

double TargetWindowFactor(const Estimate& e, double target_se, double min_effective) {
  if (!(target_se > 0)) return 1.0;
  double f = 1.0;
  if (e.se > 0) f = std::max(f, (e.se / target_se) * (e.se / target_se));
  if (e.effective_samples > 0) f = std::max(f, min_effective / e.effective_samples);
  return std::isfinite(f) ? f : 1.0;
}

bool RunOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  if (!(sample_strain > 0) || !std::isfinite(sample_strain))
    return fail(FieldError("sample_strain", sample_strain, "must be > 0"));
  if (!(window_strain > 0) || !std::isfinite(window_strain))
    return fail(FieldError("window_strain", window_strain, "must be > 0"));
  // Blocking needs 2 * min_blocks samples in the window.
  if (window_strain / sample_strain < 2.0 * blocking.min_blocks)
    return fail(FieldError("window_strain", window_strain,
                           "holds too few samples for block averaging (need >= 2 * min_blocks samples)"));
  if (!(max_transient_strain >= 0) || !std::isfinite(max_transient_strain))
    return fail(FieldError("max_transient_strain", max_transient_strain, "must be >= 0"));
  if (!(target_mu_rel_se >= 0) || !std::isfinite(target_mu_rel_se))
    return fail(FieldError("target_mu_rel_se", target_mu_rel_se, "must be >= 0 (0 = off)"));
  if (!(target_phi_se >= 0) || !std::isfinite(target_phi_se))
    return fail(FieldError("target_phi_se", target_phi_se, "must be >= 0 (0 = off)"));
  if (!(min_window_strain > 0) || !std::isfinite(min_window_strain))
    return fail(FieldError("min_window_strain", min_window_strain, "must be > 0"));
  if (!(check_strain > 0) || !std::isfinite(check_strain))
    return fail(FieldError("check_strain", check_strain, "must be > 0"));
  if (!(frame_every_strain >= 0) || !std::isfinite(frame_every_strain))
    return fail(FieldError("frame_every_strain", frame_every_strain, "must be >= 0 (0 = no frames)"));
  if (profile_bins < 0) return fail(FieldError("profile_bins", profile_bins, "must be >= 0"));
  if (!(steady.min_transient_strain >= 0))
    return fail(FieldError("steady.min_transient_strain", steady.min_transient_strain, "must be >= 0"));
  if (!(steady.transient_safety_factor >= 1))
    return fail(FieldError("steady.transient_safety_factor", steady.transient_safety_factor, "must be >= 1"));
  return true;
}

void AnalyzeRun(RunResult& r) {
  const auto& s = r.samples;
  const auto& o = r.options;
  r.steady = DetectSteadyStart(s, o.steady);
  r.steady_index = std::min(r.steady.index, s.size() ? s.size() - 1 : 0);
  r.steady_strain = s.empty() ? 0.0 : s[r.steady_index].strain;
  const double window = s.empty() ? 0.0 : s.back().strain - r.steady_strain;
  // Half a sample of slack: Advance() takes whole time steps.
  const bool complete = window >= o.window_strain - 0.5 * o.sample_strain;
  r.steady_state_reached = complete || r.stopped_on_target;
  std::size_t start = r.steady_index;
  // Never average fewer samples than blocking needs, even when not steady.
  const std::size_t need = 2 * static_cast<std::size_t>(o.blocking.min_blocks);
  if (s.size() - start < need) start = s.size() >= need ? s.size() - need : 0;
  r.measurements = ComputeMeasurements(r.scene, s, start, s.size(), o.blocking, o.banding);

  r.warnings.clear();
  if (!r.steady_state_reached) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "steady state not reached within max_transient_strain = %g: averaged over "
                  "strain %.3g instead of %g",
                  o.max_transient_strain, r.measurements.window_strain, o.window_strain);
    r.warnings.push_back(buf);
  }
  if (r.measurements.banded) r.warnings.push_back("velocity profile flagged as banded (inhomogeneous)");
  r.target_mu_met = MuTargetMet(r.measurements.mu, o);
  r.target_phi_met = PhiTargetMet(r.measurements.phi, o);
  if (!r.target_mu_met)
    r.warnings.push_back("target SE(mu)/mu <= " + std::to_string(o.target_mu_rel_se) + " not met");
  if (!r.target_phi_met) r.warnings.push_back("target SE(phi) <= " + std::to_string(o.target_phi_se) + " not met");
  if (const auto shorts = ShortWindowQuantities(r.measurements); !shorts.empty()) {
    std::string names;
    for (const auto& q : shorts) names += (names.empty() ? "" : ", ") + q;
    r.warnings.push_back("short window: " + names +
                         " vary too slowly for the window (fewer than ~4 effective samples); their SEs are rough "
                         "guesses (run longer)");
  }
  if (r.measurements.mu.effective_samples < kFewEffectiveSamples)
    r.warnings.push_back("mu: the window holds fewer than " + std::to_string(int(kFewEffectiveSamples)) +
                         " effective samples; its SE is uncertain (run longer)");
}

SimulationOptions SimulationOptionsAsUsed(const Scene& scene, const SimulationOptions& simulation_options,
                                          const RunOptions& run_options) {
  SimulationOptions used = simulation_options;
  if (run_options.profile_bins > 0) used.profile_bins = run_options.profile_bins;
  used.max_overlap = used.MaxOverlapFor(scene);
  return used;
}

RunResult RunSteadyShear(const Scene& scene, const SimulationOptions& simulation_options,
                         const RunOptions& run_options) {
  return RunSteadyShear(scene, simulation_options, run_options, RunControl{});
}

namespace {

using Clock = std::chrono::steady_clock;

// The run's timing and checkpoint bookkeeping across the loop.
struct RunClock {
  Clock::time_point t0, t_shear, last_checkpoint_time;
  double earlier_seconds = 0;  // wall time of earlier sessions of this run
  double session_start_strain = 0, last_checkpoint_strain = 0;
};

// The simulation a run starts from: the checkpoint's (resume), the donor's
// (warm start) or a fresh preparation, and the loop state at its first
// sample. nullptr when a signal stopped the preparation (r says so).
std::shared_ptr<Simulation> StartRun(const Scene& scene, const RunControl& control, RunResult& r, RunLoopState& st,
                                     RunClock& clock) {
  const RunOptions& o = r.options;
  std::shared_ptr<Simulation> sim;
  if (control.resume_simulation) {
    sim = control.resume_simulation;
    if (!sim->prepared()) throw std::invalid_argument("RunSteadyShear: resume_simulation is not loaded");
    st = control.resume_state;
    if (st.samples.empty()) throw std::invalid_argument("RunSteadyShear: resume_state holds no samples");
    clock.earlier_seconds = st.elapsed_seconds;
    r.prepare_seconds = st.prepare_seconds;
    r.resumed = true;
    r.resumed_strain = st.samples.back().strain - st.base_strain;
    r.warm_start = control.warm_start_note;  // a warm-started run resumed
    return sim;
  }
  if (control.start_simulation) {
    sim = control.start_simulation;
    if (!sim->prepared()) throw std::invalid_argument("RunSteadyShear: start_simulation is not prepared");
    r.warm_start = control.warm_start_note.empty() ? "warm start" : control.warm_start_note;
  } else {
    sim = std::make_shared<Simulation>(scene, r.simulation_options);
    if (!sim->Prepare(control.stop)) {
      r.interrupted = r.interrupted_in_preparation = true;
      r.wall_seconds = r.prepare_seconds = Seconds(clock.t0);
      return nullptr;
    }
  }
  r.prepare_seconds = Seconds(clock.t0);
  st.prepare_seconds = r.prepare_seconds;
  const std::size_t expected =
      static_cast<std::size_t>((o.window_strain + 2 * o.steady.min_transient_strain) / o.sample_strain) + 2;
  st.samples.reserve(expected);
  st.samples.push_back(sim->Observe());
  StartLoop(o, st);
  KeepFrameIfDue(*sim, o, st);
  return sim;
}

// Top of the loop, where `sim` and `st` are the whole state of the run: a
// checkpoint when one is due or a signal came. Returns whether to stop.
bool CheckpointOrStop(const RunControl& control, const Simulation& sim, RunLoopState& st, RunClock& clock,
                      RunResult& r) {
  const double strain = st.samples.back().strain - st.base_strain;
  const bool stop = control.stop && *control.stop != 0;
  const bool due_time =
      control.checkpoint_every_seconds > 0 && Seconds(clock.last_checkpoint_time) >= control.checkpoint_every_seconds;
  const bool due_strain = control.checkpoint_every_strain > 0 &&
                          strain - clock.last_checkpoint_strain >= control.checkpoint_every_strain - 1e-12;
  if (control.checkpoint && (stop || ((due_time || due_strain) && strain > clock.session_start_strain))) {
    st.elapsed_seconds = clock.earlier_seconds + Seconds(clock.t0);
    try {
      control.checkpoint(sim, st);
    } catch (const std::exception& e) {
      if (stop || !control.checkpoint_failed) throw;
      control.checkpoint_failed(e.what());
    }
    clock.last_checkpoint_time = Clock::now();
    clock.last_checkpoint_strain = strain;
  }
  if (stop) {
    r.interrupted = true;
    r.interrupted_strain = strain;
  }
  return stop;
}

// Re-detects the steady start when due and decides whether the window is
// complete: the full window, the committed SE-target window, or the cap.
bool WindowComplete(const RunOptions& o, double strain, std::size_t min_for_mser, RunLoopState& st, RunResult& r) {
  const auto& samples = st.samples;
  const double cap = o.max_transient_strain + o.window_strain;
  const bool at_cap = strain >= cap - 0.5 * o.sample_strain;
  if (!((strain >= st.next_check || strain >= st.planned - 0.5 * o.sample_strain || at_cap) &&
        samples.size() >= min_for_mser))
    return false;
  st.next_check = strain + o.check_strain;
  const SteadyStart ss = DetectSteadyStart(samples, o.steady);
  st.steady_strain = ss.index < samples.size() ? samples[ss.index].strain - st.base_strain : strain;
  st.planned = std::min(cap, st.steady_strain + o.window_strain);
  const double window = strain - st.steady_strain;
  if (ss.index < samples.size() && window >= o.window_strain - 0.5 * o.sample_strain) return true;
  if (AnyTarget(o) && window >= o.min_window_strain &&
      samples.size() - ss.index >= 2 * static_cast<std::size_t>(o.blocking.min_blocks)) {
    if (st.target_window <= 0) st.target_window = TargetWindow(samples, ss.index, window, o);
    st.planned = std::min(st.planned, st.steady_strain + st.target_window);
    if (window >= st.target_window - 0.5 * o.sample_strain) {
      r.stopped_on_target = true;
      return true;
    }
  }
  return at_cap;
}

void ReportProgress(const RunOptions& run_options, double strain, const Simulation& sim, const RunLoopState& st,
                    const RunClock& clock) {
  if (!run_options.progress) return;
  RunProgress p;
  p.sample = &st.samples.back();
  p.steps = sim.steps();
  p.neighbour_rebuilds = sim.neighbour_rebuilds();
  p.strain = strain;
  p.planned_strain = st.planned;
  p.steady_strain = st.steady_strain;
  p.elapsed_seconds = clock.earlier_seconds + Seconds(clock.t0);
  const double rate = (strain - clock.session_start_strain) / std::max(1e-9, Seconds(clock.t_shear));
  p.eta_seconds = strain > clock.session_start_strain ? (st.planned - strain) / rate : -1.0;
  run_options.progress(p);
}

// The last frame, the series and frames into the result, the analysis.
void FinishRun(std::shared_ptr<Simulation> sim, RunLoopState& st, const RunClock& clock, RunResult& r) {
  const RunOptions& o = r.options;
  r.loop_frames = st.frames.size();  // the end frame below is not the loop's
  if (!r.interrupted && o.frame_every_strain > 0 && (st.frames.empty() || st.frames.back().strain != sim->strain()))
    st.frames.push_back(io::CaptureFrame(sim->engine(), sim->strain(), sim->time()));
  r.target_window_strain = st.target_window;
  r.samples = std::move(st.samples);
  r.frames = std::move(st.frames);
  if (!r.interrupted) AnalyzeRun(r);
  r.wall_seconds = clock.earlier_seconds + Seconds(clock.t0);
  st.samples.clear();
  st.frames.clear();
  r.final_loop = std::move(st);
  r.final_loop.elapsed_seconds = r.wall_seconds;
  r.steps = sim->steps();
  r.neighbour_rebuilds = sim->neighbour_rebuilds();
  r.simulation = std::move(sim);
}

}  // namespace

// Start, then sample by sample: checkpoint or stop, advance, observe, test
// the window, report progress; then finish. The loop state lives in `st`
// (samples moved into r at the end), so that a checkpoint can be taken at
// the top of any iteration.
RunResult RunSteadyShear(const Scene& scene, const SimulationOptions& simulation_options,
                         const RunOptions& run_options, const RunControl& control) {
  if (std::string why; !simulation_options.IsValid(scene, &why)) throw std::invalid_argument(why);
  if (std::string why; !run_options.IsValid(&why)) throw std::invalid_argument(why);
  RunClock clock;
  clock.t0 = Clock::now();
  RunResult r;
  r.scene = scene;
  r.options = run_options;
  r.options.progress = nullptr;
  r.simulation_options = SimulationOptionsAsUsed(scene, simulation_options, run_options);
  const RunOptions& o = r.options;

  RunLoopState st;
  std::shared_ptr<Simulation> sim = StartRun(scene, control, r, st, clock);
  if (!sim) return r;
  clock.t_shear = Clock::now();
  clock.session_start_strain = st.samples.back().strain - st.base_strain;
  clock.last_checkpoint_time = r.resumed ? clock.t_shear : clock.t0;
  clock.last_checkpoint_strain = clock.session_start_strain;
  const std::size_t min_for_mser = MinForMser(o);
  for (;;) {
    if (CheckpointOrStop(control, *sim, st, clock, r)) break;
    sim->Advance(o.sample_strain);
    st.samples.push_back(sim->Observe());
    KeepFrameIfDue(*sim, o, st);
    const double strain = st.samples.back().strain - st.base_strain;
    if (WindowComplete(o, strain, min_for_mser, st, r)) break;
    ReportProgress(run_options, strain, *sim, st, clock);
  }
  FinishRun(std::move(sim), st, clock, r);
  return r;
}

LoopReplay ReplayRunLoop(const RunOptions& o, const std::vector<Sample>& samples) {
  if (samples.empty()) throw std::invalid_argument("ReplayRunLoop: no samples");
  if (std::string why; !o.IsValid(&why)) throw std::invalid_argument(why);
  LoopReplay out;
  RunLoopState& st = out.state;
  st.samples.reserve(samples.size());
  st.samples.push_back(samples.front());
  StartLoop(o, st);
  out.frames_due += FrameDue(o, st);
  const std::size_t min_for_mser = MinForMser(o);
  RunResult scratch;  // WindowComplete's stopped_on_target
  for (std::size_t k = 1; k < samples.size(); ++k) {
    st.samples.push_back(samples[k]);
    out.frames_due += FrameDue(o, st);
    if (WindowComplete(o, st.samples.back().strain - st.base_strain, min_for_mser, st, scratch)) {
      out.stop_index = k;
      out.stopped_on_target = scratch.stopped_on_target;
      return out;
    }
  }
  out.stop_index = samples.size();
  return out;
}

std::string RunResult::Summary() const {
  const auto& m = measurements;
  std::ostringstream out;
  char buf[256];
  std::snprintf(buf, sizeof buf, "steady shear: I = %g, C = %g, K = %g (W = %.3g), %d grains, seed %llu\n",
                scene.I, scene.C, scene.K, m.W, scene.grains,
                static_cast<unsigned long long>(scene.seed));
  out << buf;
  if (!warm_start.empty()) out << "  " << warm_start << "\n";
  std::snprintf(buf, sizeof buf,
                "steady from strain %.3g (MSER x %.3g, min %.3g); averaged %zu samples over strain %.3g%s%s\n",
                steady_strain, options.steady.transient_safety_factor, options.steady.min_transient_strain,
                m.samples, m.window_strain, stopped_on_target ? " (the window the SE targets asked for)" : "",
                steady_state_reached ? "" : " (NOT STEADY)");
  out << buf;
  if (options.target_mu_rel_se > 0 || options.target_phi_se > 0) {
    std::snprintf(buf, sizeof buf,
                  "SE targets: window %.3g strain committed after a pilot of %g (each SE scaled to its target, "
                  ">= %.0f effective samples)\n",
                  target_window_strain, options.min_window_strain, kTargetEffectiveSamples);
    out << buf;
  }
  if (options.target_mu_rel_se > 0) {
    std::snprintf(buf, sizeof buf, "target SE(mu)/mu <= %g: %.3g, %s\n", options.target_mu_rel_se,
                  m.mu.mean != 0 ? std::abs(m.mu.se / m.mu.mean) : INFINITY, target_mu_met ? "met" : "NOT MET");
    out << buf;
  }
  if (options.target_phi_se > 0) {
    std::snprintf(buf, sizeof buf, "target SE(phi) <= %g: %.3g, %s\n", options.target_phi_se, m.phi.se,
                  target_phi_met ? "met" : "NOT MET");
    out << buf;
  }
  out << "  " << Pm("mu", m.mu) << "\n";
  out << "  " << Pm("phi", m.phi) << "\n";
  out << "  " << Pm("Z", m.Z) << "\n";
  out << "  " << Pm("nc", m.nc) << "\n";
  out << "  " << Pm("syy", m.syy) << "\n";
  out << "  " << Pm("F", m.F) << "\n";
  out << "  " << Pm("corr", m.corr) << "\n";
  out << "  " << Pm("alpha_l", m.alpha_l) << "\n";
  out << "  " << Pm("A", m.A) << "\n";
  if (std::isfinite(m.A_filtered.mean)) out << "  " << Pm("A_filt", m.A_filtered) << "  (rigid-grain A)\n";
  std::snprintf(buf, sizeof buf, "  mu = beta F: residual %.3g +- %.2g (relative %.2g)\n",
                m.identity_residual.mean, m.identity_residual.se, m.identity_relative);
  out << buf;
  if (m.profile_measured) {
    std::snprintf(buf, sizeof buf,
                  "  velocity profile (%zu slabs): max deviation from linear %.3g (%.1f SE) -> %s\n",
                  m.profile.size(), m.profile_max_deviation, m.profile_max_z,
                  m.banded ? "BANDED" : "homogeneous");
  } else {
    std::snprintf(buf, sizeof buf, "  velocity profile: not measured (profile_bins = 0)\n");
  }
  out << buf;
  if (wall_seconds > 0) {
    std::snprintf(buf, sizeof buf, "  wall time %.1f s (preparation %.1f s), %lld steps, %lld neighbour rebuilds\n",
                  wall_seconds, prepare_seconds, static_cast<long long>(steps),
                  static_cast<long long>(neighbour_rebuilds));
    out << buf;
  }
  for (const auto& w : warnings) out << "  warning: " << w << "\n";
  return out.str();
}

}  // namespace granrheo::dem
