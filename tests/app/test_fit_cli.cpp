// granrheo fit, run as the real binary: exit codes, the table with the paper's
// values beside the fitted ones, the files written by --out, and bad inputs
// (exit 2, message naming flag or file/line/column, no output files).
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "fitting/dataset.hpp"
#include "fitting/law_table.hpp"
#include "fitting/paper.hpp"
#include "fitting/synthetic.hpp"

namespace fs = std::filesystem;
using namespace granrheo::fitting;

namespace {

struct Result {
  int code;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("granrheo_fit_cli_") + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result Run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string(GRANRHEO_BINARY) + " fit " + args + " >" + out.string() +
                            " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  // A synthetic dataset from the paper's constants, as CSV.
  std::string SyntheticCsv(std::uint64_t seed) {
    auto o = SyntheticOptions::FromPaper(ReadPaperConstants(DefaultPaperConstantsPath()),
                                         ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath())));
    o.seed = seed;
    const std::string p = (dir_ / "synthetic.csv").string();
    WriteCsv(MakeSyntheticDataset(o), p);
    return p;
  }

  std::string Write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  fs::path dir_;
};

std::string G4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// Number after "key": in a JSON object that starts at `from`.
double JsonNumberAfter(const std::string& json, const std::string& key, std::size_t from) {
  const auto k = json.find("\"" + key + "\":", from);
  if (k == std::string::npos) return NAN;
  return std::strtod(json.c_str() + k + key.size() + 3, nullptr);
}

}  // namespace

