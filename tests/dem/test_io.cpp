// Measurements CSV and HDF5 run file: layout, round trips, and no partial files.
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/steady_state.hpp"
#include "fitting/measurement_schema.hpp"
#include "granrheo/version.hpp"

namespace fs = std::filesystem;
namespace gd = granrheo::dem;
namespace io = granrheo::dem::io;

namespace {

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("granrheo_test_io_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  // Every entry of the directory (to spot stray temp files).
  std::vector<std::string> Entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  fs::path path_;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  return out;
}

std::vector<gd::Sample> Samples(std::size_t n, std::size_t bins, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<gd::Sample> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& x = s[i];
    x.strain = 0.01 * double(i);
    x.time = x.strain / 0.1;
    x.syy = 1 + 0.05 * g(rng);
    x.sxy = 0.4 + 0.03 * g(rng);
    x.sxx = 1.01 + 0.05 * g(rng);
    x.syx = x.sxy;
    x.mu = x.sxy / x.syy;
    x.phi = 0.77 + 0.005 * g(rng);
    x.Z = 3.1 + 0.05 * g(rng);
    x.nc = 2.4 + 0.05 * g(rng);
    x.F = 1.2 + 0.05 * g(rng);
    x.corr = 0.25;
    x.alpha_l = 0.71;
    x.beta = x.nc * x.alpha_l * x.corr;
    x.sxy_contact = 0.95 * x.sxy;
    x.identity_residual = x.sxy_contact - x.beta * x.F;
    x.A = 1.0 + 0.1 * g(rng);
    x.height = 40 + g(rng);
    x.width = 40;
    x.velocity_profile.resize(bins);
    for (std::size_t b = 0; b < bins; ++b) x.velocity_profile[b] = (b + 0.5) / bins - 0.5 + 0.01 * g(rng);
  }
  return s;
}

gd::Measurements SomeMeasurements(std::uint64_t seed = 7) {
  gd::Scene scene;
  scene.I = 0.03;
  scene.C = 2.5;
  scene.K = 1e-4;
  scene.grains = 2000;
  scene.seed = seed;
  const auto s = Samples(600, 8, seed);
  return gd::ComputeMeasurements(scene, s, 100, s.size());
}

}  // namespace

// ------------------------------------------------------------------- CSV

TEST(MeasurementsCsv, HeaderIsTheSchema) {
  const auto cols = Split(io::MeasurementsCsvHeader());
  ASSERT_EQ(cols.size(), granrheo::kMeasurementColumns.size());
  for (std::size_t i = 0; i < cols.size(); ++i) EXPECT_EQ(cols[i], granrheo::kMeasurementColumns[i].name);
  // The literal list, independently of the schema header; alpha_l_cc
  // (the paper's centre-to-centre alpha_l) and A_filtered came later and go
  // last, so that the first 24 columns keep their positions; then the SE dof.
  EXPECT_EQ(io::MeasurementsCsvHeader(),
            "I,C,K,W,mu,mu_se,phi,phi_se,Z,Z_se,nc,nc_se,F,F_se,corr,alpha_l,A,A_se,syy,syy_se,"
            "grains,strain,seed,banded,alpha_l_cc,A_filtered,A_filtered_se,beta,beta_se,corr_se,"
            "Z_touching,Z_touching_se,mu_se_dof,phi_se_dof,Z_se_dof,nc_se_dof,F_se_dof,A_se_dof,Z_touching_se_dof,"
            "short_window");
}

