#pragma once
// The stability envelope: where the engine's runs blow up, and what the edges
// of the paper's range do. Two campaigns of short runs (RunSteadyShear):
//
//  - time-step scan: for each (K, C), steps_per_collision n from fine to
//    coarse until a run blows up (SimulationError, or measurements that are
//    not finite and physical). mu and phi at every stable n are compared with
//    the finest n by z = difference / combined SE;
//  - corners: scenes at the edges of the range, each of which must finish
//    with sane measurements or be refused with a reason.
//
// `granrheo stability` runs it and writes reports/stability.md (Markdown());
// tests/validation/test_envelope_stability.cpp checks the CI-sized envelope.
//
//   granrheo::workflow::StabilityOptions o;       // CI-sized defaults
//   auto envelope = granrheo::workflow::MapStabilityEnvelope(o);
//   std::cout << envelope.Markdown();

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "dem/scene.hpp"
#include "dem/steady_state.hpp"

namespace granrheo::workflow {

using dem::Estimate;
using dem::kMinStepsPerCollision;
using dem::Scene;

// One scene at an edge of the range.
struct StabilityCorner {
  std::string name;  // e.g. "C = 10, I = 5e-3 (clusters, shear bands)"
  double I = 0.1, C = 0, K = 1e-3;
};

// The corners: strong cohesion at low inertia, soft grains at high
// inertia, I above the paper's range, strong cohesion with stiff K = 1e-2.
std::vector<StabilityCorner> DefaultStabilityCorners();

struct StabilityOptions {
  int grains = 200;              // per run (the full report: 1000)
  double scan_I = 0.1;           // inertial number of the time-step scan
  double window_strain = 2.0;    // averaging window of every run
  double max_transient_strain = 3.0;
  std::vector<double> K = {1e-5, 1e-3, 1e-2};
  std::vector<double> C = {0, 10};
  // Scanned from the first (finest, the reference) to the last; the scan of
  // one (K, C) stops at the first n that blows up. Strictly decreasing, >= 1.
  std::vector<int> steps_per_collision = {100, 50, 20, 10, 7, 5, 4, 3, 2, 1};
  std::vector<StabilityCorner> corners = DefaultStabilityCorners();
  // A dt trend (TimeStepTrend) beyond this many SEs from zero is flagged.
  // The default scan makes 12 such tests (6 scenes x mu, phi): at 3 SE the
  // chance of any false flag is ~3%, at 2 SE it would be ~45%. The per-n z
  // against the reference is shown, not judged.
  double z_flag = 3.0;
  // Barostat step: after the preparation and one strain at P = 1, the target
  // becomes 1 + barostat_step for barostat_strain more (C = 0, at scan_I,
  // for each K). Reached: the first block (barostat_block strain) whose mean
  // syy is within barostat_band of the new P; settled: reached, the later
  // blocks' mean within half the band and their sd at most twice the sd of
  // blocks before the step.
  double barostat_step = 0.2;
  double barostat_strain = 4.0;
  double barostat_block = 0.25;
  double barostat_band = 0.05;
  // The margin asked of kMinStepsPerCollision over the largest n that blew up.
  double required_margin = 2.0;
  std::uint64_t seed = 1;
  // Seeds (seed, seed + 1, ...) of the runs with n >= kMinStepsPerCollision
  // that the dt trend is fitted through. One seed let a single unlucky run
  // flag a trend: at K = 1e-5, C = 0 (CI size, on an AMD EPYC VM) seed 1's
  // n = 10 run sat 2.8 SE low and the trend read z = -3.2, while seeds 2 and
  // 3 gave -0.74 and -0.76.
  int trend_seeds = 3;
  int threads = 1;
  // Told one line per finished run (may be empty).
  std::function<void(const std::string&)> progress;

