// `granrheo simulate` through the real binary: bad input exits 2 naming the
// flag and leaves no file; flags override the INI file; a blow-up exits 1.
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fitting/dataset.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Simulate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("granrheo_test_simulate_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "work");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs the binary with `args` (already shell-safe), in dir_/work.
  // With `timeout_s`, killed after that many seconds (exit 124): for cases
  // that hung or ran a whole simulation when wrong.
  Result Run(const std::string& args, int timeout_s = 0) {
    const std::string limit = timeout_s > 0 ? "timeout " + std::to_string(timeout_s) + " " : "";
    const std::string cmd = "cd '" + (dir_ / "work").string() + "' && " + limit + "'" GRANRHEO_BINARY "' simulate " + args +
                            " >'" + (dir_ / "stdout").string() + "' 2>'" + (dir_ / "stderr").string() + "'";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Slurp(dir_ / "stdout");
    r.err = Slurp(dir_ / "stderr");
    return r;
  }

  // Files the run left in its working directory.
  std::vector<std::string> Left() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_ / "work")) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / "work" / name;
    std::ofstream(p) << text;
    return p;
  }

  fs::path dir_;
};

// Every bad-input case: exit 2, the message names the flag, nothing written.
struct BadCase {
  const char* args;
  const char* must_mention;
};

const BadCase kBadCases[] = {
    {"--I 0", "--I"},
    {"--I -0.1", "--I"},
    {"--I abc", "--I"},
    {"--C -1", "--C"},
    {"--K 0", "--K"},
    {"--K 0.1", "--K"},
    {"--K -1e-3", "--K"},
    {"--grains 99", "--grains"},
    {"--no-such-flag 3", "no-such-flag"},
    {"--coulomb-base sideways", "--coulomb-base"},
    {"--strain 0", "--strain"},
    {"--strain 0.05", "--strain"},  // too few samples for block averaging
    {"--sample-strain -1", "--sample-strain"},
    {"--target-se -0.1", "--target-se"},
    {"--steps-per-collision 5", "--steps-per-collision"},
    {"--threads -2", "--threads"},
    {"--config missing.ini", "--config"},
    {"--out nodir/run.h5", "--out"},
    {"--csv nodir/m.csv", "--csv"},
    {"stray_positional", "stray_positional"},
    {"--gra 300", "--gra"},                        // no abbreviations: not taken as --grains
    {"--grains 1e9", "an integer is expected"},
    {"--grains 1000000000", "of memory"},          // refused with the estimate, not std::bad_alloc
    {"--out /proc/o.h5", "--out"},                  // root may write nowhere in /proc: test-created
    {"--checkpoint-every -1", "--checkpoint-every"},
    {"--thermo -1", "--thermo -1: must be >= 0"},
};

TEST_F(Simulate, BadInputExitsTwoNamingTheFlagAndWritesNothing) {
  for (const auto& c : kBadCases) {
    SCOPED_TRACE(c.args);
    // Outputs requested unless the case is about them; nothing else added, so
    // no flag is given twice (that would be an error of its own).
    std::string args = c.args;
    if (args.find("--out") == std::string::npos) args += " --out run.h5";
    if (args.find("--csv") == std::string::npos) args += " --csv m.csv";
    if (args.find("--grains") == std::string::npos) args += " --grains 200";
    if (args.find("--strain") == std::string::npos) args += " --strain 1";
    const Result r = Run(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(c.must_mention), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    EXPECT_TRUE(Left().empty());
  }
}

// No guessing: an abbreviation is an unknown flag, not --grains (the bad-case
// table above adds --grains itself, which hid this).
TEST_F(Simulate, AbbreviatedFlagsAreRefused) {
  const Result r = Run("--gra 300 --strain 1 --out run.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unrecognised option '--gra'"), std::string::npos) << r.err;
  EXPECT_TRUE(Left().empty());
}

