// `granrheo reproduce` through the real binary on a tiny plan (100 grains,
// strain 1: seconds, not physics): plan -> sweep -> fit -> report end to end,
// a rerun keeps finished cases, a plan that contradicts finished runs is
// refused naming the parameter, bad plans are refused naming file, line and key.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/workflow/report_figures.hpp"
#include "binary_fixture.hpp"

namespace fs = std::filesystem;

namespace {

class Reproduce : public granrheo::testing::BinaryTest {
 protected:
  Reproduce() : BinaryTest("granrheo_test_reproduce") {}
  int Run(const std::string& args, const std::string& env = "") { return RunCommand("reproduce " + args, env); }
  void WritePlan(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
  }
  static std::size_t Count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
  }
};

// A CSV file as header names and rows of cells.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t At(const std::string& c) const {
    const auto it = std::find(header.begin(), header.end(), c);
    EXPECT_NE(it, header.end()) << "no column " << c;
    return it - header.begin();
  }
};
Table ReadCsv(const fs::path& file) {
  std::ifstream in(file);
  Table t;
  std::string line, cell;
  const auto split = [&](const std::string& l) {
    std::vector<std::string> cells;
    for (std::stringstream s(l); std::getline(s, cell, ',');) cells.push_back(cell);
    return cells;
  };
  if (std::getline(in, line)) t.header = split(line);
  while (std::getline(in, line)) t.rows.push_back(split(line));
  return t;
}
// The (x, y) of a figure's .dat file (comment and blank lines skipped).
std::vector<std::pair<double, double>> DataPoints(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::pair<double, double>> pts;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double x, y;
    if (s >> x >> y) pts.emplace_back(x, y);
  }
  return pts;
}
bool Near(double a, double b) { return std::abs(a - b) <= 1e-5 * std::max(std::abs(a), std::abs(b)); }
// (x, y, y_se) rows of a figure's data file.
std::vector<std::array<double, 3>> DataRows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::array<double, 3>> pts;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double x, y, se;
    if (s >> x >> y >> se) pts.push_back({x, y, se});
  }
  return pts;
}

// C = 0 at four I (mu_d: 3 constants), two C > 0 (b, I1; phi's cphi), one
// extra K: 9 cases of 100 grains. Cells this small identify every constant
// only on lucky trajectories: at the default t_c/40 mu_d's fit did not
// converge and F0 lost its C = 2 point, so the step stays pinned at t_c/50,
// where they do (a pipeline check, not physics).
const std::string kTinyPlan =
    "# test plan\n"
    "grains = 100\n"
    "strain = 1\n"
    "seeds = 1\n"
    "sweep_flags = --quiet --threads 1 --steps-per-collision 50\n"
    "identifies = nothing (a pipeline check)\n"
    "[series cohesion]\n"
    "I = 0.05, 0.1, 0.2, 0.3\n"
    "C = 0, 2\n"
    "K = 1e-3\n"
    "[series stiffness]\n"
    "I = 0.3\n"
    "C = 2\n"
    "K = 1e-4, 1e-3\n";

