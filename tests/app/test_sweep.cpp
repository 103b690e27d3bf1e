// `granrheo sweep` through the real binary: one run file per grid point, a
// measurements CSV equal to the run files, resume keeps finished points, and
// any bad point refuses the whole grid before anything runs. Tiny runs
// (100 grains, strain 1): seconds, not physics.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "fitting/dataset.hpp"

namespace fs = std::filesystem;
namespace gf = granrheo::fitting;

namespace {

class Sweep : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("granrheo_test_sweep_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  int Run(const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && '" GRANRHEO_BINARY "' sweep " + args +
                            " >stdout.txt 2>stderr.txt";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Err() const {
    std::ifstream in(dir_ / "stderr.txt");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
};

constexpr const char* kTiny = " --grains 100 --strain 1 --threads 1 --quiet";

TEST_F(Sweep, OneRunFilePerPointAndADatasetOfThemAll) {
  ASSERT_EQ(Run(std::string("--I 0.2,0.3 --C 0,1 --dir out") + kTiny), 0) << Err();
  const fs::path out = dir_ / "out";
  std::vector<std::string> files;
  for (const char* f : {"I0.2_C0_K0.001_s1.h5", "I0.3_C0_K0.001_s1.h5", "I0.2_C1_K0.001_s1.h5",
                        "I0.3_C1_K0.001_s1.h5"}) {
    ASSERT_TRUE(fs::exists(out / f)) << f;
    files.push_back((out / f).string());
  }
  const auto from_h5 = gf::ReadDatasets(files);
  const auto from_csv = gf::ReadCsv((out / "measurements.csv").string());
  ASSERT_EQ(from_csv.rows(), 4u);
  for (const char* c : {"I", "C", "K", "mu", "mu_se", "phi", "Z", "F", "A", "seed", "grains"}) {
    ASSERT_TRUE(from_csv.HasColumn(c)) << c;
    for (std::size_t r = 0; r < 4; ++r) EXPECT_EQ(from_csv.Column(c)[r], from_h5.Column(c)[r]) << c;
  }
  // The grid is what was asked for, in order.
  EXPECT_EQ(from_csv.Column("I")[1], 0.3);
  EXPECT_EQ(from_csv.Column("C")[2], 1.0);
}

TEST_F(Sweep, ResumeKeepsFinishedPoints) {
  ASSERT_EQ(Run(std::string("--I 0.3 --dir out") + kTiny), 0) << Err();
  const fs::path first = dir_ / "out" / "I0.3_C0_K0.001_s1.h5";
  const auto stamp = fs::last_write_time(first);
  ASSERT_EQ(Run(std::string("--I 0.3 --seeds 1,2 --dir out") + kTiny), 0) << Err();
  EXPECT_EQ(fs::last_write_time(first), stamp) << "finished point was run again";
  EXPECT_TRUE(fs::exists(dir_ / "out" / "I0.3_C0_K0.001_s2.h5"));
  EXPECT_EQ(gf::ReadCsv((dir_ / "out" / "measurements.csv").string()).rows(), 2u);
}

TEST_F(Sweep, ABadPointRefusesTheGridBeforeRunning) {
  // C = -1 is the third point: nothing may run, not even the first two.
  EXPECT_EQ(Run(std::string("--I 0.3 --C 0,0.5,-1 --dir out") + kTiny), 2);
  EXPECT_NE(Err().find("--C"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "out" / "I0.3_C0_K0.001_s1.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "measurements.csv"));

  EXPECT_EQ(Run(std::string("--I 0.3,x --dir out") + kTiny), 2);
  EXPECT_NE(Err().find("--I: 'x'"), std::string::npos) << Err();
  EXPECT_EQ(Run(std::string("--I 0.3 --dir out --out a.h5") + kTiny), 2);
  EXPECT_NE(Err().find("--out"), std::string::npos) << Err();
  EXPECT_EQ(Run("--I 0.3 --dir out --grains 5 --quiet"), 2);
  EXPECT_NE(Err().find("--grains"), std::string::npos) << Err();
}

}  // namespace