// boost fills "%value%" and the like into its messages until none is left:
// a word holding one hung simulate forever (fuzz_simulate_config and
// fuzz_simulate_cli; corpus regress_boost_placeholder_*). Refused instead.
TEST_F(Simulate, BoostPlaceholderInAWordIsRefusedNotAHang) {
  Result r = Run("--I %value% --grains 200", 20);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("argument '%value%' contains '%value%'"), std::string::npos) << r.err;
  r = Run("--x%canonical_option% --grains 200", 20);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("'%canonical_option%'"), std::string::npos) << r.err;
  Write("p.ini", "grains = 200\nI = %value%\n");
  r = Run("--config p.ini", 20);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("p.ini:2: contains '%value%'"), std::string::npos) << r.err;
  Write("s.ini", "# a section whose name holds a placeholder\n[run %original_token%]\nI = 0.1\n");
  r = Run("--config s.ini", 20);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("s.ini:2: contains '%original_token%'"), std::string::npos) << r.err;
  std::filesystem::remove(dir_ / "work" / "s.ini");
  // A lone percent sign is no placeholder: boost reports it as usual.
  r = Run("--I 5% --grains 200", 20);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--I"), std::string::npos) << r.err;
  EXPECT_EQ(Left(), std::vector<std::string>{"p.ini"});
}

// boost takes the word after --csv as its value even when it is a flag:
// `--csv --dry-run` ran the whole simulation and wrote the CSV '--dry-run'
// (fuzz_simulate_cli; corpus regress_option_as_value.txt).
TEST_F(Simulate, AFlagIsNotTheValueOfTheFlagBefore) {
  for (const std::string flag : {"--out", "--csv", "--checkpoint", "--config", "--se-method"}) {
    SCOPED_TRACE(flag);
    const Result r = Run("--grains 100 --strain 0.2 " + flag + " --dry-run", 60);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(flag + " '--dry-run': a value is expected, not an option"), std::string::npos) << r.err;
    EXPECT_TRUE(Left().empty());
  }
  // A file name starting with '-' is still possible, written ./-name.
  const Result r = Run("--grains 100 --csv ./-m.csv --dry-run", 60);
  EXPECT_EQ(r.code, 0) << r.err;
}

// Messages name the flag as typed, never the internal field.
TEST_F(Simulate, StrainZeroIsReportedAsTheFlag) {
  const Result r = Run("--strain 0 --grains 200");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--strain 0: must be > 0"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("window_strain"), std::string::npos) << r.err;
}

// A negative seed is refused (boost's unsigned parse read -1 as 2^64 - 1,
// and the run file then disagreed with itself).
TEST_F(Simulate, NegativeSeedIsRefused) {
  const Result r = Run("--seed -1 --grains 200 --dry-run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--seed '-1'"), std::string::npos) << r.err;
  EXPECT_EQ(Run("--seed 18446744073709551615 --grains 200 --dry-run").code, 0);
  EXPECT_EQ(Run("--seed 1.5 --grains 200 --dry-run").code, 2);
}

