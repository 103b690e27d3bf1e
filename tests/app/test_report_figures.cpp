// The report's law lines (app/report_figures.cpp): each figure's law is drawn
// from the fitted law's own functor, once at the fitted constants (solid)
// and once at the paper's (dashed). Checked against the paper's formulas
// written out here, at every point of figID.law.dat.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "app/workflow/report_figures.hpp"
#include "fitting/dataset.hpp"

namespace fs = std::filesystem;
namespace ga = granrheo::workflow;
namespace gf = granrheo::fitting;

namespace {

struct Block {
  std::string header;
  std::vector<std::pair<double, double>> xy;
};

std::vector<Block> ReadBlocks(const fs::path& file) {
  std::ifstream in(file);
  std::vector<Block> blocks;
  bool fresh = true;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) {
      fresh = true;
      continue;
    }
    if (line[0] == '#') {
      if (line.find("constants") != std::string::npos && line.find("columns") == std::string::npos)
        blocks.push_back({line, {}});
      continue;
    }
    EXPECT_FALSE(blocks.empty() || (fresh && !blocks.back().xy.empty())) << "a block without its header";
    fresh = false;
    std::istringstream s(line);
    double x = 0, y = 0;
    s >> x >> y;
    blocks.back().xy.emplace_back(x, y);
  }
  return blocks;
}

const ga::FigureSpec& Figure(const std::string& id) {
  for (const auto& f : ga::ReportFigures())
    if (f.id == id) return f;
  throw std::runtime_error("no figure " + id);
}

double Mu(const std::map<std::string, double>& k, double I, double C, double K) {
  const double mud = k.at("mu0") + (k.at("mu2") - k.at("mu0")) / (1 + k.at("I0") / I);  // Eq. (eq:mud)
  const double W = C * std::sqrt(K) / I;
  return mud * (1 + k.at("b") * W / (1 + k.at("I1") / I));  // Eq. (eq:g)
}

class ReportFigures : public ::testing::Test {
 protected:
  ReportFigures() : dir_(fs::temp_directory_path() / ("granrheo_figs_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
    std::ofstream csv(dir_ / "m.csv");
    csv << "I,C,K,mu,mu_se\n";
    for (double K : {1e-3, 1e-4})
      for (double C : {0.0, 2.0, 10.0})
        for (double I : {0.01, 0.03, 0.1, 0.3}) csv << I << "," << C << "," << K << "," << 0.3 + C * 0.05 << ",0.01\n";
    csv.close();
    data_ = gf::ReadCsv((dir_ / "m.csv").string());
    in_.data = &data_;
    in_.K = 1e-3;
    in_.no_gnuplot = "not in this test";
    in_.fitted = {{"mu0", 0.27}, {"mu2", 0.9}, {"I0", 0.5}, {"b", 0.6}, {"I1", 0.05}};
    in_.paper = {{"mu0", 0.266}, {"mu2", 0.83}, {"I0", 0.0316}, {"b", 0.527}, {"I1", 0.062}};
  }
  ~ReportFigures() override { fs::remove_all(dir_); }
  fs::path dir_;
  gf::Dataset data_;
  ga::FigureInput in_;
};

TEST_F(ReportFigures, MuLinesFollowThePapersLawAtBothSetsOfConstants) {
  const ga::FigureResult r = ga::MakeFigure(Figure("2a"), in_, dir_);
  const auto blocks = ReadBlocks(dir_ / "fig2a.law.dat");
  ASSERT_EQ(blocks.size(), 6u);  // 3 C x (fitted, paper)
  int checked = 0;
  for (const auto& b : blocks) {
    const bool paper = b.header.find("the paper's") != std::string::npos;
    const double C = std::stod(b.header.substr(b.header.find("C = ") + 4));
    ASSERT_GE(b.xy.size(), 100u) << b.header;
    EXPECT_DOUBLE_EQ(b.xy.front().first, 0.01);
    EXPECT_DOUBLE_EQ(b.xy.back().first, 0.3);
    for (const auto& [x, y] : b.xy) {
      EXPECT_NEAR(y, Mu(paper ? in_.paper : in_.fitted, x, C, 1e-3), 1e-5 * y) << b.header << " at I = " << x;
      ++checked;
    }
  }
  EXPECT_GT(checked, 600);
  std::ifstream gp(dir_ / "fig2a.gp");
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("'fig2a.law.dat' index 1 using 1:2 with lines lc 1 dt 2"), std::string::npos) << script;
  EXPECT_NE(script.find("keyentry with lines lc 'black' dt 2 title 'paper: mu_d g'"), std::string::npos) << script;
  EXPECT_TRUE(r.notes.size() == 1 && r.notes[0].find("not rendered") != std::string::npos);
}

// g = mu / mu_d against sqrt(K): the cohesive law with mu_d held at 1.
TEST_F(ReportFigures, EnhancementLinesAreTheLawOfGAlone) {
  ga::MakeFigure(Figure("2c"), in_, dir_);
  const auto blocks = ReadBlocks(dir_ / "fig2c.law.dat");
  ASSERT_EQ(blocks.size(), 3u * 4u * 2u);  // 3 C x 4 I, (fitted, paper)
  for (const auto& b : blocks) {
    const auto& k = b.header.find("the paper's") != std::string::npos ? in_.paper : in_.fitted;
    const double C = std::stod(b.header.substr(b.header.find("C = ") + 4));
    const double I = std::stod(b.header.substr(b.header.find("I = ") + 4));
    for (const auto& [x, y] : b.xy)
      EXPECT_NEAR(y, 1 + k.at("b") * (C * x / I) / (1 + k.at("I1") / I), 1e-5 * y) << b.header;
  }
}

TEST_F(ReportFigures, AMissingConstantIsSaidAndItsLineLeftOut) {
  in_.paper.erase("b");
  const ga::FigureResult r = ga::MakeFigure(Figure("2a"), in_, dir_);
  const auto blocks = ReadBlocks(dir_ / "fig2a.law.dat");
  EXPECT_EQ(blocks.size(), 3u);
  for (const auto& b : blocks) EXPECT_NE(b.header.find("fitted"), std::string::npos);
  bool said = false;
  for (const auto& n : r.notes) said = said || n == "the paper's law not drawn: the paper gives no b";
  EXPECT_TRUE(said);
}

// A fitted constant the fit could not give: the note names it with its law's
// reason, grouped as UnfittedNames groups them.
TEST_F(ReportFigures, AnUnfittedConstantIsNamedWithItsLawsReason) {
  for (const char* k : {"mu0", "mu2", "I0", "b"}) in_.fitted.erase(k);
  in_.unfitted = {{"mu0", "mu_d: too few points (n = 1 <= p = 3)"},
                  {"mu2", "mu_d: too few points (n = 1 <= p = 3)"},
                  {"I0", "mu_d: too few points (n = 1 <= p = 3)"},
                  {"b", "mu: not converged"}};
  const ga::FigureResult r = ga::MakeFigure(Figure("2a"), in_, dir_);
  bool said = false;
  for (const auto& n : r.notes)
    said = said || n == "fitted law not drawn: no fitted value for mu0, mu2, I0 (mu_d: too few points (n = 1 <= p = "
                        "3)), b (mu: not converged)";
  EXPECT_TRUE(said) << (r.notes.empty() ? "" : r.notes.front());
  EXPECT_EQ(ga::UnfittedNames({"a", "b"}, {}), "a, b");
  EXPECT_EQ(ga::UnfittedNames({"a", "b", "c"}, {{"b", "why"}}), "a, b (why), c");
}

}  // namespace
