// `reproduce --dry-run` and `sweep --dry-run` against what the run then does
// (issue 21): the smoke profile's predicted particle-steps against the steps
// its run files record, its predicted CPU time against their wall times, and
// a sweep's dry run writing nothing and printing commands that run.
#include <H5Cpp.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "tests/app/binary_fixture.hpp"

namespace fs = std::filesystem;

namespace {

class DryRun : public granrheo::testing::BinaryTest {
 protected:
  DryRun() : BinaryTest("granrheo_dry_run") {}
};

// The number after `key` in `text` (NaN if absent).
double After(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  return at == std::string::npos ? NAN : std::strtod(text.c_str() + at + key.size(), nullptr);
}

// Seconds of a format::Duration ("1m01s", "45s", "2h03m", "1.2s").
double DurationSeconds(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return NAN;
  const char* p = text.c_str() + at + key.size();
  double total = 0;
  for (;;) {
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) break;
    const char unit = *end;
    total += v * (unit == 'd' ? 86400 : unit == 'h' ? 3600 : unit == 'm' ? 60 : 1);
    p = end + 1;
    if (unit == 's') break;
  }
  return total;
}

template <typename T>
T RunAttribute(const H5::H5File& f, const std::string& group, const std::string& name, const H5::PredType& type) {
  T v{};
  f.openGroup(group).openAttribute(name).read(type, &v);
  return v;
}

}  // namespace

// The smoke profile (13 cases) run as the dry run said: its particle-steps
// within 20% of the prediction (the model counts the preparation's nominal
// compression and least shear and the least transient; the run backs its
// compression off near P and detects its own transient: 1.11 on an AMD EPYC
// VM, deterministic for a given binary; without the preparation term the
// model predicts 5.55e8, 1.26), and the CPU of the whole command (sweep,
// fit, report, gnuplot) within 0.6-2 of the predicted CPU (1.27 there).
// Both sides are CPU time, so a loaded machine (ctest's other tests) moves
// neither much; wall time under load was 2.4 and is not checked.
TEST_F(DryRun, SmokeProfileCostsWhatItsDryRunSaid) {
  ASSERT_EQ(RunCommand("reproduce --profile smoke --out rep --jobs 2 --dry-run"), 0) << Err();
  const std::string dry = Out();
  EXPECT_FALSE(fs::exists(dir_ / "rep")) << "a dry run made its output directory";
  const double predicted_steps = After(dry, "13 to run (");
  const double ns = After(dry, "step rate here: ");
  const double predicted_cpu = DurationSeconds(dry, "expected: ");
  ASSERT_NE(dry.find("\n  13 cases, "), std::string::npos) << dry;
  ASSERT_GT(predicted_steps, 0) << dry;
  ASSERT_GT(ns, 0) << dry;
  EXPECT_NEAR(predicted_cpu, predicted_steps * ns * 1e-9, 0.05 * predicted_cpu + 1) << dry;

  rusage before{}, after{};
  ::getrusage(RUSAGE_CHILDREN, &before);
  ASSERT_EQ(RunCommand("reproduce --profile smoke --out rep --jobs 2"), 0) << Err();
  ::getrusage(RUSAGE_CHILDREN, &after);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
  // The CPU of every process the command ran (each waited for: RUSAGE_CHILDREN
  // counts grandchildren), the fit, report and gnuplot too.
  const double cpu = seconds(after.ru_utime) - seconds(before.ru_utime) + seconds(after.ru_stime) -
                     seconds(before.ru_stime);
  double steps = 0;
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "rep" / "runs")) {
    if (e.path().extension() != ".h5") continue;
    H5::H5File f(e.path().string(), H5F_ACC_RDONLY);
    const auto grains = RunAttribute<std::int64_t>(f, "/scene", "grains", H5::PredType::NATIVE_INT64);
    steps += static_cast<double>(grains) *
             static_cast<double>(RunAttribute<std::int64_t>(f, "/run", "steps", H5::PredType::NATIVE_INT64));
    ++files;
  }
  ASSERT_EQ(files, 13);
  const double ratio = steps / predicted_steps;
  EXPECT_GT(ratio, 1 / 1.2) << steps << " particle-steps run, " << predicted_steps << " predicted";
  EXPECT_LT(ratio, 1.2) << steps << " particle-steps run, " << predicted_steps << " predicted";
  EXPECT_GT(cpu / predicted_cpu, 0.6) << cpu << " s of CPU, " << predicted_cpu << " s predicted";
  EXPECT_LT(cpu / predicted_cpu, 2.0) << cpu << " s of CPU, " << predicted_cpu << " s predicted";
  std::printf("smoke: %.4g particle-steps run / %.4g predicted = %.3f; CPU %.1f s / %.1f s predicted = %.2f\n", steps,
              predicted_steps, ratio, cpu, predicted_cpu, cpu / predicted_cpu);

  // Afterwards every case is answered: nothing to run.
  ASSERT_EQ(RunCommand("reproduce --profile smoke --out rep --dry-run"), 0) << Err();
  EXPECT_NE(Out().find("13 already answered by a run file in rep/runs, 0 to run (0 particle-steps)"),
            std::string::npos) << Out();
}

