// granrheo stability: the report a small scan writes, and its refusals.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "binary_fixture.hpp"

namespace {

class Stability : public granrheo::testing::BinaryTest {
 protected:
  Stability() : BinaryTest("granrheo_stability") {}
};

// One scene, three time steps: n = 1 (omega dt = pi) must blow up and be
// reported as the limit, with the margin 10 / 1.
TEST_F(Stability, SmallScanWritesTheLimitAndTheMargin) {
  const int rc = RunCommand("stability --K 1e-3 --C 0 --steps 20,10,1 --grains 100 --strain 1 "
                            "--max-transient-strain 1 --no-corners --out s.md");
  ASSERT_TRUE(rc == 0 || rc == 1) << Err();  // 1 = a check failed; the report is written either way
  const std::string md = Slurp(dir_ / "s.md");
  EXPECT_NE(md.find("# Stability envelope"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.001 | 0 | 1 | 10 | 10.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1 | blew up: "), std::string::npos) << md;
  EXPECT_NE(Err().find("stability: K = 0.001, C = 0, n = 20: "), std::string::npos) << Err();
}

TEST_F(Stability, StepsMustDecrease) {
  EXPECT_EQ(RunCommand("stability --steps 10,20 --out s.md"), 2);
  EXPECT_NE(Err().find("--steps: must be strictly decreasing"), std::string::npos) << Err();
  EXPECT_EQ(RunCommand("stability --steps 10,2.5 --out s.md"), 2);
  EXPECT_NE(Err().find("--steps: '2.5'"), std::string::npos) << Err();
  EXPECT_FALSE(std::filesystem::exists(dir_ / "s.md"));
}

TEST_F(Stability, UnwritableReportIsRefusedBeforeAnyRun) {
  EXPECT_EQ(RunCommand("stability --out no/such/dir/s.md"), 1);
  EXPECT_NE(Err().find("--out 'no/such/dir/s.md'"), std::string::npos) << Err();
  EXPECT_EQ(Err().find("stability: K ="), std::string::npos) << Err();  // nothing ran
}

}  // namespace
