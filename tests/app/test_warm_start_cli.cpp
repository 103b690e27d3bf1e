// simulate --warm-start RUN.h5: starts from a finished run of another I,
// records where it started, and refuses a donor of another scene, naming
// the parameter.
#include <H5Cpp.h>

#include <string>

#include "binary_fixture.hpp"

namespace {

class WarmStartCli : public granrheo::testing::BinaryTest {
 protected:
  WarmStartCli() : BinaryTest("granrheo_test_warm_start") {}
  static constexpr const char* kShort = "--grains 150 --strain 0.5 --min-transient-strain 0.5 --C 1 --seed 3 --quiet";
  std::string RunAttr(const std::string& file, const std::string& name) {
    H5::H5File f((dir_ / file).string(), H5F_ACC_RDONLY);
    H5::Attribute a = f.openGroup("/run").openAttribute(name);
    std::string v;
    a.read(a.getStrType(), v);
    return v;
  }
};

}  // namespace

TEST_F(WarmStartCli, StartsFromTheDonorAndRecordsIt) {
  ASSERT_EQ(RunCommand(std::string("simulate --I 0.2 ") + kShort + " --out donor.h5"), 0) << Err();
  ASSERT_EQ(RunCommand(std::string("simulate --I 0.1 ") + kShort + " --out warm.h5 --warm-start donor.h5"), 0)
      << Err();
  EXPECT_NE(Out().find("warm start from donor.h5 (I = 0.2)"), std::string::npos) << Out();
  const std::string note = RunAttr("warm.h5", "warm_start");
  EXPECT_NE(note.find("donor.h5"), std::string::npos) << note;
  EXPECT_NE(note.find("I = 0.2"), std::string::npos) << note;
  EXPECT_EQ(RunAttr("donor.h5", "warm_start"), "");
}

TEST_F(WarmStartCli, ADonorOfAnotherSceneOrWithoutStateIsRefusedByName) {
  ASSERT_EQ(RunCommand(std::string("simulate --I 0.2 ") + kShort + " --out donor.h5"), 0) << Err();
  EXPECT_EQ(RunCommand("simulate --I 0.1 --grains 200 --strain 0.5 --min-transient-strain 0.5 --C 1 --quiet "
                       "--out w.h5 --warm-start donor.h5"),
            2);
  EXPECT_NE(Err().find("scene.grains"), std::string::npos) << Err();
  EXPECT_EQ(RunCommand("simulate --I 0.1 --grains 150 --strain 0.5 --min-transient-strain 0.5 --C 2 --quiet "
                       "--out w.h5 --warm-start donor.h5"),
            2);
  EXPECT_NE(Err().find("scene.C"), std::string::npos) << Err();
  EXPECT_EQ(RunCommand(std::string("simulate --I 0.1 ") + kShort + " --out w.h5 --warm-start nothere.h5"), 2);
  EXPECT_NE(Err().find("nothere.h5"), std::string::npos) << Err();
  EXPECT_FALSE(std::filesystem::exists(dir_ / "w.h5"));
}

// At a fixed --W a ranged law's w0 and range follow I, so they differ
// between donor and case; what sets them (the law, W) must still match.
TEST_F(WarmStartCli, AFixedWLetsARangedLawWarmStartAcrossIButNotAcrossW) {
  const std::string law = " --adhesion-law jkr --W 2 ";
  ASSERT_EQ(RunCommand(std::string("simulate --I 0.2") + law + kShort + " --out donor.h5"), 0) << Err();
  ASSERT_EQ(RunCommand(std::string("simulate --I 0.1") + law + kShort + " --out warm.h5 --warm-start donor.h5"), 0)
      << Err();
  EXPECT_NE(RunAttr("warm.h5", "warm_start").find("I = 0.2"), std::string::npos);
  EXPECT_EQ(RunCommand(std::string("simulate --I 0.1 --adhesion-law jkr --W 3 ") + kShort +
                       " --out w.h5 --warm-start donor.h5"),
            2);
  EXPECT_NE(Err().find("scene.W_requested"), std::string::npos) << Err();
  EXPECT_EQ(RunCommand(std::string("simulate --I 0.1 --adhesion-law dmt --W 2 ") + kShort +
                       " --out w.h5 --warm-start donor.h5"),
            2);
  EXPECT_NE(Err().find("scene.adhesion_law"), std::string::npos) << Err();
}
