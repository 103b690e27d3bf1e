#include "app/workflow/stability.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>


#include "common/format.hpp"
#include "dem/engine.hpp"
#include "fitting/statistics.hpp"
#include "dem/run.hpp"
#include "dem/simulation.hpp"

namespace granrheo::workflow {

using dem::Engine;
using dem::Measurements;
using dem::RunOptions;
using dem::RunResult;
using dem::RunSteadyShear;
using dem::Simulation;
using dem::SimulationError;
using dem::SimulationOptions;
namespace {

// The default step's n (dem::Scene), which the report's shift and margin are about.
int DefaultSteps() { return Scene{}.steps_per_collision; }

// "100 → 20": the reference and the default, as the report's headers name them.
std::string ShiftHeader(const StabilityOptions& o) {
  return std::to_string(o.steps_per_collision.front()) + " → " + std::to_string(DefaultSteps());
}

// Bounds of a physical steady shear of 2D disks at P = 1: a solid fraction
// between a loose gas and beyond any disk packing is a blow-up, as is a
// friction coefficient or coordination no granular flow has.
constexpr double kPhiLow = 0.3, kPhiHigh = 0.95;
constexpr double kMuLow = -0.05, kMuHigh = 5.0;
constexpr double kZHigh = 8.0;

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Empty when the measurements are finite and physical; else what is not.
std::string InsaneMeasurement(const Measurements& m) {
  char buf[160];
  for (const auto& [name, e] : {std::pair<const char*, const Estimate&>{"mu", m.mu}, {"phi", m.phi},
                                {"Z", m.Z}, {"kinetic_energy", m.kinetic_energy}}) {
    if (!std::isfinite(e.mean) || !std::isfinite(e.se)) {
      std::snprintf(buf, sizeof buf, "%s is not finite (%g +- %g)", name, e.mean, e.se);
      return buf;
    }
  }
  if (!(m.phi.mean > kPhiLow && m.phi.mean < kPhiHigh)) {
    std::snprintf(buf, sizeof buf, "phi = %.4g outside (%g, %g)", m.phi.mean, kPhiLow, kPhiHigh);
    return buf;
  }
  if (!(m.mu.mean > kMuLow && m.mu.mean < kMuHigh)) {
    std::snprintf(buf, sizeof buf, "mu = %.4g outside (%g, %g)", m.mu.mean, kMuLow, kMuHigh);
    return buf;
  }
  if (!(m.Z.mean >= 0 && m.Z.mean < kZHigh)) {
    std::snprintf(buf, sizeof buf, "Z = %.4g outside [0, %g)", m.Z.mean, kZHigh);
    return buf;
  }
  return {};
}

double Z(const Estimate& a, const Estimate& b) {
  const double se = std::hypot(a.se, b.se);
  return se > 0 ? (a.mean - b.mean) / se : 0.0;
}

// "mean ± se", both with `digits` after the point (appends: GCC 12's false
// -Wrestrict on string + string when inlined).
std::string Pm(const Estimate& e, int digits = 4) {
  std::string s = format::Fixed(e.mean, digits);
  s += " ± ";
  s += format::Fixed(e.se, digits);
  return s;
}

std::string OneLine(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (c == '\n' || c == '|') c = ' ';
  return out;
}

// Every run of the envelope: the scene's defaults at (I, C, K), the
// campaign's size and seed.
Scene SceneAt(double I, double C, double K, const StabilityOptions& o) {
  Scene scene;
  scene.I = I;
  scene.C = C;
  scene.K = K;
  scene.grains = o.grains;
  scene.seed = o.seed;
  return scene;
}

// Weighted least squares of y = a + b / n over the finished probes with
// n >= kMinStepsPerCollision.
TimeStepTrend FitTrend(const std::vector<TimeStepProbe>& probes, Estimate ProbeOutcome::*q) {
  double sw = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
  std::vector<std::pair<double, const Estimate*>> pts;
  for (const TimeStepProbe& p : probes) {
    const Estimate& e = p.outcome.*q;
    if (!p.outcome.finished() || p.steps_per_collision < kMinStepsPerCollision || !(e.se > 0)) continue;
    const double x = 1.0 / p.steps_per_collision, w = 1.0 / (e.se * e.se);
    sw += w, sx += w * x, sxx += w * x * x, sy += w * e.mean, sxy += w * x * e.mean;
    pts.emplace_back(x, &e);
  }
  TimeStepTrend t;
  t.points = static_cast<int>(pts.size());
  const double det = sw * sxx - sx * sx;
  if (t.points < 3 || !(det > 0)) return t;
  t.slope = (sw * sxy - sx * sy) / det;
  const double a = (sxx * sy - sx * sxy) / det;
  double chi2 = 0;
  for (const auto& [x, e] : pts) chi2 += std::pow((e->mean - a - t.slope * x) / e->se, 2);
  const bool scaled = chi2 / (t.points - 2) > 1;
  t.slope_se = std::sqrt(sw / det * std::max(1.0, chi2 / (t.points - 2)));
  // slope = sum c_i y_i, c_i = w_i (sw x_i - sx) / det: var = sum c_i^2 se_i^2,
  // each term on its run's SE dof.
  double v = 0, v2_nu = 0;
  for (const auto& [x, e] : pts) {
    const double c = (sw * x - sx) / det / (e->se * e->se), vi = c * c * e->se * e->se;
    v += vi;
    v2_nu += vi * vi / SeDegreesOfFreedom(*e);
  }
  t.dof = scaled ? t.points - 2.0 : (v2_nu > 0 ? v * v / v2_nu : std::numeric_limits<double>::infinity());
  return t;
}

// The trend's other seeds, at every n >= kMinStepsPerCollision that finished.
void RunTrendReplicas(TimeStepScan& scan, double K, double C, const StabilityOptions& o) {
  for (int r = 1; r < o.trend_seeds; ++r)
    for (const TimeStepProbe& first : scan.probes) {
      if (!first.outcome.finished() || first.steps_per_collision < kMinStepsPerCollision) continue;
      StabilityOptions so = o;
      so.seed = o.seed + r;
      Scene scene = SceneAt(o.scan_I, C, K, so);
      scene.steps_per_collision = first.steps_per_collision;
      TimeStepProbe p;
      p.steps_per_collision = first.steps_per_collision;
      p.outcome = ProbeScene(scene, so);
      if (o.progress)
        o.progress("stability: K = " + format::Sig(K) + ", C = " + format::Sig(C) + ", n = " +
                   std::to_string(p.steps_per_collision) + ", trend seed " + std::to_string(so.seed) + ": " +
                   ProbeStatusName(p.outcome.status));
      scan.trend_replicas.push_back(std::move(p));
    }
}

TimeStepScan ScanTimeStep(double K, double C, const StabilityOptions& o) {
  TimeStepScan scan;
  scan.K = K;
  scan.C = C;
  for (const int n : o.steps_per_collision) {
    Scene scene = SceneAt(o.scan_I, C, K, o);
    scene.steps_per_collision = n;
    TimeStepProbe p;
    p.steps_per_collision = n;
    p.outcome = ProbeScene(scene, o);
    const ProbeOutcome& ref = scan.probes.empty() ? p.outcome : scan.probes.front().outcome;
    if (!scan.probes.empty() && p.outcome.finished() && ref.finished()) {
      p.z_mu = Z(p.outcome.mu, ref.mu);
      p.z_phi = Z(p.outcome.phi, ref.phi);
    }
    if (o.progress) {
      char buf[240];
      std::snprintf(buf, sizeof buf, "stability: K = %g, C = %g, n = %d: %s (%.1f s)", K, C, n,
                    ProbeStatusName(p.outcome.status), p.outcome.wall_seconds);
      std::string line = buf;
      if (p.outcome.finished()) {
        std::snprintf(buf, sizeof buf, ", mu %.4f, phi %.4f", p.outcome.mu.mean, p.outcome.phi.mean);
        line += buf;
      } else {
        line += ": " + p.outcome.reason;
      }
      o.progress(line);
    }
    const ProbeStatus status = p.outcome.status;
    if (p.outcome.finished()) scan.smallest_stable = n;
    scan.probes.push_back(std::move(p));
    if (status == ProbeStatus::kBlewUp) {
      scan.largest_unstable = n;
      break;  // coarser steps only blow up sooner
    }
    if (status == ProbeStatus::kRefused) break;  // the scene itself is refused: so is every n
  }
  RunTrendReplicas(scan, K, C, o);
  std::vector<TimeStepProbe> all = scan.probes;
  all.insert(all.end(), scan.trend_replicas.begin(), scan.trend_replicas.end());
  scan.mu_trend = FitTrend(all, &ProbeOutcome::mu);
  scan.phi_trend = FitTrend(all, &ProbeOutcome::phi);
  return scan;
}

double SampleSd(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double m = 0, s2 = 0;
  for (double x : v) m += x / v.size();
  for (double x : v) s2 += (x - m) * (x - m);
  return std::sqrt(s2 / (v.size() - 1));
}

// Prepare at P = 1, shear one strain, then step the target to 1 + step and
// record block means of the syy the barostat acts on (every step).
BarostatStepResponse StepPressure(double K, const StabilityOptions& o) {
  BarostatStepResponse r;
  r.K = K;
  r.pressure = 1 + o.barostat_step;
  try {
    const Scene scene = SceneAt(o.scan_I, 0, K, o);
    SimulationOptions sim;
    sim.threads = o.threads;
    Simulation s(scene, sim);
    s.Prepare();
    s.Advance(1.0);
    Engine e = s.engine();
    e.SetBarostat(true);
    const double strain_per_step = e.config().shear_rate * e.config().dt;
    const auto per_block = static_cast<std::int64_t>(std::ceil(o.barostat_block / strain_per_step));
    const int blocks = static_cast<int>(std::ceil(o.barostat_strain / o.barostat_block));
    auto block_mean = [&] {
      double sum = 0;
      for (std::int64_t k = 0; k < per_block; ++k) {
        e.Step();
        sum += e.barostat_syy();
      }
      return sum / per_block;
    };
    // The blocks' own noise, at P = 1 before the step: half as many blocks.
    for (int b = 0; b < std::max(4, blocks / 2); ++b) r.before_syy.push_back(block_mean());
    e.mutable_config().barostat_law.pressure = r.pressure;
    for (int b = 0; b < blocks; ++b) {
      r.block_syy.push_back(block_mean() / r.pressure);
      r.block_strain.push_back((b + 1) * per_block * strain_per_step);
    }
  } catch (const std::exception& e) {
    r.error = e.what();
    return r;
  }
  // Reached: the first block within the band. Settled: reached, the later
  // blocks' mean within half the band, and their scatter at most twice the
  // scatter before the step (ringing or a runaway adds to the noise).
  const int n = static_cast<int>(r.block_syy.size());
  int first = n;
  for (int b = 0; b < n && first == n; ++b)
    if (std::abs(r.block_syy[b] - 1) <= o.barostat_band) first = b;
  r.sd_before = SampleSd(r.before_syy);
  if (first < n) {
    r.settle_strain = r.block_strain[first];
    const std::vector<double> later(r.block_syy.begin() + first + 1, r.block_syy.end());
    if (later.size() >= 2) {
      for (double v : later) r.mean_after += v / later.size();
      r.sd_after = SampleSd(later);
      r.settled = std::abs(r.mean_after - 1) <= 0.5 * o.barostat_band && r.sd_after <= 2 * r.sd_before;
    }
  }
  return r;
}

}  // namespace

const char* ProbeStatusName(ProbeStatus s) {
  switch (s) {
    case ProbeStatus::kSteady: return "steady";
    case ProbeStatus::kNotSteady: return "not steady";
    case ProbeStatus::kBlewUp: return "blew up";
    case ProbeStatus::kRefused: return "refused";
  }
  return "?";
}

std::vector<StabilityCorner> DefaultStabilityCorners() {
  return {
      {"C = 10 at I = 5e-3 (clusters, shear bands)", 5e-3, 10, 1e-3},
      {"K = 1e-5 at I = 0.3 (stiff grains, fast flow)", 0.3, 0, 1e-5},
      {"I = 0.5 (beyond the paper's range)", 0.5, 0, 1e-3},
      {"I = 0.5 with C = 10", 0.5, 10, 1e-3},
      {"C = 10 with K = 1e-2 (soft, strongly cohesive)", 0.1, 10, 1e-2},
  };
}

bool StabilityOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (trend_seeds < 1) return fail("trend_seeds: must be >= 1 (got " + std::to_string(trend_seeds) + ")");
  if (grains < 100) return fail("grains: must be >= 100 (got " + std::to_string(grains) + ")");
  if (!(scan_I > 0) || !std::isfinite(scan_I)) return fail("scan_I: must be > 0");
  if (!(window_strain > 0) || !std::isfinite(window_strain)) return fail("window_strain: must be > 0");
  if (!(max_transient_strain > 0) || !std::isfinite(max_transient_strain))
    return fail("max_transient_strain: must be > 0");
  if (K.empty() || C.empty()) return fail("K, C: the scan needs at least one of each");
  if (steps_per_collision.size() < 2) return fail("steps_per_collision: needs a reference and at least one more");
  for (std::size_t i = 0; i < steps_per_collision.size(); ++i) {
    if (steps_per_collision[i] < 1) return fail("steps_per_collision: every n must be >= 1");
    if (i > 0 && steps_per_collision[i] >= steps_per_collision[i - 1])
      return fail("steps_per_collision: must be strictly decreasing (finest first: the reference)");
  }
  if (!(z_flag > 0)) return fail("z_flag: must be > 0");
  if (!(barostat_step > -1) || barostat_step == 0 || !std::isfinite(barostat_step))
    return fail("barostat_step: must be > -1 and not 0");
  if (!(barostat_block > 0) || !(barostat_strain >= barostat_block) || !std::isfinite(barostat_strain))
    return fail("barostat_strain, barostat_block: need 0 < block <= strain");
  if (!(barostat_band > 0)) return fail("barostat_band: must be > 0");
  if (!(required_margin >= 1)) return fail("required_margin: must be >= 1");
  if (threads < 0) return fail("threads: must be >= 0");
  return true;
}