TEST(MeasurementsCsv, CreatesThenAppendsAndRoundTrips) {
  TempDir dir;
  const fs::path csv = dir.path() / "m.csv";
  const auto m1 = SomeMeasurements(7);
  auto m2 = SomeMeasurements(8);
  m2.banded = true;
  io::AppendMeasurementsCsv(csv, m1);
  io::AppendMeasurementsCsv(csv, m2);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"m.csv"});  // no temp file left

  std::istringstream in(Slurp(csv));
  std::string header, row1, row2, extra;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header, io::MeasurementsCsvHeader());
  const auto names = Split(header);
  const auto v1 = Split(row1), v2 = Split(row2);
  ASSERT_EQ(v1.size(), names.size());
  ASSERT_EQ(v2.size(), names.size());
  auto col = [&](const std::vector<std::string>& row, const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return std::strtod(row[it - names.begin()].c_str(), nullptr);
  };
  // Exact round trip (shortest representation), values from the Measurements.
  EXPECT_EQ(col(v1, "mu"), m1.mu.mean);
  EXPECT_EQ(col(v1, "mu_se"), m1.mu.se);
  EXPECT_EQ(col(v1, "phi"), m1.phi.mean);
  EXPECT_EQ(col(v1, "Z_se"), m1.Z.se);
  EXPECT_EQ(col(v1, "I"), 0.03);
  EXPECT_EQ(col(v1, "W"), 2.5 * std::sqrt(1e-4) / 0.03);
  EXPECT_EQ(col(v1, "strain"), m1.window_strain);
  EXPECT_EQ(v1[std::find(names.begin(), names.end(), "grains") - names.begin()], "2000");
  EXPECT_EQ(v1[std::find(names.begin(), names.end(), "seed") - names.begin()], "7");
  EXPECT_EQ(col(v1, "banded"), 0);
  EXPECT_EQ(col(v2, "banded"), 1);
  EXPECT_EQ(col(v2, "seed"), 8);
}

TEST(MeasurementsCsv, RefusesForeignHeaderAndLeavesFileUntouched) {
  TempDir dir;
  const fs::path csv = dir.path() / "other.csv";
  const std::string foreign = "I,C,K,mu\n0.1,0,0.001,0.4\n";
  { std::ofstream(csv) << foreign; }
  try {
    io::AppendMeasurementsCsv(csv, SomeMeasurements());
    FAIL() << "append to a foreign CSV must throw";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("other.csv"), std::string::npos) << what;
    EXPECT_NE(what.find("'mu'"), std::string::npos) << what;  // first mismatching column
  }
  EXPECT_EQ(Slurp(csv), foreign);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"other.csv"});
}

TEST(MeasurementsCsv, EmptyFileGetsHeaderAndMissingNewlineIsRepaired) {
  TempDir dir;
  const fs::path empty = dir.path() / "empty.csv";
  { std::ofstream{empty}; }
  io::AppendMeasurementsCsv(empty, SomeMeasurements());
  EXPECT_EQ(Split(Slurp(empty), '\n').size(), 2u);

  const fs::path noeol = dir.path() / "noeol.csv";
  { std::ofstream(noeol) << io::MeasurementsCsvHeader() << "\n" << io::MeasurementsCsvRow(SomeMeasurements()); }
  io::AppendMeasurementsCsv(noeol, SomeMeasurements(9));
  const auto lines = Split(Slurp(noeol), '\n');
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(Split(lines[2]).size(), granrheo::kMeasurementColumns.size());
}

TEST(MeasurementsCsv, OneRowPerCaseKeyAppendReplaces) {
  TempDir dir;
  const fs::path csv = dir.path() / "m.csv";
  auto a = SomeMeasurements(1), b = SomeMeasurements(2);
  EXPECT_EQ(io::AppendMeasurementsCsv(csv, a), io::AppendResult::kAppended);
  EXPECT_EQ(io::AppendMeasurementsCsv(csv, b), io::AppendResult::kAppended);
  a.mu.mean += 0.125;
  EXPECT_EQ(io::AppendMeasurementsCsv(csv, a), io::AppendResult::kReplaced);
  const auto lines = Split(Slurp(csv), '\n');
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1], io::MeasurementsCsvRow(a));  // replaced in place
  EXPECT_EQ(lines[2], io::MeasurementsCsvRow(b));
}

