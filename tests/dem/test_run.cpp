// The run driver on the real engine, small and short: stopping rules, that
// the measurements are the statistics of the reported window, and that the
// run file round-trips including a loadable final state.
#include <unistd.h>

#include <H5Cpp.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "dem/io/checkpoint.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/run.hpp"

namespace fs = std::filesystem;
namespace gd = granrheo::dem;

namespace {

gd::Scene SmallScene() {
  gd::Scene s;
  s.grains = 200;
  s.I = 0.3;  // fewest steps per unit strain
  s.seed = 3;
  return s;
}

gd::SimulationOptions OneThread() {
  gd::SimulationOptions o;
  o.threads = 1;
  return o;
}

gd::RunOptions Short() {
  gd::RunOptions o;
  o.window_strain = 1.5;
  o.steady.min_transient_strain = 0.5;
  o.max_transient_strain = 5;
  return o;
}

}  // namespace

TEST(Run, WindowAndMeasurementsAreConsistent) {
  std::vector<gd::RunProgress> progress;
  auto opt = Short();
  opt.progress = [&](const gd::RunProgress& p) { progress.push_back(p); };
  const auto r = gd::RunSteadyShear(SmallScene(), OneThread(), opt);

  ASSERT_GT(r.samples.size(), 100u);
  EXPECT_EQ(r.samples.front().strain, 0.0);
  // Samples every sample_strain, up to one time step of strain (dt * gammadot).
  const double step_strain = gd::DeriveParameters(r.scene).dt * r.scene.I;
  for (std::size_t i = 1; i < r.samples.size(); ++i)
    ASSERT_NEAR(r.samples[i].strain - r.samples[i - 1].strain, opt.sample_strain, 1.01 * step_strain) << i;

  // Stopping rule: the window is complete, and no longer than one check.
  EXPECT_TRUE(r.steady_state_reached);
  EXPECT_FALSE(r.stopped_on_target);
  EXPECT_GE(r.steady_strain, opt.steady.min_transient_strain - step_strain);
  const double window = r.samples.back().strain - r.steady_strain;
  EXPECT_GE(window, opt.window_strain - 0.5 * opt.sample_strain);
  EXPECT_LE(window, opt.window_strain + opt.check_strain + opt.sample_strain);

  // The steady start is what the detector says about the final series, and
  // the measurements are the statistics of exactly that window.
  EXPECT_EQ(r.steady_index, gd::DetectSteadyStart(r.samples, opt.steady).index);
  const auto m = gd::ComputeMeasurements(r.scene, r.samples, r.steady_index, r.samples.size(),
                                         opt.blocking, opt.banding);
  EXPECT_EQ(r.measurements.mu.mean, m.mu.mean);
  EXPECT_EQ(r.measurements.mu.se, m.mu.se);
  EXPECT_EQ(r.measurements.phi.mean, m.phi.mean);
  // mu is the ratio of the mean stresses (brute force).
  double sxy = 0, syy = 0;
  for (std::size_t i = r.steady_index; i < r.samples.size(); ++i) {
    sxy += r.samples[i].sxy;
    syy += r.samples[i].syy;
  }
  EXPECT_NEAR(r.measurements.mu.mean, sxy / syy, 1e-12);
  EXPECT_EQ(r.measurements.samples, r.samples.size() - r.steady_index);
  EXPECT_TRUE(r.measurements.profile_measured);
  EXPECT_EQ(r.measurements.profile.size(), static_cast<std::size_t>(opt.profile_bins));
  EXPECT_EQ(r.simulation_options.profile_bins, opt.profile_bins);

  // Progress: after every sample but the initial one and the final one
  // (the run ends at that check), with monotone strain.
  ASSERT_EQ(progress.size(), r.samples.size() - 2);
  for (std::size_t i = 1; i < progress.size(); ++i) EXPECT_GT(progress[i].strain, progress[i - 1].strain);

  EXPECT_NE(r.Summary().find("mu"), std::string::npos);
  ASSERT_TRUE(r.simulation);
  EXPECT_EQ(r.steps, r.simulation->steps());
}

