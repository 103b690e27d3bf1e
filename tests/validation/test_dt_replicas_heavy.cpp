// Replica validation of the default time step (issue 19, item 1): at six
// corners of the paper's range, 24 seeds at the default dt = t_c/n
// (dem::Scene's steps_per_collision) and 24 at t_c/100; per quantity (mu,
// phi, Z, n_c, F, A) the pooled shift default - t_c/100 in units of one run's
// SE must stay below 0.3, and no corner alone may shift beyond a Bonferroni
// band (`granrheo shift --fail-on-shift`, app/workflow/shift_check.hpp).
//
// Corners: I = 5e-3 and 0.3 with C = 0 and 10 at K = 1e-3, and I = 0.3 with
// C = 0 and 10 at K = 1e-5 (the stiff grains, where the steps per strain are
// 10x those of K = 1e-3). The other two corners of the range, I = 5e-3 at
// K = 1e-5, cost 10x an I = 5e-3, K = 1e-3 case each (~15 min per run at
// 400 grains) and are left out. 400 grains, strain 5 (the quick profile's
// cells). 24 seeds, not 12: the pooled shift's SE is then 0.12 run SE, so a
// quantity that does not shift fails the 0.3 bound 1.2% of the time (8% with
// 12 seeds), and a shift of 0.40 is caught 80% of the time. The t_c/100 runs
// take ~38 min on 2 cores of an AMD EPYC VM shared with other work, the
// default t_c/40 16 more (reports/2026-12-23-coarse-dt/, which keeps the
// campaigns: t_c/40 passes, t_c/20 fails on A). Too long
// for CI: label validation_heavy, and it skips unless GRANRHEO_HEAVY=1:
//   GRANRHEO_HEAVY=1 scripts/run-tests.sh -L heavy
// GRANRHEO_DT_CAMPAIGN=DIR keeps the campaign there (a rerun keeps its
// finished runs), GRANRHEO_DT_NEW=n checks another n than the default, and
// GRANRHEO_DT_SEEDS / GRANRHEO_DT_GRAINS shrink it (a plumbing check: the
// 0.3 bound is then not asked, only the command's verdict).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dem/scene.hpp"
#include "tests/app/binary_fixture.hpp"

namespace {

class DtReplicas : public granrheo::testing::BinaryTest {
 protected:
  DtReplicas() : BinaryTest("granrheo_test_dt_replicas") {}
};

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

}  // namespace

TEST_F(DtReplicas, DefaultStepMeasuresWhatTcOver100MeasuresAtSixCorners) {
  namespace fs = std::filesystem;
  if (EnvInt("GRANRHEO_HEAVY", 0) != 1) GTEST_SKIP() << "a campaign of about an hour: set GRANRHEO_HEAVY=1";
  const char* keep = std::getenv("GRANRHEO_DT_CAMPAIGN");
  const fs::path campaign = keep && *keep ? fs::absolute(keep) : dir_ / "campaign";
  const int seeds = EnvInt("GRANRHEO_DT_SEEDS", 24);
  const int grains = EnvInt("GRANRHEO_DT_GRAINS", 400);
  const int n_ref = 100, n_new = EnvInt("GRANRHEO_DT_NEW", granrheo::dem::Scene{}.steps_per_collision);
  ASSERT_GE(seeds, 3);
  ASSERT_LT(n_new, n_ref) << "the default step is already t_c/100 or finer: nothing to validate";
  std::string seed_list;
  for (int s = 1; s <= seeds; ++s) seed_list += (s > 1 ? "," : "") + std::to_string(s);
  struct Grid {
    const char *I, *C, *K;
  };
  // Two sweep grids per step: {5e-3, 0.3} x {0, 10} at K = 1e-3, then 0.3 x {0, 10} at K = 1e-5.
  const Grid grids[] = {{"0.005,0.3", "0,10", "1e-3"}, {"0.3", "0,10", "1e-5"}};
  const auto dir_of = [&](int n) { return campaign / ("n" + std::to_string(n)); };
  for (const int n : {n_ref, n_new})
    for (const Grid& g : grids) {
      const auto start = std::chrono::steady_clock::now();
      const std::string args = std::string("sweep --I ") + g.I + " --C " + g.C + " --K " + g.K + " --seeds " +
                               seed_list + " --grains " + std::to_string(grains) + " --strain 5 --steps-per-collision " +
                               std::to_string(n) + " --quiet --dir '" + dir_of(n).string() + "'";
      ASSERT_EQ(RunCommand(args), 0) << args << "\n" << Err();
      std::printf("%s: %.0f s\n", args.c_str(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  const std::string shift = "shift --ref '" + dir_of(n_ref).string() + "' --new '" + dir_of(n_new).string() +
                            "' --out '" + campaign.string() + "' --fail-on-shift";
  const int rc = RunCommand(shift);
  std::printf("%s\n%s", shift.c_str(), Out().c_str());
  ASSERT_NE(rc, 1) << Err();
  ASSERT_NE(rc, 2) << Err();
  EXPECT_EQ(rc, 0) << Err();

  // Pooled rows of shift.csv: the shift per quantity, and the power rows.
  const auto lines = Lines(Slurp(campaign / "shift.csv"));
  ASSERT_GT(lines.size(), 1u);
  const auto h = granrheo::testing::CsvHeader(lines[0]);
  std::map<std::string, double> pooled;
  std::map<std::string, int> cases;
  int power_rows = 0;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto f = granrheo::testing::CsvFields(lines[r]);
    if (f[0] == "pooled") pooled[f[h.at("quantity")]] = std::stod(f[h.at("shift")]);
    else if (f[0] == "power") ++power_rows;
    else ++cases[f[h.at("quantity")]];
  }
  EXPECT_EQ(power_rows, 3);
  const bool full = grains >= 400 && seeds >= 24;
  for (const char* q : {"mu", "phi", "Z", "nc", "F", "A"}) {
    ASSERT_TRUE(pooled.count(q)) << q;
    EXPECT_EQ(cases[q], 6) << q << ": every corner in both sets";
    if (full) {
      EXPECT_LT(std::fabs(pooled[q]), 0.3) << q;
    }
  }
}