ProbeOutcome ProbeScene(const Scene& scene, const StabilityOptions& o, int min_steps_per_collision) {
  ProbeOutcome out;
  SimulationOptions sim;
  sim.threads = o.threads;
  sim.min_steps_per_collision = min_steps_per_collision;
  RunOptions run;
  run.window_strain = o.window_strain;
  run.max_transient_strain = o.max_transient_strain;
  run.min_window_strain = std::min(run.min_window_strain, o.window_strain);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const RunResult r = RunSteadyShear(scene, sim, run);
    const Measurements& m = r.measurements;
    out.mu = m.mu;
    out.phi = m.phi;
    out.Z = m.Z;
    out.kinetic_energy = m.kinetic_energy.mean;
    out.max_overlap = m.max_overlap.mean;
    out.banded = m.banded;
    if (std::string bad = InsaneMeasurement(m); !bad.empty()) {
      out.status = ProbeStatus::kBlewUp;
      out.reason = "unphysical: " + bad;
    } else {
      out.status = r.steady_state_reached ? ProbeStatus::kSteady : ProbeStatus::kNotSteady;
      for (const std::string& w : r.warnings) out.reason += (out.reason.empty() ? "" : "; ") + w;
    }
  } catch (const SimulationError& e) {
    out.status = ProbeStatus::kBlewUp;
    out.reason = e.what();
  } catch (const std::invalid_argument& e) {
    out.status = ProbeStatus::kRefused;
    out.reason = e.what();
  }
  out.wall_seconds = Seconds(t0);
  return out;
}

