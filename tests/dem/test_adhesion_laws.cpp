// The adhesion laws beyond the paper's (dem/contact/pieces.hpp: DMT-like,
// JKR-like, capillary bridge), each set by C and W. Checked against analytic
// forms written here, not the pieces' own formulas: the force curve; the
// pull-off force, by scanning the curve; the work of separation, by
// quadrature of the curve and by letting two grains fly apart in the engine
// (energy in minus energy out, no damping); the hysteresis of the bonded
// laws; the run file's f0 and w0; a bonded run cut and restored is the same
// run, bit for bit.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "dem/contact/adhesion_table.hpp"
#include "dem/contact/law.hpp"
#include "dem/engine.hpp"
#include "dem/io/engine_state.hpp"
#include "dem/io/run_file.hpp"
#include "dem/run.hpp"
#include "dem/scene.hpp"
#include "dem/simulation.hpp"

namespace fs = std::filesystem;
using namespace granrheo::dem;
using contact::AdhesionLaw;

namespace {

constexpr double kF0 = 0.05, kK = 1000.0, kRange = 0.02;

// The analytic attraction across a gap g < range (force on i along n, < 0).
double GapForce(AdhesionLaw law, double g) {
  switch (law) {
    case AdhesionLaw::kDmt: return -kF0 * (1 - g / kRange);
    case AdhesionLaw::kJkr: return -kF0;
    case AdhesionLaw::kCapillary: return -kF0 * std::exp(-2 * g / kRange);
    default: return 0;
  }
}
// w0 = f0^2/2k + integral of the gap force, by hand.
double AnalyticWork(AdhesionLaw law) {
  const double contact = kF0 * kF0 / (2 * kK);
  switch (law) {
    case AdhesionLaw::kDmt: return contact + kF0 * kRange / 2;
    case AdhesionLaw::kJkr: return contact + kF0 * kRange;
    case AdhesionLaw::kCapillary: return contact + kF0 * (kRange / 2) * (1 - std::exp(-2.0));
    default: return contact;
  }
}

// Evaluates the law's normal force at overlap delta (< 0: a gap), at rest,
// friction and damping off, for a pair the law sees (bond on).
struct Curve {
  AdhesionLaw law;
  double operator()(double delta) const {
    double fn = 0;
    contact::VisitAdhesion(law, {kF0, kRange}, false, [&](const auto& ad) {
      using Ad = std::decay_t<decltype(ad)>;
      const contact::ContactLaw<contact::HookeNormal, contact::RestitutionDamping, contact::NoFriction, Ad> l{
          {kK}, contact::RestitutionDamping::Make(1.0, kK), {}, ad};
      const double r = 0.5, d = 2 * r - delta;
      if (!l.Interacts(d * d, r, r, true)) return;
      fn = l.Evaluate({delta, r, r, 1, 0, 0, 0, 1}, 0, 0).fn;
    });
    return fn;
  }
};

const AdhesionLaw kLaws[] = {AdhesionLaw::kDmt, AdhesionLaw::kJkr, AdhesionLaw::kCapillary};

std::string Name(AdhesionLaw law) { return contact::AdhesionLawName(law); }

// Two equal grains on the x axis in a large cell, nothing else.
Engine TwoGrains(AdhesionLaw law, double gap, double v_apart, double dt, double skin = 0.05) {
  ParticleArrays p;
  const double r = 0.5, L = 12;
  p.x = {L / 2 - r - gap / 2, L / 2 + r + gap / 2};
  p.y = {L / 2, L / 2};
  p.radius = {r, r};
  p.vx = {-v_apart / 2, v_apart / 2};
  p.vy = {0, 0};
  p.omega = {0, 0};
  EngineConfig c;
  c.k_n = kK;
  c.k_t = 0;
  c.friction = 0;
  c.restitution = 1;  // no damping: the energy that goes is the adhesion's work
  c.f0 = kF0;
  c.adhesion_law = law;
  c.adhesion_range = kRange;
  c.dt = dt;
  c.skin = skin;
  LeesEdwardsBox b;
  b.L = L;
  b.h = L;
  return Engine(c, p, b);
}

double KineticEnergy(const Engine& e) {
  const auto& p = e.particles();
  double k = 0;
  for (int i = 0; i < e.size(); ++i) k += 0.5 * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) / p.inv_mass[i];
  return k;
}

double CollisionTimeStep(const Engine& e) {
  const double m_red = 0.5 / e.particles().inv_mass[0];
  return std::numbers::pi * std::sqrt(m_red / kK) / 400;
}

}  // namespace