// Two-stage SE targets: after the pilot (min_window_strain) the run commits
// to a window and stops there, at the first check at or after it.
TEST(Run, StopsEarlyAtTheWindowTheErrorTargetCommittedTo) {
  auto opt = Short();
  opt.window_strain = 50;        // would be long
  opt.min_window_strain = 0.5;
  opt.target_mu_rel_se = 0.5;    // loose: met at the pilot; 20 effective samples set the window
  const auto r = gd::RunSteadyShear(SmallScene(), OneThread(), opt);
  EXPECT_TRUE(r.stopped_on_target);
  EXPECT_TRUE(r.steady_state_reached);
  const double window = r.samples.back().strain - r.steady_strain;
  EXPECT_GE(r.target_window_strain, opt.min_window_strain);
  EXPECT_LT(r.target_window_strain, 10) << "20 effective samples of mu need a few strain, not 50";
  // It ran to the committed window (the steady start may still move earlier
  // between the commitment and the stop, lengthening the final window: seen
  // +0.7 in the sanitizer build), and stopped long before window_strain.
  EXPECT_GE(window, r.target_window_strain - 0.01);
  EXPECT_LT(window, r.target_window_strain + 1.5);
  EXPECT_TRUE(r.target_mu_met);
  EXPECT_LE(r.measurements.mu.se / r.measurements.mu.mean, 0.5);
  EXPECT_NE(r.Summary().find("committed after a pilot"), std::string::npos) << r.Summary();
}

TEST(Run, PhiTargetAloneStopsEarly) {
  auto opt = Short();
  opt.window_strain = 50;
  opt.min_window_strain = 3;
  opt.target_phi_se = 0.05;  // loose: the window is set by phi's 20 effective samples
  const auto r = gd::RunSteadyShear(SmallScene(), OneThread(), opt);
  EXPECT_TRUE(r.stopped_on_target);
  EXPECT_TRUE(r.target_mu_met);  // not set, so met
  EXPECT_LE(r.measurements.phi.se, 0.05);
  // phi decorrelates slowly: the window is longer than the pilot, shorter than 50
  // (how much shorter depends on the trajectory: 35 in the sanitizer build at t_c/40).
  EXPECT_GT(r.target_window_strain, opt.min_window_strain);
  EXPECT_LT(r.samples.back().strain - r.steady_strain, opt.window_strain - 1);
  EXPECT_NE(r.Summary().find("target SE(phi) <= 0.05"), std::string::npos) << r.Summary();
  std::printf("phi target: window %.3g, phi n_eff %.1f, met %d\n", r.target_window_strain,
              r.measurements.phi.effective_samples, int(r.target_phi_met));
}

TEST(Run, EveryTargetMustBeMetToStopAndEachIsReported) {
  auto opt = Short();
  opt.window_strain = 2;
  opt.min_window_strain = 0.5;
  opt.target_mu_rel_se = 0.5;   // met at once
  opt.target_phi_se = 1e-9;     // never met
  const auto r = gd::RunSteadyShear(SmallScene(), OneThread(), opt);
  EXPECT_FALSE(r.stopped_on_target);
  // The whole window, not the 0.5 a stop on target would give: complete and
  // no longer than one check (the steady start may move earlier between checks).
  EXPECT_GE(r.samples.back().strain - r.steady_strain, 2 - 0.01);
  EXPECT_LE(r.samples.back().strain - r.steady_strain, 2 + opt.check_strain + 0.01);
  EXPECT_TRUE(r.target_mu_met);
  EXPECT_FALSE(r.target_phi_met);
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.find("SE(phi)") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_NE(r.Summary().find("NOT MET"), std::string::npos) << r.Summary();
}

