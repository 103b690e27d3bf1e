// The mu = beta F check (app/workflow/identity_check.hpp) on run files made
// here with known residuals: a band from the normal quantile at the
// Bonferroni level, a run outside it named, an unreadable file a failure.
#include <H5Cpp.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/workflow/identity_check.hpp"
#include "dem/io/run_file.hpp"

namespace fs = std::filesystem;
namespace gw = granrheo::workflow;
namespace gd = granrheo::dem;

namespace {

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("granrheo_identity_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

void Attr(H5::Group& g, const char* name, double v) {
  g.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace()).write(H5::PredType::NATIVE_DOUBLE, &v);
}

// The objects the check reads, and nothing else: /scene and /run as a run
// file records them, the identity residual's mean and SE, mu's parts.
fs::path RunFile(const fs::path& dir, double I, std::uint64_t seed, double mean, double se) {
  const fs::path p = dir / ("I" + std::to_string(I) + "_s" + std::to_string(seed) + ".h5");
  H5::H5File f(p.string(), H5F_ACC_TRUNC);
  gd::Scene scene;
  scene.I = I;
  scene.seed = seed;
  H5::Group sg = f.createGroup("/scene"), rg = f.createGroup("/run");
  gd::io::WriteParameterGroups(sg, rg, scene, gd::SimulationOptionsAsUsed(scene, {}, {}), {});
  H5::Group steady = f.createGroup("/steady");
  Attr(steady, "identity_relative", mean / 0.4);
  for (const auto& [name, m, s] : {std::tuple{"identity_residual", mean, se}, std::tuple{"mu", 0.5, 0.01},
                                   std::tuple{"sxy_contact", 0.4, 0.01}, std::tuple{"syy", 1.0, 0.01}}) {
    H5::Group g = steady.createGroup(name);
    Attr(g, "mean", m);
    Attr(g, "se", s);
  }
  return p;
}

TEST(IdentityCheck, BandIsTheBonferroniNormalQuantileAndAnOutlierIsNamed) {
  TempDir dir;
  std::vector<fs::path> files;
  // z = mean / se: 0, +-1, +-2.5 hold in a band of 5 runs at alpha 0.01:
  // z_max = Phi^-1(1 - 0.001) = 3.0902323 (Python statistics.NormalDist).
  int k = 0;
  for (const double z : {0.0, 1.0, -1.0, 2.5, -2.5}) {
    ++k;
    files.push_back(RunFile(dir.path, 0.01 * k, k, z * 1e-3, 1e-3));
  }
  gw::IdentityCheck check = gw::CheckIdentity(files);
  ASSERT_EQ(check.runs.size(), 5u);
  EXPECT_NEAR(check.z_max, 3.0902323, 1e-6);
  EXPECT_TRUE(check.Passed()) << check.Markdown();
  EXPECT_NEAR(check.WorstZ(), 2.5, 1e-12);
  EXPECT_EQ(check.runs[2].seed, 3u);  // read back through the parameter table
  EXPECT_DOUBLE_EQ(check.runs[2].I, 0.03);
  EXPECT_NE(check.Markdown().find("**holds**"), std::string::npos);

  // One run at z = 3.2: outside the 6-run band.
  files.push_back(RunFile(dir.path, 0.3, 9, 3.2e-3, 1e-3));
  check = gw::CheckIdentity(files);
  EXPECT_NEAR(check.z_max, 3.1439803, 1e-6);  // Phi^-1(1 - 0.01 / 12), Python statistics.NormalDist
  EXPECT_EQ(check.Failed(), 1);
  EXPECT_FALSE(check.Holds(check.runs.back()));
  EXPECT_NE(check.Markdown().find("**violated**"), std::string::npos);

  // A file that is not HDF5 is a failed run with its error; a directory and
  // a missing path are skipped.
  std::ofstream(dir.path / "junk.h5") << "not hdf5";
  check = gw::CheckIdentity({dir.path / "junk.h5", dir.path, dir.path / "absent.h5", files[0]});
  ASSERT_EQ(check.runs.size(), 2u);
  EXPECT_NE(check.runs[0].error, "");
  EXPECT_EQ(check.Failed(), 1);
  EXPECT_NE(check.Markdown().find("**unreadable**"), std::string::npos);
}

}  // namespace
