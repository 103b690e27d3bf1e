// Bit-identical trajectories: kernel specialisation, checkpoint/resume, threads.
#include <gtest/gtest.h>

#include <H5Cpp.h>
#include <omp.h>

#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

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
         p.fx == q.fx && p.afx == q.afx && p.afy == q.afy && a.pairs().history == b.pairs().history &&
         a.box().h == b.box().h;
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
  // The acceleration filter's state is part of the checkpoint (on by default).
  ASSERT_FALSE(sim.engine().particles().afx.empty());
  EXPECT_EQ(a.A_filtered, b.A_filtered);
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

// A corrupt checkpoint that still parses must be refused at Load, not crash
// the run later in a kernel that trusts its indices (found by reading the
// loader after the run-file fuzzer; the fuzzer only loads).
TEST(Reproducibility, LoadRefusesOutOfRangeIndicesAndBadRadii) {
  Simulation sim(SmallScene(), Quick(1));
  sim.Prepare();
  const std::string path = ::testing::TempDir() + "granrheo_checkpoint_corrupt.h5";
  auto corrupt = [&](const char* name, auto value, std::size_t at) {
    {
      H5::H5File file(path, H5F_ACC_TRUNC);
      H5::Group g = file.createGroup("state");
      sim.Save(g);
    }
    H5::H5File file(path, H5F_ACC_RDWR);
    H5::DataSet ds = file.openDataSet(std::string("state/engine/") + name);
    hsize_t dims[1] = {0};
    ds.getSpace().getSimpleExtentDims(dims);
    using T = decltype(value);
    std::vector<T> v(dims[0]);
    ASSERT_GT(v.size(), at);
    ds.read(v.data(), ds.getDataType());
    v[at] = value;
    ds.write(v.data(), ds.getDataType());
  };
  const struct {
    const char* name;
    std::function<void()> spoil;
    const char* message;
  } cases[] = {
      {"pair_j", [&] { corrupt("pair_j", std::int32_t{1000000}, 0); }, "contact pair 0 names a grain"},
      {"pair_i", [&] { corrupt("pair_i", std::int32_t{-3}, 1); }, "contact pair 1 names a grain"},
      {"radius", [&] { corrupt("radius", -0.5, 2); }, "radius must be > 0"},
      {"x", [&] { corrupt("x", std::numeric_limits<double>::quiet_NaN(), 2); }, "grain 2 has a non-finite position"},
      {"id", [&] { corrupt("id", std::int32_t{999999}, 3); }, "grain 3 has an id outside"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    c.spoil();
    Simulation resumed(SmallScene(), Quick(1));
    H5::H5File file(path, H5F_ACC_RDONLY);
    try {
      resumed.Load(file.openGroup("state"));
      ADD_FAILURE() << "loaded a checkpoint with a corrupt " << c.name;
    } catch (const std::exception& e) {  // runtime_error, or invalid_argument from the mass set-up
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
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
