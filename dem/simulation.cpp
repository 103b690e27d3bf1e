#include "dem/simulation.hpp"

#include "dem/field_error.hpp"

#include <H5Cpp.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "dem/engine.hpp"
#include "dem/h5util.hpp"
#include "dem/io/engine_state.hpp"
#include "dem/observers.hpp"
#include "dem/packing.hpp"

namespace granrheo::dem {

namespace {

// A saved state (Simulation::Save) must hold the scene's grain count and the
// listed numbers among I, C, K; throws std::invalid_argument naming the first
// that differs, as "<theirs>N grains<ours>M" or "<theirs>C = v<ours>w".
void CheckSavedScene(const H5::Group& group, const Scene& scene, std::initializer_list<const char*> numbers,
                     const char* theirs, const char* ours) {
  const auto grains = h5::ReadScalar<std::int64_t>(group, "grains");
  if (grains != scene.grains) {
    std::ostringstream out;
    out << theirs << grains << " grains" << ours << scene.grains;
    throw std::invalid_argument(out.str());
  }
  for (const char* name : numbers) {
    const double v = h5::ReadScalar<double>(group, name);
    const double want = name[0] == 'I' ? scene.I : name[0] == 'C' ? scene.C : scene.K;
    if (v != want) {
      std::ostringstream out;
      out << theirs << name << " = " << v << ours << want;
      throw std::invalid_argument(out.str());
    }
  }
}

}  // namespace

int AutoThreads(int grains) { return grains >= kThreadsPayFromGrains ? omp_get_num_procs() : 1; }


struct Simulation::Impl {
  Scene scene;
  SimulationOptions options;
  PhysicalParameters params;
  std::mt19937_64 rng;
  Engine engine;
  bool prepared = false;
  double requested_strain = 0;   // sum of Advance() arguments since Prepare()
  std::int64_t shear_steps = 0;  // steps taken since Prepare()
  std::int64_t tile_steps = 0;   // the tile's, when Prepare() tiled
  mutable std::vector<double> wx, wy, wvx;  // wrapped copies for particles()
  mutable ContactSnapshot contacts_scratch;  // Observe()'s contact list, reused

  // Every route to a prepared start ends here: strain, time and the shear's
  // step count start from zero.
  void MarkPrepared() {
    engine.ResetClock();
    requested_strain = 0;
    shear_steps = 0;
    prepared = true;
  }

  EngineConfig MakeConfig() const {
    EngineConfig c;
    c.k_n = params.k_n;
    c.k_t = params.k_t;
    c.friction = scene.friction;
    c.restitution = scene.restitution;
    c.f0 = params.f0;
    c.adhesion_law = scene.adhesion_law;
    c.adhesion_range = params.adhesion_range;
    c.coulomb_base = scene.coulomb_base;
    c.shear_rate = params.shear_rate;
    c.dt = params.dt;
    c.skin = options.skin;  // d = 1
    c.threads = options.threads > 0 ? options.threads : AutoThreads(scene.grains);
    c.max_overlap = options.MaxOverlapFor(scene);
    c.sort_every = options.sort_every;
    c.accel_filter_time = options.accel_filter_time;  // t_i = d sqrt(rho/P) = 1
    c.barostat = false;
    c.barostat_law = BarostatLaw{scene.barostat_gain, scene.barostat_max_rate, params.shear_rate, 1.0};
    return c;
  }
};

double AutoMaxOverlap(double K) { return std::max(0.1, 20 * K); }

double SimulationOptions::MaxOverlapFor(const Scene& scene) const {
  return max_overlap > 0 ? max_overlap : AutoMaxOverlap(scene.K);
}

bool SimulationOptions::IsValid(const Scene& scene, std::string* why) const {
  auto fail = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  if (min_steps_per_collision < 1)
    return fail(FieldError("min_steps_per_collision", min_steps_per_collision, "must be >= 1"));
  if (!scene.IsValid(why, min_steps_per_collision)) return false;
  if (threads < 0) return fail(FieldError("threads", threads, "must be >= 0"));
  if (profile_bins < 0) return fail(FieldError("profile_bins", profile_bins, "must be >= 0"));
  if (!(skin > 0)) return fail(FieldError("skin", skin, "must be > 0"));
  if (!(accel_filter_time >= 0) || !std::isfinite(accel_filter_time))
    return fail(FieldError("accel_filter_time", accel_filter_time, "must be >= 0 (0 = off)"));
  if (!(max_overlap >= 0) || !std::isfinite(max_overlap))
    return fail(FieldError("max_overlap", max_overlap, "must be >= 0 (0 = automatic)"));
  // Adhesion alone holds a contact at k delta = f0, i.e. delta = C K d (every
  // law of contact/adhesion_table.hpp pulls with f0 in contact); an
  // arriving grain overshoots to twice that, and cluster collapse and force
  // chains add more. Measured at 200 grains, max_overlap 0.1: C = 10 ran at
  // K = 2e-3 and stopped on max_overlap at K = 2.5e-3 and 3e-3; at K = 1e-2
  // with max_overlap 0.2, C = 5 stopped too. Refused up front, not after the
  // preparation.
  if (const double limit = MaxOverlapFor(scene); scene.C * scene.K >= 0.25 * limit) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "C = %g: with K = %g the adhesion alone holds contacts at an overlap C K d = %g d, at least "
                  "a quarter of max_overlap = %g d: such runs stop on it (lower C or K, or raise max_overlap)",
                  scene.C, scene.K, scene.C * scene.K, limit);
    return fail(buf);
  }
  if (prepare_tile_above < 0)
    return fail(FieldError("prepare_tile_above", prepare_tile_above, "must be >= 0 (0 = never tile)"));
  if (prepare_tile_grains < 100)
    return fail(FieldError("prepare_tile_grains", prepare_tile_grains, "must be >= 100"));
  if (!(prepare_loose_fraction > 0 && prepare_loose_fraction < 0.5))
    return fail(FieldError("prepare_loose_fraction", prepare_loose_fraction, "must be in (0, 0.5)"));
  if (!(prepare_final_fraction > prepare_loose_fraction && prepare_final_fraction < 0.9))
    return fail(FieldError("prepare_final_fraction", prepare_final_fraction, "must be in (loose fraction, 0.9)"));
  return true;
}