TEST_F(Reproduce, EndToEndWritesReportWithEmbeddedFiguresAndTable) {
  WritePlan("tiny.plan", kTinyPlan);
  ASSERT_EQ(Run("--plan tiny.plan --out rep --jobs 2"), 0) << Err() << Out();
  const fs::path rep = dir_ / "rep";
  for (const char* f : {"report.md", "report.html", "comparison.md", "comparison.json", "comparison.csv",
                        "figures/fig2a.gp", "figures/fig2a.dat", "figures/fig2a.png", "runs/measurements.csv"})
    EXPECT_TRUE(fs::exists(rep / f)) << f;
  EXPECT_EQ(Count(Slurp(rep / "runs/measurements.csv"), "\n"), 10u) << "9 cases + header";
  const std::string md = Slurp(rep / "report.md");
  for (const char* row : {"| mu_d | mu0 |", "| mu_d | mu2 |", "| mu_d | I0 |", "| mu | b |", "| mu | I1 |",
                          "| phi | phi0 |", "| phi | bphi |", "| phi | cphi |", "| F0 | alphac |"})
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  for (const char* item : {"| grains | 100 |", "| strain window | 1 |", "code version", "machine", "wall time",
                           "<summary>Not identified</summary>", "<summary>Check: mu = beta F in every run</summary>",
                           "9 runs checked"})
    EXPECT_NE(md.find(item), std::string::npos) << item;
  // A reader's order: summary, constants, figures, then the collapsed details.
  std::size_t last = 0;
  for (const char* section : {"## Summary", "## Fitted constants vs Macaulay & Rognon", "## Figures", "## Details",
                              "<details><summary>"}) {
    const std::size_t at = md.find(section);
    EXPECT_NE(at, std::string::npos) << section;
    EXPECT_GE(at, last) << section << " out of order";
    last = at == std::string::npos ? last : at;
  }
  EXPECT_NE(md.find("The check of mu = beta F: 9 runs checked"), std::string::npos) << "in the summary\n" << md;
  EXPECT_EQ(md.find("**violated**"), std::string::npos) << md;
  EXPECT_NE(Out().find("mu = beta F holds in 9 runs"), std::string::npos) << Out();
  const std::string html = Slurp(rep / "report.html");
  // Every figure of the table is drawn and embedded: the file stands alone.
  EXPECT_EQ(Count(html, "src=\"data:image/png;base64,iVBORw0KGgo"), granrheo::workflow::ReportFigures().size())
      << "one embedded PNG per figure\n" << md;
  EXPECT_NE(md.find("| SE of each mean | spectral"), std::string::npos) << md;
  for (const auto& [id, why] : granrheo::workflow::NotDrawnFigures())  // the ones not drawn say so
    EXPECT_NE(md.find("Fig. " + id + ":"), std::string::npos) << id;
  // The derived figures recompute from the runs' CSV and the fitted constants (comparison.csv).
  {
    const Table runs = ReadCsv(rep / "runs" / "measurements.csv");
    const Table fits = ReadCsv(rep / "comparison.csv");
    const auto fitted = [&](const std::string& name) -> double {
      for (std::size_t r = 0; r < fits.rows.size(); ++r)
        if (fits.rows[r][fits.At("name")] == name) return std::stod(fits.rows[r][fits.At("value")]);
      ADD_FAILURE() << "no fitted " << name;
      return NAN;
    };
    const double mu0 = fitted("mu0"), mu2 = fitted("mu2"), I0 = fitted("I0"), alphac = fitted("alphac");
    // Fig. 2c: the stiffness series I = 0.3, C = 2 at K = 1e-4 and 1e-3: (sqrt K, mu / mu_d(I)).
    const auto c2 = DataPoints(rep / "figures" / "fig2c.dat");
    ASSERT_EQ(c2.size(), 2u);
    // Fig. 6b: mu^s = n_c alpha_l corr (1 + alphac C) against I.
    const auto b6 = DataPoints(rep / "figures" / "fig6b.dat");
    ASSERT_FALSE(b6.empty());
    std::size_t matched_2c = 0, matched_6b = 0;
    for (const auto& row : runs.rows) {
      const auto v = [&](const char* c) { return std::stod(row[runs.At(c)]); };
      const double g = v("mu") / (mu0 + (mu2 - mu0) / (1 + I0 / v("I")));
      for (const auto& [x, y] : c2)
        matched_2c += v("I") == 0.3 && v("C") == 2 && Near(x, std::sqrt(v("K"))) && Near(y, g);
      if (v("K") != 1e-3) continue;
      const double mu_s = v("nc") * v("alpha_l") * v("corr") * (1 + alphac * v("C"));
      for (const auto& [x, y] : b6) matched_6b += Near(x, v("I")) && Near(y, mu_s);
      // Its error bar: SE(beta) F0(C), with beta_se the runs' own column.
      const double se = v("beta_se") * (1 + alphac * v("C"));
      ASSERT_GT(se, 0);
      bool found = false;
      for (const auto& p : DataRows(rep / "figures" / "fig6b.dat"))
        found |= Near(p[0], v("I")) && Near(p[1], mu_s) && Near(p[2], se);
      EXPECT_TRUE(found) << "fig6b has no point (I, mu^s, SE) = (" << v("I") << ", " << mu_s << ", " << se << ")";
    }
    EXPECT_EQ(matched_2c, 2u) << "fig2c points are not the runs' (sqrt K, g)";
    EXPECT_EQ(matched_6b, b6.size()) << "fig6b points are not the runs' (I, mu^s)";
  }
  // Fig. 4b plots F against n_c: its points are (nc, F) pairs of the runs.
  {
    std::ifstream dat(rep / "figures" / "fig4b.dat");
    std::string line;
    while (std::getline(dat, line) && (line.empty() || line[0] == '#')) {
    }
    std::istringstream first(line);
    double x = 0, y = 0;
    ASSERT_TRUE(first >> x >> y) << line;
    const std::string csv = Slurp(rep / "runs" / "measurements.csv");
    std::istringstream rows(csv);
    std::string header;
    std::getline(rows, header);
    std::vector<std::string> cols;
    for (std::stringstream h(header); std::getline(h, line, ',');) cols.push_back(line);
    const auto at = [&](const std::string& c) { return std::find(cols.begin(), cols.end(), c) - cols.begin(); };
    bool matched = false;
    for (std::string row; std::getline(rows, row);) {
      std::vector<std::string> f;
      for (std::stringstream r(row); std::getline(r, line, ',');) f.push_back(line);
      matched |= std::abs(std::stod(f[at("nc")]) - x) <= 1e-5 * std::abs(x) &&
                 std::abs(std::stod(f[at("F")]) - y) <= 1e-5 * std::abs(y);
    }
    EXPECT_TRUE(matched) << "fig4b point (" << x << ", " << y << ") is no run's (nc, F)";
  }
  // Fig. 4d draws every contact of the runs it shows, each once.
  {
    std::ifstream dat(rep / "figures" / "fig4d.dat");
    std::size_t drawn = 0, expected = 0, panels = 0;
    for (std::string line; std::getline(dat, line);) {
      if (line.starts_with("# I = ") && line.ends_with("block 0")) {
        ++panels;
        double I = 0, C = 0;
        ASSERT_EQ(std::sscanf(line.c_str(), "# I = %lf, C = %lf", &I, &C), 2) << line;
        std::ostringstream name;
        name << "I" << I << "_C" << C << "_K0.001_s1.contacts.csv";
        const std::string csv = Slurp(rep / "runs" / "snapshots" / name.str());
        ASSERT_FALSE(csv.empty()) << name.str();
        expected += Count(csv, "\n") - 1;  // minus the header
      } else if (!line.empty() && line[0] != '#' && !line.starts_with("NaN")) {
        ++drawn;
      }
    }
    EXPECT_EQ(panels, 4u) << "lowest and highest I at C = 0 and 2";
    EXPECT_EQ(drawn, expected);
    EXPECT_GT(drawn, 0u);
  }
  EXPECT_EQ(Count(html, "src=\"figures/"), 0u);
  EXPECT_NE(html.find("<td>mu0</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>alphac</td>"), std::string::npos);
}

