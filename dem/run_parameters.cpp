#include "dem/run_parameters.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <utility>

#include "common/format.hpp"

namespace granrheo::dem {
namespace {

using Value = RecordedParameter::Value;
using LL = long long;

std::string_view Trimmed(std::string_view t) {
  while (!t.empty() && (t.front() == ' ' || t.front() == '\t')) t.remove_prefix(1);
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t' || t.back() == '\r')) t.remove_suffix(1);
  return t;
}

std::string ReadReal(std::string_view t, double& x) {
  t = Trimmed(t);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || end != t.data() + t.size()) return "a number is expected";
  x = v;
  return "";
}

std::string ReadInt(std::string_view t, int& x) {
  t = Trimmed(t);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  long long v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || end != t.data() + t.size()) return "an integer is expected";
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) return "out of range";
  x = static_cast<int>(v);
  return "";
}

// from_chars into an unsigned type takes no sign; "-1" must not wrap to 2^64 - 1.
std::string ReadUnsigned(std::string_view t, std::uint64_t& x) {
  t = Trimmed(t);
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || end != t.data() + t.size())
    return "a whole number from 0 to 18446744073709551615 is expected";
  x = v;
  return "";
}

template <typename E, std::size_t N>
std::string ReadChoice(std::string_view t, E& x, const std::pair<const char*, E> (&choices)[N]) {
  t = Trimmed(t);
  std::string names;
  for (std::size_t i = 0; i < N; ++i) {
    if (t == choices[i].first) {
      x = choices[i].second;
      return "";
    }
    names += (i == 0 ? "'" : i + 1 == N ? " or '" : ", '") + std::string(choices[i].first) + "'";
  }
  return "not " + names;
}

constexpr std::pair<const char*, SizeSampling> kSizeSamplings[] = {{"stratified", SizeSampling::kStratified},
                                                                   {"random", SizeSampling::kRandom}};
constexpr std::pair<const char*, CoulombBase> kCoulombBases[] = {{"repulsive", CoulombBase::kRepulsive},
                                                                 {"total", CoulombBase::kTotal}};
constexpr std::pair<const char*, SeMethod> kSeMethods[] = {{"spectral", SeMethod::kSpectral},
                                                           {"blocking", SeMethod::kBlocking}};

// Row makers: the field's path once, its type by the macro's name.
#define GR_REAL(path)                                                       \
  [](const RunParameters& p) -> Value { return static_cast<double>(p.path); }, \
      [](RunParameters& p, std::string_view t) { return ReadReal(t, p.path); }
#define GR_INT(path)                                                        \
  [](const RunParameters& p) -> Value { return static_cast<LL>(p.path); },  \
      [](RunParameters& p, std::string_view t) { return ReadInt(t, p.path); }
#define GR_UNSIGNED(path)                                                          \
  [](const RunParameters& p) -> Value { return static_cast<std::uint64_t>(p.path); }, \
      [](RunParameters& p, std::string_view t) { return ReadUnsigned(t, p.path); }
#define GR_CHOICE(path, name_of, choices)                                         \
  [](const RunParameters& p) -> Value { return std::string(name_of(p.path)); }, \
      [](RunParameters& p, std::string_view t) { return ReadChoice(t, p.path, choices); }
// Recorded only: no flag sets it.
#define GR_RECORDED(expr) [](const RunParameters& p) -> Value { return expr; }, nullptr

constexpr auto S = ParameterSection::kScene;
constexpr auto R = ParameterSection::kRun;
constexpr auto O = ParameterSection::kOutput;