Simulation::Simulation(const Scene& scene, const SimulationOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (std::string why; !options.IsValid(scene, &why)) throw std::invalid_argument(why);
  impl_->scene = scene;
  impl_->options = options;
  impl_->params = DeriveParameters(scene);
  impl_->rng.seed(scene.seed);
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

bool Simulation::Prepare(const volatile std::sig_atomic_t* stop) {
  const SimulationOptions& o = impl_->options;
  if (o.prepare_tile_above > 0 && impl_->scene.grains > o.prepare_tile_above) return PrepareByTiling(stop);
  return PrepareFromPacking(stop);
}

std::int64_t Simulation::tile_steps() const { return impl_->tile_steps; }

bool Simulation::PrepareByTiling(const volatile std::sig_atomic_t* stop) {
  Impl& s = *impl_;
  const SimulationOptions& o = s.options;
  const int N = s.scene.grains;
  const int k = std::max(2, static_cast<int>(std::floor(std::sqrt(double(N) / o.prepare_tile_grains))));
  const int nt = (N + k * k - 1) / (k * k);
  Scene tile_scene = s.scene;
  tile_scene.grains = nt;
  SimulationOptions tile_options = o;
  tile_options.prepare_tile_above = 0;
  tile_options.threads = s.MakeConfig().threads;  // the run's (measured: 2 threads pay on a 2,800-grain tile)
  Simulation tile(tile_scene, tile_options);
  if (!tile.Prepare(stop)) return false;
  s.tile_steps = tile.steps();
  const Engine& te = tile.impl_->engine;
  const LeesEdwardsBox tb = te.box();
  const ParticleArrays& tp = te.particles();

  // Which of the k*k*nt copies go: `surplus` distinct ones, drawn from the run's stream.
  std::vector<char> drop(static_cast<std::size_t>(k) * k * nt, 0);
  for (int removed = 0, total = k * k * nt; removed < total - N;) {
    const auto c = std::uniform_int_distribution<int>(0, total - 1)(s.rng);
    if (!drop[c]) drop[c] = 1, ++removed;
  }
  LeesEdwardsBox box;
  box.L = k * tb.L;
  box.h = k * tb.h;
  box.offset = std::fmod(k * tb.offset, tb.L);  // the rows repeat with period tb.L
  ParticleArrays p;
  for (auto* v : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.radius}) v->reserve(N);
  const double gd = s.params.shear_rate;
  std::size_t c = 0;
  for (int row = 0; row < k; ++row) {
    for (int col = 0; col < k; ++col) {
      for (int g = 0; g < nt; ++g, ++c) {
        if (drop[c]) continue;
        double x = tp.x[g], y = tp.y[g], vx = tp.vx[g];
        tb.Wrap(x, y, vx);
        p.x.push_back(x + col * tb.L + row * tb.offset);
        p.y.push_back(y + row * tb.h);
        // The tile's streaming profile is centred on its mid-height; the cell's on its own.
        p.vx.push_back(vx + gd * ((row + 0.5) * tb.h - 0.5 * box.h));
        p.vy.push_back(tp.vy[g]);
        p.omega.push_back(tp.omega[g]);
        p.radius.push_back(tp.radius[g]);
      }
    }
  }
  for (int i = 0; i < N; ++i) p.x[i] -= box.L * std::floor(p.x[i] / box.L);
  s.engine = Engine(s.MakeConfig(), std::move(p), box);
  s.engine.SetBarostat(true);
  s.engine.Refresh();
  s.MarkPrepared();
  return true;
}