// Writers in separate processes (sweep jobs, array tasks, MPI ranks) append
// to one file at once: every row must survive, whole. Without the lock the
// read-modify-rename of one writer drops the rows of another.
TEST(MeasurementsCsv, ConcurrentWritersLoseNoRow) {
  TempDir dir;
  const fs::path csv = dir.path() / "m.csv";
  constexpr int kWriters = 4, kRows = 40;
  std::vector<pid_t> children;
  for (int w = 0; w < kWriters; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        for (int r = 0; r < kRows; ++r) io::AppendMeasurementsCsv(csv, SomeMeasurements(1000 * (w + 1) + r));
      } catch (...) {
        code = 1;
      }
      ::_exit(code);
    }
    children.push_back(pid);
  }
  for (const pid_t pid : children) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  const auto lines = Split(Slurp(csv), '\n');
  ASSERT_EQ(lines.size(), 1u + kWriters * kRows) << "rows were lost";
  const auto names = Split(lines[0]);
  const std::size_t seed_col = std::find(names.begin(), names.end(), "seed") - names.begin();
  std::set<std::string> seeds;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto cells = Split(lines[i]);
    ASSERT_EQ(cells.size(), names.size()) << "interleaved row: " << lines[i];
    seeds.insert(cells[seed_col]);
  }
  EXPECT_EQ(seeds.size(), static_cast<std::size_t>(kWriters * kRows));
}

TEST(MeasurementsCsv, MissingDirectoryIsAClearError) {
  TempDir dir;
  const fs::path csv = dir.path() / "no" / "such" / "m.csv";
  try {
    io::AppendMeasurementsCsv(csv, SomeMeasurements());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("m.csv"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(csv));
}

// ------------------------------------------------------------------ HDF5

namespace {

gd::RunResult SomeResult() {
  gd::RunResult r;
  r.scene.I = 0.1;
  r.scene.C = 1.5;
  r.scene.K = 1e-3;
  r.scene.grains = 500;
  r.scene.seed = 42;
  r.samples = Samples(400, 6, 3);
  r.steady_index = 50;
  r.steady_strain = r.samples[50].strain;
  r.steady_state_reached = true;
  r.measurements = gd::ComputeMeasurements(r.scene, r.samples, 50, r.samples.size());
  r.warnings = {"first", "second"};
  return r;
}

}  // namespace

// A run file answers a request only when every recorded parameter is equal;
// the first one that differs is named with both values.
TEST(RunFile, FirstParameterDifferenceNamesTheParameter) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  auto r = SomeResult();
  r.simulation_options = gd::SimulationOptionsAsUsed(r.scene, r.simulation_options, r.options);  // as RunSteadyShear records
  io::WriteRunFile(h5, r);
  EXPECT_EQ(io::FirstParameterDifference(h5, r.scene, r.simulation_options, r.options), "");

  auto scene = r.scene;
  scene.friction = 0.4;
  EXPECT_EQ(io::FirstParameterDifference(h5, scene, r.simulation_options, r.options),
            "scene.friction: run file has 0.5, requested 0.4");
  scene = r.scene;
  scene.coulomb_base = gd::CoulombBase::kTotal;
  EXPECT_EQ(io::FirstParameterDifference(h5, scene, r.simulation_options, r.options),
            "scene.coulomb_base: run file has 'repulsive', requested 'total'");
  scene = r.scene;
  scene.seed = 43;
  EXPECT_EQ(io::FirstParameterDifference(h5, scene, r.simulation_options, r.options),
            "scene.seed: run file has 42, requested 43");
  auto run = r.options;
  run.steady.transient_safety_factor += 1;
  EXPECT_NE(io::FirstParameterDifference(h5, r.scene, r.simulation_options, run)
                .find("run.steady.transient_safety_factor: run file has"),
            std::string::npos);
  auto sim = r.simulation_options;
  sim.skin = 0.25;
  EXPECT_EQ(io::FirstParameterDifference(h5, r.scene, sim, r.options),
            "run.simulation.skin: run file has 0.3, requested 0.25");
  // Every recorded parameter is compared: each one, when the file lacks it, is
  // named, unless the request holds its default (a file from before the
  // parameter existed ran with the default's behaviour).
  const auto defaults = io::RecordedParameters(gd::Scene{}, gd::SimulationOptionsAsUsed(r.scene, {}, {}), {});
  int named = 0, accepted = 0;
  for (const auto& p : io::RecordedParameters(r.scene, r.simulation_options, r.options)) {
    bool at_default = false;
    for (const auto& d : defaults) at_default |= d.group == p.group && d.name == p.name && d.value == p.value;
    H5::H5File f(h5.string(), H5F_ACC_RDWR);
    f.openGroup("/" + p.group).removeAttr(p.name);
    f.close();
    const std::string diff = io::FirstParameterDifference(h5, r.scene, r.simulation_options, r.options);
    if (at_default) {
      EXPECT_EQ(diff, "") << p.name;
      ++accepted;
    } else {
      EXPECT_NE(diff.find(p.group + "." + p.name + ": not recorded"), std::string::npos) << p.name;
      ++named;
    }
    io::WriteRunFile(h5, r);
  }
  EXPECT_GT(named, 3);     // seed, I, grains, ... differ from the defaults
  EXPECT_GT(accepted, 10);  // most options are at their defaults
  // The two branches by name: seed 42 is not Scene's default, frame_every_strain 0 is RunOptions'.
  for (const char* name : {"seed", "frame_every_strain"}) {
    for (const auto& p : io::RecordedParameters(r.scene, r.simulation_options, r.options)) {
      if (p.name != name) continue;
      H5::H5File f(h5.string(), H5F_ACC_RDWR);
      f.openGroup("/" + p.group).removeAttr(p.name);
      f.close();
    }
  }
  EXPECT_EQ(io::FirstParameterDifference(h5, r.scene, r.simulation_options, r.options),
            "scene.seed: not recorded in the run file (requested 42, not its default)");
}