double TimeStepScan::margin() const {
  return largest_unstable > 0 ? double(kMinStepsPerCollision) / largest_unstable
                              : std::numeric_limits<double>::infinity();
}

StabilityEnvelope MapStabilityEnvelope(const StabilityOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw std::invalid_argument(why);
  const auto t0 = std::chrono::steady_clock::now();
  StabilityEnvelope env;
  env.options = options;
  env.options.progress = nullptr;
  for (const double K : options.K)
    for (const double C : options.C) env.scans.push_back(ScanTimeStep(K, C, options));
  for (const StabilityCorner& c : options.corners) {
    CornerOutcome co{c, ProbeScene(SceneAt(c.I, c.C, c.K, options), options, kMinStepsPerCollision)};
    if (options.progress)
      options.progress("stability: corner " + c.name + ": " + ProbeStatusName(co.outcome.status) + " (" +
                       format::Fixed(co.outcome.wall_seconds, 1) + " s)");
    env.corners.push_back(std::move(co));
  }
  for (const double K : options.K) {
    env.barostat.push_back(StepPressure(K, options));
    const BarostatStepResponse& b = env.barostat.back();
    if (options.progress)
      options.progress("stability: barostat step at K = " + format::Sig(K) + ": " +
                       (!b.error.empty() ? "failed: " + b.error
                        : b.settled     ? "reached P after strain " + format::Fixed(b.settle_strain, 2) + ", stayed"
                                        : std::string("not settled")));
  }
  env.wall_seconds = Seconds(t0);
  return env;
}

