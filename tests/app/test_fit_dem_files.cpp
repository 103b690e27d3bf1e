// Contract between the DEM writer and the fit reader: files written by
// `granrheo simulate` (HDF5 run file and CSV row) read back identically and
// feed `granrheo fit`. Tiny runs (100 grains, strain 1): seconds, not physics.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "fitting/dataset.hpp"
#include "fitting/measurement_schema.hpp"

namespace fs = std::filesystem;
using namespace granrheo::fitting;

namespace {

int Sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(FitDemFiles, SimulateOutputsReadBackAndFit) {
  // Per process: two build trees' suites may run at once on one machine.
  const fs::path dir = fs::temp_directory_path() / ("granrheo_fit_dem_files_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bin = GRANRHEO_BINARY;
  const fs::path csv = dir / "rows.csv";
  std::vector<std::string> h5;
  int k = 0;
  for (const char* args : {"--I 0.2 --C 0", "--I 0.3 --C 1"}) {
    const fs::path out = dir / ("run" + std::to_string(k++) + ".h5");
    const std::string cmd = bin + " simulate --grains 100 --strain 1 --threads 1 --quiet " + args +
                            " --out " + out.string() + " --csv " + csv.string() + " >" +
                            (dir / "log.txt").string() + " 2>&1";
    ASSERT_EQ(Sh(cmd), 0) << cmd;
    h5.push_back(out.string());
  }
  const Dataset from_h5 = ReadDatasets(h5);
  const Dataset from_csv = ReadCsv(csv.string());
  ASSERT_EQ(from_h5.rows(), 2u);
  ASSERT_EQ(from_csv.rows(), 2u);
  // Every schema column the DEM writes is in both, with the same values.
  int shared = 0;
  for (const auto& c : granrheo::kMeasurementColumns) {
    const std::string name(c.name);
    if (!from_csv.HasColumn(name)) continue;
    ASSERT_TRUE(from_h5.HasColumn(name)) << name << " is in the CSV but not the HDF5 file";
    ++shared;
    for (std::size_t r = 0; r < 2; ++r) {
      const double a = from_h5.Column(name)[r], b = from_csv.Column(name)[r];
      if (std::isnan(a) && std::isnan(b)) continue;
      EXPECT_NEAR(a, b, 1e-12 * std::max(1.0, std::fabs(a))) << name << " row " << r;
    }
  }
  for (const char* need : {"I", "C", "K", "mu", "mu_se", "phi", "F", "A"})
    EXPECT_TRUE(from_csv.HasColumn(need)) << need;
  EXPECT_GE(shared, 8);
  EXPECT_NO_THROW(ValidateForLaws(from_h5, {"mu", "phi", "acceleration", "kappa"}));

  const fs::path out = dir / "fit";
  const std::string fit = bin + " fit --data " + h5[0] + " --data " + h5[1] +
                          " --laws acceleration --out " + out.string() + " >" +
                          (dir / "fit.txt").string() + " 2>&1";
  ASSERT_EQ(Sh(fit), 0) << fit;
  std::ifstream in(out / "comparison.json");
  const std::string json((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(json.find("\"law\": \"acceleration\", \"n\": 2"), std::string::npos) << json;
  EXPECT_NE(json.find(h5[1]), std::string::npos) << "provenance names both files";
  fs::remove_all(dir);
}
