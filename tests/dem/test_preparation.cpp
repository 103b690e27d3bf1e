// Preparation by tiling (SimulationOptions::prepare_tile_above): the cell
// made of k x k copies of a prepared tile must be the tile's own periodic
// image, so every intensive observable equals the tile's at the same instant
// (brute force: the tile is prepared separately, exactly as Prepare() does).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/engine.hpp"
#include "dem/simulation.hpp"

using namespace granrheo::dem;

namespace {

Scene Cohesive(int grains) {
  Scene s;
  s.grains = grains;
  s.I = 0.1;
  s.C = 5;
  s.seed = 11;
  return s;
}

SimulationOptions Tiling(int above, int tile) {
  SimulationOptions o;
  o.threads = 1;
  o.prepare_tile_above = above;
  o.prepare_tile_grains = tile;
  o.prepare_min_strain = 0.2;
  o.prepare_max_strain = 0.5;
  return o;
}

}  // namespace

// 4 x 400 grains, no surplus: the tiled cell is an exact repetition.
TEST(Preparation, TiledCellHasTheTilesObservables) {
  const Scene big = Cohesive(1600);
  Simulation tiled(big, Tiling(1000, 400));
  ASSERT_TRUE(tiled.Prepare());
  Scene one = big;
  one.grains = 400;  // k = floor(sqrt(1600 / 400)) = 2
  Simulation tile(one, Tiling(0, 400));
  ASSERT_TRUE(tile.Prepare());
  EXPECT_EQ(tiled.tile_steps(), tile.steps());
  EXPECT_EQ(tiled.steps(), 0);

  const auto& tb = tile.engine().box();
  const auto& bb = tiled.engine().box();
  EXPECT_EQ(tiled.engine().particles().size(), 1600);
  EXPECT_DOUBLE_EQ(bb.L, 2 * tb.L);
  EXPECT_DOUBLE_EQ(bb.h, 2 * tb.h);

  const Sample a = tile.Observe(), b = tiled.Observe();
  // Contacts across the copies' seams are the tile's across its periodic
  // boundaries (a wrong row shift or offset breaks them); the kinetic part
  // needs each row's streaming velocity. The tangential springs are not
  // copied (they restart at zero, as on a fresh packing), so only the normal
  // forces are the tile's: the trace of the stress, not each component.
  for (auto [name, x, y] : {std::tuple{"phi", a.phi, b.phi}, {"Z", a.Z, b.Z},
                            {"pressure", a.sxx + a.syy, b.sxx + b.syy}, {"kinetic", a.kinetic_energy, b.kinetic_energy}})
    EXPECT_NEAR(y, x, 1e-9 * std::max(1.0, std::abs(x))) << name;
  EXPECT_NEAR(b.syy, a.syy, 0.15);

  // And it shears on as a cell of its own: the barostat holds syy near P.
  double syy = 0;
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    tiled.Advance(0.02);
    syy += tiled.Observe().syy / n;
  }
  EXPECT_NEAR(syy, 1.0, 0.25);
}

// With a surplus the exact count is kept and the removed grains are spread
// over the copies; below the threshold nothing is tiled.
TEST(Preparation, TilingKeepsTheGrainCountAndTheThresholdHolds) {
  Simulation tiled(Cohesive(1990), Tiling(1000, 400));  // 4 x 498 = 1992: 2 removed
  ASSERT_TRUE(tiled.Prepare());
  EXPECT_EQ(tiled.engine().particles().size(), 1990);
  EXPECT_GT(tiled.tile_steps(), 0);
  Simulation plain(Cohesive(1990), Tiling(2000, 400));
  ASSERT_TRUE(plain.Prepare());
  EXPECT_EQ(plain.tile_steps(), 0);
  EXPECT_GT(plain.steps(), 0);
  SimulationOptions bad = Tiling(1000, 50);
  std::string why;
  ASSERT_FALSE(bad.IsValid(Cohesive(1990), &why));
  EXPECT_NE(why.find("prepare_tile_grains"), std::string::npos) << why;
}