TEST_F(Reproduce, RerunKeepsFinishedCasesAndAChangedPlanIsRefusedNamingTheParameter) {
  // No --threads in the plan: reproduce's own default must keep --jobs changes compatible.
  const std::string small = "grains = 100\nstrain = 1\nsweep_flags = --quiet\n"
                            "[series s]\nI = 0.2, 0.3\nC = 0\nK = 1e-3\n";
  WritePlan("a.plan", small);
  ASSERT_EQ(Run("--plan a.plan --out rep --jobs 2"), 0) << Err() << Out();
  const fs::path run = dir_ / "rep/runs/I0.3_C0_K0.001_s1.h5";
  const auto stamp = fs::last_write_time(run);
  // Another --jobs is the same plan: the thread count recorded in the run files is fixed.
  ASSERT_EQ(Run("--plan a.plan --out rep --jobs 1"), 0) << Err() << Out();
  EXPECT_EQ(fs::last_write_time(run), stamp) << "a finished case was run again";
  EXPECT_NE(Out().find("2 kept"), std::string::npos) << Out();

  // --dry-run: the finished cases are counted, nothing runs, no directory is made.
  ASSERT_EQ(Run("--plan a.plan --out rep --dry-run"), 0) << Err();
  EXPECT_NE(Out().find("2 cases"), std::string::npos) << Out();
  EXPECT_NE(Out().find("2 already answered by a run file in rep/runs, 0 to run (0 particle-steps)"),
            std::string::npos) << Out();
  EXPECT_EQ(fs::last_write_time(run), stamp);
  ASSERT_EQ(Run("--plan a.plan --out fresh --dry-run"), 0) << Err();
  EXPECT_NE(Out().find("0 already answered by a run file in fresh/runs, 2 to run"), std::string::npos) << Out();
  EXPECT_FALSE(fs::exists(dir_ / "fresh"));
  // The shard command it prints makes run files that answer the plan: a
  // reproduce afterwards keeps them.
  std::string shard;
  for (const auto& line : Lines(Out()))
    if (line.find("granrheo sweep --I") != std::string::npos) shard = line.substr(line.find("sweep"));
  ASSERT_NE(shard, "") << Out();
  shard.replace(shard.find("$i/N"), 4, "1/1");
  ASSERT_EQ(RunCommand(shard), 0) << Err() << shard;
  ASSERT_EQ(Run("--plan a.plan --out fresh"), 0) << Err() << Out();
  EXPECT_NE(Out().find("2 kept"), std::string::npos) << Out();

  WritePlan("b.plan", "grains = 120\n" + small.substr(small.find('\n') + 1));
  EXPECT_EQ(Run("--plan b.plan --out rep --jobs 2"), 2) << Out();
  EXPECT_NE(Err().find("scene.grains"), std::string::npos) << Err();
  EXPECT_NE(Err().find("b.plan"), std::string::npos) << Err();
  EXPECT_EQ(fs::last_write_time(run), stamp) << "the refused plan ran a case";
}

