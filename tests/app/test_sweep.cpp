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

#include <H5Cpp.h>

#include "binary_fixture.hpp"
#include "fitting/dataset.hpp"

namespace fs = std::filesystem;
namespace gf = granrheo::fitting;

namespace {

class Sweep : public granrheo::testing::BinaryTest {
 protected:
  Sweep() : BinaryTest("granrheo_test_sweep") {}
  int Run(const std::string& args) { return RunCommand("sweep " + args); }
  std::string Csv(const std::string& sub) const { return Slurp(dir_ / sub / "measurements.csv"); }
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

// A value of many digits runs and is recorded as given: cases reach simulate
// as typed requests (child processes: shortest round-trip words), not as
// 6-digit text (`--I 0.0123456789` ran and recorded I = 0.0123457).
TEST_F(Sweep, ValuesReachTheRunExactly) {
  ASSERT_EQ(Run(std::string("--I 0.0123456789 --C 0.333333333333 --dir out --jobs 2") + kTiny), 0) << Err();
  const fs::path file = dir_ / "out" / "I0.0123457_C0.333333_K0.001_s1.h5";
  ASSERT_TRUE(fs::exists(file));
  H5::H5File f(file.string(), H5F_ACC_RDONLY);
  double I = 0, C = 0;
  f.openGroup("/scene").openAttribute("I").read(H5::PredType::NATIVE_DOUBLE, &I);
  f.openGroup("/scene").openAttribute("C").read(H5::PredType::NATIVE_DOUBLE, &C);
  EXPECT_EQ(I, 0.0123456789);
  EXPECT_EQ(C, 0.333333333333);
  // Two values that name one file are refused before anything runs.
  EXPECT_EQ(Run(std::string("--I 0.0123456789,0.01234568 --dir other") + kTiny), 2);
  EXPECT_NE(Err().find("would both be written to I0.0123457_C0_K0.001_s1.h5"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "other" / "I0.0123457_C0_K0.001_s1.h5"));
}

// `sweep --snapshots 0.5` (simulate's form) is refused before any run, with
// no directory left behind, instead of failing in every simulate run.
TEST_F(Sweep, SnapshotsWithANumberIsRefusedUpFront) {
  EXPECT_EQ(Run(std::string("--I 0.2 --dir out --snapshots 0.5") + kTiny), 2);
  EXPECT_NE(Err().find("is a switch"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// --snapshots: every case's final configuration in DIR/snapshots/<case>.*;
// a --snapshot of its own would make every case write one file, so it is refused.
TEST_F(Sweep, SnapshotsWriteOneSetPerCase) {
  ASSERT_EQ(Run(std::string("--I 0.2,0.3 --dir out --snapshots") + kTiny), 0) << Err();
  for (const char* c : {"I0.2_C0_K0.001_s1", "I0.3_C0_K0.001_s1"})
    for (const char* ext : {".vtp", ".xyz", ".contacts.csv"})
      EXPECT_TRUE(fs::exists(dir_ / "out" / "snapshots" / (std::string(c) + ext))) << c << ext;
  EXPECT_EQ(Run(std::string("--I 0.3 --dir other --snapshot s") + kTiny), 2);
  EXPECT_NE(Err().find("--snapshot: set by the sweep itself"), std::string::npos) << Err();
}

// --warm-start: each (C, seed) runs as a chain from high to low I, each case
// starting from its neighbour's final state, which its run file records.
TEST_F(Sweep, WarmStartChainsRunFromHighToLowI) {
  ASSERT_EQ(Run(std::string("--I 0.1,0.2,0.3 --C 1 --seeds 1,2 --dir out --jobs 2 --warm-start") + kTiny), 0)
      << Err();
  auto warm = [&](const std::string& file) {
    H5::H5File f((dir_ / "out" / file).string(), H5F_ACC_RDONLY);
    H5::Attribute a = f.openGroup("/run").openAttribute("warm_start");
    std::string v;
    a.read(a.getStrType(), v);
    return v;
  };
  for (const char* seed : {"1", "2"}) {
    const std::string s(seed);
    EXPECT_EQ(warm("I0.3_C1_K0.001_s" + s + ".h5"), "");
    EXPECT_NE(warm("I0.2_C1_K0.001_s" + s + ".h5").find("I0.3_C1_K0.001_s" + s + ".h5 (I = 0.3)"), std::string::npos)
        << warm("I0.2_C1_K0.001_s" + s + ".h5");
    EXPECT_NE(warm("I0.1_C1_K0.001_s" + s + ".h5").find("I0.2_C1_K0.001_s" + s + ".h5 (I = 0.2)"), std::string::npos)
        << warm("I0.1_C1_K0.001_s" + s + ".h5");
  }
  EXPECT_EQ(Run(std::string("--I 0.3 --dir other --warm-start x.h5") + kTiny), 2);
}

// No guessing, neither of sweep's flags (--see is not --seeds) nor of those it
// hands to simulate (--gra is not --grains).
TEST_F(Sweep, AbbreviatedFlagsAreRefused) {
  EXPECT_EQ(Run("--I 0.3 --see 1 --dir d --grains 100 --strain 1 --threads 1 --quiet"), 2);
  EXPECT_NE(Err().find("--see"), std::string::npos) << Err();
  EXPECT_EQ(Run("--I 0.3 --seeds 1 --dir e --gra 100 --strain 1 --threads 1 --quiet"), 2);
  EXPECT_NE(Err().find("--gra"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "d" / "measurements.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "e" / "measurements.csv"));
}

// A case interrupted (SIGTERM: checkpoint left in DIR) is continued by the
// next sweep from its checkpoint, and its row equals an uninterrupted sweep's.
TEST_F(Sweep, AnInterruptedCaseIsResumedFromItsCheckpoint) {
  // Strain 30, so that the SIGTERM at 2 s lands mid-run on fast processors
  // too: strain 12 finished within 2 s on an AMD EPYC VM (the whole test now
  // takes 8 s there), strain 4 sometimes on the 2.0 GHz Xeon.
  const std::string opts = " --grains 300 --strain 30 --threads 1 --min-transient-strain 0.5 --quiet";
  const std::string grid = "--I 0.1 --C 0 --K 1e-3 --seeds 3";
  ASSERT_EQ(Run(grid + " --dir r" + opts), 0) << Err();
  fs::create_directories(dir_ / "s");
  const std::string one = "simulate --I 0.1 --C 0 --K 1e-3 --seed 3 --out s/I0.1_C0_K0.001_s3.h5" + std::string(opts);
  const int status = std::system(("cd '" + dir_.string() + "' && timeout --preserve-status -s TERM 2 '" GRANRHEO_BINARY
                                  "' " + one + " >stdout.txt 2>stderr.txt").c_str());
  ASSERT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 143) << Err();
  ASSERT_TRUE(fs::exists(dir_ / "s" / "I0.1_C0_K0.001_s3.ckpt.h5")) << Err();
  ASSERT_EQ(Run(grid + " --dir s" + opts), 0) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "s" / "I0.1_C0_K0.001_s3.ckpt.h5"));
  EXPECT_NE(Slurp(dir_ / "s" / "logs" / "I0.1_C0_K0.001_s3.log").find("resuming from"), std::string::npos);
  // One log per case (issue 21): the runner's DIR/logs/<case>.log, which
  // holds the case's own log lines once each; none beside the run file.
  EXPECT_FALSE(fs::exists(dir_ / "r" / "I0.1_C0_K0.001_s3.log"));
  const std::string log = Slurp(dir_ / "r" / "logs" / "I0.1_C0_K0.001_s3.log");
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = log.find(what); at != std::string::npos; at = log.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("=== "), 1u) << log;          // the header: command line and time
  EXPECT_EQ(count("steady shear: "), 1u) << log;  // the summary, once
  EXPECT_EQ(count("\nwrote "), 1u) << log;
  EXPECT_GE(count("\nthermo "), 2u) << log;      // the thermo table reaches it
  const auto r = Lines(Csv("r")), s = Lines(Csv("s"));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r, s);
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

// One header line and no comment above it (pandas/csv/numpy defaults), shortest
// round-trip digits (0.2, not 0.20000000000000001), and a sidecar naming each
// row's run file.
TEST_F(Sweep, MeasurementsCsvIsPlainCsvWithShortestDigits) {
  ASSERT_EQ(Run(std::string("--I 0.2,0.3 --dir out") + kTiny), 0) << Err();
  const auto lines = Lines(Csv("out"));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].rfind("I,C,K,W,mu,", 0), 0u) << "first line must be the header: " << lines[0];
  EXPECT_EQ(lines[1].rfind("0.2,0,0.001,0,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("0.3,0,0.001,0,", 0), 0u) << lines[2];
  const std::string json = Slurp(dir_ / "out" / "measurements.json");
  EXPECT_NE(json.find("\"row_files\": [\"I0.2_C0_K0.001_s1.h5\", \"I0.3_C0_K0.001_s1.h5\"]"), std::string::npos)
      << json;
}

// measurements.csv lists every run file in the directory (as --help says),
// also those of an earlier sweep with another grid: this grid's first.
TEST_F(Sweep, MeasurementsCsvListsEveryRunFileInTheDirectory) {
  ASSERT_EQ(Run(std::string("--I 0.3 --dir out") + kTiny), 0) << Err();
  ASSERT_EQ(Run(std::string("--I 0.2 --dir out") + kTiny), 0) << Err();
  const auto lines = Lines(Csv("out"));
  ASSERT_EQ(lines.size(), 3u) << Csv("out");
  EXPECT_EQ(lines[1].rfind("0.2,", 0), 0u);
  EXPECT_EQ(lines[2].rfind("0.3,", 0), 0u);
  ASSERT_EQ(Run("--help"), 0);
  EXPECT_NE(Out().find("one row per granrheo run file present"), std::string::npos) << Out();
}

// A finished run file is reused only when every recorded parameter equals the
// request; otherwise nothing runs and the case and parameter are named, until
// --rerun-changed replaces the case.
TEST_F(Sweep, ChangedParametersStopTheSweepBeforeAnythingRuns) {
  ASSERT_EQ(Run(std::string("--I 0.3 --dir out") + kTiny), 0) << Err();
  const fs::path file = dir_ / "out" / "I0.3_C0_K0.001_s1.h5";
  const auto stamp = fs::last_write_time(file);

  // A new case (seed 2) and a changed one: the new one must not run either.
  EXPECT_EQ(Run("--I 0.3 --seeds 1,2 --dir out --grains 120 --strain 1 --threads 1 --quiet"), 2);
  EXPECT_NE(Err().find("I0.3_C0_K0.001_s1.h5: scene.grains: run file has 100, requested 120"), std::string::npos)
      << Err();
  EXPECT_NE(Err().find("--rerun-changed"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "out" / "I0.3_C0_K0.001_s2.h5"));
  EXPECT_EQ(fs::last_write_time(file), stamp);

  // A run option (the window) and a simulation option (threads) count too.
  EXPECT_EQ(Run("--I 0.3 --dir out --grains 100 --strain 1.5 --threads 1 --quiet"), 2);
  EXPECT_NE(Err().find("run.window_strain: run file has 1, requested 1.5"), std::string::npos) << Err();
  EXPECT_EQ(Run("--I 0.3 --dir out --grains 100 --strain 1 --threads 2 --quiet"), 2);
  EXPECT_NE(Err().find("run.simulation.threads"), std::string::npos) << Err();
  EXPECT_EQ(fs::last_write_time(file), stamp);

  ASSERT_EQ(Run("--I 0.3 --dir out --grains 120 --strain 1 --threads 1 --quiet --rerun-changed"), 0) << Err();
  const auto lines = Lines(Csv("out"));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[1].find(",120,"), std::string::npos) << lines[1];  // grains 120 now
}

// --jobs N runs cases side by side; at the same seeds and threads the rows
// are those of --jobs 1, byte for byte.
TEST_F(Sweep, JobsGiveTheRowsOfOneJob) {
  const std::string grid = "--I 0.2,0.3 --C 0,1 --seeds 1,2";
  ASSERT_EQ(Run(grid + " --jobs 1 --dir one" + kTiny), 0) << Err();
  ASSERT_EQ(Run(grid + " --jobs 3 --dir three" + kTiny), 0) << Err();
  EXPECT_EQ(Lines(Csv("one")).size(), 9u);
  EXPECT_EQ(Csv("three"), Csv("one"));
  // Progress names done, running and left, per case when not on a terminal.
  EXPECT_NE(Out().find("[8 done, 0 running, 0 left; took"), std::string::npos) << Out();
  EXPECT_NE(Out().find("[1 done, "), std::string::npos) << Out();
}

// Shards are disjoint and cover the grid; merged, they give the rows of the
// single-process sweep.
TEST_F(Sweep, ShardsMergedGiveTheRowsOfOneProcess) {
  const std::string grid = "--I 0.2,0.3 --C 0,1 --seeds 1";
  ASSERT_EQ(Run(grid + " --dir all" + kTiny), 0) << Err();
  ASSERT_EQ(Run(grid + " --shard 1/3 --dir s1" + kTiny), 0) << Err();
  ASSERT_EQ(Run(grid + " --shard 2/3 --dir s2" + kTiny), 0) << Err();
  // The same options in another order: still the same plan.
  ASSERT_EQ(Run(grid + " --shard 3/3 --dir s3 --quiet --threads 1 --strain 1 --grains 100"), 0) << Err();
  EXPECT_EQ(Lines(Csv("s1")).size() + Lines(Csv("s2")).size() + Lines(Csv("s3")).size(), 4u + 3u);
  ASSERT_EQ(RunCommand("merge --dir merged s1 s3 s2"), 0) << Err();
  EXPECT_EQ(Csv("merged"), Csv("all"));
  EXPECT_EQ(Lines(Csv("merged")).size(), 5u);
}

TEST_F(Sweep, MergeRefusesOverlapsAndMismatchedPlansNamingThem) {
  const std::string grid = "--I 0.2,0.3 --seeds 1";
  ASSERT_EQ(Run(grid + " --shard 1/2 --dir a1" + kTiny), 0) << Err();
  ASSERT_EQ(Run(grid + " --shard 2/2 --dir a2" + kTiny), 0) << Err();
  ASSERT_EQ(Run(grid + " --shard 2/2 --dir b2 --grains 120 --strain 1 --threads 1 --quiet"), 0) << Err();
  ASSERT_EQ(Run(grid + " --shard 2/2 --dir again" + kTiny), 0) << Err();

  EXPECT_EQ(RunCommand("merge --dir m a1 b2"), 2);
  EXPECT_NE(Err().find("'b2' is not a shard of the sweep in 'a1': plans differ in simulate_options"),
            std::string::npos) << Err();
  EXPECT_EQ(RunCommand("merge --dir m a1 a2 again"), 2);
  EXPECT_NE(Err().find("'a2' and 'again' are both shard 2/2"), std::string::npos) << Err();
  // A case file copied into another shard's directory: an overlap.
  for (const auto& e : fs::directory_iterator(dir_ / "a2"))
    if (e.path().extension() == ".h5") fs::copy_file(e.path(), dir_ / "a1" / e.path().filename());
  EXPECT_EQ(RunCommand("merge --dir m a1 a2"), 2);
  EXPECT_NE(Err().find("is in two shard directories: 'a1' and 'a2'"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "m" / "measurements.csv"));

  EXPECT_EQ(Run(grid + " --shard 3/2 --dir x" + kTiny), 2);
  EXPECT_NE(Err().find("--shard: '3/2'"), std::string::npos) << Err();
}

}  // namespace

// boost's error text loops forever on a word holding %value%: every
// subcommand refuses such a word before boost sees it (app/main.cpp).
TEST_F(Sweep, PlaceholderWordIsRefusedNotAHang) {
  for (const char* args : {"sweep --I %value% --dir d", "merge --dir %canonical_option% a", "replicas --dir %value%"}) {
    EXPECT_EQ(RunCommand(args, "timeout 20"), 2) << args << "\n" << Err();
    EXPECT_NE(Err().find("which no option takes"), std::string::npos) << args << "\n" << Err();
  }
}

namespace {

// `granrheo help sweep` is `granrheo sweep --help`, not the command list.
TEST_F(Sweep, HelpCommandGivesTheCommandsHelp) {
  ASSERT_EQ(RunCommand("help sweep"), 0) << Err();
  EXPECT_NE(Out().find("usage: granrheo sweep"), std::string::npos) << Out();
  ASSERT_EQ(RunCommand("help simulate"), 0) << Err();
  EXPECT_NE(Out().find("usage: granrheo simulate"), std::string::npos) << Out();
  ASSERT_EQ(RunCommand("help"), 0);
  EXPECT_NE(Out().find("commands:"), std::string::npos) << Out();
}

}  // namespace