// The run file read back through the parameter table: every settable row,
// each moved off its default, comes back exactly; a row the file lacks (added
// after it was written) keeps its default.
TEST(RunFile, ReadRunParametersGivesBackEverySettableRow) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  gd::RunParameters want;
  int moved = 0;
  for (const auto& row : gd::RunParameterTable()) {
    if (!row.set) continue;
    const auto v = row.get(want);
    std::string text;
    char b[40];
    if (const auto* d = std::get_if<double>(&v)) {
      std::snprintf(b, sizeof b, "%.17g", *d * 1.5 + 0.0123456789);
      text = b;
    } else if (const auto* i = std::get_if<long long>(&v)) {
      text = std::to_string(*i + 3);
    } else if (const auto* u = std::get_if<std::uint64_t>(&v)) {
      text = std::to_string(*u + 12345678901234567ULL);
    } else {
      for (const char* w : {"stratified", "random", "repulsive", "total", "spectral", "blocking", "dmt"}) {
        gd::RunParameters p = want;
        if (row.set(p, w).empty() && row.get(p) != v) text = w;
      }
    }
    if (!text.empty() && row.set(want, text).empty()) ++moved;
  }
  auto r = SomeResult();
  r.scene = want.scene;
  r.simulation_options = want.simulation;
  r.options = want.run;
  io::WriteRunFile(h5, r);
  const gd::RunParameters got = io::ReadRunParameters(h5);
  int compared = 0;
  for (const auto& row : gd::RunParameterTable()) {
    if (!row.set) continue;
    EXPECT_EQ(gd::ValueText(row.get(got)), gd::ValueText(row.get(want))) << row.group << "." << row.name;
    EXPECT_NE(row.get(got), row.get(gd::RunParameters{})) << row.group << "." << row.name << " was not moved";
    ++compared;
  }
  EXPECT_EQ(moved, compared);
  EXPECT_GE(compared, 30);
  // A file from before `friction` existed: the default comes back.
  {
    H5::H5File f(h5.string(), H5F_ACC_RDWR);
    f.openGroup("/scene").removeAttr("friction");
  }
  EXPECT_EQ(io::ReadRunParameters(h5).scene.friction, gd::Scene{}.friction);
  EXPECT_THROW(io::ReadRunParameters(dir.path() / "absent.h5"), std::runtime_error);
}