// Frames without a run file to keep them in are refused, also in a dry run.
TEST_F(Simulate, SnapshotsWithoutOutAreRefused) {
  const Result r = Run("--snapshots 0.5 --grains 200 --dry-run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("give --out"), std::string::npos) << r.err;
  EXPECT_EQ(Run("--snapshots 0.5 --grains 200 --out f.h5 --dry-run").code, 0);
}

// A malformed INI line, an unknown key and a bad value: file and line named.
TEST_F(Simulate, ConfigErrorsNameFileAndLine) {
  Write("m.ini", "# comment\nI = 0.1\ngrains 200\n");
  Result r = Run("--config m.ini --out run.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("m.ini:3: 'grains 200' is not 'name = value'"), std::string::npos) << r.err;
  Write("u.ini", "I = 0.1\n\nbogus_key = 3\n");
  r = Run("--config u.ini --out run.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("u.ini:3"), std::string::npos) << r.err;
  Write("v.ini", "I = 0.1\ngrains = 1e9\n");
  r = Run("--config v.ini --out run.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("v.ini:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("an integer is expected"), std::string::npos) << r.err;
  EXPECT_EQ(Left(), (std::vector<std::string>{"m.ini", "u.ini", "v.ini"}));
}

// Messages name the flag, not the field behind it; an INI under a [section]
// names the line; a directory is no INI file (issue 21, trap 8).
TEST_F(Simulate, MessagesNameWhatTheUserWrote) {
  Result r = Run("--snapshots -1 --grains 200 --out f.h5 --dry-run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--snapshots -1: must be >= 0"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("frame-every"), std::string::npos) << r.err;
  Write("sec.ini", "grains = 200\n[run]\nstrain = 1\n");
  r = Run("--config sec.ini --dry-run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("sec.ini:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[section]"), std::string::npos) << r.err;
  std::filesystem::create_directories(dir_ / "work" / "cfgdir");
  r = Run("--config cfgdir --dry-run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  Write("bad.ini", "grains = 200\nseed = -4\n");
  r = Run("--config bad.ini --dry-run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.ini:2: seed = '-4'"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir_ / "work" / "cfgdir");
  EXPECT_EQ(Left(), (std::vector<std::string>{"bad.ini", "sec.ini"}));
}

TEST_F(Simulate, ForeignCsvIsRefusedBeforeRunningAndKeptIntact) {
  const std::string foreign = "a,b,c\n1,2,3\n";
  Write("m.csv", foreign);
  const Result r = Run("--grains 200 --strain 1 --out run.h5 --csv m.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--csv"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(dir_ / "work" / "m.csv"), foreign);
  EXPECT_EQ(Left(), std::vector<std::string>{"m.csv"});
}

TEST_F(Simulate, ConfigFileErrorsNameTheKey) {
  Write("unknown.ini", "I = 0.1\nbogus_key = 3\n");
  Result r = Run("--config unknown.ini --out run.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bogus_key"), std::string::npos) << r.err;

  Write("bad.ini", "K = 0.5\n");
  r = Run("--config bad.ini --out run.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--K"), std::string::npos) << r.err;
  EXPECT_EQ(Left(), (std::vector<std::string>{"bad.ini", "unknown.ini"}));
}

// Flags win over the file: the file's bad I is overridden by --I, so the
// error reported is the file's next bad value (K), not I; and when the flag
// fixes K too, the error is the flag's own bad grains.
TEST_F(Simulate, FlagsOverrideConfig) {
  Write("c.ini", "I = -1\nK = 0.5\ngrains = 300\n");
  Result r = Run("--config c.ini --I 0.1 --out run.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--K"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--I"), std::string::npos) << r.err;
  r = Run("--config c.ini --I 0.1 --K 1e-3 --grains 50 --out run.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--grains"), std::string::npos) << r.err;
}

TEST_F(Simulate, BlowUpExitsOneWithNoOutput) {
  // An overlap limit below the mean overlap (~K d) must stop the flow at once.
  const Result r = Run("--grains 200 --strain 1 --max-overlap 1e-7 --out run.h5 --csv m.csv");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("failed"), std::string::npos) << r.err;
  EXPECT_EQ(Left(), std::vector<std::string>{"run.log"});  // the log only, and it says why
  EXPECT_NE(Slurp(dir_ / "work" / "run.log").find("the simulation failed"), std::string::npos);
}

TEST_F(Simulate, HelpNamesThePaperValues) {
  const Result r = Run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("10000"), std::string::npos);
  EXPECT_NE(r.out.find("PAPER: 15"), std::string::npos);
}

// --log chooses the log (LAMMPS's -log); '-' puts its lines on stdout, once
// each, with the summary not doubled; a directory for it is refused naming --log.
TEST_F(Simulate, LogGoesWhereToldAndDashIsStdout) {
  const std::string run = "--grains 100 --strain 0.5 --I 0.3 --threads 1 --min-transient-strain 0.2 --out run.h5";
  Result r = Run(run + " --log here.log");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Left(), (std::vector<std::string>{"here.log", "run.h5"}));
  EXPECT_NE(Slurp(dir_ / "work" / "here.log").find("=== "), std::string::npos);
  fs::remove(dir_ / "work" / "run.h5");
  r = Run(run + " --log -");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Left(), (std::vector<std::string>{"here.log", "run.h5"}));
  EXPECT_EQ(r.out.find("=== "), 0u) << r.out;
  const auto first = r.out.find("steady shear: ");
  ASSERT_NE(first, std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("steady shear: ", first + 1), std::string::npos) << "the summary twice:\n" << r.out;
  const auto header = r.out.find("thermo         step");
  ASSERT_NE(header, std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("thermo         step", header + 1), std::string::npos) << "the thermo table twice:\n" << r.out;
  fs::create_directories(dir_ / "work" / "adir");
  r = Run(run + " --log adir");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--log"), std::string::npos) << r.err;
}