TEST(AdhesionLaws, TableOffersTheFourLawsByName) {
  std::vector<std::string> names;
  for (const auto& [name, law] : contact::kOfferedAdhesionLaws) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"constant", "dmt", "jkr", "capillary"}));
  for (AdhesionLaw law : kLaws) EXPECT_TRUE(contact::AdhesionLawRanged(law)) << Name(law);
}

// k delta - f0 in contact, the analytic attraction across a gap, nothing
// beyond the range.
TEST(AdhesionLaws, ForceCurvesAreTheAnalyticOnes) {
  for (AdhesionLaw law : kLaws) {
    const Curve f{law};
    for (double delta : {1e-3, 5e-5, 1e-9}) EXPECT_NEAR(f(delta), kK * delta - kF0, 1e-12) << Name(law) << " " << delta;
    for (double g : {1e-9, 0.003, 0.01, 0.0175, 0.0199})
      EXPECT_NEAR(f(-g), GapForce(law, g), 1e-12) << Name(law) << " gap " << g;
    for (double g : {0.0201, 0.05}) EXPECT_EQ(f(-g), 0.0) << Name(law) << " gap " << g;
  }
}

// The largest attraction over a scan from deep contact out past the range
// is f0, reached at touching.
TEST(AdhesionLaws, PullOffForceIsF0) {
  for (AdhesionLaw law : kLaws) {
    const Curve f{law};
    double most = 0, at = 0;
    for (int k = 0; k <= 200000; ++k) {
      const double delta = 2e-4 - k * 1e-7;  // 2e-4 (beyond delta_eq = 5e-5) to -0.0198
      if (-f(delta) > most) most = -f(delta), at = delta;
    }
    EXPECT_NEAR(most, kF0, 1e-6 * kF0) << Name(law);
    EXPECT_NEAR(at, 0.0, 1e-6) << Name(law);
  }
}

// w0 by quadrature of the curve from rest (delta_eq = f0/k) out past the
// range, against the analytic w0 and the piece's own Work().
TEST(AdhesionLaws, WorkOfSeparationByQuadrature) {
  for (AdhesionLaw law : kLaws) {
    const Curve f{law};
    const double from = kF0 / kK, to = -1.5 * kRange;
    const int n = 600000;
    const double h = (from - to) / n;
    double w = 0;  // work against the net force while delta goes from `from` to `to`
    for (int k = 0; k < n; ++k) w += -f(from - (k + 0.5) * h) * h;
    EXPECT_NEAR(w, AnalyticWork(law), 2e-4 * AnalyticWork(law)) << Name(law);
    EXPECT_NEAR(contact::AdhesionWork(law, kF0, kK, kRange), AnalyticWork(law), 1e-14) << Name(law);
    EXPECT_NEAR(contact::AdhesionRangeForWork(law, kF0, kK, AnalyticWork(law)), kRange, 1e-14) << Name(law);
  }
}

// Two grains at rest in contact, pulled apart with kinetic energy 2 w0: they
// leave with w0 (no damping, no friction), through the engine's touch test,
// bonds and list; the bonded laws only because the bond carries them across
// the gap. A skin of a fifth of the range rebuilds the list while they are
// bonded across it, so the bonds must survive rebuilds.
TEST(AdhesionLaws, GrainsFlyingApartLoseTheWorkOfSeparation) {
  for (AdhesionLaw law : kLaws) {
    const double w0 = AnalyticWork(law);
    Engine probe = TwoGrains(law, 0, 0, 1e-6);
    const double m = 1 / probe.particles().inv_mass[0];
    const double v = std::sqrt(2 * (2 * w0) / (0.5 * m));  // relative speed: KE = (m/2)/2 v^2 = 2 w0
    const double dt = CollisionTimeStep(probe);
    Engine e = TwoGrains(law, -kF0 / kK, v, dt, kRange / 5);
    const double ke0 = KineticEnergy(e);
    ASSERT_NEAR(ke0, 2 * w0, 1e-12 * w0);
    // Out past the range: the gap grows at ~v/sqrt(2) at least.
    const int steps = static_cast<int>(3 * (kRange + 1e-3) / (v / 2) / dt) + 10;
    e.Run(steps);
    const auto& p = e.particles();
    ASSERT_GT(p.x[1] - p.x[0] - 1.0, kRange) << Name(law) << ": still within range";
    EXPECT_NEAR(ke0 - KineticEnergy(e), w0, 2e-3 * w0) << Name(law);
    EXPECT_GE(e.rebuilds(), 4) << Name(law);
    EXPECT_EQ(e.lost_histories(), 0) << Name(law);
  }
}