  // True when valid; otherwise false, with "field: reason" for the first bad
  // field in *why (when why is not null).
  bool IsValid(std::string* why) const;
};

// How one run ended.
enum class ProbeStatus {
  kSteady,     // finished, steady state reached, measurements finite and sane
  kNotSteady,  // finished and sane, but the steady state was not reached in time
  kBlewUp,     // SimulationError, or measurements not finite / unphysical
  kRefused,    // the scene was refused before running (std::invalid_argument)
};
const char* ProbeStatusName(ProbeStatus s);  // "steady", "not steady", "blew up", "refused"

struct ProbeOutcome {
  ProbeStatus status = ProbeStatus::kRefused;
  std::string reason;  // the error or the failed sanity check; warnings otherwise
  Estimate mu, phi, Z;
  double kinetic_energy = 0;  // mean peculiar kinetic energy per grain
  double max_overlap = 0;     // mean over the window of the largest overlap / d
  bool banded = false;
  double wall_seconds = 0;
  bool finished() const { return status == ProbeStatus::kSteady || status == ProbeStatus::kNotSteady; }
};

// Runs one scene with `options`' run settings and classifies the outcome;
// never throws for a bad scene or a blow-up (those are outcomes).
ProbeOutcome ProbeScene(const Scene& scene, const StabilityOptions& options, int min_steps_per_collision = 1);

struct TimeStepProbe {
  int steps_per_collision = 0;
  ProbeOutcome outcome;
  double z_mu = 0, z_phi = 0;  // against the reference (finest n); 0 for it
};

// A weighted straight line through one quantity against dt/t_c = 1/n over
// the finished runs with n >= kMinStepsPerCollision: the shift of the
// measurement at n from its dt -> 0 limit is slope / n. Pooling every run
// keeps one unlucky reference run from flagging all the others. SEs are from
// the fit's covariance, scaled by chi^2/dof when that exceeds 1.
struct TimeStepTrend {
  int points = 0;            // runs in the fit; < 3: no trend
  double slope = 0, slope_se = 0;
  // Of slope / slope_se: Welch-Satterthwaite over the runs' SE dof
  // (SeDegreesOfFreedom), or points - 2 when the SE was scaled by chi^2/dof.
  double dof = std::numeric_limits<double>::infinity();
  double ShiftAt(int n) const { return slope / n; }
  double ShiftSeAt(int n) const { return slope_se / n; }
  // The normal deviate with the tail probability of t = slope / slope_se on
  // dof, so that z_flag reads on the usual scale whatever the dof.
  double z() const;
};

struct TimeStepScan {
  double K = 0, C = 0;
  std::vector<TimeStepProbe> probes;  // in scan order
  // The other trend seeds' runs at the finished n >= kMinStepsPerCollision.
  std::vector<TimeStepProbe> trend_replicas;
  TimeStepTrend mu_trend, phi_trend;
  int largest_unstable = 0;  // largest n that blew up; 0 = none in the scan
  int smallest_stable = 0;   // smallest n that finished (of those above any blow-up)
  // kMinStepsPerCollision / largest_unstable (infinite when nothing blew up).
  double margin() const;
};

// The response of the barostat to a step change of the target pressure.
struct BarostatStepResponse {
  double K = 0;
  double pressure = 0;                 // the new target (the old one is 1)
  std::vector<double> block_strain;    // end of each block, strain since the step
  std::vector<double> block_syy;       // mean syy / new P over each block
  std::vector<double> before_syy;      // block means of syy at P = 1 before the step
  bool settled = false;
  double settle_strain = 0;            // end of the first block within the band (0: never)
  double mean_after = 0, sd_after = 0; // of the block means after that block
  double sd_before = 0;                // of before_syy
  std::string error;                   // a blow-up or refusal; empty when the run finished
};

struct CornerOutcome {
  StabilityCorner corner;
  ProbeOutcome outcome;
};

struct StabilityEnvelope {
  StabilityOptions options;  // progress cleared
  std::vector<TimeStepScan> scans;
  std::vector<CornerOutcome> corners;
  std::vector<BarostatStepResponse> barostat;
  double wall_seconds = 0;

  // The verdicts the report states (and the test checks):
  //  - every scan's margin >= options.required_margin;
  //  - every n >= kMinStepsPerCollision finished, and the trend of mu and phi
  //    with dt over them is within z_flag of zero;
  //  - every corner finished sane or was refused (none blew up);
  //  - every barostat step reached the new P and stayed there.
  // One line per failure; empty when all hold.
  std::vector<std::string> Failures() const;

  // reports/stability.md: settings, the dt limit against K and C, the
  // per-n tables, and each corner's outcome.
  std::string Markdown(const std::string& command_line, const std::string& version) const;
};

// Throws std::invalid_argument (the reason) when !options.IsValid().
StabilityEnvelope MapStabilityEnvelope(const StabilityOptions& options);

}  // namespace granrheo::workflow