TEST_F(Reproduce, BadPlansAndOptionsAreRefusedByName) {
  WritePlan("bad.plan", "grains = 100\nstrain = 1\n[series s]\nI = 0.1, x\nC = 0\nK = 1e-3\n");
  EXPECT_EQ(Run("--plan bad.plan --out rep"), 2);
  EXPECT_NE(Err().find("bad.plan:4: I: 'x' is not a number"), std::string::npos) << Err();
  WritePlan("bad2.plan", "grains = 10\nstrain = 1\n[series s]\nI = 0.1\nC = 0\nK = 1e-3\n");
  EXPECT_EQ(Run("--plan bad2.plan --out rep"), 2);
  EXPECT_NE(Err().find("bad2.plan:1: grains"), std::string::npos) << Err();
  WritePlan("bad3.plan", "grains = 100\nstrain = 1\ncolour = red\n");
  EXPECT_EQ(Run("--plan bad3.plan --out rep"), 2);
  EXPECT_NE(Err().find("unknown key 'colour'"), std::string::npos) << Err();
  EXPECT_EQ(Run("--profile nosuch"), 2);
  EXPECT_NE(Err().find("no plan 'nosuch'"), std::string::npos) << Err();
  EXPECT_NE(Err().find("smoke"), std::string::npos) << "known profiles listed: " << Err();
  EXPECT_EQ(Run("--plan bad.plan --jobs -1"), 2);
  EXPECT_NE(Err().find("--jobs"), std::string::npos) << Err();
}

TEST_F(Reproduce, MissingGnuplotIsNamedAndTheReportIsStillWritten) {
  WritePlan("a.plan", "grains = 100\nstrain = 1\nsweep_flags = --quiet --threads 1\n"
                      "[series s]\nI = 0.2, 0.3\nC = 0\nK = 1e-3\n");
  EXPECT_EQ(Run("--plan a.plan --out rep --jobs 2", "GRANRHEO_GNUPLOT=/nonexistent/gnuplot"), 0) << Err();
  const std::string md = Slurp(dir_ / "rep/report.md");
  EXPECT_NE(md.find("not rendered: gnuplot not found (looked for GRANRHEO_GNUPLOT=/nonexistent/gnuplot"),
            std::string::npos)
      << md;
  EXPECT_TRUE(fs::exists(dir_ / "rep/report.html"));
  EXPECT_TRUE(fs::exists(dir_ / "rep/figures/fig2a.gp")) << "script written for a later render";
  EXPECT_FALSE(fs::exists(dir_ / "rep/figures/fig2a.png"));
  // With only C = 0, Fig. 2b has one point and no model for want of qs fits; said, not skipped.
  for (const char* id : {"Fig. 2a", "Fig. 2b", "Fig. 3b", "Fig. 3c", "Fig. 4a", "Fig. 5a"})
    EXPECT_NE(md.find(std::string("### ") + id), std::string::npos) << id;
}

}  // namespace

