// `granrheo shift` through the real binary on two tiny three-seed sweeps at
// two time steps (100 grains, I = 0.3, strain 1: seconds, not physics). The
// shift it reports is recomputed here from the sweeps' measurements.csv.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "binary_fixture.hpp"

namespace {

class Shift : public granrheo::testing::BinaryTest {
 protected:
  Shift() : BinaryTest("granrheo_test_shift") {}
};

using granrheo::testing::CsvFields;
using granrheo::testing::CsvHeader;

// phi of each run of a sweep's measurements.csv.
std::vector<double> Phi(const std::string& csv) {
  std::vector<double> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  const auto h = CsvHeader(line);
  while (std::getline(in, line)) out.push_back(std::stod(CsvFields(line)[h.at("phi")]));
  return out;
}

}  // namespace

TEST_F(Shift, ShiftOfTwoTimeStepsIsThatOfTheRunsAndFailsBelowItsLimit) {
  const std::string sweep = "sweep --I 0.3 --seeds 1,2,3 --grains 100 --strain 1 --quiet --jobs 2";
  ASSERT_EQ(RunCommand(sweep + " --steps-per-collision 40 --dir ref"), 0) << Err();
  ASSERT_EQ(RunCommand(sweep + " --steps-per-collision 20 --dir new"), 0) << Err();
  ASSERT_EQ(RunCommand("shift --ref ref --new new --out out --draws 200"), 0) << Err();
  const std::string md = Slurp(dir_ / "out" / "shift.md");
  EXPECT_NE(md.find("steps_per_collision 40; new set: 3 run files, steps_per_collision 20"), std::string::npos) << md;
  EXPECT_NE(md.find("granrheo shift --ref ref --new new --out out --draws 200"), std::string::npos) << md;
  EXPECT_NE(md.find("## Power of the pooled test"), std::string::npos) << md;

  // phi's shift from the runs themselves: Hedges' g on 4 dof.
  const auto r = Phi(Slurp(dir_ / "ref" / "measurements.csv")), n = Phi(Slurp(dir_ / "new" / "measurements.csv"));
  ASSERT_EQ(r.size(), 3u);
  ASSERT_EQ(n.size(), 3u);
  auto moments = [](const std::vector<double>& x) {
    double m = (x[0] + x[1] + x[2]) / 3, ss = 0;
    for (double v : x) ss += (v - m) * (v - m);
    return std::pair{m, ss};
  };
  const auto [mr, ssr] = moments(r);
  const auto [mn, ssn] = moments(n);
  const double j = std::tgamma(2.0) / (std::sqrt(2.0) * std::tgamma(1.5));
  const double shift = j * (mn - mr) / std::sqrt((ssr + ssn) / 4);
  const auto lines = Lines(Slurp(dir_ / "out" / "shift.csv"));
  const auto h = CsvHeader(lines.at(0));
  std::map<std::string, int> pooled;
  bool found = false;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const auto f = CsvFields(lines[k]);
    if (f[0] == "pooled") ++pooled[f[h.at("quantity")]];
    if (f[0] == "pooled" || f[0] == "power" || f[h.at("quantity")] != "phi") continue;
    found = true;
    EXPECT_EQ(f[0], "I=0.3 C=0 K=0.001 grains=100 strain=1");
    EXPECT_NEAR(std::stod(f[h.at("shift")]), shift, 1e-6 * std::max(1.0, std::fabs(shift)));
  }
  EXPECT_TRUE(found);
  for (const char* q : {"mu", "phi", "Z", "nc", "F", "A"}) EXPECT_EQ(pooled[q], 1) << q;

  // A limit no real pair of sets meets fails, with exit 3 under --fail-on-shift.
  EXPECT_EQ(RunCommand("shift --ref ref --new new --out out --draws 0 --limit 1e-9 --fail-on-shift"), 3) << Err();
  EXPECT_NE(Err().find("shifted beyond the check"), std::string::npos) << Err();
}

TEST_F(Shift, RefusesSetsThatDifferInMoreThanSeedAndTimeStep) {
  const std::string sweep = "sweep --I 0.3 --seeds 1,2 --strain 1 --quiet --jobs 2";
  ASSERT_EQ(RunCommand(sweep + " --grains 100 --dir ref"), 0) << Err();
  ASSERT_EQ(RunCommand(sweep + " --grains 100 --restitution 0.6 --dir new"), 0) << Err();
  EXPECT_EQ(RunCommand("shift --ref ref --new new"), 2);
  EXPECT_NE(Err().find("differ in more than seed and time step"), std::string::npos) << Err();
  EXPECT_NE(Err().find("scene.restitution=0.5 against scene.restitution=0.6"), std::string::npos) << Err();
  EXPECT_EQ(RunCommand("shift --ref ref"), 2);
  EXPECT_NE(Err().find("--ref and --new are both required"), std::string::npos) << Err();
}

// Warm against cold starts (or one rule against another) differ in a run
// parameter: refused, naming it, until --may-differ lets it differ; a name
// that is no run parameter is refused.
TEST_F(Shift, MayDifferLetsTheSetsDifferInTheNamedParameterOnly) {
  // Two seeds per set: the check runs, its power cannot be computed (said, not an error).
  const std::string sweep = "sweep --I 0.3 --seeds 1,2 --grains 100 --strain 1 --quiet --jobs 2";
  ASSERT_EQ(RunCommand(sweep + " --dir ref"), 0) << Err();
  ASSERT_EQ(RunCommand(sweep + " --min-transient-strain 0.3 --dir new"), 0) << Err();
  EXPECT_EQ(RunCommand("shift --ref ref --new new --draws 0"), 2);
  EXPECT_NE(Err().find("steady.min_transient_strain"), std::string::npos) << Err();
  ASSERT_EQ(RunCommand("shift --ref ref --new new --out out --draws 0 --may-differ run.steady.min_transient_strain"), 0)
      << Err();
  const std::string md = Slurp(dir_ / "out" / "shift.md");
  EXPECT_NE(md.find("may also differ in: run.steady.min_transient_strain"), std::string::npos) << md;
  EXPECT_NE(md.find("Not computed: a case has 2 + 2 runs"), std::string::npos) << md;
  EXPECT_EQ(RunCommand("shift --ref ref --new new --draws 0 --may-differ run.min_transient"), 2);
  EXPECT_NE(Err().find("--may-differ run.min_transient: not a run parameter"), std::string::npos) << Err();
  // Letting one parameter differ does not let another.
  ASSERT_EQ(RunCommand(sweep + " --min-transient-strain 0.3 --restitution 0.6 --dir other"), 0) << Err();
  EXPECT_EQ(RunCommand("shift --ref ref --new other --draws 0 --may-differ run.steady.min_transient_strain"), 2);
  EXPECT_NE(Err().find("scene.restitution"), std::string::npos) << Err();
}
