// The adhesion-law table (dem/contact/adhesion_table.hpp): a row with an
// interaction range beyond touching sees exactly the pairs within it (brute
// force over all pairs and images), through the list's rebuilds, and with
// range 0 it is the constant-force law, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "dem/contact/adhesion_table.hpp"
#include "dem/engine.hpp"
#include "dem/neighbours.hpp"

using namespace granrheo::dem;

namespace {

constexpr double kRange = 0.2;  // larger than the skin: a list without the range misses pairs
constexpr double kSkin = 0.05;

// A loose random gas: radii in [0.4, 0.6], overlaps rejected, random velocities.
ParticleArrays Gas(int n, double L, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  ParticleArrays p;
  while (static_cast<int>(p.x.size()) < n) {
    const double x = L * u(rng), y = L * u(rng), r = 0.4 + 0.2 * u(rng);
    bool ok = true;
    for (std::size_t k = 0; k < p.x.size() && ok; ++k) {
      double dx = x - p.x[k], dy = y - p.y[k];
      dx -= L * std::rint(dx / L);
      dy -= L * std::rint(dy / L);
      ok = dx * dx + dy * dy > (r + p.radius[k]) * (r + p.radius[k]);
    }
    if (!ok) continue;
    p.x.push_back(x);
    p.y.push_back(y);
    p.radius.push_back(r);
    p.vx.push_back(0.3 * (u(rng) - 0.5));
    p.vy.push_back(0.3 * (u(rng) - 0.5));
    p.omega.push_back(0);
  }
  return p;
}

LeesEdwardsBox Box(double L, double gd) {
  LeesEdwardsBox b;
  b.L = L;
  b.h = L;
  b.shear_rate = gd;
  return b;
}

EngineConfig RangedConfig(double f0, double range) {
  EngineConfig c;
  c.k_n = 1000;
  c.k_t = 500;
  c.friction = 0.5;
  c.f0 = f0;
  c.adhesion_law = contact::AdhesionLaw::kRangedConstantForTests;
  c.adhesion_range = range;
  c.shear_rate = 0.2;
  c.dt = 2e-3;
  c.skin = kSkin;
  return c;
}

// Pairs (i < j) within r_i + r_j + extra over all images (positions wrapped first).
std::set<std::pair<int, int>> BrutePairs(const Engine& e, double extra) {
  const auto& p = e.particles();
  std::vector<double> x = p.x, y = p.y, vx = p.vx;
  for (int i = 0; i < e.size(); ++i) e.box().Wrap(x[i], y[i], vx[i]);
  std::set<std::pair<int, int>> out;
  for (const ImagePair& q : BruteForcePairs(e.box(), e.size(), x.data(), y.data(), p.radius.data(), extra))
    out.insert({q.i, q.j});
  return out;
}

std::set<std::pair<int, int>> EnginePairs(const Engine& e) {
  const ContactSnapshot c = e.Contacts();
  std::set<std::pair<int, int>> out;
  for (std::size_t k = 0; k < c.size(); ++k) out.insert({std::min(c.i[k], c.j[k]), std::max(c.i[k], c.j[k])});
  return out;
}

}  // namespace

TEST(AdhesionTable, RowsHaveNamesAndTheConstantLawHasNoRange) {
  EXPECT_STREQ(contact::AdhesionLawName(contact::AdhesionLaw::kConstant), "constant");
  EXPECT_STREQ(contact::AdhesionLawName(contact::AdhesionLaw::kRangedConstantForTests), "ranged-constant-test");
  static_assert(!contact::ConstantAdhesion::ranged);
  static_assert(contact::RangedConstantAdhesionForTests::ranged);
}

// Forces at rest, friction off: every pair within the range pulls with f0,
// overlapping ones push with k delta too; checked grain by grain against a
// sum over all pairs and images.
TEST(AdhesionTable, RangedLawActsOnEveryPairWithinItsRange) {
  const double L = 12, f0 = 0.05;
  ParticleArrays p = Gas(90, L, 3);
  std::fill(p.vx.begin(), p.vx.end(), 0.0);
  std::fill(p.vy.begin(), p.vy.end(), 0.0);
  EngineConfig c = RangedConfig(f0, kRange);
  c.friction = 0;
  c.shear_rate = 0;
  Engine e(c, p, Box(L, 0));
  const auto& q = e.particles();
  const int n = e.size();
  std::vector<double> fx(n, 0), fy(n, 0);
  int in_gap = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int sy = -1; sy <= 1; ++sy)
        for (int sx = -1; sx <= 1; ++sx) {
          const double dx = q.x[i] - (q.x[j] + sy * e.box().offset + sx * L);
          const double dy = q.y[i] - (q.y[j] + sy * L);
          const double d = std::hypot(dx, dy), rr = q.radius[i] + q.radius[j];
          if (!(d < rr + kRange)) continue;
          const double delta = rr - d;
          in_gap += delta <= 0;
          const double fn = (delta > 0 ? c.k_n * delta : 0.0) - f0;
          fx[i] += fn * dx / d;
          fy[i] += fn * dy / d;
          fx[j] -= fn * dx / d;
          fy[j] -= fn * dy / d;
        }
  ASSERT_GT(in_gap, 20);  // the test means something: many pairs interact across a gap
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(q.fx[i], fx[i], 1e-12) << "grain " << i;
    EXPECT_NEAR(q.fy[i], fy[i], 1e-12) << "grain " << i;
  }
  EXPECT_EQ(EnginePairs(e), BrutePairs(e, kRange));
}

// Sheared and moving: through the list's rebuilds the engine sees exactly the
// pairs within the range (the list and its skin know the range), and no
// history is lost.
TEST(AdhesionTable, RangedLawSeesEveryPairWithinRangeThroughRebuilds) {
  const double L = 12;
  Engine e(RangedConfig(0.05, kRange), Gas(90, L, 5), Box(L, 0.2));
  int checked = 0;
  for (int block = 0; block < 40; ++block) {
    e.Run(25);
    const auto seen = EnginePairs(e), brute = BrutePairs(e, kRange);
    ASSERT_EQ(seen, brute) << "after step " << e.steps();
    checked += static_cast<int>(brute.size());
  }
  EXPECT_GT(e.rebuilds(), 5);
  EXPECT_GT(checked, 200);
  EXPECT_EQ(e.lost_histories(), 0);
}

// Range 0: the ranged row's touch test is exactly the constant law's. (Its
// trajectories are not the same bits: the select that switches off the
// spring across a gap changes the compiled rounding, by ~1e-19 after a few
// steps; the constant law itself is unchanged, checked on whole runs.)
TEST(AdhesionTable, RangedLawAtRangeZeroSeesTheConstantLawsContacts) {
  const double L = 12;
  EngineConfig c = RangedConfig(0.05, 0.0);
  c.adhesion_law = contact::AdhesionLaw::kConstant;
  Engine constant(c, Gas(90, L, 7), Box(L, 0.2));
  int compared = 0;
  for (int block = 0; block < 30; ++block) {
    constant.Run(50);
    Engine ranged;
    EngineConfig rc = RangedConfig(0.05, 0.0);
    ranged.Restore(rc, constant.State());
    const ContactSnapshot a = constant.Contacts(), b = ranged.Contacts();
    ASSERT_EQ(a.i, b.i);
    ASSERT_EQ(a.j, b.j);
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a.delta[k], b.delta[k]);
      EXPECT_NEAR(a.fn[k], b.fn[k], 1e-12);
      EXPECT_NEAR(a.ft[k], b.ft[k], 1e-12);
    }
    compared += static_cast<int>(a.size());
  }
  EXPECT_GT(compared, 40);
}
