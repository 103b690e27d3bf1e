// `granrheo simulate` survives: SIGTERM writes a checkpoint and --resume ends
// bit-identically to an uninterrupted run, also after kill -9 (from a
// periodic checkpoint); outputs are test-created before the run, and a final
// write that fails leaves the result in a rescue file.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/file_text.hpp"

#include "dem/io/run_file.hpp"

namespace fs = std::filesystem;
namespace io = granrheo::dem::io;

namespace {

using granrheo::testing::Slurp;

// A case that runs for a few seconds: long enough to be interrupted.
const std::vector<std::string> kCase = {"--grains", "300", "--strain", "4", "--I", "0.1", "--seed", "3",
                                        "--threads", "1", "--min-transient-strain", "0.5"};

class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("granrheo_test_resume_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "work");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Starts `granrheo simulate args` in dir_/work, stdout/stderr to files.
  pid_t Spawn(std::vector<std::string> args, const std::string& tag) {
    args.insert(args.begin(), {"granrheo", "simulate"});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string out = (dir_ / (tag + ".out")).string(), err = (dir_ / (tag + ".err")).string();
    const std::string work = (dir_ / "work").string(), tmp = dir_.string();
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (::chdir(work.c_str()) != 0) ::_exit(120);
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(o, 1);
      ::dup2(e, 2);
      ::setenv("TMPDIR", tmp.c_str(), 1);
      ::execv(GRANRHEO_BINARY, argv.data());
      ::_exit(121);
    }
    return pid;
  }
  static int Wait(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 1000 + WTERMSIG(status) : -1;
  }
  int Run(std::vector<std::string> args, const std::string& tag) { return Wait(Spawn(std::move(args), tag)); }
  std::string Out(const std::string& tag) const { return Slurp(dir_ / (tag + ".out")); }
  std::string Err(const std::string& tag) const { return Slurp(dir_ / (tag + ".err")); }
  fs::path Work(const std::string& name) const { return dir_ / "work" / name; }

  // Polls until `done` or the timeout; false on timeout.
  template <typename F>
  static bool WaitFor(F done, double seconds = 120) {
    const auto t0 = std::chrono::steady_clock::now();
    while (!done()) {
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  }

  static std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& more) {
    a.insert(a.end(), more.begin(), more.end());
    return a;
  }

  // The uninterrupted reference, a.h5.
  void RunReference() {
    ASSERT_EQ(Run(With(kCase, {"--out", "a.h5"}), "a"), 0) << Err("a");
  }

  void ExpectSameResult(const fs::path& a, const fs::path& b) {
    EXPECT_EQ(io::MeasurementsCsvRowOfRunFile(a), io::MeasurementsCsvRowOfRunFile(b));
    for (const char* f : {"strain", "mu", "syy", "phi", "Z", "height", "kinetic_energy"}) {
      SCOPED_TRACE(f);
      const auto x = io::ReadTimeSeries(a, f), y = io::ReadTimeSeries(b, f);
      ASSERT_EQ(x.size(), y.size());
      for (std::size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x[i], y[i]) << "sample " << i;  // bit-identical
    }
    EXPECT_EQ(io::ReadAttribute(a, "/run", "steps"), io::ReadAttribute(b, "/run", "steps"));
    EXPECT_EQ(io::ReadAttribute(a, "/run", "steady_strain"), io::ReadAttribute(b, "/run", "steady_strain"));
  }

  fs::path dir_;
};