// sweep --dry-run: nothing is written (not even --dir), the cases and their
// cost are said, finished cases count as done, and the printed shard and
// merge commands run and give the same rows as the plain sweep.
TEST_F(DryRun, SweepSaysItsCasesWritesNothingAndItsShardCommandsRun) {
  const std::string grid = "--I 0.2,0.3 --C 0 --K 1e-3 --grains 100 --strain 0.5 --min-transient-strain 0.2 --quiet";
  ASSERT_EQ(RunCommand("sweep " + grid + " --dir s --dry-run"), 0) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "s")) << "a dry run made --dir";
  const std::string dry = Out();
  EXPECT_NE(dry.find("2 cases"), std::string::npos) << dry;
  EXPECT_NE(dry.find("0 already answered by a run file in s, 2 to run"), std::string::npos) << dry;
  EXPECT_NE(dry.find("ns per particle-step"), std::string::npos) << dry;
  std::string shard, merge;
  for (const auto& line : Lines(dry)) {
    if (line.find("N shards:") != std::string::npos) shard = line.substr(line.find("sweep"));
    if (line.find("granrheo merge") != std::string::npos) merge = line.substr(line.find("merge"));
  }
  ASSERT_NE(shard, "") << dry;
  ASSERT_NE(merge, "") << dry;
  shard = shard.substr(0, shard.find("  (i = 1..N)"));
  for (const char* i : {"1", "2"}) {
    std::string cmd = shard;
    cmd.replace(cmd.find("$i/N"), 4, std::string(i) + "/2");
    cmd.replace(cmd.find("shard$i"), 7, std::string("shard") + i);
    ASSERT_EQ(RunCommand(cmd), 0) << Err() << cmd;
  }
  ASSERT_EQ(RunCommand(merge), 0) << Err() << merge;
  ASSERT_EQ(RunCommand("sweep " + grid + " --dir plain"), 0) << Err();
  const auto rows = [&](const fs::path& csv) {
    auto lines = Lines(Slurp(csv));
    std::sort(lines.begin(), lines.end());
    return lines;
  };
  const auto merged = rows(dir_ / "s" / "measurements.csv"), plain = rows(dir_ / "plain" / "measurements.csv");
  EXPECT_EQ(merged.size(), 3u);  // header + 2 cases
  ASSERT_EQ(RunCommand("sweep " + grid + " --dir plain --dry-run"), 0) << Err();
  EXPECT_NE(Out().find("2 already answered by a run file in plain, 0 to run"), std::string::npos) << Out();
  EXPECT_EQ(merged, plain) << "the shards and the merge give other rows than one sweep";
}
