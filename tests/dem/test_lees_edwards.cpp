// Lees-Edwards images and neighbour finding against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "dem/engine.hpp"
#include "dem/lees_edwards.hpp"
#include "dem/neighbours.hpp"
#include "dem/simulation.hpp"

using namespace granrheo::dem;

namespace {

LeesEdwardsBox MakeBox(double L, double h, double offset, double gd) {
  LeesEdwardsBox b;
  b.L = L;
  b.h = h;
  b.offset = offset;
  b.shear_rate = gd;
  return b;
}

std::vector<ImagePair> ListedPairs(const NeighbourPairs& p) {
  std::vector<ImagePair> out;
  for (std::size_t q = 0; q < p.size(); ++q) out.push_back({p.i[q], p.j[q], p.sy[q]});
  return out;
}

}  // namespace

TEST(LeesEdwards, CrossingTheTopShiftsXByMinusOffsetAndVxByMinusJump) {
  const double L = 10, h = 8, off = 3, gd = 0.5;
  const LeesEdwardsBox b = MakeBox(L, h, off, gd);
  double x = 2, y = h + 0.1, vx = 1;
  b.Wrap(x, y, vx);
  EXPECT_NEAR(y, 0.1, 1e-12);
  EXPECT_NEAR(x, 2 - off + L, 1e-12);  // 2 - 3 wraps to 9
  EXPECT_NEAR(vx, 1 - gd * h, 1e-12);
  // And back across the bottom.
  double x2 = 2, y2 = -0.1, vx2 = 1;
  b.Wrap(x2, y2, vx2);
  EXPECT_NEAR(y2, h - 0.1, 1e-12);
  EXPECT_NEAR(x2, 2 + off, 1e-12);
  EXPECT_NEAR(vx2, 1 + gd * h, 1e-12);
  // Inside: untouched.
  double x3 = 4, y3 = 4, vx3 = 1;
  b.Wrap(x3, y3, vx3);
  EXPECT_EQ(x3, 4);
  EXPECT_EQ(y3, 4);
  EXPECT_EQ(vx3, 1);
}

TEST(LeesEdwards, ImageOffsetFollowsTheIntegratedShear) {
  LeesEdwardsBox b = MakeBox(10, 8, 0, 0.5);
  for (int s = 0; s < 1000; ++s) b.AdvanceOffset(0.01);
  // offset = gd * h * t mod L = 0.5*8*10 = 40 -> 0
  EXPECT_NEAR(std::fmod(b.offset + 5, 10) - 5, 0.0, 1e-9);
  b.AdvanceOffset(0.1);
  EXPECT_NEAR(b.offset, 0.4, 1e-9);
}

TEST(LeesEdwards, GrainCrossingInTheEngineMatchesTheImageRule) {
  EngineConfig cfg;
  cfg.shear_rate = 0.2;
  cfg.dt = 1e-3;
  cfg.sort_every = 0;
  ParticleArrays p;
  p.Resize(2);
  p.radius = {0.5, 0.5};
  p.x = {5, 15};
  p.y = {9.95, 5};
  p.vy = {1.0, 0.0};
  p.vx = {0.3, 0.0};
  LeesEdwardsBox box = MakeBox(20, 10, 0, 0.2);
  box.offset = 4.0;
  Engine eng(cfg, p, box);
  const auto rebuilds = eng.rebuilds();
  eng.Run(120);  // grain 0 moves up by 0.12 < skin/2 and crosses y = h
  ASSERT_EQ(eng.rebuilds(), rebuilds);
  const double off = eng.box().offset;
  const auto& q0 = eng.particles();
  // Unwrapped until the next rebuild; force one and compare with the rule.
  const double x_unwrapped = q0.x[0], y_unwrapped = q0.y[0];
  ASSERT_GT(y_unwrapped, 10.0);
  eng.Rebuild();
  const auto& q = eng.particles();
  EXPECT_NEAR(q.y[0], y_unwrapped - 10.0, 1e-12);
  double expect_x = x_unwrapped - off;
  expect_x -= 20 * std::floor(expect_x / 20);
  EXPECT_NEAR(q.x[0], expect_x, 1e-12);
  EXPECT_NEAR(q.vx[0], 0.3 - 0.2 * 10, 1e-12);
}