bool Simulation::PrepareFromPacking(const volatile std::sig_atomic_t* stop) {
  // Checked every kStopEvery steps: a few ms even at 100,000 grains.
  constexpr std::int64_t kStopEvery = 256;
  auto stopped = [stop] { return stop != nullptr && *stop != 0; };
  Impl& s = *impl_;
  const SimulationOptions& o = s.options;
  PackingOptions po;
  po.grains = s.scene.grains;
  po.polydispersity = s.scene.polydispersity;
  po.stratified_sizes = s.scene.size_sampling == SizeSampling::kStratified;
  po.solid_fraction = o.prepare_loose_fraction;
  po.aspect = o.prepare_final_fraction / o.prepare_loose_fraction;  // square once compressed
  Packing pk = RandomLoosePacking(po, s.rng);
  LeesEdwardsBox box;
  box.L = pk.L;
  box.h = pk.h;
  EngineConfig cfg = s.MakeConfig();
  cfg.shear_rate = 0;
  s.engine = Engine(cfg, std::move(pk.particles), box);

  // Phase A: affine compression of the loose gas, no shear. The rate backs
  // off as syy approaches P, so jammed clusters are never squeezed hard.
  const double dt = s.params.dt;
  const double nominal = std::log(o.prepare_final_fraction / o.prepare_loose_fraction) /
                         (o.prepare_compression_rate * dt);
  const auto max_steps_a = static_cast<std::int64_t>(std::ceil(4 * nominal));
  const double grain_area = [&] {
    double a = 0;
    for (double r : s.engine.particles().radius) a += std::numbers::pi * r * r;
    return a;
  }();
  for (std::int64_t k = 0; k < max_steps_a; ++k) {
    const double phi = grain_area / (s.engine.box().L * s.engine.box().h);
    if (phi >= o.prepare_final_fraction) break;
    if (k % kStopEvery == 0 && stopped()) return false;
    const double room = std::clamp(1.0 - s.engine.barostat_syy(), 0.0, 1.0);  // P = 1
    s.engine.SetFixedHeightRate(-o.prepare_compression_rate * room);
    s.engine.Step();
  }
  s.engine.SetFixedHeightRate(0);

  // Phase B: linear velocity profile, shear under the barostat until syy ~ P.
  s.engine.Rebuild();  // wraps positions into the cell
  {
    auto& p = s.engine.mutable_particles();
    const double h = s.engine.box().h;
    for (int i = 0; i < p.size(); ++i) p.vx[i] += s.params.shear_rate * (p.y[i] - 0.5 * h);
  }
  s.engine.SetShearRate(s.params.shear_rate);
  s.engine.SetBarostat(true);
  s.engine.Refresh();
  const double gd_dt = s.params.shear_rate * dt;
  const auto window_steps = std::max<std::int64_t>(1, std::llround(o.prepare_window / gd_dt));
  double strain = 0;
  while (true) {
    double sum = 0;
    for (std::int64_t k = 0; k < window_steps; ++k) {
      if (k % kStopEvery == 0 && stopped()) return false;
      s.engine.Step();
      sum += s.engine.barostat_syy();
    }
    strain += window_steps * gd_dt;
    const double mean = sum / window_steps;
    if (strain >= o.prepare_max_strain) break;
    if (strain >= o.prepare_min_strain && std::abs(mean - 1.0) < o.prepare_tolerance) break;
  }
  s.MarkPrepared();
  return true;
}

void Simulation::Advance(double strain) {
  Impl& s = *impl_;
  if (!s.prepared) throw std::logic_error("Simulation::Advance: call Prepare() (or Load()) first");
  if (!(strain >= 0) || !std::isfinite(strain))
    throw std::invalid_argument("Simulation::Advance: strain must be >= 0");
  s.requested_strain += strain;
  const std::int64_t target =
      std::llround(s.requested_strain / (s.params.shear_rate * s.params.dt));
  const std::int64_t n = target - s.shear_steps;
  if (n > 0) {
    s.engine.Run(n);
    s.shear_steps = target;
  }
}

