// `granrheo replicas` through the real binary on a tiny three-seed sweep
// (100 grains, strain 2: seconds, not physics). The spread and the rms SE it
// reports are recomputed here from the sweep's own measurements.csv.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "binary_fixture.hpp"

namespace {

class Replicas : public granrheo::testing::BinaryTest {
 protected:
  Replicas() : BinaryTest("granrheo_test_replicas") {}
};

using granrheo::testing::CsvFields;
using granrheo::testing::CsvHeader;

}  // namespace

TEST_F(Replicas, SpreadAndRmsSeAreThoseOfTheRuns) {
  ASSERT_EQ(RunCommand("sweep --I 0.1 --seeds 1,2,3 --grains 100 --strain 2 --quiet --jobs 2 --dir runs"), 0) << Err();
  ASSERT_EQ(RunCommand("replicas --dir runs"), 0) << Err();
  // The runs' own means and (spectral, the default) SEs of mu.
  const auto m = Lines(Slurp(dir_ / "runs" / "measurements.csv"));
  ASSERT_EQ(m.size(), 4u);
  const auto mh = CsvHeader(m[0]);
  std::vector<double> mu, se;
  for (std::size_t k = 1; k < m.size(); ++k) {
    const auto f = CsvFields(m[k]);
    mu.push_back(std::stod(f[mh.at("mu")]));
    se.push_back(std::stod(f[mh.at("mu_se")]));
  }
  const double mean = (mu[0] + mu[1] + mu[2]) / 3;
  double ss = 0, s2 = 0;
  for (int k = 0; k < 3; ++k) ss += (mu[k] - mean) * (mu[k] - mean), s2 += se[k] * se[k];
  const double sd = std::sqrt(ss / 2), rms = std::sqrt(s2 / 3);

  const auto r = Lines(Slurp(dir_ / "runs" / "replicas.csv"));
  ASSERT_GT(r.size(), 2u);
  const auto rh = CsvHeader(r[0]);
  bool found = false;
  for (std::size_t k = 1; k < r.size(); ++k) {
    const auto f = CsvFields(r[k]);
    if (f[rh.at("quantity")] != "mu" || f[rh.at("method")] != "spectral" || f[0] == "pooled") continue;
    found = true;
    EXPECT_EQ(f[rh.at("replicas")], "3");
    EXPECT_EQ(f[rh.at("grains")], "100");
    EXPECT_NEAR(std::stod(f[rh.at("mean")]), mean, 1e-12 * std::fabs(mean));
    EXPECT_NEAR(std::stod(f[rh.at("sd")]), sd, 1e-9 * sd);
    EXPECT_NEAR(std::stod(f[rh.at("rms_se")]), rms, 1e-9 * rms);
    EXPECT_NEAR(std::stod(f[rh.at("ratio")]), sd / rms, 1e-9 * sd / rms);
  }
  EXPECT_TRUE(found) << Slurp(dir_ / "runs" / "replicas.csv");
  EXPECT_NE(Slurp(dir_ / "runs" / "replicas.md").find("3 of 3 run files"), std::string::npos);

  // The same runs split over two directories pool into the same rows.
  namespace fs = std::filesystem;
  fs::create_directories(dir_ / "a");
  fs::create_directories(dir_ / "b");
  for (const auto& e : fs::directory_iterator(dir_ / "runs"))
    if (e.path().extension() == ".h5")
      fs::copy_file(e.path(), dir_ / (e.path().filename().string().find("_s3") != std::string::npos ? "b" : "a") /
                                  e.path().filename());
  ASSERT_EQ(RunCommand("replicas --dir a b --out pooled --fail-on-low"), 0) << Err();
  EXPECT_EQ(Slurp(dir_ / "pooled" / "replicas.csv"), Slurp(dir_ / "runs" / "replicas.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "a" / "replicas.csv"));

  // Block levels down to 16 blocks: one more level in the max, so no
  // spectral SE can fall, and the blocking ones are unchanged.
  ASSERT_EQ(RunCommand("replicas --dir runs --out levels16 --spectral-min-blocks 16"), 0) << Err();
  const auto l16 = Lines(Slurp(dir_ / "levels16" / "replicas.csv"));
  ASSERT_EQ(l16.size(), r.size());
  int raised = 0;
  for (std::size_t k = 1; k < r.size(); ++k) {
    const auto a = CsvFields(r[k]), b = CsvFields(l16[k]);
    if (a[0] == "pooled") continue;
    const double se32 = std::stod(a[rh.at("rms_se")]), se16 = std::stod(b[rh.at("rms_se")]);
    if (a[rh.at("method")] == "spectral") {
      EXPECT_GE(se16, se32 * (1 - 1e-12)) << r[k];
      raised += se16 > se32 * (1 + 1e-9);
    } else {
      EXPECT_EQ(se16, se32) << r[k];
    }
  }
  EXPECT_GT(raised, 0) << "the option changed nothing";
  EXPECT_EQ(RunCommand("replicas --dir runs --spectral-min-blocks 8"), 2);
  EXPECT_NE(Err().find("--spectral-min-blocks must be >= 16"), std::string::npos) << Err();
}

TEST_F(Replicas, BadInputIsNamed) {
  EXPECT_EQ(RunCommand("replicas --dir nowhere"), 2);
  EXPECT_NE(Err().find("'nowhere' is not a directory"), std::string::npos) << Err();
  std::filesystem::create_directories(dir_ / "empty");
  EXPECT_EQ(RunCommand("replicas --dir empty"), 2);
  EXPECT_NE(Err().find("no granrheo run file"), std::string::npos) << Err();
  EXPECT_EQ(RunCommand("replicas --dir empty stray"), 2);
  EXPECT_NE(Err().find("'stray'"), std::string::npos) << Err();
}
