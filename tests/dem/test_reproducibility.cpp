// Bit-identical trajectories: kernel specialisation, checkpoint/resume, threads.
#include <gtest/gtest.h>

#include <H5Cpp.h>
#include <omp.h>

#include <cstdio>
#include <string>

#include "dem/engine.hpp"
#include "dem/simulation.hpp"

using namespace granrheo::dem;

namespace {

Scene SmallScene(double C = 0.0, std::uint64_t seed = 3) {
  Scene scene;
  scene.grains = 150;
  scene.I = 0.1;
  scene.C = C;
  scene.seed = seed;
  return scene;
}

SimulationOptions Quick(int threads) {
  SimulationOptions opt;
  opt.threads = threads;
  opt.prepare_min_strain = 0.1;
  opt.prepare_max_strain = 0.2;
  return opt;
}

bool SameParticles(const Engine& a, const Engine& b) {
  const auto& p = a.particles();
  const auto& q = b.particles();
  return p.x == q.x && p.y == q.y && p.vx == q.vx && p.vy == q.vy && p.omega == q.omega &&
         p.fx == q.fx && a.pairs().history == b.pairs().history && a.box().h == b.box().h;
}

}  // namespace

TEST(Reproducibility, GeneralAdhesiveKernelWithZeroF0MatchesPlainKernel) {
  Simulation sim(SmallScene(), Quick(1));
  sim.Prepare();
  Engine plain = sim.engine();
  Engine general = sim.engine();
  general.mutable_config().force_adhesion_kernel = true;
  ASSERT_EQ(general.config().f0, 0.0);
  plain.Run(3000);
  general.Run(3000);
  EXPECT_TRUE(SameParticles(plain, general));
  // The check can fail: a tiny f0 changes the trajectory.
  Engine sticky = sim.engine();
  sticky.mutable_config().f0 = 1e-9;
  sticky.Run(3000);
  EXPECT_FALSE(SameParticles(plain, sticky));
}

TEST(Reproducibility, SaveLoadResumesBitIdentically) {
  const Scene scene = SmallScene(1.0);
  Simulation sim(scene, Quick(1));
  sim.Prepare();
  sim.Advance(0.2);
  const std::string path = ::testing::TempDir() + "granrheo_checkpoint_test.h5";
  {
    H5::H5File file(path, H5F_ACC_TRUNC);
    H5::Group g = file.createGroup("state");
    sim.Save(g);
  }
  sim.Advance(0.3);
  const Sample a = sim.Observe();

  Simulation resumed(scene, Quick(1));
  {
    H5::H5File file(path, H5F_ACC_RDONLY);
    resumed.Load(file.openGroup("state"));
  }
  resumed.Advance(0.3);
  const Sample b = resumed.Observe();
  std::remove(path.c_str());
  EXPECT_TRUE(SameParticles(sim.engine(), resumed.engine()));
  EXPECT_EQ(sim.steps(), resumed.steps());
  EXPECT_EQ(sim.neighbour_rebuilds(), resumed.neighbour_rebuilds());
  EXPECT_EQ(a.strain, b.strain);
  EXPECT_EQ(a.sxy, b.sxy);
  EXPECT_EQ(a.syy, b.syy);
  EXPECT_EQ(a.A, b.A);
}

TEST(Reproducibility, LoadRefusesAMismatchedScene) {
  Simulation sim(SmallScene(), Quick(1));
  sim.Prepare();
  const std::string path = ::testing::TempDir() + "granrheo_checkpoint_mismatch.h5";
  {
    H5::H5File file(path, H5F_ACC_TRUNC);
    H5::Group g = file.createGroup("state");
    sim.Save(g);
  }
  Scene other = SmallScene();
  other.grains = 160;
  Simulation wrong(other, Quick(1));
  H5::H5File file(path, H5F_ACC_RDONLY);
  EXPECT_THROW(wrong.Load(file.openGroup("state")), std::invalid_argument);
  std::remove(path.c_str());
}

TEST(Reproducibility, SameSeedAndThreadsGiveIdenticalRuns) {
  for (int threads : {1, 2}) {
    Simulation a(SmallScene(0.5), Quick(threads));
    Simulation b(SmallScene(0.5), Quick(threads));
    a.Prepare();
    b.Prepare();
    a.Advance(0.3);
    b.Advance(0.3);
    EXPECT_TRUE(SameParticles(a.engine(), b.engine())) << "threads " << threads;
    EXPECT_EQ(a.Observe().sxy, b.Observe().sxy);
  }
  // And a different seed differs.
  Simulation c(SmallScene(0.5, 4), Quick(1));
  Simulation d(SmallScene(0.5, 3), Quick(1));
  c.Prepare();
  d.Prepare();
  EXPECT_NE(c.Observe().sxy, d.Observe().sxy);
}

TEST(Simulation, RejectsBadScenesByName) {
  Scene s = SmallScene();
  s.K = 0.2;
  try {
    Simulation sim(s, {});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("K"), std::string::npos) << e.what();
  }
  Scene n = SmallScene();
  n.grains = 50;
  EXPECT_THROW(Simulation(n, {}), std::invalid_argument);
}

TEST(Simulation, BlowUpThrowsSimulationError) {
  // Far too few steps per collision for such soft grains is refused by
  // Validate; here a tiny max_overlap makes a normal flow "blow up".
  SimulationOptions opt = Quick(1);
  opt.max_overlap = 1e-4;
  Simulation sim(SmallScene(), opt);
  try {
    sim.Prepare();
    sim.Advance(1.0);
    FAIL() << "no exception";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
  }
}

TEST(Simulation, AdvanceTakesWholeStepsAndTracksRequestedStrain) {
  Simulation sim(SmallScene(), Quick(1));
  sim.Prepare();
  EXPECT_EQ(sim.strain(), 0.0);
  for (int k = 0; k < 10; ++k) sim.Advance(0.01);
  const double per_step = sim.parameters().shear_rate * sim.parameters().dt;
  EXPECT_NEAR(sim.strain(), 0.1, per_step);
  const auto p = sim.particles();
  for (int i = 0; i < p.n; ++i) {
    ASSERT_GE(p.y[i], 0.0);
    ASSERT_LT(p.y[i], sim.Observe().height);
    ASSERT_GE(p.x[i], 0.0);
    ASSERT_LT(p.x[i], sim.Observe().width);
  }
}

TEST(Threads, AutomaticCountIsOneBelowTheSizeWhereThreadsPay) {
  EXPECT_EQ(granrheo::dem::AutoThreads(100), 1);
  EXPECT_EQ(granrheo::dem::AutoThreads(granrheo::dem::kThreadsPayFromGrains - 1), 1);
  EXPECT_EQ(granrheo::dem::AutoThreads(granrheo::dem::kThreadsPayFromGrains), omp_get_num_procs());
}