std::vector<std::string> StabilityEnvelope::Failures() const {
  std::vector<std::string> f;
  const StabilityOptions& o = options;
  for (const TimeStepScan& s : scans) {
    const std::string where = "K = " + format::Sig(s.K) + ", C = " + format::Sig(s.C);
    if (s.margin() < o.required_margin)
      f.push_back(where + ": blew up at n = " + std::to_string(s.largest_unstable) + ", margin of n >= " +
                  std::to_string(kMinStepsPerCollision) + " only " + format::Fixed(s.margin(), 2) + " (required " +
                  format::Sig(o.required_margin) + ")");
    for (const TimeStepProbe& p : s.probes) {
      if (p.steps_per_collision < kMinStepsPerCollision) continue;
      const std::string at = where + ", n = " + std::to_string(p.steps_per_collision);
      // A scene refused for itself (e.g. C K too large) is an outcome with a
      // reason; a refusal of the time step itself at n >= the minimum is a bug.
      const bool refused_scene = p.outcome.status == ProbeStatus::kRefused &&
                                 p.outcome.reason.find("steps_per_collision") == std::string::npos;
      if (!p.outcome.finished() && !refused_scene)
        f.push_back(at + ": " + ProbeStatusName(p.outcome.status) + " (" + OneLine(p.outcome.reason) + ")");
    }
    for (const auto& [name, t] : {std::pair<const char*, const TimeStepTrend&>{"mu", s.mu_trend}, {"phi", s.phi_trend}})
      if (t.points >= 3 && std::abs(t.z()) > o.z_flag)
        f.push_back(where + ": " + name + " trends with dt: shift at n = " + std::to_string(kMinStepsPerCollision) +
                    " is " + format::Sig(t.ShiftAt(kMinStepsPerCollision), 2) + " ± " +
                    format::Sig(t.ShiftSeAt(kMinStepsPerCollision), 2) +
                    " (z = " + format::Fixed(t.z(), 2) + ", flag above " + format::Sig(o.z_flag) + ")");
  }
  for (const CornerOutcome& c : corners)
    if (c.outcome.status == ProbeStatus::kBlewUp)
      f.push_back("corner " + c.corner.name + ": blew up (" + OneLine(c.outcome.reason) + ")");
  for (const BarostatStepResponse& b : barostat) {
    if (!b.error.empty())
      f.push_back("barostat step at K = " + format::Sig(b.K) + ": " + OneLine(b.error));
    else if (!b.settled)
      f.push_back("barostat step at K = " + format::Sig(b.K) + ": not settled (" +
                  (b.settle_strain > 0 ? "reached after strain " + format::Fixed(b.settle_strain, 2)
                                       : std::string("never within the band")) +
                  ", later mean " + format::Fixed(b.mean_after, 3) + ", sd " +
                  format::Fixed(b.sd_after, 3) + " against " + format::Fixed(b.sd_before, 3) + " before the step)");
  }
  return f;
}