TEST(RunFile, LayoutAndRoundTrip) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  const auto r = SomeResult();
  io::RunFileOptions opt;
  opt.command_line = "granrheo simulate --I 0.1";
  opt.save_state = [](H5::Group& g) {
    const double v[3] = {1, 2, 3};
    hsize_t dims[1] = {3};
    g.createDataSet("x", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims)).write(v, H5::PredType::NATIVE_DOUBLE);
  };
  io::WriteRunFile(h5, r, opt);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"run.h5"});

  // /measurements: every schema column, length 1, equal to the row values.
  const auto meas = io::ReadMeasurementsGroup(h5);
  const auto values = io::MeasurementValues(r.measurements);
  ASSERT_EQ(meas.size(), granrheo::kMeasurementColumns.size());
  for (std::size_t i = 0; i < granrheo::kMeasurementColumns.size(); ++i) {
    const std::string name(granrheo::kMeasurementColumns[i].name);
    ASSERT_TRUE(meas.count(name)) << name;
    ASSERT_EQ(meas.at(name).size(), 1u) << name;
    EXPECT_EQ(meas.at(name)[0], values[i]) << name;
  }
  EXPECT_EQ(meas.at("seed")[0], 42);
  EXPECT_EQ(meas.at("grains")[0], 500);

  // Time series, one dataset per field, the whole series.
  for (const auto& f : io::TimeSeriesFields()) EXPECT_EQ(io::ReadTimeSeries(h5, f).size(), r.samples.size()) << f;
  const auto mu = io::ReadTimeSeries(h5, "mu");
  for (std::size_t i = 0; i < mu.size(); ++i) ASSERT_EQ(mu[i], r.samples[i].mu);

  // Parameters, version, steady-state estimates, state.
  EXPECT_EQ(io::ReadAttribute(h5, "/scene", "I"), 0.1);
  EXPECT_EQ(io::ReadAttribute(h5, "/scene", "C"), 1.5);
  EXPECT_EQ(io::ReadAttribute(h5, "/scene", "dt"), gd::DeriveParameters(r.scene).dt);
  EXPECT_EQ(io::ReadAttribute(h5, "/run", "window_strain"), r.options.window_strain);
  EXPECT_EQ(io::ReadAttribute(h5, "/run", "steady_index"), 50);
  EXPECT_EQ(io::ReadStringAttribute(h5, "/run", "warnings"), "first\nsecond");
  EXPECT_EQ(io::ReadStringAttribute(h5, "/", "granrheo_version"), granrheo::kVersion);
  EXPECT_EQ(io::ReadStringAttribute(h5, "/", "git_describe"), granrheo::kGitDescribe);
  EXPECT_EQ(io::ReadStringAttribute(h5, "/", "command_line"), opt.command_line);
  EXPECT_EQ(io::ReadAttribute(h5, "/steady/mu", "mean"), r.measurements.mu.mean);
  EXPECT_EQ(io::ReadAttribute(h5, "/steady/mu", "se"), r.measurements.mu.se);
  EXPECT_EQ(io::ReadAttribute(h5, "/steady/phi", "se"), r.measurements.phi.se);

  H5::H5File file(h5.string(), H5F_ACC_RDONLY);
  double x[3] = {};
  file.openDataSet("/state/x").read(x, H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(x[2], 3);
  hsize_t dims[2] = {};
  file.openDataSet("/timeseries/velocity_profile").getSpace().getSimpleExtentDims(dims);
  EXPECT_EQ(dims[0], r.samples.size());
  EXPECT_EQ(dims[1], 6u);
}