// Approaching from within the range: the DMT-like law pulls across the gap;
// the bonded laws do nothing until the grains touch (no bond yet).
TEST(AdhesionLaws, BondedLawsDoNotPullBeforeTouching) {
  for (AdhesionLaw law : kLaws) {
    Engine e = TwoGrains(law, 0.6 * kRange, -0.02, 1e-4);
    const double ke0 = KineticEnergy(e);
    e.Run(100);  // the gap closes by 0.002, still > 0.5 range
    const double gained = KineticEnergy(e) - ke0;
    const auto& p = e.particles();
    ASSERT_GT(p.x[1] - p.x[0] - 1.0, 0.5 * kRange);
    if (law == AdhesionLaw::kDmt)
      EXPECT_GT(gained, 1e-6) << "the DMT-like law pulls across the gap";
    else
      EXPECT_EQ(gained, 0.0) << Name(law) << " pulled before a bond formed";
  }
}

// A bonded run cut and restored through the HDF5 state is the same run.
TEST(AdhesionLaws, BondedRunRestoredFromItsStateIsTheSameRun) {
  for (AdhesionLaw law : {AdhesionLaw::kJkr, AdhesionLaw::kCapillary}) {
    Engine whole = TwoGrains(law, -kF0 / kK, 0.2, 1e-4);
    Engine first = TwoGrains(law, -kF0 / kK, 0.2, 1e-4);
    whole.Run(2000);
    first.Run(500);  // mid-gap: bonded, not touching
    const auto& q = first.particles();
    const double gap = q.x[1] - q.x[0] - 1.0;
    ASSERT_GT(gap, 0.0) << Name(law);
    ASSERT_LT(gap, kRange) << Name(law);
    const fs::path file = fs::temp_directory_path() / ("granrheo_bond_state_" + Name(law) + ".h5");
    {
      H5::H5File f(file.string(), H5F_ACC_TRUNC);
      H5::Group g = f.createGroup("/state");
      io::WriteEngineState(g, first.State());
    }
    Engine second;
    {
      H5::H5File f(file.string(), H5F_ACC_RDONLY);
      second.Restore(first.config(), io::ReadEngineState(f.openGroup("/state")));
    }
    fs::remove(file);
    second.Run(1500);
    EXPECT_EQ(second.particles().vx, whole.particles().vx) << Name(law);
    EXPECT_EQ(second.particles().x, whole.particles().x) << Name(law);
  }
}

// The run file records f0 and the law's w0 and range; w0 is what W asked for,
// (I W)^2 / 2, and equals the quadrature of the law's force curve at the
// recorded f0, k and range.
TEST(AdhesionLaws, RunFileRecordsF0AndW0OfTheLaw) {
  const fs::path dir = fs::temp_directory_path() / "granrheo_adhesion_laws_run";
  fs::create_directories(dir);
  for (AdhesionLaw law : {AdhesionLaw::kConstant, AdhesionLaw::kDmt, AdhesionLaw::kJkr, AdhesionLaw::kCapillary}) {
    Scene s;
    s.grains = 100;
    s.I = 0.3;
    s.C = 2;
    s.K = 1e-3;
    s.adhesion_law = law;
    s.W = law == AdhesionLaw::kConstant ? 0.0 : 1.0;  // C sqrt(K)/I = 0.21
    SimulationOptions so;
    so.threads = 1;
    RunOptions ro;
    ro.window_strain = 0.3;
    ro.steady.min_transient_strain = 0.1;
    ro.max_transient_strain = 0.3;
    const RunResult r = RunSteadyShear(s, so, ro);
    const fs::path h5 = dir / (Name(law) + ".h5");
    io::WriteRunFile(h5, r);
    H5::H5File f(h5.string(), H5F_ACC_RDONLY);
    const H5::Group scene = f.openGroup("/scene");
    auto attr = [&](const char* name) {
      double v = 0;
      scene.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v);
      return v;
    };
    const double f0 = attr("f0"), w0 = attr("w0"), range = attr("adhesion_range"), k = attr("k_n");
    EXPECT_DOUBLE_EQ(f0, s.C) << Name(law);
    const double W = law == AdhesionLaw::kConstant ? s.C * std::sqrt(s.K) / s.I : s.W;
    EXPECT_NEAR(attr("W"), W, 1e-12 * W) << Name(law);
    EXPECT_NEAR(w0, 0.5 * (s.I * W) * (s.I * W), 1e-12 * w0) << Name(law);
    if (law == AdhesionLaw::kConstant) {
      EXPECT_EQ(range, 0.0);
      EXPECT_NEAR(w0, f0 * f0 / (2 * k), 1e-12 * w0);
      continue;
    }
    ASSERT_GT(range, 0.0) << Name(law);
    // Quadrature of the analytic curve at the recorded numbers.
    const int n = 400000;
    const double from = f0 / k, to = -range;
    const double h = (from - to) / n;
    double w = 0;
    for (int i = 0; i < n; ++i) {
      const double delta = from - (i + 0.5) * h;
      double fn;
      if (delta > 0) fn = k * delta - f0;
      else if (law == AdhesionLaw::kDmt) fn = -f0 * (1 + delta / range);
      else if (law == AdhesionLaw::kJkr) fn = -f0;
      else fn = -f0 * std::exp(2 * delta / range);
      w += -fn * h;
    }
    EXPECT_NEAR(w0, w, 1e-4 * w0) << Name(law);
  }
  fs::remove_all(dir);
}

