#include "dem/simulation.hpp"

#include <H5Cpp.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "dem/engine.hpp"
#include "dem/h5util.hpp"
#include "dem/observers.hpp"
#include "dem/packing.hpp"

namespace granrheo::dem {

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
  mutable std::vector<double> wx, wy, wvx;  // wrapped copies for particles()

  EngineConfig MakeConfig() const {
    EngineConfig c;
    c.k_n = params.k_n;
    c.k_t = params.k_t;
    c.friction = scene.friction;
    c.restitution = scene.restitution;
    c.f0 = params.f0;
    c.coulomb_base = scene.coulomb_base;
    c.shear_rate = params.shear_rate;
    c.dt = params.dt;
    c.skin = options.skin;  // d = 1
    c.threads = options.threads > 0 ? options.threads : AutoThreads(scene.grains);
    c.max_overlap = options.max_overlap;
    c.sort_every = options.sort_every;
    c.barostat = false;
    c.barostat_law = BarostatLaw{scene.barostat_gain, scene.barostat_max_rate, params.shear_rate, 1.0};
    return c;
  }
};

Simulation::Simulation(const Scene& scene, const SimulationOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const std::string bad = scene.Validate();
  if (!bad.empty()) throw std::invalid_argument("scene: " + bad);
  if (options.threads < 0) throw std::invalid_argument("options: threads must be >= 0");
  if (options.profile_bins < 0) throw std::invalid_argument("options: profile_bins must be >= 0");
  if (!(options.skin > 0)) throw std::invalid_argument("options: skin must be > 0");
  if (!(options.max_overlap > 0)) throw std::invalid_argument("options: max_overlap must be > 0");
  if (!(options.prepare_loose_fraction > 0 && options.prepare_loose_fraction < 0.5))
    throw std::invalid_argument("options: prepare_loose_fraction must be in (0, 0.5)");
  if (!(options.prepare_final_fraction > options.prepare_loose_fraction &&
        options.prepare_final_fraction < 0.9))
    throw std::invalid_argument("options: prepare_final_fraction must be in (loose, 0.9)");
  impl_->scene = scene;
  impl_->options = options;
  impl_->params = DeriveParameters(scene);
  impl_->rng.seed(scene.seed);
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::Prepare() {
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
      s.engine.Step();
      sum += s.engine.barostat_syy();
    }
    strain += window_steps * gd_dt;
    const double mean = sum / window_steps;
    if (strain >= o.prepare_max_strain) break;
    if (strain >= o.prepare_min_strain && std::abs(mean - 1.0) < o.prepare_tolerance) break;
  }
  s.engine.ResetClock();
  s.requested_strain = 0;
  s.shear_steps = 0;
  s.prepared = true;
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
  return ObserveEngine(s.engine, oo);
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
  s.engine.Save(eg);
}

void Simulation::Load(const H5::Group& group) {
  Impl& s = *impl_;
  using namespace h5;
  const auto grains = ReadScalar<std::int64_t>(group, "grains");
  if (grains != s.scene.grains) {
    std::ostringstream out;
    out << "Simulation::Load: checkpoint has " << grains << " grains, scene has " << s.scene.grains;
    throw std::invalid_argument(out.str());
  }
  for (const char* name : {"I", "C", "K"}) {
    const double v = ReadScalar<double>(group, name);
    const double want = name[0] == 'I' ? s.scene.I : name[0] == 'C' ? s.scene.C : s.scene.K;
    if (v != want) {
      std::ostringstream out;
      out << "Simulation::Load: checkpoint has " << name << " = " << v << ", scene has " << want;
      throw std::invalid_argument(out.str());
    }
  }
  s.requested_strain = ReadScalar<double>(group, "requested_strain");
  s.shear_steps = ReadScalar<std::int64_t>(group, "shear_steps");
  std::istringstream rng(ReadString(group, "rng"));
  rng >> s.rng;
  EngineConfig cfg = s.MakeConfig();
  const H5::Group eg = group.openGroup("engine");
  s.engine = Engine();
  s.engine.Load(cfg, eg);
  s.prepared = true;
}

}  // namespace granrheo::dem