TEST_F(FitCli, SyntheticCsvPrintsTableWithPaperValuesAndWritesFiles) {
  const std::string csv = SyntheticCsv(3);
  const fs::path out = dir_ / "out";
  // The generator's sigma is exact: absolute sigma makes "within 3 SE" below a
  // 99.7% statement.
  const Result r = Run("--data " + csv + " --absolute-sigma --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto paper = ReadPaperConstants(DefaultPaperConstantsPath());
  for (const char* name : {"mu0", "mu2", "I0", "b", "I1", "phi0", "bphi", "cphi", "alphac"}) {
    // "| law | name | fitted ± se | CI | paper ± paper_se |" on one line.
    const auto& c = paper.Get(name);
    const std::string row = " | " + std::string(name) + " | ";
    const auto at = r.out.find(row);
    ASSERT_NE(at, std::string::npos) << name << "\n" << r.out;
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_NE(line.find(G4(c.value) + " ± " + G4(*c.se)), std::string::npos) << line;
  }
  EXPECT_NE(r.out.find(csv), std::string::npos) << "provenance missing";
  for (const char* f : {"comparison.md", "comparison.csv", "comparison.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_EQ(Slurp(out / "comparison.md").find("## Fitted constants"), 0u);
  const std::string json = Slurp(out / "comparison.json");
  for (const char* name : {"mu0", "mu2", "I0", "b", "I1", "phi0", "bphi", "cphi", "alphac", "qs_a",
                           "qs_s", "aA", "kappa_C2"})
    EXPECT_NE(json.find("\"name\": \"" + std::string(name) + "\""), std::string::npos) << name;
  // The JSON's mu0 is the fitted value: within 3 of its SEs of the truth.
  const auto at = json.find("\"name\": \"mu0\"");
  const double v = JsonNumberAfter(json, "value", at), se = JsonNumberAfter(json, "se", at);
  ASSERT_TRUE(std::isfinite(v) && se > 0) << json;
  EXPECT_LE(std::fabs(v - paper.Value("mu0")), 3 * se);
  EXPECT_NE(json.find("\"fits\": ["), std::string::npos);
  EXPECT_NE(json.find("\"law\": \"mu_d\", \"n\": 10"), std::string::npos) << json;
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

TEST_F(FitCli, SyntheticFlagRunsTheDemoAndJointModeNamesItsFit) {
  const Result r = Run("--synthetic 1 --laws mu_d,mu,phi,F0");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("Synthetic dataset"), std::string::npos);
  EXPECT_NE(r.out.find("| mu_d | mu0 |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("agrees"), std::string::npos);
  const fs::path out = dir_ / "joint";
  const Result j = Run("--synthetic 2 --mode joint --laws mu --out " + out.string() + " --verbose");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_NE(Slurp(out / "comparison.json").find("\"law\": \"mu_joint\""), std::string::npos);
  EXPECT_NE(j.out.find("| mu_joint | I0 |"), std::string::npos) << j.out;
  EXPECT_NE(j.out.find("residuals"), std::string::npos) << "--verbose prints FullReport";
  EXPECT_NE(j.out.find("correlation"), std::string::npos) << j.out;
}

TEST_F(FitCli, BadRowExitsTwoNamingFileLineColumnAndWritesNothing) {
  const std::string bad = Write("bad.csv",
                                "# comment\nI,C,K,mu,mu_se\n0.01,0,1e-3,0.30,0.01\n"
                                "0.02,0,1e-3,0.31,0.01\n0.05,0,1e-3,nan,0.01\n");
  const fs::path out = dir_ / "out";
  const Result r = Run("--data " + bad + " --laws mu_d --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(bad + ":5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'mu'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "no output on bad input";
  EXPECT_EQ(r.out.find("| mu_d |"), std::string::npos) << "the fit must not run";
}

TEST_F(FitCli, MoreBadInputsExitTwoWithNamedCause) {
  const std::string good = SyntheticCsv(1);
  const std::string no_phi = Write("no_phi.csv", "I,C,K,mu\n0.01,0,1e-3,0.3\n0.02,0,1e-3,0.31\n");
  const std::string zero_se = Write("zero_se.csv", "I,C,K,mu,mu_se\n0.01,0,1e-3,0.3,0\n");
  const std::string neg_c = Write("neg_c.csv", "I,C,K,mu\n0.01,-1,1e-3,0.3\n");
  const std::string garbage_h5 = Write("garbage.h5", "not hdf5\n");
  const fs::path out = dir_ / "out";
  struct Case {
    std::string args, expect1, expect2;
  };
  const std::vector<Case> cases = {
      {"--data " + no_phi, no_phi, "'phi'"},  // default laws need phi
      {"--data " + zero_se + " --laws mu_d", zero_se + ":2", "'mu_se'"},
      {"--data " + neg_c + " --laws mu_d", neg_c + ":2", "'C'"},
      {"--data " + garbage_h5, garbage_h5, "HDF5"},
      {"--data " + (dir_ / "missing.csv").string(), "missing.csv", "cannot open"},
      {"--data " + good + " --data " + no_phi + " --laws phi", no_phi, "'phi'"},
      {"--data " + good + " --mode sideways", "--mode", "sideways"},
      {"--data " + good + " --laws mu_d,bogus", "--laws", "bogus"},
      {"--data " + good + " --loss l1", "--loss", "l1"},
      {"--data " + good + " --paper " + (dir_ / "nope.csv").string(), "--paper", "nope.csv"},
      {"--data " + good + " --synthetic 3", "--synthetic", "exclusive"},
      {"", "--data", "--synthetic"},
      {"--data " + good + " --no-such-flag", "no-such-flag", ""},
  };
  for (const auto& c : cases) {
    const Result r = Run(c.args + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect1), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect2), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

TEST_F(FitCli, WrittenSyntheticDatasetRefitsToTheSameTable) {
  const std::string csv = (dir_ / "demo.csv").string();
  const Result a = Run("--synthetic 9 --write-synthetic " + csv);
  ASSERT_EQ(a.code, 0) << a.err;
  const Result b = Run("--data " + csv);
  ASSERT_EQ(b.code, 0) << b.err;
  // Same parameter rows (everything between the table header and the fits table).
  auto rows = [](const std::string& s) {
    const auto from = s.find("| law | parameter |");
    return s.substr(from, s.find("| fit | n |") - from);
  };
  EXPECT_EQ(rows(a.out), rows(b.out));
  EXPECT_NE(b.out.find(csv), std::string::npos);
}

TEST_F(FitCli, PaperAuditPrintsTheCrossChecks) {
  const fs::path out = dir_ / "audit";
  const Result w = Run("--paper-audit --out " + out.string());
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_EQ(Slurp(out / "paper_audit.txt"), w.out);
  const Result r = Run("--paper-audit");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto c = ReadPaperConstants(DefaultPaperConstantsPath());
  const double I = c.Value("I_qs");
  const double mud = c.Value("mu0") + (c.Value("mu2") - c.Value("mu0")) / (1 + c.Value("I0") / I);
  EXPECT_NE(r.out.find("computed  " + G4(mud)), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("quoted    " + G4(c.Value("qs_a"))), std::string::npos) << r.out;
  const double ratio = std::sqrt(c.Value("K_fig")) / c.Value("I1");
  EXPECT_NE(r.out.find("computed  " + G4(ratio)), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mismatch"), std::string::npos);
}

TEST_F(FitCli, SeveralDataFilesAreOneDatasetAndNoWordIsDropped) {
  // `--data a.csv b.csv` is what a shell glob gives: both must be read (the
  // old parser fitted a.csv only and exited 0).
  const std::string a = Write("a.csv", "I,C,K,mu,phi\n0.01,0,0.001,0.3,0.8\n0.02,0,0.001,0.32,0.79\n"
                                       "0.05,0,0.001,0.36,0.78\n");
  const std::string b = Write("b.csv", "I,C,K,mu,phi\n0.1,0,0.001,0.42,0.77\n0.2,0,0.001,0.5,0.73\n");
  const Result r = Run("--data " + a + " " + b + " --laws mu_d --unweighted");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("a.csv (csv, 3 rows)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("b.csv (csv, 2 rows)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| mu_d | 5 |"), std::string::npos) << r.out;
  // A word no option takes is an error, not ignored; abbreviations are not guessed.
  for (const std::string& args : std::vector<std::string>{"--paper-audit nonsense", "--da " + a, "--synthetic 1 extra"}) {
    const Result bad = Run(args);
    EXPECT_EQ(bad.code, 2) << args << "\n" << bad.out;
    EXPECT_TRUE(bad.err.find("nonsense") != std::string::npos ||
                bad.err.find("--da") != std::string::npos || bad.err.find("extra") != std::string::npos)
        << bad.err;
  }
}

TEST_F(FitCli, LargeFilesRunWithoutACrash) {
  // 274 phi rows (dof 271, where gsl_cdf_fdist_Pinv stopped converging and
  // aborted) and 100,000 rows: exit 0 and a finite table.
  for (const int rows : {10, 274, 100000}) {
    std::ostringstream csv;
    csv << "I,C,K,mu,phi,phi_se\n";
    for (int i = 0; i < rows; ++i) {
      const long long j = i;
      const double I = 0.005 + 0.295 * double((j * 7919) % rows) / rows, C = 10.0 * double((j * 104729) % rows) / rows;
      const double phi = (0.812 - 0.429 * I) * (1 - 0.014 * C) * (1 + 0.002 * std::sin(i * 12.9898));
      csv << I << "," << C << ",0.001,0.5," << phi << "," << 0.002 * phi << "\n";
    }
    const std::string p = Write("rows" + std::to_string(rows) + ".csv", csv.str());
    const Result r = Run("--data " + p + " --laws phi");
    ASSERT_EQ(r.code, 0) << rows << " rows\n" << r.err;
    EXPECT_NE(r.out.find("| phi | " + std::to_string(rows) + " | 3 |"), std::string::npos) << r.out;
  }
}

// A law without its SE column is not fitted unweighted behind the user's
// back: refused, naming the law and the column, unless --unweighted.
TEST_F(FitCli, MissingSeColumnIsRefusedUnlessUnweightedIsAsked) {
  const std::string a = Write("nose.csv", "I,C,K,mu\n0.01,0,0.001,0.3\n0.02,0,0.001,0.32\n0.05,0,0.001,0.36\n"
                                          "0.1,0,0.001,0.42\n0.2,0,0.001,0.5\n");
  const Result r = Run("--data " + a + " --laws mu_d");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("no standard errors for mu_d (column mu_se missing)"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("| mu_d |"), std::string::npos) << "no table is printed";
  const Result ok = Run("--data " + a + " --laws mu_d --unweighted");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

namespace {

// --laws' help lists every law of the table (it was typed by hand and had
// gone stale: no acceleration_filtered).
TEST_F(FitCli, HelpNamesEveryLawOfTheTable) {
  const Result r = Run("--help");
  ASSERT_EQ(r.code, 0);
  std::string help = r.out;
  for (char& c : help)
    if (c == '\n') c = ' ';
  std::string squeezed;
  for (char c : help)
    if (!(c == ' ' && !squeezed.empty() && squeezed.back() == ' ')) squeezed += c;
  const auto a = squeezed.find("comma list of "), b = squeezed.find("(default:");
  ASSERT_TRUE(a != std::string::npos && b != std::string::npos && a < b) << squeezed;
  std::string listed = squeezed.substr(a + 14, b - a - 14);
  for (char& c : listed)
    if (c == '(' || c == ')') c = ',';
  std::set<std::string> names;
  std::istringstream words(listed);
  for (std::string w; std::getline(words, w, ',');) {
    while (!w.empty() && w.front() == ' ') w.erase(0, 1);
    while (!w.empty() && w.back() == ' ') w.pop_back();
    if (w.rfind("or ", 0) == 0) w = w.substr(3);
    names.insert(w);
  }
  for (const auto& spec : granrheo::fitting::LawTable()) {
    EXPECT_TRUE(names.count(spec.name)) << spec.name << " missing from: " << listed;
    for (const auto& alias : spec.aliases) EXPECT_TRUE(names.count(alias)) << alias;
  }
}

}  // namespace

namespace {

// Too few points for a law is named with what it had and refused (issue 21,
// trap 7: a 1-row file said "not converged", or blamed a missing SE column
// the file had; a --figure-k no row has gave empty fits, both with exit 0).
TEST_F(FitCli, TooFewPointsAreNamedPerLaw) {
  const std::string one = Write("one.csv", "I,C,K,mu,mu_se,phi,phi_se\n0.01,0,0.001,0.3,0.01,0.8,0.001\n");
  Result r = Run("--data " + one + " --laws mu_d,phi");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("mu_d: 1 point(s), needs at least 3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("phi: 1 point(s), needs at least 3"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("column mu_se missing"), std::string::npos) << r.err;
  const std::string many = SyntheticCsv(3);
  r = Run("--data " + many + " --figure-k 0.5");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("F0: 0 point(s), needs at least 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the data's K: "), std::string::npos) << r.err;
  EXPECT_EQ(Run("--data " + many).code, 0);
}

}  // namespace

// lmfit's habits reach the fits: --fix holds a parameter (listed as fixed,
// and the staged law downstream still converges on it), --start changes the
// start and not the optimum, --bounds stops a parameter at its bound,
// --confidence sets the intervals' level; bad words are named.
TEST_F(FitCli, FixStartBoundsAndConfidenceReachTheFits) {
  const std::string csv = SyntheticCsv(3);
  const auto json_of = [&](const std::string& extra, const std::string& name) {
    const fs::path out = dir_ / name;
    const Result r = Run("--data " + csv + " --laws mu " + extra + " --out " + out.string());
    EXPECT_EQ(r.code, 0) << extra << ": " << r.err;
    return Slurp(out / "comparison.json");
  };
  const auto row = [](const std::string& json, const std::string& name) {
    const auto at = json.find("\"name\": \"" + name + "\"");
    return at == std::string::npos ? std::string() : json.substr(at, json.find('}', at) - at);
  };
  const std::string base = json_of("", "base");
  const double mu0 = JsonNumberAfter(base, "value", base.find("\"name\": \"mu0\""));
  ASSERT_TRUE(std::isfinite(mu0)) << base;

  const std::string fixed = json_of("--fix I0=0.04", "fixed");
  EXPECT_EQ(JsonNumberAfter(fixed, "value", fixed.find("\"name\": \"I0\"")), 0.04) << row(fixed, "I0");
  EXPECT_NE(row(fixed, "I0").find("fixed (--fix)"), std::string::npos) << row(fixed, "I0");
  EXPECT_EQ(row(fixed, "b").find("not converged"), std::string::npos) << row(fixed, "b");
  EXPECT_NE(JsonNumberAfter(fixed, "value", fixed.find("\"name\": \"mu0\"")), mu0);

  const std::string started = json_of("--start mu0=0.4,I0=0.1", "started");
  EXPECT_NEAR(JsonNumberAfter(started, "value", started.find("\"name\": \"mu0\"")), mu0, 1e-6 * mu0);

  const std::string bounded = json_of("--bounds b=0:0.5", "bounded");  // the truth is 0.527
  EXPECT_NE(row(bounded, "b").find("at bound"), std::string::npos) << row(bounded, "b");

  // A 90% interval of mu0 is narrower than the 95% one by about 1.645/1.96.
  const auto half = [&](const std::string& json) {
    const auto at = json.find("\"ci95\": [", json.find("\"name\": \"mu0\""));
    char* end = nullptr;
    const double lo = std::strtod(json.c_str() + at + 9, &end);
    const double hi = std::strtod(end + 1, nullptr);
    return (hi - lo) / 2;
  };
  const std::string c90 = json_of("--confidence 0.9", "c90");
  EXPECT_NEAR(half(c90) / half(base), 1.6449 / 1.96, 0.05) << row(c90, "mu0") << "\n" << row(base, "mu0");
  EXPECT_NE(Slurp(dir_ / "c90" / "comparison.md").find("| 90% CI |"), std::string::npos);

  for (const auto& [args, said] : std::vector<std::pair<std::string, std::string>>{
           {"--fix nosuch=1", "--fix nosuch: no law has a parameter 'nosuch'"},
           {"--fix I0", "--fix I0: not NAME=VALUE"},
           {"--start I0=abc", "--start I0=abc: not NAME=VALUE"},
           {"--bounds b=1:0", "--bounds b: need LO < HI"},
           {"--bounds b=1", "--bounds b=1: not NAME=LO:HI"},
           {"--bounds I0=0:1 --fix I0=0.1", "--bounds I0: also fixed by --fix"},
           {"--confidence 1.5", "--confidence 1.5: must be in (0, 1)"}}) {
    const Result r = Run("--data " + csv + " " + args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find(said), std::string::npos) << args << ": " << r.err;
  }
}

// lmfit's habits (issue 21): -v prints AIC and BIC by lmfit's formula from
// the printed chi2, n and p, and one residual per point labelled file:line,
// I, C, K. Each label is checked against the CSV's own line, and each
// residual recomputed from that line and the printed mu_d constants, so a
// shuffled or shifted label fails.
TEST_F(FitCli, VerboseGivesAicBicAndResidualsLabelledByPoint) {
  const std::string csv = SyntheticCsv(5);
  const Result r = Run("--data " + csv + " --laws mu_d -v");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string& o = r.out;
  int n = 0, p = 0;
  double chi2 = NAN, aic = NAN, bic = NAN;
  ASSERT_EQ(std::sscanf(o.c_str() + o.find("  n = "), "  n = %d points, p = %d", &n, &p), 2) << o;
  ASSERT_EQ(std::sscanf(o.c_str() + o.find("  chi2 = "), "  chi2 = %lf", &chi2), 1) << o;
  ASSERT_NE(o.find("  AIC = "), std::string::npos) << o;
  ASSERT_EQ(std::sscanf(o.c_str() + o.find("  AIC = "), "  AIC = %lf, BIC = %lf", &aic, &bic), 2) << o;
  const double base = n * std::log(chi2 / n);
  EXPECT_NEAR(aic, base + 2 * p, 1e-3 * std::abs(aic) + 1e-3);
  EXPECT_NEAR(bic, base + std::log(double(n)) * p, 1e-3 * std::abs(bic) + 1e-3);

  std::map<std::string, double> theta;
  for (const char* name : {"mu0", "mu2", "I0"}) {
    const auto at = o.find("\n  " + std::string(name) + " ");
    ASSERT_NE(at, std::string::npos) << name;
    theta[name] = std::strtod(o.c_str() + at + 3 + std::string(name).size(), nullptr);
  }
  const Dataset ds = ReadDataset(csv);
  std::map<int, std::size_t> row_of_line;
  for (std::size_t row = 0; row < ds.rows(); ++row) row_of_line[ds.row_line[row]] = row;
  std::istringstream lines(o.substr(o.find("residuals (y - model)/sigma:")));
  std::string line;
  int labelled = 0;
  while (std::getline(lines, line)) {
    const auto colon = line.find(csv + ":");
    if (colon == std::string::npos) continue;
    std::istringstream fields(line.substr(colon + csv.size() + 1));
    int at = 0;
    double I = NAN, C = NAN, K = NAN, res = NAN;
    ASSERT_TRUE(fields >> at >> I >> C >> K >> res) << line;
    ASSERT_EQ(row_of_line.count(at), 1u) << line;
    const std::size_t row = row_of_line[at];
    EXPECT_NEAR(I, ds.Column("I")[row], 1e-3 * I) << line;
    EXPECT_EQ(C, 0) << "mu_d is fitted on C = 0: " << line;
    EXPECT_NEAR(K, ds.Column("K")[row], 1e-2 * K) << line;
    const double model = theta["mu0"] + (theta["mu2"] - theta["mu0"]) / (1 + theta["I0"] / ds.Column("I")[row]);
    EXPECT_NEAR(res, (ds.Column("mu")[row] - model) / ds.Column("mu_se")[row], 2e-3 * std::abs(res) + 2e-3) << line;
    ++labelled;
  }
  EXPECT_EQ(labelled, n) << o;
}