TEST_F(Resume, SigtermWritesACheckpointAndResumeIsBitIdentical) {
  RunReference();
  // No periodic checkpoints: the one resumed from is SIGTERM's.
  const auto args = With(kCase, {"--out", "b.h5", "--checkpoint-every", "0", "--progress-every", "0"});
  const pid_t pid = Spawn(args, "b");
  ASSERT_TRUE(WaitFor([&] { return Out("b").find("progress: strain 0.2") != std::string::npos; })) << Err("b");
  ASSERT_FALSE(fs::exists(Work("b.ckpt.h5")));
  ::kill(pid, SIGTERM);
  ASSERT_EQ(Wait(pid), 128 + SIGTERM) << Err("b");
  const std::string err = Err("b");
  EXPECT_NE(err.find("interrupted by SIGTERM at strain"), std::string::npos) << err;
  EXPECT_NE(err.find("resume with: granrheo simulate"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  ASSERT_TRUE(fs::exists(Work("b.ckpt.h5")));
  EXPECT_FALSE(fs::exists(Work("b.h5")));

  // Without --resume the checkpoint is not silently overwritten.
  EXPECT_EQ(Run(args, "b2"), 2);
  EXPECT_NE(Err("b2").find("--resume"), std::string::npos) << Err("b2");
  // Another request is refused, naming the difference.
  auto other = args;
  other[7] = "4";  // --seed 4
  EXPECT_EQ(Run(With(other, {"--resume"}), "b3"), 2);
  EXPECT_NE(Err("b3").find("seed"), std::string::npos) << Err("b3");

  ASSERT_EQ(Run(With(args, {"--resume"}), "b4"), 0) << Err("b4");
  EXPECT_NE(Out("b4").find("resuming from b.ckpt.h5 at strain"), std::string::npos) << Out("b4");
  EXPECT_FALSE(fs::exists(Work("b.ckpt.h5"))) << "removed after success";
  ExpectSameResult(Work("a.h5"), Work("b.h5"));

  // One log for both sessions, beside the output.
  const std::string log = Slurp(Work("b.log"));
  EXPECT_NE(log.find("simulate --grains 300"), std::string::npos) << log;
  EXPECT_NE(log.find("granrheo "), std::string::npos);
  EXPECT_NE(log.find("progress: strain"), std::string::npos);
  EXPECT_NE(log.find("interrupted by SIGTERM"), std::string::npos);
  EXPECT_NE(log.find("resuming from"), std::string::npos);
  EXPECT_NE(log.find("mu "), std::string::npos) << "summary";
  EXPECT_NE(log.find("wrote b.h5"), std::string::npos);
}

// A run that stops on its error target stops at a steady-state check, so
// the checks' strains must survive the checkpoint too (RunLoopState::
// next_check): re-anchoring them at the resumed strain moves the stop.
TEST_F(Resume, StopOnTargetHappensAtTheSameCheckAfterResume) {
  const std::vector<std::string> target = {"--target-se", "0.5", "--min-window", "0.5", "--check-strain", "0.37"};
  ASSERT_EQ(Run(With(With(kCase, target), {"--out", "a.h5"}), "a"), 0) << Err("a");
  ASSERT_NE(Out("a").find("(the window the SE targets asked for)"), std::string::npos) << Out("a");
  const auto args = With(With(kCase, target), {"--out", "t.h5", "--checkpoint-every", "0", "--progress-every", "0"});
  const pid_t pid = Spawn(args, "t");
  ASSERT_TRUE(WaitFor([&] { return Out("t").find("progress: strain 0.2") != std::string::npos; })) << Err("t");
  ::kill(pid, SIGTERM);
  ASSERT_EQ(Wait(pid), 128 + SIGTERM) << "the run ended before SIGTERM: " << Err("t");
  ASSERT_EQ(Run(With(args, {"--resume"}), "t2"), 0) << Err("t2");
  ExpectSameResult(Work("a.h5"), Work("t.h5"));
}

// SIGTERM during a long preparation (40,000 grains: ~10 s) ends the run
// within a few thousand steps, says there is nothing to resume, and leaves no
// checkpoint or output behind.
TEST_F(Resume, SigtermDuringPreparationStopsPromptlyAndSaysWhy) {
  const pid_t pid = Spawn({"--grains", "40000", "--C", "1", "--strain", "1", "--threads", "1", "--out", "p.h5"}, "p");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto t_kill = std::chrono::steady_clock::now();
  ::kill(pid, SIGTERM);
  ASSERT_EQ(Wait(pid), 128 + SIGTERM) << Err("p");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
  EXPECT_NE(Err("p").find("during the preparation"), std::string::npos) << Err("p");
  EXPECT_NE(Err("p").find("run the same command again"), std::string::npos) << Err("p");
  EXPECT_LT(seconds, 5.0) << "the preparation ran on after SIGTERM";
  for (const auto& e : fs::directory_iterator(dir_ / "work"))
    EXPECT_EQ(e.path().extension(), ".log") << "left behind: " << e.path();
}

TEST_F(Resume, KillNineResumesFromThePeriodicCheckpointBitIdentically) {
  RunReference();
  const auto args = With(kCase, {"--out", "c.h5", "--checkpoint-every", "0", "--checkpoint-strain", "0.3"});
  const pid_t pid = Spawn(args, "c");
  ASSERT_TRUE(WaitFor([&] { return fs::exists(Work("c.ckpt.h5")); })) << Err("c");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // perhaps mid-way through the next one
  ::kill(pid, SIGKILL);
  ASSERT_EQ(Wait(pid), 1000 + SIGKILL) << "the run ended before kill -9; make kCase longer";
  EXPECT_FALSE(fs::exists(Work("c.h5")));
  ASSERT_EQ(Run(With(args, {"--resume"}), "c2"), 0) << Err("c2");
  ExpectSameResult(Work("a.h5"), Work("c.h5"));
  // Nothing left behind: no checkpoint, no temp file of one cut short.
  for (const auto& e : fs::directory_iterator(dir_ / "work"))
    EXPECT_EQ(e.path().filename().string().find("ckpt"), std::string::npos) << e.path();
}

TEST_F(Resume, UnwritableOutputIsRefusedBeforeTheRun) {
  // access(W_OK) is true for root in /proc; only creating a file tells.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(Run(With(kCase, {"--out", "/proc/o.h5"}), "p"), 2);
  EXPECT_NE(Err("p").find("--out"), std::string::npos) << Err("p");
  EXPECT_NE(Err("p").find("/proc"), std::string::npos) << Err("p");
  EXPECT_EQ(Run(With(kCase, {"--csv", "/proc/m.csv"}), "q"), 2);
  EXPECT_NE(Err("q").find("--csv"), std::string::npos) << Err("q");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5) << "refused at once";
  EXPECT_TRUE(fs::is_empty(dir_ / "work"));
}

TEST_F(Resume, AFailedFinalWriteKeepsTheResultAndSaysWhere) {
  fs::create_directories(Work("sub"));
  const pid_t pid = Spawn(With(kCase, {"--out", "sub/run.h5", "--checkpoint-every", "0", "--progress-every", "0"}), "r");
  ASSERT_TRUE(WaitFor([&] { return Out("r").find("progress: strain") != std::string::npos; })) << Err("r");
  fs::remove_all(Work("sub"));  // the output directory goes away mid-run
  ASSERT_EQ(Wait(pid), 1) << Err("r");
  const std::string err = Err("r");
  const fs::path rescue = dir_ / ("granrheo-rescue-" + std::to_string(pid) + ".h5");
  EXPECT_NE(err.find("the result is kept in " + rescue.string()), std::string::npos) << err;
  ASSERT_TRUE(fs::exists(rescue)) << err;
  EXPECT_FALSE(io::MeasurementsCsvRowOfRunFile(rescue).empty());
  EXPECT_NE(Out("r").find("mu "), std::string::npos) << "the summary is printed anyway";
}

TEST_F(Resume, ARunWithoutOutputsSaysNothingWillBeSaved) {
  ASSERT_EQ(Run({"--grains", "100", "--strain", "0.5", "--I", "0.3", "--threads", "1", "--min-transient-strain",
                 "0.5"},
                "n"),
            0)
      << Err("n");
  EXPECT_NE(Err("n").find("nothing will be saved"), std::string::npos) << Err("n");
  EXPECT_TRUE(fs::is_empty(dir_ / "work"));
}

TEST_F(Resume, ResumeWithoutACheckpointIsRefused) {
  EXPECT_EQ(Run(With(kCase, {"--out", "d.h5", "--resume"}), "d"), 2);
  EXPECT_NE(Err("d").find("no checkpoint 'd.ckpt.h5'"), std::string::npos) << Err("d");
  EXPECT_EQ(Run(With(kCase, {"--resume"}), "e"), 2);
  EXPECT_NE(Err("e").find("--resume"), std::string::npos) << Err("e");
}

}  // namespace