// `granrheo report` refits and redraws from the measurements alone: the same
// table as the reproduce that made them, the plan read back from DIR/plan.plan,
// and a bad DIR named.
TEST_F(Reproduce, ReportFromMeasurementsGivesTheSameTableWithoutSimulating) {
  WritePlan("tiny.plan", kTinyPlan);
  ASSERT_EQ(Run("--plan tiny.plan --out rep --jobs 2"), 0) << Err() << Out();
  ASSERT_EQ(RunCommand("report rep --out again"), 0) << Err() << Out();
  const Table a = ReadCsv(dir_ / "rep" / "comparison.csv"), b = ReadCsv(dir_ / "again" / "comparison.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_FALSE(a.rows.empty());
  // The CSV lists the runs in another order than the plan's run files, so sums
  // run in another order: equal to the solver's tolerance, in any row order
  // (a weakly determined I1 moved by 1.0e-7 relative on the tiny plan).
  const auto number = [](const std::string& cell) { return cell.empty() ? NAN : std::stod(cell); };
  std::map<std::string, std::pair<double, double>> refit;
  for (const auto& row : b.rows) refit[row[b.At("name")]] = {number(row[b.At("value")]), number(row[b.At("se")])};
  for (const auto& row : a.rows) {
    const std::string name = row[a.At("name")];
    ASSERT_TRUE(refit.count(name)) << name;
    const double value = number(row[a.At("value")]), se = number(row[a.At("se")]);
    EXPECT_EQ(std::isnan(value), std::isnan(refit[name].first)) << name;
    if (!std::isnan(value)) {
      EXPECT_NEAR(refit[name].first, value, 1e-6 * std::abs(value)) << name;
    }
    if (!std::isnan(se)) {
      EXPECT_NEAR(refit[name].second, se, 1e-6 * std::abs(se)) << name;
    }
  }
  const std::string md = Slurp(dir_ / "again" / "report.md");
  EXPECT_NE(md.find("| profile | custom |"), std::string::npos) << md;
  EXPECT_NE(md.find("| grains | 100 |"), std::string::npos) << md;
  EXPECT_NE(md.find("no simulation in this command"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir_ / "again" / "figures" / "fig4d.png")) << "snapshots read from rep/runs/snapshots";
  EXPECT_FALSE(fs::exists(dir_ / "again" / "runs")) << "report must not simulate";
  // The run files beside the data are checked for mu = beta F, as reproduce does.
  EXPECT_NE(md.find("<summary>Check: mu = beta F in every run</summary>"), std::string::npos) << md;
  EXPECT_NE(Out().find("mu = beta F holds in"), std::string::npos) << Out();
  // A user's own file, no plan: said so.
  ASSERT_EQ(RunCommand("report rep --data rep/runs/measurements.csv --out mine"), 0) << Err();
  EXPECT_TRUE(fs::exists(dir_ / "mine" / "report.html"));
  EXPECT_NE(Slurp(dir_ / "mine" / "report.md").find("mu = beta F not checked"), std::string::npos);
  EXPECT_EQ(RunCommand("report nosuchdir"), 2);
  EXPECT_NE(Err().find("'nosuchdir' is not a directory"), std::string::npos) << Err();
  // A directory of bare measurements is not written into without --out.
  fs::create_directories(dir_ / "bare");
  fs::copy_file(dir_ / "rep" / "runs" / "measurements.csv", dir_ / "bare" / "measurements.csv");
  EXPECT_EQ(RunCommand("report bare"), 2);
  EXPECT_NE(Err().find("--out OUT is needed"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "bare" / "report.md"));
  EXPECT_EQ(RunCommand("report bare --out bare-report"), 0) << Err();
}