Sample Simulation::Observe() const {
  const Impl& s = *impl_;
  if (!s.prepared) throw std::logic_error("Simulation::Observe: call Prepare() (or Load()) first");
  ObserveOptions oo;
  oo.profile_bins = s.options.profile_bins;
  return ObserveEngine(s.engine, oo, &s.contacts_scratch);
}

double Simulation::strain() const { return impl_->engine.strain(); }
double Simulation::time() const { return impl_->engine.time(); }
std::int64_t Simulation::steps() const { return impl_->engine.steps(); }
std::int64_t Simulation::neighbour_rebuilds() const { return impl_->engine.rebuilds(); }
const Scene& Simulation::scene() const { return impl_->scene; }
const PhysicalParameters& Simulation::parameters() const { return impl_->params; }
const Engine& Simulation::engine() const { return impl_->engine; }
bool Simulation::prepared() const { return impl_->prepared; }

Simulation::ParticleView Simulation::particles() const {
  const Impl& s = *impl_;
  const auto& p = s.engine.particles();
  s.wx = p.x;
  s.wy = p.y;
  s.wvx = p.vx;
  for (int i = 0; i < p.size(); ++i) s.engine.box().Wrap(s.wx[i], s.wy[i], s.wvx[i]);
  return {p.size(), s.wx.data(), s.wy.data(), s.wvx.data(), p.vy.data(), p.omega.data(),
          p.radius.data()};
}

const std::int32_t* Simulation::particle_ids() const { return impl_->engine.particles().id.data(); }

void Simulation::Save(H5::Group& group) const {
  const Impl& s = *impl_;
  if (!s.prepared) throw std::logic_error("Simulation::Save: nothing to save before Prepare()");
  using namespace h5;
  WriteScalar<std::int64_t>(group, "grains", s.scene.grains);
  WriteScalar<std::int64_t>(group, "seed", static_cast<std::int64_t>(s.scene.seed));
  WriteScalar(group, "I", s.scene.I);
  WriteScalar(group, "C", s.scene.C);
  WriteScalar(group, "K", s.scene.K);
  WriteScalar(group, "requested_strain", s.requested_strain);
  WriteScalar(group, "shear_steps", s.shear_steps);
  std::ostringstream rng;
  rng << s.rng;
  WriteString(group, "rng", rng.str());
  H5::Group eg = group.createGroup("engine");
  io::WriteEngineState(eg, s.engine.State());
}

void Simulation::Load(const H5::Group& group) {
  Impl& s = *impl_;
  using namespace h5;
  CheckSavedScene(group, s.scene, {"I", "C", "K"}, "Simulation::Load: checkpoint has ", ", scene has ");
  s.requested_strain = ReadScalar<double>(group, "requested_strain");
  s.shear_steps = ReadScalar<std::int64_t>(group, "shear_steps");
  std::istringstream rng(ReadString(group, "rng"));
  rng >> s.rng;
  EngineConfig cfg = s.MakeConfig();
  const H5::Group eg = group.openGroup("engine");
  s.engine = Engine();
  s.engine.Restore(cfg, io::ReadEngineState(eg));
  s.prepared = true;
}

double Simulation::WarmStart(const H5::Group& group) {
  Impl& s = *impl_;
  using namespace h5;
  CheckSavedScene(group, s.scene, {"C", "K"}, "warm start: the donor has ", ", this scene ");
  const double donor_I = ReadScalar<double>(group, "I");
  if (!(donor_I > 0)) throw std::invalid_argument("warm start: the donor's I is not positive");
  EngineConfig cfg = s.MakeConfig();
  s.engine = Engine();
  s.engine.Restore(cfg, io::ReadEngineState(group.openGroup("engine")));
  s.engine.SetShearRate(s.params.shear_rate);
  // gammadot = I in units d = rho = P = 1; the peculiar velocity about the
  // mid-height flow, u = v - gammadot (y - h/2), is image-invariant.
  const double ratio = s.scene.I / donor_I, g_old = donor_I, g_new = s.params.shear_rate;
  ParticleArrays& p = s.engine.mutable_particles();
  const double half_h = 0.5 * s.engine.box().h;
  for (int i = 0; i < p.size(); ++i) {
    const double u = p.vx[i] - g_old * (p.y[i] - half_h);
    p.vx[i] = ratio * u + g_new * (p.y[i] - half_h);
    p.vy[i] *= ratio;
    p.omega[i] *= ratio;
  }
  s.engine.SetBarostat(true);
  s.engine.Refresh();
  s.engine.ResetCounters();
  s.MarkPrepared();
  return donor_I;
}

}  // namespace granrheo::dem