namespace {

// Markdown's sections, in the report's order.

// Who made the report, the run settings, and how blow-ups and dt trends are judged.
void WriteIntro(std::ostream& md, const StabilityEnvelope& env, const std::string& command_line,
                const std::string& version) {
  const StabilityOptions& o = env.options;
  md << "# Stability envelope\n\n"
     << "Made by `" << command_line << "` (granrheo " << version << ") in " << format::Fixed(env.wall_seconds, 0)
     << " s. Every run: " << o.grains << " grains, seed " << o.seed << ", averaging window "
     << format::Sig(o.window_strain) << " strain after a steady start detected by MSER (given up after "
     << format::Sig(o.max_transient_strain) << " strain), spectral SEs, " << o.threads << " thread(s).\n\n"
     << "A run **blew up** when the engine stopped it (an overlap beyond max(0.1, 20 K) d, or a NaN) or "
     << "its measurements were not finite and physical (" << format::Sig(kPhiLow) << " < φ < "
     << format::Sig(kPhiHigh) << ", " << format::Sig(kMuLow) << " < μ < " << format::Sig(kMuHigh)
     << ", 0 ≤ Z < " << format::Sig(kZHigh) << ").\n\n"
     << "**Does dt change μ and φ?** Single runs are compared with the finest step by z = difference / "
     << "combined SE (the per-n tables), but one unlucky reference would flag every other run, so the "
     << "verdict uses all runs with n ≥ " << kMinStepsPerCollision << " of " << o.trend_seeds
     << " seed(s) (" << o.seed << " on): a weighted straight line through "
     << "each quantity against dt/t_c = 1/n. Its slope / n is the shift at n from the dt → 0 limit, with "
     << "an SE from the fit's covariance (scaled by χ²/dof when above 1). Its z is the normal deviate "
     << "with the tail of slope/SE on Student's t, whose dof come from the runs' SEs (each SE on "
     << "n_eff/2 dof, Welch-Satterthwaite; n - 2 when scaled): a run of few effective samples carries an "
     << "uncertain SE. A z beyond " << format::Sig(o.z_flag)
     << " is flagged (with " << 2 * env.scans.size() << " trends tested, a 2 SE flag would fire "
     << "by chance in about half of all reports). The issue asks for a change below one SE from t_c/100 "
     << "to the default; "
     << "the tables give that shift, slope × (1/" << DefaultSteps() << " − 1/" << o.steps_per_collision.front()
     << "), beside the runs' own SE.\n\n";
}

void WriteVerdict(std::ostream& md, const StabilityOptions& o, const std::vector<std::string>& failures) {
  md << "## Verdict\n\n";
  if (failures.empty()) {
    md << "All checks hold: every scan keeps a margin of at least " << format::Sig(o.required_margin)
       << " between the refused limit n < " << kMinStepsPerCollision << " and the largest n that blew up; "
       << "every n ≥ " << kMinStepsPerCollision << " finished, with no trend of μ or φ with dt beyond "
       << format::Sig(o.z_flag) << " SE; no corner blew up.\n\n";
  } else {
    md << "**" << failures.size() << " check(s) fail:**\n\n";
    for (const std::string& f : failures) md << "- " << f << "\n";
    md << "\n";
  }
}

// The μ and φ cells of one scan's row: the trend's shift from the reference
// to the default n, the median run SE, the trend's z.
void WriteTrendCells(std::ostream& md, const TimeStepScan& s, const StabilityOptions& o) {
  for (const auto& [t, q] : {std::pair<const TimeStepTrend&, Estimate ProbeOutcome::*>{s.mu_trend, &ProbeOutcome::mu},
                             {s.phi_trend, &ProbeOutcome::phi}}) {
    std::vector<double> se;
    for (const TimeStepProbe& p : s.probes)
      if (p.outcome.finished()) se.push_back((p.outcome.*q).se);
    std::sort(se.begin(), se.end());
    if (t.points < 3) {
      md << " | — | — | —";
      continue;
    }
    const double span = 1.0 / DefaultSteps() - 1.0 / o.steps_per_collision.front();
    const double shift = t.slope * span, shift_se = t.slope_se * span;
    md << " | " << format::Sig(shift, 2) << " ± " << format::Sig(shift_se, 2) << " | "
       << format::Sig(se[se.size() / 2], 2) << " | " << format::Fixed(t.z(), 2);
  }
}

void WriteLimitRow(std::ostream& md, const TimeStepScan& s, const StabilityOptions& o) {
  if (!s.probes.empty() && s.probes.front().outcome.status == ProbeStatus::kRefused) {
    md << "| " << format::Sig(s.K) << " | " << format::Sig(s.C) << " | refused before any run: "
       << OneLine(s.probes.front().outcome.reason) << " | | | | | | | | | |\n";
    return;
  }
  md << "| " << format::Sig(s.K) << " | " << format::Sig(s.C) << " | "
     << (s.largest_unstable > 0 ? std::to_string(s.largest_unstable)
                                : "none down to " + std::to_string(o.steps_per_collision.back()))
     << " | " << (s.smallest_stable > 0 ? std::to_string(s.smallest_stable) : "—") << " | "
     << (std::isfinite(s.margin())
             ? format::Fixed(s.margin(), 1)
             : "> " + format::Fixed(double(kMinStepsPerCollision) / o.steps_per_collision.back(), 1))
     << " | "
     << (s.largest_unstable > 0 ? format::Fixed(double(DefaultSteps()) / s.largest_unstable, 1)
                                : "> " + format::Fixed(double(DefaultSteps()) / o.steps_per_collision.back(), 1));
  WriteTrendCells(md, s, o);
  md << " |\n";
}

void WriteLimitTable(std::ostream& md, const StabilityEnvelope& env) {
  const StabilityOptions& o = env.options;
  md << "## Time-step limit against K and C\n\n"
     << "dt = t_c / n (t_c: collision time of the lightest pair); scan at I = " << format::Sig(o.scan_I)
     << ", from n = " << o.steps_per_collision.front() << " (the reference) down to the first blow-up. "
     << "`simulate` refuses n < " << kMinStepsPerCollision << "; the default is n = " << DefaultSteps()
     << " (its margin to blow-up: " << DefaultSteps() << " / n_blow-up). Shift " << ShiftHeader(o)
     << ": the trend's change of the measurement from t_c/" << o.steps_per_collision.front() << " to the default t_c/"
     << DefaultSteps() << ", ± its SE; run SE: the median SE of one run.\n\n"
     << "| K | C | largest n that blew up | smallest n that ran | margin " << kMinStepsPerCollision
     << " / n_blow-up | margin " << DefaultSteps() << " / n_blow-up | μ: shift " << ShiftHeader(o)
     << " | μ: run SE | μ: trend z | φ: shift " << ShiftHeader(o) << " | φ: run SE | φ: trend z |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const TimeStepScan& s : env.scans) WriteLimitRow(md, s, o);
}

// One table per scan, one row per n.
void WriteTimeStepTables(std::ostream& md, const std::vector<TimeStepScan>& scans) {
  md << "\n## Each time step\n\n";
  for (const TimeStepScan& s : scans) {
    md << "### K = " << format::Sig(s.K) << ", C = " << format::Sig(s.C) << "\n\n"
       << "| n | outcome | μ | φ | z_μ | z_φ | kinetic energy / grain | mean max overlap / d | wall s |\n"
       << "|---|---|---|---|---|---|---|---|---|\n";
    for (const TimeStepProbe& p : s.probes) {
      const ProbeOutcome& q = p.outcome;
      md << "| " << p.steps_per_collision << " | " << ProbeStatusName(q.status);
      if (q.status == ProbeStatus::kBlewUp || q.status == ProbeStatus::kRefused)
        md << ": " << OneLine(q.reason) << " | | | | | | | " << format::Fixed(q.wall_seconds, 1) << " |\n";
      else
        md << " | " << Pm(q.mu) << " | " << Pm(q.phi) << " | " << format::Fixed(p.z_mu, 2) << " | "
           << format::Fixed(p.z_phi, 2) << " | " << format::Sig(q.kinetic_energy) << " | "
           << format::Sig(q.max_overlap) << " | " << format::Fixed(q.wall_seconds, 1) << " |\n";
    }
    md << "\n";
  }
}

void WriteCorners(std::ostream& md, const std::vector<CornerOutcome>& corners) {
  md << "## Corners\n\n"
     << "Each must finish with finite, physical measurements, or be refused with a reason. Default time step "
        "(n = " << DefaultSteps() << ").\n\n"
     << "| corner | I | C | K | outcome | μ | φ | Z | banded | notes | wall s |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const CornerOutcome& c : corners) {
    const ProbeOutcome& q = c.outcome;
    md << "| " << c.corner.name << " | " << format::Sig(c.corner.I) << " | " << format::Sig(c.corner.C) << " | "
       << format::Sig(c.corner.K) << " | " << ProbeStatusName(q.status) << " | ";
    if (q.finished())
      md << Pm(q.mu) << " | " << Pm(q.phi) << " | " << Pm(q.Z, 3) << " | " << (q.banded ? "yes" : "no");
    else
      md << " | | | ";
    md << " | " << OneLine(q.reason) << " | " << format::Fixed(q.wall_seconds, 1) << " |\n";
  }
  md << "\n";
}