TEST(LeesEdwards, ForceAcrossTheBoundaryEqualsTheInteriorForce) {
  // Pair A: grain 1 near the bottom, its upper image touching grain 0 near
  // the top. Pair B: the same relative position and velocity, in the interior.
  const double L = 12, h = 10, gd = 0.3, off = 4.7;
  EngineConfig cfg;
  cfg.shear_rate = gd;
  cfg.dt = 2e-4;
  cfg.sort_every = 0;
  cfg.f0 = 0.5;
  const double rel_x = 0.55, rel_y = -0.7;  // r_1(image) - r_0
  ParticleArrays a;
  a.Resize(2);
  a.radius = {0.5, 0.45};
  a.x = {3.0, 3.0 + rel_x - off + L};
  a.y = {h - 0.3, h - 0.3 + rel_y - h};
  a.vx = {0.1, -0.2};
  a.vy = {0.05, -0.1};
  a.omega = {0.3, -0.1};
  ParticleArrays b = a;
  b.x = {3.0, 3.0 + rel_x};
  b.y = {5.0, 5.0 + rel_y};
  b.vx = {0.1, -0.2 + gd * h};  // the image moves faster by gd*h
  Engine ea(cfg, a, MakeBox(L, h, off, gd));
  Engine eb(cfg, b, MakeBox(L, h, off, gd));
  ASSERT_EQ(ea.Contacts().size(), 1u);
  EXPECT_NE(ea.particles().fx[0], 0.0);
  EXPECT_NE(ea.particles().torque[0], 0.0);
  for (int s = 0; s < 200; ++s) {
    const auto& pa = ea.particles();
    const auto& pb = eb.particles();
    EXPECT_NEAR(pa.fx[0], pb.fx[0], 1e-9);
    EXPECT_NEAR(pa.fy[0], pb.fy[0], 1e-9);
    EXPECT_NEAR(pa.torque[0], pb.torque[0], 1e-9);
    EXPECT_NEAR(pa.torque[1], pb.torque[1], 1e-9);
    ea.Step();
    eb.Step();
  }
}

TEST(Neighbours, MatchBruteForceInRandomShearedConfigurations) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  // One workspace through every trial, as the engine keeps it between
  // rebuilds: cells, grain counts and threads change from trial to trial.
  NeighbourWorkspace workspace;
  for (int trial = 0; trial < 60; ++trial) {
    const double L = 6 + 6 * u(rng), h = 5 + 7 * u(rng);
    // Include the special offsets 0 and exactly L/2, and random ones.
    const double off = trial % 3 == 0 ? 0.0 : (trial % 3 == 1 ? L / 2 : L * u(rng));
    const LeesEdwardsBox box = MakeBox(L, h, off, 0.1);
    const int n = 150 - 40 * (trial % 4 == 3);
    std::vector<double> x(n), y(n), r(n);
    for (int i = 0; i < n; ++i) {
      x[i] = L * u(rng);
      y[i] = h * u(rng);
      r[i] = 0.4 + 0.2 * u(rng);
    }
    // Grains exactly on the boundaries.
    x[0] = 0.0; y[0] = 0.0;
    x[1] = L * (1 - 1e-15); y[1] = h * (1 - 1e-15);
    x[2] = 0.5 * L; y[2] = 0.0;
    x[3] = std::fmod(0.5 * L + off, L); y[3] = h * (1 - 1e-15);
    const double skin = 0.3;
    NeighbourPairs list;
    BuildNeighbourPairs(box, n, x.data(), y.data(), r.data(), 0.6, skin, 1 + trial % 2, list, workspace);
    const auto listed = ListedPairs(list);
    const auto brute = BruteForcePairs(box, n, x.data(), y.data(), r.data(), skin);
    // Brute force counts every image separately: no pair may have two images.
    std::set<std::pair<int, int>> unique;
    for (auto& pq : brute) unique.insert({pq.i, pq.j});
    ASSERT_EQ(unique.size(), brute.size()) << "box too small for a unique image";
    std::set<ImagePair> listed_set(listed.begin(), listed.end());
    EXPECT_EQ(listed_set.size(), listed.size()) << "duplicate pairs, trial " << trial;
    EXPECT_EQ(listed, brute) << "trial " << trial << " offset " << off;
  }
}