// Every dataset of /measurements and /timeseries carries its unit and meaning
// (h5py: ds.attrs["unit"]); a run file written before alpha_l_cc existed
// still reads, alpha_l_cc as NaN and an empty CSV cell.
TEST(RunFile, DatasetsCarryUnitsAndOlderFilesStillRead) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  const auto r = SomeResult();
  io::WriteRunFile(h5, r);
  const auto attr = [&](const std::string& ds, const std::string& name) {
    H5::H5File f(h5.string(), H5F_ACC_RDONLY);
    H5::Attribute a = f.openDataSet(ds).openAttribute(name);
    std::string v;
    a.read(a.getStrType(), v);
    return v;
  };
  EXPECT_EQ(attr("/measurements/mu", "unit"), "1");
  EXPECT_EQ(attr("/measurements/nc", "unit"), "d^-2");
  EXPECT_EQ(attr("/measurements/seed", "unit"), "1");
  EXPECT_EQ(attr("/timeseries/F", "unit"), "P d");
  EXPECT_EQ(attr("/timeseries/time", "unit"), "t_i");  // the unit every other table calls t_i
  EXPECT_NE(attr("/timeseries/alpha_l_cc", "description").find("centre-to-centre"), std::string::npos);
  for (const auto& c : granrheo::kMeasurementColumns)
    EXPECT_FALSE(attr("/measurements/" + std::string(c.name), "description").empty()) << c.name;

  {  // An older file: none of the columns added after the first 24.
    H5::H5File f(h5.string(), H5F_ACC_RDWR);
    for (const char* name : {"/measurements/alpha_l_cc", "/timeseries/alpha_l_cc", "/measurements/A_filtered",
                             "/measurements/A_filtered_se", "/timeseries/A_filtered", "/measurements/beta",
                             "/measurements/beta_se", "/measurements/corr_se", "/measurements/mu_se_dof",
                             "/measurements/phi_se_dof", "/measurements/Z_se_dof", "/measurements/nc_se_dof",
                             "/measurements/F_se_dof", "/measurements/A_se_dof", "/measurements/short_window",
                             "/measurements/Z_touching", "/measurements/Z_touching_se",
                             "/measurements/Z_touching_se_dof", "/timeseries/Z_touching"})
      f.unlink(name);
  }
  const auto samples = io::ReadSamples(h5);
  ASSERT_EQ(samples.size(), r.samples.size());
  EXPECT_TRUE(std::isnan(samples[0].alpha_l_cc));
  EXPECT_TRUE(std::isnan(samples[0].A_filtered));
  EXPECT_TRUE(std::isnan(samples[0].Z_touching));
  EXPECT_EQ(samples[3].phi, r.samples[3].phi);
  const std::string row = io::MeasurementsCsvRowOfRunFile(h5);
  EXPECT_EQ(row.substr(row.size() - 16), std::string(16, ',')) << "the last sixteen columns are empty: " << row;
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), static_cast<long>(granrheo::kMeasurementColumns.size() - 1));
  {  // Another missing column is still an error naming it.
    H5::H5File f(h5.string(), H5F_ACC_RDWR);
    f.unlink("/measurements/phi");
  }
  try {
    io::MeasurementsCsvRowOfRunFile(h5);
    ADD_FAILURE() << "a run file without /measurements/phi was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("phi"), std::string::npos) << e.what();
  }
}

namespace {

std::string StringAttribute(const H5::H5Object& o, const std::string& name) {
  H5::Attribute a = o.openAttribute(name);
  std::string v;
  a.read(a.getStrType(), v);
  return v;
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Every object under `g` (path `where`) lacking a unit: a dataset without a
// "unit" attribute, a group attribute without "<name>.unit" beside it (or,
// for a steady-estimate group, the group's own "unit").
void CollectMissingUnits(const H5::Group& g, const std::string& where, std::vector<std::string>& missing) {
  const bool group_unit = g.attrExists("unit");
  for (int i = 0; i < g.getNumAttrs(); ++i) {
    const std::string name = g.openAttribute(static_cast<unsigned>(i)).getName();
    if (EndsWith(name, ".unit") || name == "unit" || group_unit) continue;
    if (!g.attrExists(name + ".unit")) missing.push_back(where + " attribute " + name);
  }
  for (hsize_t i = 0; i < g.getNumObjs(); ++i) {
    const std::string name = g.getObjnameByIdx(i);
    if (g.getObjTypeByIdx(i) == H5G_GROUP) {
      CollectMissingUnits(g.openGroup(name), where + "/" + name, missing);
    } else if (!g.openDataSet(name).attrExists("unit")) {
      missing.push_back(where + "/" + name);
    }
  }
}

}  // namespace

// Issue 21, trap 10: every dataset and every attribute of a run file's
// /scene, /run, /timeseries, /steady and /measurements says its unit (the
// root's attributes are provenance text, /state the engine's own dump).
TEST(RunFile, EveryDatasetAndAttributeHasAUnit) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  auto r = SomeResult();
  for (auto& s : r.samples) s.velocity_profile = {-0.4, 0.0, 0.4};
  r.measurements = gd::ComputeMeasurements(r.scene, r.samples, 50, r.samples.size());
  ASSERT_TRUE(r.measurements.profile_measured);
  io::WriteRunFile(h5, r);
  H5::H5File f(h5.string(), H5F_ACC_RDONLY);
  std::vector<std::string> missing;
  for (const char* group : {"scene", "run", "timeseries", "steady", "measurements"})
    CollectMissingUnits(f.openGroup(std::string("/") + group), std::string("/") + group, missing);
  EXPECT_TRUE(missing.empty()) << missing.size() << " without a unit, first: " << missing.front();