TEST(Run, CapFlagsARunThatNeverReachedSteadyState) {
  auto opt = Short();
  opt.steady.min_transient_strain = 3;  // steady start forced beyond the cap
  opt.max_transient_strain = 0.5;
  opt.window_strain = 1;
  const auto r = gd::RunSteadyShear(SmallScene(), OneThread(), opt);
  EXPECT_FALSE(r.steady_state_reached);
  EXPECT_NEAR(r.samples.back().strain, 1.5, 0.02);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("not reached"), std::string::npos);
  EXPECT_NE(r.Summary().find("NOT STEADY"), std::string::npos);
}

TEST(Run, BadOptionsNameTheField) {
  auto opt = Short();
  opt.sample_strain = 0;
  try {
    gd::RunSteadyShear(SmallScene(), OneThread(), opt);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample_strain"), std::string::npos);
  }
  auto scene = SmallScene();
  scene.K = 0.2;
  EXPECT_THROW(gd::RunSteadyShear(scene, OneThread(), Short()), std::invalid_argument);
}

TEST(Run, RunFileHoldsTheFinalStateAndTheRow) {
  const auto r = gd::RunSteadyShear(SmallScene(), OneThread(), Short());
  const fs::path dir = fs::temp_directory_path() / ("granrheo_test_run_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path h5 = dir / "run.h5", csv = dir / "m.csv";
  granrheo::dem::io::RunFileOptions fo;
  fo.save_state = [&](H5::Group& g) { r.simulation->Save(g); };
  granrheo::dem::io::WriteRunFile(h5, r, fo);
  granrheo::dem::io::AppendMeasurementsCsv(csv, r.measurements);

  const auto meas = granrheo::dem::io::ReadMeasurementsGroup(h5);
  EXPECT_EQ(meas.at("mu")[0], r.measurements.mu.mean);
  EXPECT_EQ(meas.at("phi_se")[0], r.measurements.phi.se);
  EXPECT_EQ(granrheo::dem::io::ReadTimeSeries(h5, "syy").size(), r.samples.size());

  // /state loads into a fresh simulation with the same particles.
  gd::Simulation loaded(r.scene, r.simulation_options);
  {
    H5::H5File f(h5.string(), H5F_ACC_RDONLY);
    loaded.Load(f.openGroup("/state"));
  }
  const auto a = r.simulation->particles(), b = loaded.particles();
  ASSERT_EQ(a.n, b.n);
  for (int i = 0; i < a.n; ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << i;
    ASSERT_EQ(a.vy[i], b.vy[i]) << i;
  }
  EXPECT_EQ(loaded.strain(), r.simulation->strain());
  fs::remove_all(dir);
}

TEST(Run, SameSeedAndThreadsReproduce) {
  auto opt = Short();
  opt.window_strain = 0.5;
  opt.steady.min_transient_strain = 0.2;
  const auto a = gd::RunSteadyShear(SmallScene(), OneThread(), opt);
  const auto b = gd::RunSteadyShear(SmallScene(), OneThread(), opt);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) ASSERT_EQ(a.samples[i].sxy, b.samples[i].sxy) << i;
  EXPECT_EQ(a.measurements.mu.mean, b.measurements.mu.mean);
  auto other = SmallScene();
  other.seed += 1;
  const auto c = gd::RunSteadyShear(other, OneThread(), opt);
  EXPECT_NE(a.samples.back().sxy, c.samples.back().sxy);  // the seed matters
}