void WriteBarostatRow(std::ostream& md, const BarostatStepResponse& b) {
  md << "| " << format::Sig(b.K) << " | ";
  if (!b.error.empty()) {
    md << "failed: " << OneLine(b.error) << " | | | | | |\n";
    return;
  }
  const bool first_block = b.settle_strain > 0 && b.settle_strain <= b.block_strain.front() * (1 + 1e-9);
  md << (b.settle_strain <= 0 ? "never"
         : first_block       ? "≤ " + format::Fixed(b.settle_strain, 2) + " (the first block)"
                             : format::Fixed(b.settle_strain, 2))
     << " | " << format::Fixed(b.mean_after, 3) << " | " << format::Fixed(b.sd_after, 3) << " | "
     << format::Fixed(b.sd_before, 3) << " | " << (b.settled ? "yes" : "**no**") << " | ";
  for (std::size_t k = 0; k < b.block_syy.size(); ++k) md << (k ? ", " : "") << format::Fixed(b.block_syy[k], 3);
  md << " |\n";
}

void WriteBarostat(std::ostream& md, const StabilityOptions& o, const std::vector<BarostatStepResponse>& barostat) {
  md << "## Barostat: a step change of P\n\n"
     << "After the preparation and one strain at P = 1 (C = 0, I = " << format::Sig(o.scan_I) << "), the target "
     << "pressure steps to " << format::Sig(1 + o.barostat_step) << ". Block means of syy / P over "
     << format::Sig(o.barostat_block) << " strain. Reached: the end of the first block within ±"
     << format::Sig(100 * o.barostat_band) << "% of the new P. Settled: reached, the later blocks' mean within ±"
     << format::Sig(50 * o.barostat_band)
     << "%, and their scatter at most twice the scatter of the blocks before the step at P = 1 (the "
     << "blocks' own noise; ringing or a runaway would add to it).\n\n"
     << "| K | reached after strain | later mean syy / P | later sd | sd before the step | settled | "
        "syy / P per block |\n|---|---|---|---|---|---|---|\n";
  for (const BarostatStepResponse& b : barostat) WriteBarostatRow(md, b);
  md << "\n";
}

}  // namespace

std::string StabilityEnvelope::Markdown(const std::string& command_line, const std::string& version) const {
  std::ostringstream md;
  WriteIntro(md, *this, command_line, version);
  WriteVerdict(md, options, Failures());
  WriteLimitTable(md, *this);
  WriteTimeStepTables(md, scans);
  WriteCorners(md, corners);
  WriteBarostat(md, options, barostat);
  return md.str();
}

double TimeStepTrend::z() const {
  if (!(slope_se > 0)) return 0.0;
  return fitting::StudentTToNormal(slope / slope_se, std::isfinite(dof) && dof > 0 ? dof : INFINITY);
}

}  // namespace granrheo::workflow
