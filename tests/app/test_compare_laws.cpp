// `granrheo compare-laws` through the real binary on two tiny two-seed
// sweeps (100 grains, strain 1: seconds, not physics): the constant law at
// K = 1e-3 and the JKR-like law at K = 2.5e-4 with --energy-K 1e-3, so both
// have the same I, C and W. Every seed's z is in the CSV, recomputed here
// from the sweeps' own measurements.csv.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "binary_fixture.hpp"

namespace {

class CompareLaws : public granrheo::testing::BinaryTest {
 protected:
  CompareLaws() : BinaryTest("granrheo_test_compare_laws") {}
};

using granrheo::testing::CsvFields;
using granrheo::testing::CsvHeader;

}  // namespace

TEST_F(CompareLaws, EverySeedsZIsInTheTableAndIsTheRunsOwn) {
  const std::string grid = "sweep --I 0.3 --C 2 --seeds 1,2 --grains 100 --strain 1 --quiet --jobs 2";
  ASSERT_EQ(RunCommand(grid + " --K 1e-3 --dir constant"), 0) << Err();
  ASSERT_EQ(RunCommand(grid + " --K 2.5e-4 --adhesion-law jkr --energy-K 1e-3 --dir jkr"), 0) << Err();
  ASSERT_EQ(RunCommand("compare-laws --by dir --reference-law constant --dir constant --dir jkr --out cmp"), 0)
      << Err();
  // mu and its SE per seed, from each sweep's measurements.
  auto read = [&](const char* d) {
    std::map<std::string, std::pair<double, double>> by_seed;
    const auto m = Lines(Slurp(dir_ / d / "measurements.csv"));
    const auto h = CsvHeader(m.at(0));
    for (std::size_t k = 1; k < m.size(); ++k) {
      const auto f = CsvFields(m[k]);
      by_seed[f[h.at("seed")]] = {std::stod(f[h.at("mu")]), std::stod(f[h.at("mu_se")])};
    }
    return by_seed;
  };
  const auto ref = read("constant"), jkr = read("jkr");
  ASSERT_EQ(ref.size(), 2u);
  ASSERT_EQ(jkr.size(), 2u);

  const auto r = Lines(Slurp(dir_ / "cmp" / "law-comparison.csv"));
  ASSERT_EQ(r.size(), 1u + 2 * 4) << "one row per seed and quantity (mu, phi, Z, F)";
  const auto h = CsvHeader(r[0]);
  int seen = 0;
  for (std::size_t k = 1; k < r.size(); ++k) {
    const auto f = CsvFields(r[k]);
    EXPECT_EQ(f[h.at("law")], "jkr");
    if (f[h.at("quantity")] != "mu") continue;
    const std::string seed = f[h.at("seed")];
    const auto [a, sa] = jkr.at(seed);
    const auto [b, sb] = ref.at(seed);
    const double z = (a - b) / std::sqrt(sa * sa + sb * sb);
    EXPECT_NEAR(std::stod(f[h.at("z")]), z, 1e-6 * std::fabs(z) + 1e-9) << "seed " << seed;
    ++seen;
  }
  EXPECT_EQ(seen, 2);
  const std::string md = Slurp(dir_ / "cmp" / "law-comparison.md");
  EXPECT_NE(md.find("| jkr | mu | 2 |"), std::string::npos) << md;
}
