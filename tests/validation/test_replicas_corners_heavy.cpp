// Replica check at the corners of the paper's range (issue 9): I = 5e-3 and
// 0.01 with C = 0 and 10, I = 0.3 with C = 10, and K = 1e-5 (I = 0.052,
// C = 2); 400 grains, strain 5 (the quick profile's cells), 12 seeds each:
// 72 runs, about 1 h on 2 cores (58 min measured, 2026-12-17). Too long for CI: label validation_heavy,
// run with GRANRHEO_HEAVY=1 scripts/run-tests.sh -L heavy.
//
// It drives the real binary: `granrheo sweep` per corner into one campaign
// directory, then `granrheo replicas --fail-on-low`, which exits 3 when the
// pooled spectral SE of any quantity is low (its 90% interval wholly above
// 1.11). GRANRHEO_REPLICA_CAMPAIGN=DIR keeps the campaign there (a rerun
// keeps its finished runs), GRANRHEO_REPLICA_SEEDS=N and
// GRANRHEO_REPLICA_GRAINS=N shrink it (a plumbing check, not the physics).
// Beyond the exit code: pooled ratios of mu, phi, Z and n_c below 1.3, and
// blocking's phi flagged low (the check has the power to fail).
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/app/binary_fixture.hpp"

namespace {

class ReplicasCorners : public granrheo::testing::BinaryTest {
 protected:
  ReplicasCorners() : BinaryTest("granrheo_test_replicas_corners") {}
};

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

}  // namespace

TEST_F(ReplicasCorners, PooledSpreadMatchesTheReportedSEAtEveryCorner) {
  namespace fs = std::filesystem;
  const char* keep = std::getenv("GRANRHEO_REPLICA_CAMPAIGN");
  const fs::path campaign = keep && *keep ? fs::absolute(keep) : dir_ / "campaign";
  fs::create_directories(campaign);
  const int seeds = EnvInt("GRANRHEO_REPLICA_SEEDS", 12);
  const int grains = EnvInt("GRANRHEO_REPLICA_GRAINS", 400);
  ASSERT_GE(seeds, 2);
  std::string seed_list;
  for (int s = 1; s <= seeds; ++s) seed_list += (s > 1 ? "," : "") + std::to_string(s);
  struct Corner {
    const char *I, *C, *K;
  };
  for (const Corner c : {Corner{"0.005", "0", "1e-3"}, Corner{"0.005", "10", "1e-3"}, Corner{"0.01", "0", "1e-3"},
                         Corner{"0.01", "10", "1e-3"}, Corner{"0.3", "10", "1e-3"}, Corner{"0.052", "2", "1e-5"}}) {
    const std::string args = std::string("sweep --I ") + c.I + " --C " + c.C + " --K " + c.K + " --seeds " + seed_list +
                             " --grains " + std::to_string(grains) + " --strain 5 --quiet --dir '" +
                             (campaign / "runs").string() + "'";
    ASSERT_EQ(RunCommand(args), 0) << args << "\n" << Err();
  }
  const int rc = RunCommand("replicas --dir '" + (campaign / "runs").string() + "' --fail-on-low");
  std::printf("%s\n", Out().c_str());
  ASSERT_NE(rc, 1) << Err();
  ASSERT_NE(rc, 2) << Err();
  EXPECT_EQ(rc, 0) << Err();

  // Pooled rows of replicas.csv: ratio per (quantity, method).
  const auto lines = Lines(Slurp(campaign / "runs" / "replicas.csv"));
  ASSERT_GT(lines.size(), 1u);
  const auto h = granrheo::testing::CsvHeader(lines[0]);
  std::map<std::string, double> pooled;
  std::map<std::string, std::string> verdict;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    if (lines[r].rfind("pooled,", 0) != 0) continue;
    const auto f = granrheo::testing::CsvFields(lines[r]);
    const std::string key = f[h.at("quantity")] + "/" + f[h.at("method")];
    pooled[key] = std::stod(f[h.at("ratio")]);
    verdict[key] = f[h.at("verdict")];
  }
  // The fixed bound and the power check need the full campaign's dof (a
  // 2-seed plumbing run scatters by +-40%).
  const bool full = grains >= 400 && seeds >= 8;
  for (const char* q : {"mu", "phi", "Z", "nc"}) {
    const std::string key = std::string(q) + "/spectral";
    ASSERT_TRUE(pooled.count(key)) << key;
    EXPECT_NE(verdict[key], "SE low") << key;
    if (full) EXPECT_LT(pooled[key], 1.3) << key;
  }
  if (full) EXPECT_EQ(verdict["phi/blocking"], "SE low") << "the check lost its power";
}
