// Replica check in CI: are the SEs the runs report the spread their means
// really have? 6 cases (I = 0.1, 0.3; C = 0, 2, 10; K = 1e-3) x 8 seeds of
// small cells (200 grains, window 5 strain). Per quantity the pooled ratio
// sd / rms(SE) over the 42 dof must not say "SE low" (its 90% interval wholly
// above 1.11), and must stay below 1.3. The same runs judged by blocking's SE
// are flagged low for phi: the check has the power to fail. Measured here
// (spectral / blocking): mu 0.77 / 0.94, phi 1.11 / 1.99, Z 1.12 / 1.51,
// n_c 1.22 / 1.77; an SE scaled by 0.7 fails on phi, Z and n_c. The same grid
// through 'granrheo sweep' (2 threads per run: other trajectories) gave
// 1.05, 0.98, 1.20, 1.12 (reports/2026-12-16-replica-check).
// Window 5, not 3: at 3 strain phi has 2-20 effective samples per run
// (median ~6, below the 10 under which a run's summary calls its SE
// uncertain), and on an AMD EPYC VM, whose -march=native trajectories differ,
// phi pooled at 1.32 [1.13, 1.62] ("SE low"; 2.3 at I = 0.1, C = 10). At 5
// strain there: mu 0.82, phi 1.21 [1.03, 1.48], Z 1.00, n_c 1.28; phi's and
// n_c's SEs are still ~20% low in cells this small (issue 22, item 2). With
// the noise-lowered level choice and the AR(1) bias correction (same VM):
// mu 0.83, phi 1.24 [0.99, 1.56], Z 1.03, n_c 1.29 [1.08, 1.59]; penalising
// each level's shared noise as well gave phi 1.32 and n_c 1.32.
#include <future>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/workflow/replica_check.hpp"
#include "dem/run.hpp"

namespace gd = granrheo::dem;
namespace gw = granrheo::workflow;

namespace {

struct Case {
  double I, C;
};

gd::Measurements Shear(Case c, std::uint64_t seed) {
  gd::Scene scene;
  scene.I = c.I;
  scene.C = c.C;
  scene.K = 1e-3;
  scene.grains = 200;
  scene.seed = seed;
  gd::SimulationOptions sim;
  sim.threads = 1;
  gd::RunOptions run;
  run.window_strain = 5;
  return gd::RunSteadyShear(scene, sim, run).measurements;
}

}  // namespace

TEST(Replicas, PooledSpreadMatchesTheReportedSE) {
  const std::vector<Case> cases = {{0.1, 0}, {0.1, 2}, {0.1, 10}, {0.3, 0}, {0.3, 2}, {0.3, 10}};
  const int seeds = 8;
  std::vector<std::pair<std::string, gd::Measurements>> runs;
  // Two at a time: the CI machine has two cores.
  std::vector<std::future<gd::Measurements>> pending;
  std::vector<std::string> keys;
  for (const auto& c : cases)
    for (int s = 1; s <= seeds; ++s) {
      keys.push_back("I=" + std::to_string(c.I) + " C=" + std::to_string(c.C));
      pending.push_back(std::async(std::launch::deferred, Shear, c, static_cast<std::uint64_t>(s)));
    }
  for (std::size_t k = 0; k < pending.size(); k += 2) {
    auto a = std::async(std::launch::async, [&, k] { return pending[k].get(); });
    if (k + 1 < pending.size()) runs.emplace_back(keys[k + 1], pending[k + 1].get());
    runs.emplace_back(keys[k], a.get());
  }
  gw::ReplicaCheckOptions o;
  o.methods = {"spectral", "blocking"};
  struct Q {
    const char* name;
    gd::Estimate gd::Measurements::*member;
  };
  for (const Q q : {Q{"mu", &gd::Measurements::mu}, Q{"phi", &gd::Measurements::phi}, Q{"Z", &gd::Measurements::Z},
                    Q{"nc", &gd::Measurements::nc}}) {
    std::vector<gw::ReplicaValue> v;
    for (const auto& [key, m] : runs) {
      const gd::Estimate& e = m.*(q.member);
      v.push_back({key, e.mean, {e.se_spectral, e.se_blocking}});
    }
    const auto rows = gw::CheckReplicas(v, o);
    ASSERT_EQ(rows.size(), cases.size() + 1);
    const auto& pooled = rows.back();
    ASSERT_EQ(pooled.dof, 42);
    const auto& spectral = pooled.by_method[0];
    std::printf("%-4s pooled sd/rms(SE): spectral %.3f [%.3f, %.3f] coverage %.3f, blocking %.3f [%.3f, %.3f] "
                "coverage %.3f\n", q.name, spectral.ratio, spectral.low, spectral.high, spectral.coverage,
                pooled.by_method[1].ratio, pooled.by_method[1].low, pooled.by_method[1].high, pooled.by_method[1].coverage);
    EXPECT_NE(spectral.verdict, "SE low") << q.name;
    EXPECT_LT(spectral.ratio, 1.3) << q.name;
    if (std::string(q.name) == "phi") {
      EXPECT_EQ(pooled.by_method[1].verdict, "SE low") << "blocking, phi";
    }
  }
}
