// Warm starts (Simulation::WarmStart): a finished run's state as another I's
// start. Positions and contacts are the donor's; velocities relative to the
// mean flow and spins are scaled by I / I_donor; a donor of another C or
// grain count is refused.
#include <gtest/gtest.h>

#include <H5Cpp.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/engine.hpp"
#include "dem/simulation.hpp"

using namespace granrheo::dem;
namespace fs = std::filesystem;

namespace {

Scene SceneAt(double I, double C = 1.0, int grains = 150) {
  Scene s;
  s.grains = grains;
  s.I = I;
  s.C = C;
  s.seed = 8;
  return s;
}

SimulationOptions Quick() {
  SimulationOptions o;
  o.threads = 1;
  o.prepare_min_strain = 0.1;
  o.prepare_max_strain = 0.2;
  return o;
}

class WarmStartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("granrheo_warm_" + std::to_string(::getpid()) + ".h5");
    donor_ = std::make_unique<Simulation>(SceneAt(0.2), Quick());
    donor_->Prepare();
    donor_->Advance(0.3);
    H5::H5File f(path_.string(), H5F_ACC_TRUNC);
    H5::Group g = f.createGroup("/state");
    donor_->Save(g);
  }
  void TearDown() override { fs::remove(path_); }
  fs::path path_;
  std::unique_ptr<Simulation> donor_;
};

}  // namespace

TEST_F(WarmStartTest, PeculiarVelocitiesAndSpinsAreScaledByTheRatioOfI) {
  Simulation warm(SceneAt(0.05), Quick());
  H5::H5File f(path_.string(), H5F_ACC_RDONLY);
  EXPECT_EQ(warm.WarmStart(f.openGroup("/state")), 0.2);
  ASSERT_TRUE(warm.prepared());
  EXPECT_EQ(warm.strain(), 0.0);
  EXPECT_EQ(warm.steps(), 0);
  const auto& a = donor_->engine().particles();
  const auto& b = warm.engine().particles();
  const double ha = donor_->engine().box().h, hb = warm.engine().box().h;
  ASSERT_EQ(ha, hb);
  // Follow grains by id; compare peculiar velocities (image-invariant).
  std::vector<int> where(a.size());
  for (int i = 0; i < b.size(); ++i) where[b.id[i]] = i;
  double scale = 0;
  for (int i = 0; i < a.size(); ++i) {
    const int j = where[a.id[i]];
    const double ua = a.vx[i] - 0.2 * (a.y[i] - 0.5 * ha), ub = b.vx[j] - 0.05 * (b.y[j] - 0.5 * hb);
    scale = std::max(scale, std::abs(ua));
    ASSERT_NEAR(ub, 0.25 * ua, 1e-12) << "grain " << a.id[i];
    ASSERT_NEAR(b.vy[j], 0.25 * a.vy[i], 1e-15) << "grain " << a.id[i];
    ASSERT_NEAR(b.omega[j], 0.25 * a.omega[i], 1e-15) << "grain " << a.id[i];
    ASSERT_EQ(b.radius[j], a.radius[i]);
  }
  ASSERT_GT(scale, 0);
  // It runs: the flow settles at the new rate.
  warm.Advance(0.05);
  EXPECT_GT(warm.Observe().syy, 0);
}

TEST_F(WarmStartTest, ADonorOfAnotherCohesionOrSizeIsRefusedByName) {
  H5::H5File f(path_.string(), H5F_ACC_RDONLY);
  Simulation other_c(SceneAt(0.05, 2.0), Quick());
  try {
    other_c.WarmStart(f.openGroup("/state"));
    FAIL() << "a donor of another C was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("C = 1"), std::string::npos) << e.what();
  }
  Simulation other_n(SceneAt(0.05, 1.0, 200), Quick());
  EXPECT_THROW(other_n.WarmStart(f.openGroup("/state")), std::invalid_argument);
}
