// The stability envelope at CI size (StabilityOptions' defaults: 200 grains,
// window 2; about 2 minutes on one core): the refusal of n < 10 keeps a margin
// of at least 2 on the largest n that blew up, every n >= 10 runs with no
// trend of mu or phi with dt, and every corner of the range finishes sane or
// is refused with its reason. reports/stability.md is the same map at 1000
// grains (granrheo stability --profile full).
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "dem/simulation.hpp"
#include "app/workflow/stability.hpp"

namespace gd = granrheo::dem;
namespace gw = granrheo::workflow;

namespace {

std::string Lines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += "  " + x + "\n";
  return s;
}

}  // namespace

// One test, one map: ctest runs each test in its own process, so three tests
// sharing the map would compute it three times (2.5 CPU-minutes each).
TEST(StabilityEnvelope, TheMapAtCiSizeHoldsEveryCheck) {
  const gw::StabilityEnvelope env = gw::MapStabilityEnvelope(gw::StabilityOptions{});
  EXPECT_TRUE(env.Failures().empty()) << Lines(env.Failures()) << env.Markdown("test", "test");

  // The margin is only shown if the scan went far enough to blow up: n = 1
  // (omega dt = pi > 2 for the lightest pair) must, for every scene that runs.
  for (const auto& s : env.scans) {
    SCOPED_TRACE("scan K = " + std::to_string(s.K) + ", C = " + std::to_string(s.C));
    ASSERT_FALSE(s.probes.empty());
    if (s.probes.front().outcome.status == gw::ProbeStatus::kRefused) continue;
    EXPECT_GT(s.largest_unstable, 0);
    EXPECT_GE(s.margin(), env.options.required_margin);
    EXPECT_GE(s.mu_trend.points, 3);  // n = 100, 50, 20, 10
  }

  // Every corner finishes sane or is refused with a reason.
  for (const auto& c : env.corners) {
    SCOPED_TRACE("corner " + c.corner.name);
    EXPECT_NE(c.outcome.status, gw::ProbeStatus::kBlewUp) << c.outcome.reason;
    if (c.outcome.status == gw::ProbeStatus::kRefused) {
      EXPECT_FALSE(c.outcome.reason.empty());
    }
  }
}

// C K = 0.1 at K = 1e-2: adhesion alone overlaps contacts by half of the
// automatic max_overlap (0.2 d). It is refused before any work, naming C.
TEST(StabilityEnvelope, StrongCohesionOnSoftGrainsIsRefusedUpFront) {
  gd::Scene scene;
  scene.C = 10;
  scene.K = 1e-2;
  std::string bad;
  EXPECT_FALSE(gd::SimulationOptions{}.IsValid(scene, &bad));
  EXPECT_EQ(bad.rfind("C = 10:", 0), 0u) << bad;
  scene.C = 2;  // C K = 0.02 < 0.2 / 4
  std::string none;
  EXPECT_TRUE(gd::SimulationOptions{}.IsValid(scene, &none)) << none;
  EXPECT_DOUBLE_EQ(gd::AutoMaxOverlap(1e-3), 0.1);
  EXPECT_DOUBLE_EQ(gd::AutoMaxOverlap(1e-2), 0.2);
}

// IsValid: true for the defaults; else false with "field: reason", which
// MapStabilityEnvelope throws before any run.
TEST(StabilityEnvelope, OptionsNameTheFirstBadField) {
  gw::StabilityOptions o;
  std::string why = "untouched";
  EXPECT_TRUE(o.IsValid(&why));
  EXPECT_EQ(why, "untouched");
  EXPECT_TRUE(o.IsValid(nullptr));
  o.steps_per_collision = {10, 20};
  EXPECT_FALSE(o.IsValid(nullptr));
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "steps_per_collision: must be strictly decreasing (finest first: the reference)");
  o.trend_seeds = 0;
  EXPECT_THROW(
      {
        try {
          gw::MapStabilityEnvelope(o);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "trend_seeds: must be >= 1 (got 0)");
          throw;
        }
      },
      std::invalid_argument);
}