// Refused up front, naming the field and the bound.
TEST(AdhesionLaws, ScenesRefuseAWTheLawCannotHave) {
  Scene s;
  s.C = 2;
  s.K = 1e-3;
  s.I = 0.3;  // C sqrt(K)/I = 0.2108
  std::string why;
  s.W = 1.0;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("W_requested = 1: the constant law's W is C sqrt(K) / I"), std::string::npos) << why;
  s.adhesion_law = AdhesionLaw::kJkr;
  EXPECT_TRUE(s.IsValid(&why)) << why;
  s.W = 0.2;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("needs W >= C sqrt(K) / I"), std::string::npos) << why;
  s.W = 0;
  EXPECT_FALSE(s.IsValid(&why));
  s.W = 50;  // w0 = 112: range 56 d
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("range of"), std::string::npos) << why;
  // W through a stiffness: energy_K = 4 K gives W = C sqrt(4 K) / I, twice the contact's own.
  s.W = 0;
  s.energy_K = 4e-3;
  EXPECT_TRUE(s.IsValid(&why)) << why;
  EXPECT_NEAR(CohesionEnergyNumber(s), 2 * s.C * std::sqrt(s.K) / s.I, 1e-15);
  EXPECT_NEAR(DeriveParameters(s).w0, s.C * s.C * 4e-3 / 2, 1e-15);
  s.energy_K = 5e-4;  // below K: less than the contact's own
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("energy_K = 0.0005: the jkr law needs W >= C sqrt(K) / I"), std::string::npos) << why;
  s.energy_K = 4e-3;
  s.W = 1;  // both, disagreeing
  EXPECT_FALSE(s.IsValid(&why));
  s.W = CohesionEnergyNumber(Scene{s.I, s.C, 4e-3});  // both, agreeing (as a run file gives them back)
  EXPECT_TRUE(s.IsValid(&why)) << why;
  s.energy_K = 0;
  s.C = 0;
  s.W = 1;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("needs C > 0"), std::string::npos) << why;
}

// Z counts the pairs a law acts on, across a gap too; Z_touching only those
// in contact. Both against a count over the engine's own pair list, in a
// sheared capillary cell (bridges across gaps) and a constant-law one (no
// pair acts beyond contact, so the two are equal).
TEST(AdhesionLaws, ZTouchingCountsOnlyThePairsInContact) {
  for (AdhesionLaw law : {AdhesionLaw::kConstant, AdhesionLaw::kCapillary}) {
    Scene s;
    s.grains = 200;
    s.I = 0.05;
    s.C = 4;
    s.K = 1e-3;
    s.adhesion_law = law;
    s.W = law == AdhesionLaw::kConstant ? 0.0 : 5.0;  // capillary range 0.1 d or so
    SimulationOptions so;
    so.threads = 1;
    Simulation sim(s, so);
    sim.Prepare();
    sim.Advance(0.5);
    const Sample obs = sim.Observe();
    // Z: the pairs the law acts on (the engine's list; whether a bridge
    // still holds depends on its history). Z_touching by brute force: every
    // pair and every Lees-Edwards image, overlapping or not.
    const Engine& e = sim.engine();
    const auto& p = e.particles();
    const auto& box = e.box();
    const std::size_t acting = e.Contacts().size();
    std::size_t touching = 0;
    const int n = p.size();
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        for (int sy = -1; sy <= 1; ++sy) {
          const double dist = std::hypot(box.Dx(p.x[i], p.x[j], sy), box.Dy(p.y[i], p.y[j], sy));
          touching += dist < p.radius[i] + p.radius[j];
        }
    EXPECT_DOUBLE_EQ(obs.Z, 2.0 * acting / n) << Name(law);
    EXPECT_DOUBLE_EQ(obs.Z_touching, 2.0 * touching / n) << Name(law);
    if (law == AdhesionLaw::kConstant) {
      EXPECT_EQ(obs.Z_touching, obs.Z);
    } else {
      EXPECT_GT(acting, touching) << "a capillary cell holds bridges across gaps";
      EXPECT_LT(obs.Z_touching, obs.Z);
      EXPECT_GT(obs.Z_touching, 0.5);
    }
  }
}
