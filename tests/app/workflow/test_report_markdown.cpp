// The report's Markdown pieces: MarkdownToHtml renders what the report
// writes (emphasis, code, links, collapsed sections, captioned figures), and
// the summary and constants table are generated from the verdicts, with no
// sentence in a table cell.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "app/workflow/report_tables.hpp"
#include "app/workflow/reproduce_report.hpp"

namespace fs = std::filesystem;
namespace gf = granrheo::fitting;
namespace gw = granrheo::workflow;

namespace {

TEST(ReportHtml, RendersEmphasisCodeLinksAndCollapsedSections) {
  const std::string md =
      "# Title `quick`\n\n"
      "*Viscosity* and **5 agree** with `mu_d`, see [comparison.csv](comparison.csv); with *_se_dof columns.\n\n"
      "<details><summary>Fit diagnostics</summary>\n\n"
      "| law | reading |\n|---|---|\n| mu | misfit † |\n\n"
      "</details>\n";
  const std::string html = gw::MarkdownToHtml(md, fs::temp_directory_path());
  EXPECT_NE(html.find("<title>Title quick</title>"), std::string::npos) << html;
  EXPECT_NE(html.find("<em>Viscosity</em>"), std::string::npos) << html;
  EXPECT_NE(html.find("<strong>5 agree</strong>"), std::string::npos) << html;
  EXPECT_NE(html.find("<code>mu_d</code>"), std::string::npos) << html;
  EXPECT_NE(html.find("<a href=\"comparison.csv\">comparison.csv</a>"), std::string::npos) << html;
  EXPECT_NE(html.find("with *_se_dof columns"), std::string::npos) << "a lone * stays text\n" << html;
  EXPECT_NE(html.find("<details><summary>Fit diagnostics</summary>\n<table>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>misfit †</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("</table>\n</details>"), std::string::npos) << html;
}

TEST(ReportHtml, AFigureTakesTheParagraphAfterItAsItsCaption) {
  const fs::path dir = fs::temp_directory_path() / ("granrheo_html_" + std::to_string(::getpid()));
  fs::create_directories(dir / "figures");
  std::ofstream(dir / "figures" / "fig2a.png", std::ios::binary) << "PNG";  // embedded as given
  const std::string md = "![Fig. 2a: mu(I)](figures/fig2a.png)\n\n**Fig. 2a.** Markers: mu, mean ± SE.\n\n- a note\n";
  const std::string html = gw::MarkdownToHtml(md, dir);
  fs::remove_all(dir);
  EXPECT_NE(html.find("<figure><img alt=\"Fig. 2a: mu(I)\" src=\"data:image/png;base64," + gw::Base64("PNG") +
                      "\"><figcaption><strong>Fig. 2a.</strong> Markers: mu, mean ± SE.</figcaption></figure>"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("<ul>\n<li>a note</li>"), std::string::npos) << html;
  // Without a caption paragraph the alt text captions it.
  const std::string bare = gw::MarkdownToHtml("![Fig. 3a: n_c](figures/none.png)\n\nText.\n", dir);
  EXPECT_NE(bare.find("<figcaption>Fig. 3a: n_c</figcaption></figure>\n<p>Text.</p>"), std::string::npos) << bare;
}

gf::ParameterComparison Row(const std::string& name, const std::string& law, double value, double paper,
                            const std::string& verdict, const std::string& holm, bool misfit) {
  gf::ParameterComparison r;
  r.name = name;
  r.law = law;
  r.value = value;
  r.se = 0.01;
  r.ci_low = value - 0.02;
  r.ci_high = value + 0.02;
  r.ci_method = "profile";
  r.paper = paper;
  r.paper_se = holm.empty() ? std::optional<double>() : 0.001;
  r.diff = value - paper;
  if (!holm.empty()) r.z = (value - paper) / 0.01;
  r.verdict = verdict;
  r.verdict_holm = holm;
  r.misfit = misfit;
  return r;
}

gf::ComparisonTable Table() {
  gf::ComparisonTable t;
  t.parameters = {Row("mu0", "mu_d", 0.264, 0.266, "agrees", "agrees", false),
                  Row("I0", "mu_d", 0.40, 0.0316, "disagrees", "tension", false),
                  Row("phi0", "phi", 0.798, 0.812, "disagrees", "disagrees", true),
                  Row("b", "mu", 0.533, 0.527, "agrees", "agrees", true),
                  Row("qs_a", "quasi_static", 0.285, 0.29, "no paper SE", "", false),
                  Row("aA", "acceleration", 13.2, 10.5, "no paper SE", "", true)};
  for (const auto& [law, misfit, chi2_dof] :
       {std::tuple{"mu_d", false, 0.507}, {"phi", true, 150.4}, {"mu", true, 4.5}, {"quasi_static", false, 1.0},
        {"acceleration", true, 730.0}}) {
    gf::FitRecord f;
    f.law = law;
    f.misfit = misfit;
    f.chi2_dof = chi2_dof;
    f.chi2_p = misfit ? 1e-20 : 0.5;
    t.fits.push_back(f);
  }
  t.joint.k = 4;
  t.joint.chi2 = 298;
  t.joint.p = 6.3e-59;
  t.joint.verdict = "disagrees";
  t.paper_path = "data/paper/constants.csv";
  return t;
}

TEST(ReportSummary, CountsTheVerdictsAndNamesTheReasonsFromTheFits) {
  const gf::ComparisonTable t = Table();
  gw::SummaryFacts facts;
  facts.runs = 56;
  facts.grains = 400;
  facts.strain = 5;
  facts.paper_grains = 10000;
  facts.paper_strain = 15;
  facts.paper_design = "data/plans/full.plan";
  facts.short_window = 9;
  const std::string s = gw::SummaryMarkdown(&t, "", facts);
  for (const char* fact :
       {"Of the 4 constants the paper quotes with an SE, **2 agree** (mu0 and b) and **2 disagree** (I0 and phi0)",
        "Holm's adjustment over the 4 reads I0 as in tension",
        "the joint test of the 4 disagrees (chi2 = 298 on 4 dof, p = 6.3e-59)",
        "I0 comes from `mu_d`, whose law describes our points (chi2/dof = 0.507)",
        "phi0 comes from `phi`, whose law misfits our points (chi2/dof = 150.4",
        "b agrees although its law misfits",
        "smaller and shorter than the paper's (400 grains, strain window 5, against 10000 and 15: data/plans/full.plan)",
        "9 of 56 are flagged short_window",
        "inside our 95% CI for qs_a, outside it for aA", "Every constant of the table was identified"})
    EXPECT_NE(s.find(fact), std::string::npos) << fact << "\n" << s;
  EXPECT_NE(gw::SummaryMarkdown(nullptr, "no data", {}).find("The fit did not run (no data)"), std::string::npos);
}

TEST(ReportConstants, CellsAreCompactAndTheFlagsAreExplainedBelow) {
  const std::string md = gw::ConstantsMarkdown(Table());
  EXPECT_NE(md.find("| mu_d | mu0 | 0.264 ± 0.01 | [0.244, 0.284] | 0.266 ± 0.001 | -0.002 | -0.20 | agrees | agrees |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| phi | phi0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("disagrees † | disagrees |"), std::string::npos) << md;
  EXPECT_NE(md.find("- †: the law misfits its points"), std::string::npos) << md;
  // No cell holds a sentence: at most four words.
  std::istringstream lines(md);
  for (std::string line; std::getline(lines, line);) {
    if (!line.starts_with("| ")) continue;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, '|');) {
      std::istringstream words(cell);
      int n = 0;
      for (std::string w; words >> w;) ++n;
      EXPECT_LE(n, 4) << "'" << cell << "' in\n" << line;
    }
  }
}

}  // namespace