// The loop replayed over a run's own series ends where the run did, in the
// state the run file's /loop keeps (simulate --extend checks this before it
// goes on); with a longer window it goes on past the end.
TEST(Run, ReplayOfTheOwnSeriesEndsInTheRunsLoopState) {
  auto opt = Short();
  opt.check_strain = 0.37;  // checks off the planned end's grid
  opt.frame_every_strain = 0.5;
  const auto r = gd::RunSteadyShear(SmallScene(), OneThread(), opt);
  const gd::LoopReplay own = gd::ReplayRunLoop(r.options, r.samples);
  EXPECT_EQ(own.stop_index + 1, r.samples.size());
  EXPECT_EQ(own.state.next_check, r.final_loop.next_check);
  EXPECT_EQ(own.state.planned, r.final_loop.planned);
  EXPECT_EQ(own.state.steady_strain, r.final_loop.steady_strain);
  EXPECT_EQ(own.state.next_frame, r.final_loop.next_frame);
  EXPECT_EQ(own.frames_due, r.loop_frames);
  EXPECT_GT(r.loop_frames, 1u);
  auto longer = r.options;
  longer.window_strain += 1;
  EXPECT_EQ(gd::ReplayRunLoop(longer, r.samples).stop_index, r.samples.size());

  const fs::path h5 = fs::temp_directory_path() / ("granrheo_test_replay_" + std::to_string(::getpid()) + ".h5");
  gd::io::RunFileOptions fo;
  fo.save_state = [&](H5::Group& g) { r.simulation->Save(g); };
  gd::io::WriteRunFile(h5, r, fo);
  const gd::io::FinishedRun f = gd::io::ReadFinishedRun(h5);
  EXPECT_EQ(f.samples.size(), r.samples.size());
  EXPECT_EQ(f.frames_kept, r.loop_frames);
  EXPECT_EQ(f.loop.frames.size(), r.loop_frames);
  EXPECT_EQ(f.loop.next_check, r.final_loop.next_check);
  EXPECT_EQ(f.params.run.window_strain, opt.window_strain);
  EXPECT_EQ(f.simulation->steps(), r.steps);
  fs::remove(h5);
}

// A run with SE targets interrupted after its pilot check resumes with the
// window it committed to: the checkpoint keeps /loop target_window (it was
// written but never read back, so the resumed run committed anew).
TEST(Run, ResumeAfterThePilotKeepsTheCommittedTargetWindow) {
  auto opt = Short();
  // The committed window ends the run first: it took 20 effective samples of
  // mu, 5.2 strain in the sanitizer build at t_c/40, so the cap is well above.
  opt.window_strain = 15;
  opt.target_mu_rel_se = 0.5;
  opt.min_window_strain = 0.5;
  const auto whole = gd::RunSteadyShear(SmallScene(), OneThread(), opt);
  ASSERT_TRUE(whole.stopped_on_target);
  ASSERT_GT(whole.target_window_strain, 0);
  const fs::path ckpt = fs::temp_directory_path() / ("granrheo_target_ckpt_" + std::to_string(::getpid()) + ".h5");
  volatile std::sig_atomic_t stop = 0;
  auto stopping = opt;
  stopping.progress = [&](const gd::RunProgress& p) {
    if (p.strain >= whole.steady_strain + opt.min_window_strain + 0.2) stop = 1;  // past the pilot
  };
  gd::RunControl control;
  control.stop = &stop;
  bool committed = false;
  control.checkpoint = [&](const gd::Simulation& sim, const gd::RunLoopState& st) {
    committed = st.target_window > 0;
    gd::io::WriteCheckpoint(ckpt, SmallScene(), OneThread(), opt, sim, st, "test");
  };
  ASSERT_TRUE(gd::RunSteadyShear(SmallScene(), OneThread(), stopping, control).interrupted);
  ASSERT_TRUE(committed) << "interrupted before the pilot";
  gd::io::Checkpoint c = gd::io::ReadCheckpoint(ckpt, SmallScene(), OneThread(), opt);
  fs::remove(ckpt);
  EXPECT_EQ(c.loop.target_window, whole.target_window_strain);
  gd::RunControl resume;
  resume.resume_simulation = c.simulation;
  resume.resume_state = c.loop;
  const auto rest = gd::RunSteadyShear(SmallScene(), OneThread(), opt, resume);
  ASSERT_EQ(rest.samples.size(), whole.samples.size());
  EXPECT_EQ(rest.samples.back().strain, whole.samples.back().strain);
  EXPECT_EQ(rest.measurements.mu.mean, whole.measurements.mu.mean);
}