const ParameterRow kRows[] = {
    // group, name, flag, section, unit, help, get / set
    {"scene", "I", "I", S, "", "inertial number gammadot d sqrt(rho/P), > 0 (paper: 5e-3 .. 0.3)", GR_REAL(scene.I)},
    {"scene", "C", "C", S, "", "cohesion number f0/(P d), >= 0 (paper: 0 .. 10)", GR_REAL(scene.C)},
    {"scene", "K", "K", S, "", "stiffness number P/k, 0 < K < 0.1 (paper: 1e-5 .. 1e-3)", GR_REAL(scene.K)},
    {"scene", "W", nullptr, S, "",
     "cohesion energy number sqrt(2 w0 / (P d^2)) / I, as run: C sqrt(K) / I for the constant law",
     GR_RECORDED(CohesionEnergyNumber(p.scene))},
    {"scene", "W_requested", "W", S, "",
     "cohesion energy number sqrt(2 w0 / (P d^2)) / I asked for (0: the law's own); the constant law's is "
     "C sqrt(K) / I, a law acting across a gap needs W >= C sqrt(K) / I",
     GR_REAL(scene.W)},
    {"scene", "energy_K", "energy-K", S, "",
     "or set W as C sqrt(energy_K) / I: the law's w0 is the constant law's at stiffness energy_K, so a grid at a "
     "softer or stiffer K matches the constant law's grid at energy_K point by point (0: unused)",
     GR_REAL(scene.energy_K)},
    {"scene", "adhesion_law", "adhesion-law", S, "",
     "adhesion law: 'constant' (the paper's: -f0 in contact), 'dmt' (-f0 in contact, fading linearly across a "
     "gap), 'jkr' (a bond formed on touching holds -f0 to a pull-off gap) or 'capillary' (a bridge formed on "
     "touching, -f0 exp(-2 g / range) across a gap g, rupturing at the range); each pulls off at f0 and its "
     "range across a gap is set by W",
     GR_CHOICE(scene.adhesion_law, contact::AdhesionLawName, contact::kOfferedAdhesionLaws)},
    {"scene", "grains", "grains", S, "",
     "number of grains, >= 100 (default 2000 so a run takes minutes; PAPER: 10000)", GR_INT(scene.grains)},
    {"scene", "polydispersity", "polydispersity", S, "", "diameters uniform in [(1-p) d, (1+p) d]",
     GR_REAL(scene.polydispersity)},
    {"scene", "size_sampling", "size-sampling", S, "",
     "diameters: 'stratified' (one draw per 1/N slice of the range: every seed has the distribution) or "
     "'random' (N independent draws; the mean d^2 then varies ~1% between seeds at 400 grains)",
     GR_CHOICE(scene.size_sampling, SizeSamplingName, kSizeSamplings)},
    {"scene", "restitution", "restitution", S, "", "normal restitution e_n", GR_REAL(scene.restitution)},
    {"scene", "friction", "friction", S, "", "contact friction mu_p", GR_REAL(scene.friction)},
    {"scene", "kt_over_k", "kt-over-k", S, "", "tangential stiffness k_t / k", GR_REAL(scene.kt_over_k)},
    {"scene", "coulomb_base", "coulomb-base", S, "",
     "normal force bounding friction: 'repulsive' (adhesion excluded) or 'total'",
     GR_CHOICE(scene.coulomb_base, CoulombBaseName, kCoulombBases)},
    {"scene", "steps_per_collision", "steps-per-collision", S, "", "dt = t_c / this, >= 10",
     GR_INT(scene.steps_per_collision)},
    {"scene", "barostat_gain", "barostat-gain", S, "", "hdot/h = gain gammadot (syy - P)/P",
     GR_REAL(scene.barostat_gain)},
    {"scene", "barostat_max_rate", "barostat-max-rate", S, "", "cap on |hdot/h| / gammadot",
     GR_REAL(scene.barostat_max_rate)},
    {"scene", "seed", "seed", S, "", "random seed, a whole number >= 0 (same seed and --threads: same result)",
     GR_UNSIGNED(scene.seed)},
    {"scene", "shear_rate", nullptr, S, "1/t_i", "gammadot", GR_RECORDED(DeriveParameters(p.scene).shear_rate)},
    {"scene", "k_n", nullptr, S, "P", "normal stiffness k = 1/K", GR_RECORDED(DeriveParameters(p.scene).k_n)},
    {"scene", "k_t", nullptr, S, "P", "tangential stiffness", GR_RECORDED(DeriveParameters(p.scene).k_t)},
    {"scene", "f0", nullptr, S, "P d", "adhesion force (every law's pull-off force)",
     GR_RECORDED(DeriveParameters(p.scene).f0)},
    {"scene", "w0", nullptr, S, "P d^2", "work of separation of two grains at rest in contact (the law's)",
     GR_RECORDED(DeriveParameters(p.scene).w0)},
    {"scene", "adhesion_range", nullptr, S, "d", "gap across which the adhesion law acts (0: in contact only)",
     GR_RECORDED(DeriveParameters(p.scene).adhesion_range)},
    {"scene", "dt", nullptr, S, "t_i", "time step", GR_RECORDED(DeriveParameters(p.scene).dt)},
    {"scene", "collision_time", nullptr, S, "t_i", "collision time of the lightest pair",
     GR_RECORDED(DeriveParameters(p.scene).collision_time)},
    {"scene", "d_min", nullptr, S, "d", "smallest diameter", GR_RECORDED(DeriveParameters(p.scene).d_min)},
    {"scene", "d_max", nullptr, S, "d", "largest diameter", GR_RECORDED(DeriveParameters(p.scene).d_max)},

    {"run", "sample_strain", "sample-strain", R, "1", "strain between samples", GR_REAL(run.sample_strain)},
    {"run", "window_strain", "strain", R, "1", "averaging window after steady state, in shear strain (PAPER: 15)",
     GR_REAL(run.window_strain)},
    {"run", "max_transient_strain", "max-transient-strain", R, "1",
     "give up waiting for steady state after this strain (result flagged)", GR_REAL(run.max_transient_strain)},
    {"run", "target_mu_rel_se", "target-se", R, "",
     "stop early once SE(mu)/mu <= this (0 = off: full window), two-stage: after a pilot of --min-window strain "
     "the run commits to the window that brings every target's SE to it (SE ~ W^-1/2) with >= 20 effective "
     "samples, and runs to it (stopping where the SE first looks small picks lucky windows). "
     "The summary says whether each target was met",
     GR_REAL(run.target_mu_rel_se)},
    {"run", "target_phi_se", "target-se-phi", R, "", "stop early once SE(phi) <= this, absolute (0 = off)",
     GR_REAL(run.target_phi_se)},
    {"run", "min_window_strain", "min-window", R, "1", "with --target-se: the pilot window, strain",
     GR_REAL(run.min_window_strain)},
    {"run", "check_strain", "check-strain", R, "1", "re-detect steady state every this strain",
     GR_REAL(run.check_strain)},
    {"run", "profile_bins", "profile-bins", R, "", "velocity-profile slabs for the banding check",
     GR_INT(run.profile_bins)},
    {"run", "frame_every_strain", "snapshots", O, "1",
     "keep a frame (grains and contact forces) at strain 0, every this much strain and at the end, in --out's "
     "/frames group (h5py: one group per frame); 'granrheo export' writes them for Ovito and ParaView (0 = none)",
     GR_REAL(run.frame_every_strain)},
    {"run", "steady.batch_size", nullptr, R, "", "samples per MSER batch", GR_RECORDED(LL(p.run.steady.batch_size))},
    {"run", "steady.max_truncation_fraction", nullptr, R, "", "MSER: largest share of the series cut as transient",
     GR_RECORDED(p.run.steady.max_truncation_fraction)},
    {"run", "steady.min_transient_strain", "min-transient-strain", R, "1", "never average before this strain",
     GR_REAL(run.steady.min_transient_strain)},
    {"run", "steady.transient_safety_factor", "transient-safety", R, "",
     "steady start = this x the strain MSER detects", GR_REAL(run.steady.transient_safety_factor)},
    {"run", "blocking.min_blocks", nullptr, R, "", "fewest blocks of a blocking SE",
     GR_RECORDED(LL(p.run.blocking.min_blocks))},
    {"run", "blocking.significance", nullptr, R, "", "blocking plateau test level",
     GR_RECORDED(p.run.blocking.significance)},
    {"run", "blocking.safety_levels", nullptr, R, "", "blocking levels above the plateau",
     GR_RECORDED(LL(p.run.blocking.safety_levels))},
    {"run", "blocking.se_method", "se-method", R, "",
     "SE of every mean: 'spectral' (AR spectral density at zero over the series and its block means) or "
     "'blocking' (Flyvbjerg-Petersen plateau; low by 15-30% on short windows). Both are stored in --out",
     GR_CHOICE(run.blocking.se_method, SeMethodName, kSeMethods)},
    {"run", "blocking.spectral_min_blocks", nullptr, R, "", "fewest block means of a spectral level",
     GR_RECORDED(LL(p.run.blocking.spectral_min_blocks))},
    {"run", "banding.max_deviation", nullptr, R, "", "banding: largest profile deviation",
     GR_RECORDED(p.run.banding.max_deviation)},
    {"run", "banding.z_threshold", nullptr, R, "", "banding: deviation in SEs", GR_RECORDED(p.run.banding.z_threshold)},
    {"run", "simulation.threads", "threads", R, "",
     "OpenMP threads (0 = all cores from 10,000 grains, else 1: threads do not pay below)",
     GR_INT(simulation.threads)},
    {"run", "simulation.profile_bins", nullptr, R, "", "velocity-profile slabs as used",
     GR_RECORDED(LL(p.simulation.profile_bins))},
    {"run", "simulation.skin", "skin", R, "d", "Verlet skin, d", GR_REAL(simulation.skin)},
    {"run", "simulation.max_overlap", "max-overlap", R, "d",
     "stop as blown up when an overlap exceeds this, d (0 = max(0.1, 20 K): the largest contact forces reach "
     "~10 P d)",
     GR_REAL(simulation.max_overlap)},
    {"run", "simulation.prepare_loose_fraction", nullptr, R, "", "preparation: packing fraction of the loose start",
     GR_RECORDED(p.simulation.prepare_loose_fraction)},
    {"run", "simulation.prepare_final_fraction", nullptr, R, "", "preparation: packing fraction compressed to",
     GR_RECORDED(p.simulation.prepare_final_fraction)},
    {"run", "simulation.prepare_compression_rate", nullptr, R, "1/t_i", "preparation: compression rate",
     GR_RECORDED(p.simulation.prepare_compression_rate)},
    {"run", "simulation.prepare_min_strain", nullptr, R, "1", "preparation: least shear",
     GR_RECORDED(p.simulation.prepare_min_strain)},
    {"run", "simulation.prepare_max_strain", nullptr, R, "1", "preparation: most shear",
     GR_RECORDED(p.simulation.prepare_max_strain)},
    {"run", "simulation.prepare_window", nullptr, R, "1", "preparation: syy averaging window",
     GR_RECORDED(p.simulation.prepare_window)},
    {"run", "simulation.prepare_tolerance", nullptr, R, "", "preparation: relative syy tolerance",
     GR_RECORDED(p.simulation.prepare_tolerance)},
    {"run", "simulation.sort_every", nullptr, R, "", "spatial re-sort every this many rebuilds",
     GR_RECORDED(LL(p.simulation.sort_every))},
    {"run", "simulation.prepare_tile_above", "prepare-tile-above", R, "",
     "prepare scenes of more grains than this by tiling one prepared tile of about --prepare-tile-grains grains "
     "k x k times (0 = never). Fast, but at 50,000 grains and C = 0 a tiled start's Z is 0.3% high and F 0.4% "
     "low through strain 10 (mu and phi agree; reports/2026-12-24-tiling); the untiled preparation takes 8-13 s there",
     GR_INT(simulation.prepare_tile_above)},
    {"run", "simulation.prepare_tile_grains", "prepare-tile-grains", R, "", "grains per preparation tile, >= 100",
     GR_INT(simulation.prepare_tile_grains)},
    {"run", "simulation.accel_filter_time", "accel-filter-time", R, "t_i",
     "time constant of the low-pass filter on each grain's acceleration behind A_filtered, t_i = d sqrt(rho/P) "
     "(0 = off); >> the collision time, it gives the rigid-grain limit",
     GR_REAL(simulation.accel_filter_time)},
};