  const H5::Group scene = f.openGroup("/scene"), run = f.openGroup("/run"), steady = f.openGroup("/steady");
  EXPECT_EQ(StringAttribute(scene, "dt.unit"), "t_i");
  EXPECT_EQ(StringAttribute(scene, "k_n.unit"), "P");
  EXPECT_EQ(StringAttribute(scene, "f0.unit"), "P d");
  EXPECT_EQ(StringAttribute(scene, "I.unit"), "1");
  EXPECT_EQ(StringAttribute(scene, "grains.unit"), "1");
  EXPECT_EQ(StringAttribute(scene, "size_sampling.unit"), "");  // a choice
  EXPECT_EQ(StringAttribute(run, "window_strain.unit"), "1");
  EXPECT_EQ(StringAttribute(run, "simulation.skin.unit"), "d");
  EXPECT_EQ(StringAttribute(run, "wall_seconds.unit"), "s");
  EXPECT_EQ(StringAttribute(steady.openGroup("syy"), "unit"), "P");
  EXPECT_EQ(StringAttribute(steady.openGroup("F"), "unit"), "P d");
  EXPECT_EQ(StringAttribute(steady.openGroup("mu"), "unit"), "1");
  EXPECT_EQ(StringAttribute(steady.openDataSet("profile"), "unit"), "gammadot h");
}

TEST(RunFile, FailureLeavesNoFile) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  io::RunFileOptions opt;
  opt.save_state = [](H5::Group&) { throw std::runtime_error("state writer failed"); };
  try {
    io::WriteRunFile(h5, SomeResult(), opt);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("run.h5"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("state writer failed"), std::string::npos);
  }
  EXPECT_TRUE(dir.Entries().empty());

  // An existing file survives a failed rewrite untouched.
  io::WriteRunFile(h5, SomeResult(), {});
  const std::string before = Slurp(h5);
  EXPECT_THROW(io::WriteRunFile(h5, SomeResult(), opt), std::runtime_error);
  EXPECT_EQ(Slurp(h5), before);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"run.h5"});
}

