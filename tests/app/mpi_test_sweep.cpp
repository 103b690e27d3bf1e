// `mpirun -n 2 granrheo sweep` hands cases to both ranks and rank 0 writes the
// dataset: its rows must be those of the single-process sweep, byte for byte,
// at the same seeds and threads. Built and registered only when CMake found
// MPI (tests/CMakeLists.txt), as the binary's MPI mode is.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/file_text.hpp"

namespace fs = std::filesystem;

namespace {

using granrheo::testing::Slurp;

class MpiSweep : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("granrheo_test_mpi_sweep_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  int Sh(const std::string& cmd) {
    const std::string full = "cd '" + dir_.string() + "' && " + cmd + " >stdout.txt 2>stderr.txt";
    const int status = std::system(full.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Log() const { return Slurp(dir_ / "stdout.txt") + Slurp(dir_ / "stderr.txt"); }
  fs::path dir_;
};

constexpr const char* kGrid = " sweep --I 0.2,0.3 --C 0,1 --seeds 1,2 --grains 100 --strain 1 --threads 1 --quiet";

TEST_F(MpiSweep, TwoRanksGiveTheRowsOfOneProcess) {
  ASSERT_EQ(Sh(std::string("'" GRANRHEO_BINARY "'") + kGrid + " --jobs 1 --dir one"), 0) << Log();
  // As root (CI containers) OpenMPI needs both the flag and the variables.
  const std::string mpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 '" GRANRHEO_MPIEXEC
                             "' --allow-run-as-root --oversubscribe -n 2 '" GRANRHEO_BINARY "'";
  ASSERT_EQ(Sh(mpirun + kGrid + " --dir mpi"), 0) << Log();
  EXPECT_NE(Log().find("on 2 MPI ranks"), std::string::npos) << Log();
  const std::string one = Slurp(dir_ / "one" / "measurements.csv");
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 9);
  EXPECT_EQ(Slurp(dir_ / "mpi" / "measurements.csv"), one);
  // Every case, whichever rank ran it, left its output in its log.
  std::size_t logs = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "mpi" / "logs")) logs += e.path().extension() == ".log";
  EXPECT_EQ(logs, 8u);
}

}  // namespace
