// Where the binary finds its data (common/data_dir.hpp): a copy of it in
// PREFIX/bin reads PREFIX/share/granrheo/data, as `cmake --install` lays it
// out, and $GRANRHEO_DATA overrides both that and the source tree.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/app/binary_fixture.hpp"

namespace fs = std::filesystem;

namespace {

class DataDir : public granrheo::testing::BinaryTest {
 protected:
  DataDir() : BinaryTest("granrheo_datadir") {}
  // A data directory with one plan, `name`, and the paper's constants.
  fs::path MakeData(const fs::path& dir, const std::string& name) {
    fs::create_directories(dir / "plans");
    fs::create_directories(dir / "paper");
    fs::copy_file(fs::path(GRANRHEO_SOURCE_DIR) / "data/plans/smoke.plan", dir / "plans" / (name + ".plan"));
    for (const char* f : {"constants.csv", "sampling.csv"})
      fs::copy_file(fs::path(GRANRHEO_SOURCE_DIR) / "data/paper" / f, dir / "paper" / f);
    return dir;
  }
  // `BIN args` in dir_ after `env`; stdout and stderr as RunCommand's.
  int Run(const fs::path& bin, const std::string& args, const std::string& env = "") {
    const std::string cmd = "cd '" + dir_.string() + "' && " + env + " '" + bin.string() + "' " + args +
                            " >stdout.txt 2>stderr.txt";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

TEST_F(DataDir, AnInstalledCopyReadsItsOwnShareDirectory) {
  const fs::path prefix = dir_ / "prefix";
  fs::create_directories(prefix / "bin");
  fs::copy_file(GRANRHEO_BINARY, prefix / "bin" / "granrheo");
  fs::permissions(prefix / "bin" / "granrheo", fs::perms::owner_all);
  const fs::path data = MakeData(prefix / "share" / "granrheo" / "data", "onlyhere");

  EXPECT_EQ(Run(prefix / "bin" / "granrheo", "reproduce --profile nope"), 2);
  EXPECT_NE(Err().find("no plan 'nope' in " + (data / "plans").string() + " (known: onlyhere)"), std::string::npos)
      << Err();
  EXPECT_EQ(Run(prefix / "bin" / "granrheo", "fit --help"), 0);
  EXPECT_NE(Out().find((data / "paper" / "constants.csv").string()), std::string::npos) << Out();
  EXPECT_EQ(Run(prefix / "bin" / "granrheo", "reproduce --help"), 0);
  EXPECT_NE(Out().find("Plans: " + (data / "plans").string()), std::string::npos) << Out();
  // The build tree's binary has no share/ beside it: the source tree's data.
  EXPECT_EQ(RunCommand("reproduce --profile nope"), 2);
  EXPECT_NE(Err().find(std::string(GRANRHEO_SOURCE_DIR) + "/data/plans"), std::string::npos) << Err();
}

// `cmake --install` to a temporary prefix: the installed binary, run from
// a directory that is neither the prefix nor the checkout, fits synthetic
// data against the paper's constants and plans the smoke profile.
TEST_F(DataDir, InstallToAPrefixGivesAToolThatRunsFromAnywhere) {
  const fs::path prefix = dir_ / "inst";
  const std::string install = "'" GRANRHEO_CMAKE "' --install '" GRANRHEO_BUILD_DIR "' --prefix '" +
                              prefix.string() + "' >install.txt 2>&1";
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " + install).c_str()), 0) << Slurp(dir_ / "install.txt");
  const fs::path bin = prefix / "bin" / "granrheo";
  ASSERT_TRUE(fs::exists(bin));
  ASSERT_TRUE(fs::exists(prefix / "share/granrheo/data/paper/constants.csv"));
  fs::create_directories(dir_ / "elsewhere");
  EXPECT_EQ(Run(bin, "--version"), 0);
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "/elsewhere' && '" + bin.string() +
                         "' fit --synthetic 1 >../stdout.txt 2>../stderr.txt").c_str()),
            0)
      << Err();
  EXPECT_NE(Out().find("mu0"), std::string::npos) << Out();
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "/elsewhere' && '" + bin.string() +
                         "' reproduce --profile smoke --dry-run >../stdout.txt 2>../stderr.txt").c_str()),
            0)
      << Err();
  EXPECT_NE(Out().find((prefix / "share/granrheo/data/plans/smoke.plan").string()), std::string::npos) << Out();
  EXPECT_NE(Out().find("13 cases"), std::string::npos) << Out();
  EXPECT_FALSE(fs::exists(dir_ / "elsewhere" / "reproduce-smoke"));
}

TEST_F(DataDir, GranrheoDataOverridesAndAWrongOneIsNamed) {
  const fs::path mine = MakeData(dir_ / "mine", "mine");
  EXPECT_EQ(RunCommand("reproduce --profile nope", "GRANRHEO_DATA='" + mine.string() + "'"), 2);
  EXPECT_NE(Err().find("(known: mine); GRANRHEO_DATA chose that directory"), std::string::npos) << Err();
  // A wrong one is not replaced by the source tree's: the profile is not found there.
  EXPECT_EQ(RunCommand("reproduce --profile smoke", "GRANRHEO_DATA=/nonexistent/granrheo"), 2);
  EXPECT_NE(Err().find("no plan 'smoke' in /nonexistent/granrheo/plans"), std::string::npos) << Err();
}

}  // namespace