TEST(Neighbours, ListCoversEveryContactOverManyStepsAndHeightChanges) {
  Scene scene;
  scene.grains = 200;
  scene.I = 0.2;
  SimulationOptions opt;
  opt.threads = 1;
  opt.prepare_min_strain = 0.1;
  opt.prepare_max_strain = 0.3;
  Simulation sim(scene, opt);
  sim.Prepare();
  Engine eng = sim.engine();
  eng.SetBarostat(false);
  std::int64_t rebuilds0 = eng.rebuilds();
  int checked = 0, boundary_contacts = 0;
  for (int s = 0; s < 6000; ++s) {
    // Oscillating height: compress and dilate by a few percent.
    eng.SetFixedHeightRate(0.3 * std::sin(s * 2e-3));
    eng.Step();
    if (s % 7 != 0) continue;
    const auto& p = eng.particles();
    const auto brute =
        BruteForcePairs(eng.box(), p.size(), p.x.data(), p.y.data(), p.radius.data(), 0.0);
    std::set<ImagePair> listed;
    for (auto& q : ListedPairs(eng.pairs())) listed.insert(q);
    for (const auto& b : brute) {
      ASSERT_TRUE(listed.count(b)) << "contact " << b.i << "-" << b.j << " image " << b.sy
                                   << " missing from the list at step " << s;
      boundary_contacts += b.sy != 0;
    }
    ASSERT_EQ(eng.Contacts().size(), brute.size());
    ++checked;
  }
  EXPECT_GT(checked, 800);
  EXPECT_GT(boundary_contacts, 0);  // the boundary was exercised
  EXPECT_GT(eng.rebuilds() - rebuilds0, 3);
  EXPECT_EQ(eng.lost_histories(), 0);
}

// Contact histories survive rebuilds and Lees-Edwards crossings: a run that
// rebuilds its list only when the skin demands it follows the same
// trajectory as one that rebuilds (and wraps every grain) at every step. A
// tangential spring lost or reset at a rebuild, or carried to the wrong
// image across the boundary, changes the trajectory by far more than the
// round-off both runs share. Measured: positions agree to 2e-11 d after 3000
// steps, growing smoothly from 1e-14. This test found that the barostat's
// stretch of y left vx's mean-flow part behind, so the runs parted at the
// first crossing (0.4 d by the end); it fails so without that fix.
TEST(Neighbours, RebuildingEveryStepGivesTheSameTrajectory) {
  Scene scene;
  scene.grains = 200;
  scene.I = 0.3;  // fast shear: grains cross the top and bottom within the run
  scene.C = 1;
  SimulationOptions opt;
  opt.threads = 1;
  opt.sort_every = 0;  // same array order in both runs
  opt.prepare_min_strain = 0.1;
  opt.prepare_max_strain = 0.3;
  Simulation sim(scene, opt);
  sim.Prepare();
  Engine lazy = sim.engine();
  Engine eager = sim.engine();
  eager.mutable_config().skin = 1e-12;  // any motion triggers a rebuild
  const std::int64_t lazy0 = lazy.rebuilds(), eager0 = eager.rebuilds();
  constexpr int kSteps = 3000;
  int crossings = 0;
  for (int s = 0; s < kSteps; ++s) {
    const std::vector<double> y_before = eager.particles().y;
    lazy.Step();
    eager.Step();
    const auto& p = eager.particles();
    for (int i = 0; i < p.size(); ++i) {
      crossings += std::abs(p.y[i] - y_before[i]) > 0.5 * eager.box().h;
      // Wrapped every step: no grain is outside the cell.
      ASSERT_TRUE(p.x[i] >= 0 && p.x[i] < eager.box().L && p.y[i] >= 0 && p.y[i] < eager.box().h)
          << "grain " << i << " at (" << p.x[i] << ", " << p.y[i] << ") step " << s;
    }
  }
  EXPECT_GE(eager.rebuilds() - eager0, kSteps - 1);
  EXPECT_LT(lazy.rebuilds() - lazy0, kSteps / 20);
  EXPECT_GT(crossings, 0);  // the boundary was exercised
  lazy.Rebuild();  // wraps the lazy run's grains too (no change to the dynamics)
  const auto& a = lazy.particles();
  const auto& b = eager.particles();
  const LeesEdwardsBox& box = lazy.box();
  double dmax = 0, vmax = 0;
  for (int i = 0; i < a.size(); ++i) {
    // A grain within round-off of y = 0 or h may be wrapped in one run only:
    // compare it through the image rule.
    const int sy = a.y[i] - b.y[i] > 0.5 * box.h ? 1 : (a.y[i] - b.y[i] < -0.5 * box.h ? -1 : 0);
    dmax = std::max({dmax, std::abs(box.Dx(a.x[i], b.x[i], sy)), std::abs(box.Dy(a.y[i], b.y[i], sy))});
    vmax = std::max({vmax, std::abs(box.Dvx(a.vx[i], b.vx[i], sy)), std::abs(a.vy[i] - b.vy[i]),
                     std::abs(a.omega[i] - b.omega[i])});
  }
  EXPECT_LT(dmax, 1e-9);
  EXPECT_LT(vmax, 1e-8);
  EXPECT_EQ(lazy.lost_histories(), 0);
  EXPECT_EQ(eager.lost_histories(), 0);
  RecordProperty("max_position_difference", std::to_string(dmax));
  std::printf("max position difference %.3g d, velocity %.3g, crossings %d\n", dmax, vmax, crossings);
}