#undef GR_REAL
#undef GR_INT
#undef GR_UNSIGNED
#undef GR_CHOICE
#undef GR_RECORDED

}  // namespace

std::span<const ParameterRow> RunParameterTable() { return kRows; }

const ParameterRow* ParameterByFlag(std::string_view flag) {
  for (const auto& r : kRows)
    if (r.flag && flag == r.flag) return &r;
  return nullptr;
}

const ParameterRow* ParameterByName(std::string_view group, std::string_view name) {
  for (const auto& r : kRows)
    if (group == r.group && name == r.name) return &r;
  return nullptr;
}

const ParameterRow* ParameterOfMessage(std::string_view message) {
  const std::string_view field = message.substr(0, message.find_first_of(" :"));
  for (const char* group : {"scene", "run"})
    if (const auto* r = ParameterByName(group, field)) return r;
  // SimulationOptions::IsValid() names its fields bare.
  return ParameterByName("run", "simulation." + std::string(field));
}

std::string WithFlagName(const std::string& message) {
  const std::string field = message.substr(0, message.find_first_of(" :"));
  std::string flag;
  if (const ParameterRow* row = ParameterOfMessage(message); row && row->flag) {
    flag = std::string("--") + row->flag;
  } else {
    flag = "--" + field;
    for (char& c : flag)
      if (c == '_') c = '-';
  }
  const std::string eq = field + " = ";
  if (message.compare(0, eq.size(), eq) == 0) return flag + " " + message.substr(eq.size());
  return flag + ": " + message;
}

std::string ValueText(const Value& value) {
  if (const auto* d = std::get_if<double>(&value)) return format::RoundTripG(*d);
  if (const auto* i = std::get_if<long long>(&value)) return std::to_string(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&value)) return std::to_string(*u);
  return std::get<std::string>(value);
}

std::string RecordedParameter::Text() const {
  if (std::holds_alternative<std::string>(value)) return "'" + std::get<std::string>(value) + "'";
  return ValueText(value);
}

std::vector<RecordedParameter> RecordedParametersOf(const RunParameters& p) {
  std::vector<RecordedParameter> v;
  v.reserve(std::size(kRows));
  for (const auto& r : kRows) {
    RecordedParameter::Value value = r.get(p);
    const bool choice = std::holds_alternative<std::string>(value);
    v.push_back({r.group, r.name, std::move(value), choice ? "" : (*r.unit ? r.unit : "1")});
  }
  return v;
}

}  // namespace granrheo::dem