TEST(RunFile, UnwritableDirectoryIsAClearError) {
  TempDir dir;
  const fs::path h5 = dir.path() / "missing" / "run.h5";
  try {
    io::WriteRunFile(h5, SomeResult(), {});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("run.h5"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(h5));
}

// The readers check what a file claims before reading or allocating (found
// by tests/fuzz/fuzz_run_file.cpp): every malformed object is a
// std::runtime_error naming the file and the object.
namespace {

// Runs `read` and returns the runtime_error message it must throw.
template <typename F>
std::string ErrorOf(F&& read) {
  try {
    read();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error";
  return "";
}

void Replace(const fs::path& h5, const std::string& group, const std::string& name, int rank, const hsize_t* dims,
             bool write = true) {
  H5::H5File f(h5.string(), H5F_ACC_RDWR);
  H5::Group g = f.openGroup(group);
  g.unlink(name);
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(rank, dims));
  hsize_t n = 1;
  for (int i = 0; i < rank; ++i) n *= dims[i];
  if (write) ds.write(std::vector<double>(n, 1.0).data(), H5::PredType::NATIVE_DOUBLE);
}

}  // namespace

// ReadTimeSeries of the 2-D velocity_profile wrote the second extent past a
// one-element dims array and read rows x bins values into a buffer of rows.
TEST(RunFile, ReadTimeSeriesRefusesADatasetOfAnotherRank) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  io::WriteRunFile(h5, SomeResult());
  const std::string e = ErrorOf([&] { io::ReadTimeSeries(h5, "velocity_profile"); });
  EXPECT_NE(e.find(h5.string()), std::string::npos) << e;
  EXPECT_NE(e.find("/timeseries/velocity_profile' has rank 2, not 1"), std::string::npos) << e;

  const hsize_t dims2[2] = {3, 2}, dims1[1] = {5};
  Replace(h5, "/timeseries", "mu", 2, dims2);
  EXPECT_NE(ErrorOf([&] { io::ReadSamples(h5); }).find("'mu' has rank 2, not 1"), std::string::npos);
  io::WriteRunFile(h5, SomeResult());
  Replace(h5, "/timeseries", "velocity_profile", 1, dims1);
  EXPECT_NE(ErrorOf([&] { io::ReadSamples(h5); }).find("'velocity_profile' has rank 1, not 2"), std::string::npos);
  Replace(h5, "/measurements", "mu", 2, dims2);
  EXPECT_NE(ErrorOf([&] { io::ReadMeasurementsGroup(h5); }).find("'mu' has rank 2"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { io::MeasurementsCsvRowOfRunFile(h5); }).find("'mu' has rank 2"), std::string::npos);
}

// A length no file of this size can hold (a flipped byte in the dataspace)
// is refused before the reader allocates it.
TEST(RunFile, ReadersRefuseALengthTheFileCannotHold) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  io::WriteRunFile(h5, SomeResult());
  const hsize_t huge[1] = {20'000'000};  // 160 MB of doubles, never written
  Replace(h5, "/timeseries", "phi", 1, huge, /*write=*/false);
  const std::string e = ErrorOf([&] { io::ReadTimeSeries(h5, "phi"); });
  EXPECT_NE(e.find(h5.string()), std::string::npos) << e;
  EXPECT_NE(e.find("claims 20000000 values, more than the file holds"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] { io::ReadSamples(h5); }).find("more than the file holds"), std::string::npos);
}

// An attribute read as one value must be one: H5Aread writes all it has.
TEST(RunFile, ReadAttributeRefusesAnArray) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  auto r = SomeResult();
  r.simulation_options = gd::SimulationOptionsAsUsed(r.scene, r.simulation_options, r.options);
  io::WriteRunFile(h5, r);
  {
    H5::H5File f(h5.string(), H5F_ACC_RDWR);
    H5::Group g = f.openGroup("/scene");
    g.removeAttr("I");
    const hsize_t dims[1] = {64};
    const std::vector<double> v(64, 0.1);
    g.createAttribute("I", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims)).write(H5::PredType::NATIVE_DOUBLE, v.data());
  }
  std::string e = ErrorOf([&] { io::ReadAttribute(h5, "/scene", "I"); });
  EXPECT_NE(e.find(h5.string()), std::string::npos) << e;
  EXPECT_NE(e.find("attribute 'I' is not one value"), std::string::npos) << e;
  e = ErrorOf([&] { io::FirstParameterDifference(h5, r.scene, r.simulation_options, r.options); });
  EXPECT_NE(e.find("attribute 'scene.I' is not one value"), std::string::npos) << e;
}

// A time series of unequal lengths was reported without the file's name.
TEST(RunFile, MalformedTimeSeriesNamesTheFile) {
  TempDir dir;
  const fs::path h5 = dir.path() / "run.h5";
  io::WriteRunFile(h5, SomeResult());
  const hsize_t dims[1] = {3};
  Replace(h5, "/timeseries", "phi", 1, dims);
  const std::string e = ErrorOf([&] { io::ReadSamples(h5); });
  EXPECT_NE(e.find(h5.string()), std::string::npos) << e;
  EXPECT_NE(e.find("time series 'phi' has the wrong length"), std::string::npos) << e;
}
