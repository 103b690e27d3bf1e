// `granrheo simulate --extend STRAIN --out RUN.h5`: a finished run goes on as
// the run of --strain A + STRAIN, bit for bit in every dataset of /timeseries
// and /measurements (and /frames), at 1 and 2 threads; the extension can be
// interrupted and resumed, and leaves the old file whole when refused or
// stopped; conflicting flags and files without a final state are refused
// saying why.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "dem/io/run_file.hpp"
#include "tests/app/binary_fixture.hpp"

namespace fs = std::filesystem;
namespace io = granrheo::dem::io;

namespace {

// A short case with a check interval off the planned end's grid and frames,
// so that the replayed checks and the frames the loop kept both matter. At
// --strain 1.5 + 1.3 its steady start moves at the last checks: going on
// with the shorter run's own /loop (its next check and planned end) instead
// of the replayed one stops the longer run elsewhere (50,496 steps instead
// of 50,594 on 1 thread, 47,751 instead of 46,869 on 2).
std::string Case(const std::string& threads) {
  return "--grains 200 --I 0.1 --seed 4 --min-transient-strain 0.3 --check-strain 0.37 --snapshots 0.5 "
         "--threads " +
         threads;
}

// Every dataset of `group` in both files: the same names, the same bytes.
void ExpectSameGroup(const fs::path& a, const fs::path& b, const std::string& group) {
  SCOPED_TRACE(group);
  H5::H5File fa(a.string(), H5F_ACC_RDONLY), fb(b.string(), H5F_ACC_RDONLY);
  H5::Group ga = fa.openGroup(group), gb = fb.openGroup(group);
  ASSERT_EQ(ga.getNumObjs(), gb.getNumObjs());
  for (hsize_t i = 0; i < ga.getNumObjs(); ++i) {
    const std::string name = ga.getObjnameByIdx(i);
    ASSERT_TRUE(gb.nameExists(name)) << name;
    if (ga.getObjTypeByIdx(i) == H5G_GROUP) {
      ExpectSameGroup(a, b, group + "/" + name);
      continue;
    }
    H5::DataSet da = ga.openDataSet(name), db = gb.openDataSet(name);
    ASSERT_EQ(da.getSpace().getSimpleExtentNpoints(), db.getSpace().getSimpleExtentNpoints()) << name;
    ASSERT_TRUE(da.getDataType() == db.getDataType()) << name;
    const std::size_t bytes = da.getSpace().getSimpleExtentNpoints() * da.getDataType().getSize();
    std::vector<unsigned char> x(bytes), y(bytes);
    if (bytes) {
      da.read(x.data(), da.getDataType());
      db.read(y.data(), db.getDataType());
    }
    EXPECT_TRUE(x == y) << group << "/" << name << " differs";
  }
}

void ExpectSameRun(const fs::path& a, const fs::path& b) {
  ExpectSameGroup(a, b, "/timeseries");
  ExpectSameGroup(a, b, "/measurements");
  ExpectSameGroup(a, b, "/frames");
}

class Extend : public granrheo::testing::BinaryTest {
 protected:
  Extend() : BinaryTest("granrheo_test_extend") {}
  int Simulate(const std::string& args) { return RunCommand("simulate " + args + " --quiet"); }
  fs::path At(const std::string& name) const { return dir_ / name; }
  void ExpectOneLongerRun(const std::string& threads);
  void ExpectTwiceIsOnce(const std::string& threads);
};

void Extend::ExpectOneLongerRun(const std::string& threads) {
  const std::string c = Case(threads);
  ASSERT_EQ(Simulate(c + " --strain 2.8 --out long.h5"), 0) << Err();
  ASSERT_EQ(Simulate(c + " --strain 1.5 --out run.h5"), 0) << Err();
  const double end = io::ReadTimeSeries(At("run.h5"), "strain").back();
  ASSERT_EQ(RunCommand("simulate --extend 1.3 --out run.h5 --thermo 0.5"), 0) << Err();
  EXPECT_NE(Out().find("extending run.h5 from strain"), std::string::npos) << Out();
  ExpectSameRun(At("long.h5"), At("run.h5"));
  EXPECT_EQ(io::ReadAttribute(At("run.h5"), "/run", "window_strain"), 2.8);
  EXPECT_EQ(io::ReadAttribute(At("run.h5"), "/run", "extended_by"), 1.3);
  EXPECT_EQ(io::ReadAttribute(At("long.h5"), "/run", "extended_by"), 0.0);
  EXPECT_EQ(io::ReadAttribute(At("run.h5"), "/run", "steps"), io::ReadAttribute(At("long.h5"), "/run", "steps"));
  const std::string history = io::ReadStringAttribute(At("run.h5"), "/", "command_history");
  EXPECT_NE(history.find("--strain 1.5 --out run.h5"), std::string::npos) << history;
  EXPECT_NE(history.find("\ngranrheo simulate --extend 1.3 --out run.h5"), std::string::npos) << history;
  // Thermo rows go on counting from where the run ended.
  bool row = false;
  for (const std::string& line : Lines(Out()))
    if (line.starts_with("thermo ") && line.find("strain") == std::string::npos) {
      std::istringstream in(line.substr(7));
      double step = 0, strain = 0;
      in >> step >> strain;
      EXPECT_GT(strain, end - 1e-9) << line;
      EXPECT_GT(step, 0) << line;
      row = true;
    }
  EXPECT_TRUE(row) << Out();
}

void Extend::ExpectTwiceIsOnce(const std::string& threads) {
  const std::string c = Case(threads);
  ASSERT_EQ(Simulate(c + " --strain 3 --out long.h5"), 0) << Err();
  ASSERT_EQ(Simulate(c + " --strain 1.2 --out run.h5"), 0) << Err();
  ASSERT_EQ(Simulate("--extend 0.8 --out run.h5"), 0) << Err();
  ASSERT_EQ(Simulate("--extend 1 --out run.h5"), 0) << Err();
  ExpectSameRun(At("long.h5"), At("run.h5"));
  // The sums as typed: 1.2 + 0.8 + 1 is 3, not 3.0000000000000004.
  EXPECT_EQ(io::ReadAttribute(At("run.h5"), "/run", "window_strain"), 3.0);
  EXPECT_EQ(io::ReadAttribute(At("run.h5"), "/run", "extended_by"), 1.8);
}

TEST_F(Extend, IsBitIdenticalToOneLongerRunOnOneThread) { ExpectOneLongerRun("1"); }
TEST_F(Extend, IsBitIdenticalToOneLongerRunOnTwoThreads) { ExpectOneLongerRun("2"); }
TEST_F(Extend, TwiceIsTheSameAsOnceOnOneThread) { ExpectTwiceIsOnce("1"); }
TEST_F(Extend, TwiceIsTheSameAsOnceOnTwoThreads) { ExpectTwiceIsOnce("2"); }

class ExtendRefusal : public granrheo::testing::BinaryTest {
 protected:
  ExtendRefusal() : BinaryTest("granrheo_test_extend_refusal") {}
  void SetUp() override {
    BinaryTest::SetUp();
    ASSERT_EQ(RunCommand("simulate " + Case("1") + " --strain 1 --out run.h5 --quiet"), 0) << Err();
    before_ = Slurp(dir_ / "run.h5");
  }
  // Refused with exit 2, saying `what`, the run file untouched.
  void ExpectRefused(const std::string& args, const std::string& what) {
    SCOPED_TRACE(args);
    EXPECT_EQ(RunCommand("simulate " + args), 2) << Err();
    EXPECT_NE(Err().find(what), std::string::npos) << Err();
    EXPECT_EQ(Slurp(dir_ / "run.h5"), before_) << "the run file changed";
  }
  std::string before_;
};

TEST_F(ExtendRefusal, ConflictingFlagsAreNamed) {
  ExpectRefused("--extend 1 --out run.h5 --grains 300", "--grains 300: run.h5 was run with 200");
  ExpectRefused("--extend 1 --out run.h5 --strain 2", "--strain 2: run.h5 was run with 1");
  ExpectRefused("--extend 1 --out run.h5 --threads 2", "--threads 2");
  ExpectRefused("--extend 1 --out run.h5 --warm-start run.h5", "--warm-start");
  // A flag that agrees with the file is no conflict.
  EXPECT_EQ(RunCommand("simulate --extend 1 --out run.h5 --grains 200 --dry-run"), 0) << Err();
}

TEST_F(ExtendRefusal, BadStrainsAndMissingFilesAreNamed) {
  ExpectRefused("--extend 0 --out run.h5", "--extend 0: must be > 0");
  ExpectRefused("--extend 1", "--extend: give the finished run file");
  ExpectRefused("--extend 1 --out nothing.h5", "no run file 'nothing.h5'");
}

TEST_F(ExtendRefusal, ALongerRunThatWouldHaveStoppedAlreadyIsRefused) {
  ExpectRefused("--extend 0.001 --out run.h5", "stops at strain");
  EXPECT_NE(Err().find("within this run"), std::string::npos) << Err();
  // SE targets stop the run at the same window whatever --strain is.
  ASSERT_EQ(RunCommand("simulate " + Case("1") + " --strain 3 --target-se 0.5 --min-window 0.5 --out t.h5 --quiet"), 0)
      << Err();
  EXPECT_EQ(RunCommand("simulate --extend 1 --out t.h5"), 2);
  EXPECT_NE(Err().find("stopped at the window its SE targets asked for"), std::string::npos) << Err();
}

TEST_F(ExtendRefusal, AFileWithoutItsLoopStateSaysHowToRemakeIt) {
  {
    H5::H5File file((dir_ / "run.h5").string(), H5F_ACC_RDWR);
    file.unlink("/loop");  // as a granrheo from before --extend wrote it
  }
  before_ = Slurp(dir_ / "run.h5");
  ExpectRefused("--extend 1 --out run.h5", "holds no final state to go on from");
  EXPECT_NE(Err().find("remake it with this version: granrheo simulate --grains 200"), std::string::npos) << Err();
}

TEST_F(ExtendRefusal, ALoopStateThatDoesNotMatchItsSeriesIsRefused) {
  {
    H5::H5File file((dir_ / "run.h5").string(), H5F_ACC_RDWR);
    const double wrong = 99;
    file.openGroup("/loop").openAttribute("next_check").write(H5::PredType::NATIVE_DOUBLE, &wrong);
  }
  before_ = Slurp(dir_ / "run.h5");
  ExpectRefused("--extend 1 --out run.h5", "its /loop is not the state this version's run loop reaches");
}

// SIGTERM during an extension: a checkpoint, the old file whole; --resume
// ends as the longer run.
TEST_F(ExtendRefusal, AnInterruptedExtensionResumesBitIdentically) {
  ASSERT_EQ(RunCommand("simulate " + Case("1") + " --strain 6 --out long.h5 --quiet"), 0) << Err();
  const std::string cmd = "cd '" + dir_.string() + "' && exec '" GRANRHEO_BINARY
                          "' simulate --extend 5 --out run.h5 --checkpoint-every 0 --progress-every 0 "
                          ">ext.out 2>ext.err";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(121);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (Slurp(dir_ / "ext.out").find("progress: strain") == std::string::npos &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGTERM)
      << "the extension ended before SIGTERM: " << Slurp(dir_ / "ext.err");
  EXPECT_NE(Slurp(dir_ / "ext.err").find("--extend 5 --out run.h5"), std::string::npos) << Slurp(dir_ / "ext.err");
  EXPECT_EQ(Slurp(dir_ / "run.h5"), before_) << "the run file changed";
  ASSERT_TRUE(fs::exists(dir_ / "run.ckpt.h5"));
  ASSERT_EQ(RunCommand("simulate --extend 5 --out run.h5 --resume --quiet"), 0) << Err();
  EXPECT_NE(Out().find("resuming from run.ckpt.h5"), std::string::npos) << Out();
  EXPECT_FALSE(fs::exists(dir_ / "run.ckpt.h5"));
  ExpectSameRun(dir_ / "long.h5", dir_ / "run.h5");
  EXPECT_EQ(io::ReadAttribute(dir_ / "run.h5", "/run", "extended_by"), 5.0);
}

}  // namespace