// A short real run from a config file plus flags: files appear, the scene in
// the HDF5 file is the merged one, and the CSV row matches /measurements.
TEST_F(Simulate, ShortRunWritesBothFiles) {
  Write("c.ini", "# short run\ngrains = 200\nstrain = 1\nI = 0.2\nseed = 5\n");
  const Result r = Run("--config c.ini --I 0.3 --threads 1 --min-transient-strain 0.5 --out run.h5 --csv m.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("mu "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("phi"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;  // stderr is not a terminal: no progress
  EXPECT_EQ(Left(), (std::vector<std::string>{"c.ini", "m.csv", "run.h5", "run.log"}));  // no checkpoint left

  H5::H5File f((dir_ / "work" / "run.h5").string(), H5F_ACC_RDONLY);
  double I = 0, mu = 0;
  std::int64_t grains = 0;
  f.openGroup("/scene").openAttribute("I").read(H5::PredType::NATIVE_DOUBLE, &I);
  f.openGroup("/scene").openAttribute("grains").read(H5::PredType::NATIVE_INT64, &grains);
  f.openDataSet("/measurements/mu").read(&mu, H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(I, 0.3);      // flag
  EXPECT_EQ(grains, 200); // file
  EXPECT_GT(f.openGroup("/state").getNumObjs(), 0u);

  std::istringstream csv(Slurp(dir_ / "work" / "m.csv"));
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  std::vector<std::string> names, values;
  std::string cell;
  for (std::istringstream h(header); std::getline(h, cell, ',');) names.push_back(cell);
  for (std::istringstream v(row); std::getline(v, cell, ',');) values.push_back(cell);
  ASSERT_EQ(names.size(), values.size());
  const auto at = [&](const std::string& n) { return values[std::find(names.begin(), names.end(), n) - names.begin()]; };
  EXPECT_EQ(std::strtod(at("mu").c_str(), nullptr), mu);
  EXPECT_EQ(at("seed"), "5");
  EXPECT_EQ(at("grains"), "200");

  // The fitter reads both files as one dataset of two identical rows.
  const auto ds = granrheo::fitting::ReadDatasets(
      {(dir_ / "work" / "m.csv").string(), (dir_ / "work" / "run.h5").string()});
  ASSERT_EQ(ds.rows(), 2u);
  for (const char* c : {"mu", "mu_se", "phi", "Z", "syy_se", "W", "strain", "seed", "banded"}) {
    ASSERT_TRUE(ds.HasColumn(c)) << c;
    EXPECT_EQ(ds.Column(c)[0], ds.Column(c)[1]) << c;
  }
  EXPECT_EQ(ds.Column("mu")[1], mu);
}

// simulate --csv keeps one row per case (I, C, K, seed): a rerun of the same
// case replaces its row in place; another case gets its own row.
TEST_F(Simulate, CsvHoldsOneRowPerCaseARerunReplacesIt) {
  const std::string tiny = "--grains 100 --min-transient-strain 0.5 --threads 1 --I 0.3 --csv m.csv";
  ASSERT_EQ(Run(tiny + " --strain 0.5 --seed 1").code, 0);
  ASSERT_EQ(Run(tiny + " --strain 0.5 --seed 2").code, 0);
  const std::string before = Slurp(dir_ / "work" / "m.csv");
  const Result r = Run(tiny + " --strain 0.6 --seed 1");  // same case, other window: new values
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("replaced"), std::string::npos) << r.out;
  std::istringstream csv(Slurp(dir_ / "work" / "m.csv"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(csv, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 3u) << "a rerun of the same case must not add a row";
  std::istringstream old(before);
  std::vector<std::string> old_lines;
  for (std::string l; std::getline(old, l);) old_lines.push_back(l);
  EXPECT_NE(lines[1], old_lines[1]) << "seed 1's row was not replaced";
  EXPECT_NE(lines[1].find(",1,0"), std::string::npos) << lines[1];  // still seed 1, in first place
  EXPECT_EQ(lines[2], old_lines[2]) << "seed 2's row must be untouched";
}

}  // namespace

TEST_F(Simulate, SnapshotWritesParaViewAndOvitoFilesOfTheFinalState) {
  const auto r = Run("--grains 100 --I 0.3 --strain 1 --min-transient-strain 0.5 --quiet --snapshot snap");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string xyz = Slurp(dir_ / "work" / "snap.xyz"), vtp = Slurp(dir_ / "work" / "snap.vtp");
  EXPECT_EQ(xyz.substr(0, xyz.find('\n')), "100");
  EXPECT_NE(vtp.find("NumberOfVerts=\"100\""), std::string::npos);
  EXPECT_NE(vtp.find("Name=\"force_magnitude\""), std::string::npos);
  EXPECT_NE(r.out.find("wrote snap.{vtp,xyz,contacts.csv}"), std::string::npos) << r.out;
  const std::string contacts = Slurp(dir_ / "work" / "snap.contacts.csv");
  EXPECT_EQ(contacts.substr(0, contacts.find('\n')), "i,j,x1,y1,x2,y2,force_normal,force_magnitude");
  // An unwritable snapshot path is refused before the run.
  const auto bad = Run("--grains 100 --I 0.3 --strain 1 --snapshot no/such/dir/snap");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--snapshot: directory 'no/such/dir' does not exist"), std::string::npos) << bad.err;
}

// LAMMPS's thermo: a header and a row every --thermo strain on stdout (not a
// terminal here) and in the log; each row's mu and phi are the run file's
// sample at that strain; --thermo 0 prints none.
TEST_F(Simulate, ThermoRowsAreTheSamplesAtEachInterval) {
  const Result r = Run("--grains 200 --I 0.2 --strain 2 --threads 1 --thermo 0.5 --out run.h5");
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> rows;
  std::istringstream out(r.out);
  for (std::string line; std::getline(out, line);)
    if (line.rfind("thermo ", 0) == 0) rows.push_back(line);
  ASSERT_GE(rows.size(), 3u) << r.out;
  EXPECT_NE(rows[0].find("step"), std::string::npos) << rows[0];
  EXPECT_NE(rows[0].find("max_overlap"), std::string::npos) << rows[0];
  H5::H5File f((dir_ / "work" / "run.h5").string(), H5F_ACC_RDONLY);
  const auto series = [&](const char* name) {
    H5::DataSet ds = f.openGroup("timeseries").openDataSet(name);
    hsize_t n = 0;
    ds.getSpace().getSimpleExtentDims(&n);
    std::vector<double> v(n);
    ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    return v;
  };
  const auto strain = series("strain"), mu = series("mu"), phi = series("phi");
  double last = -1;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    std::istringstream row(rows[k].substr(7));
    double step, s, m, p;
    ASSERT_TRUE(row >> step >> s >> m >> p) << rows[k];
    EXPECT_GT(s, last + 0.45) << "rows every 0.5 strain: " << rows[k];
    last = s;
    const auto at = std::min_element(strain.begin(), strain.end(),
                                     [&](double a, double b) { return std::abs(a - s) < std::abs(b - s); });
    const std::size_t i = static_cast<std::size_t>(at - strain.begin());
    EXPECT_NEAR(m, mu[i], 6e-6) << rows[k];
    EXPECT_NEAR(p, phi[i], 6e-6) << rows[k];
  }
  EXPECT_NE(Slurp(dir_ / "work" / "run.log").find(rows[1]), std::string::npos) << "the log has the rows too";
  const Result none = Run("--grains 200 --I 0.2 --strain 2 --threads 1 --thermo 0 --out run0.h5");
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_EQ(none.out.find("thermo "), std::string::npos) << none.out;
}

