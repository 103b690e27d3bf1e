// Paper constants reader and the paper audit. Expected audit values are
// computed here from the constants file with the formulas written out in the
// test, never copied from the audit's output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "fitting/paper.hpp"
#include "fitting/paper_audit.hpp"

namespace fs = std::filesystem;
using namespace granrheo::fitting;

namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("granrheo_paper_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

double MuD(double mu0, double mu2, double I0, double I) { return mu0 + (mu2 - mu0) / (1 + I0 / I); }

}  // namespace

TEST(PaperConstants, ReadsValuesSeQuotedNotesAndComments) {
  const auto p = WriteTemp("c.csv",
                           "# comment\nname,value,se,law,source,note\n"
                           "a,1.5,0.25,lawA,\"Eq. (1), Fig. 2\",\"note, with comma\"\n"
                           "# another\nb,-3e-2,,lawB,Fig. 3,\n");
  const auto c = ReadPaperConstants(p);
  ASSERT_EQ(c.constants.size(), 2u);
  EXPECT_DOUBLE_EQ(c.Value("a"), 1.5);
  ASSERT_TRUE(c.Get("a").se.has_value());
  EXPECT_DOUBLE_EQ(*c.Get("a").se, 0.25);
  EXPECT_EQ(c.Get("a").source, "Eq. (1), Fig. 2");
  EXPECT_EQ(c.Get("a").note, "note, with comma");
  EXPECT_DOUBLE_EQ(c.Value("b"), -0.03);
  EXPECT_FALSE(c.Get("b").se.has_value());
  EXPECT_EQ(c.Find("zz"), nullptr);
  EXPECT_THROW(c.Get("zz"), std::out_of_range);
  fs::remove(p);
}

TEST(PaperConstants, BadFilesNameLineAndColumn) {
  const auto p = WriteTemp("bad.csv", "name,value,se,law,source\nx,abc,,l,s\n");
  try {
    ReadPaperConstants(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p + ":2"), std::string::npos) << m;
    EXPECT_NE(m.find("'value'"), std::string::npos) << m;
  }
  const auto q = WriteTemp("bad2.csv", "name,value,law,source\nx,1,l,s\n");
  EXPECT_THROW(ReadPaperConstants(q), std::runtime_error);  // no se column
  const auto r = WriteTemp("bad3.csv", "name,value,se,law,source\nx,1,0,l,s\n");
  EXPECT_THROW(ReadPaperConstants(r), std::runtime_error);  // se must be > 0
  const auto d = WriteTemp("bad4.csv", "name,value,se,law,source\nx,1,,l,s\nx,2,,l,s\n");
  EXPECT_THROW(ReadPaperConstants(d), std::runtime_error);  // duplicate
  EXPECT_THROW(ReadPaperConstants("/nonexistent/constants.csv"), std::runtime_error);
  for (const auto& f : {p, q, r, d}) fs::remove(f);
}

TEST(PaperConstants, ShippedFileHasEveryFittedParameterWithItsSource) {
  const auto c = ReadPaperConstants(DefaultPaperConstantsPath());
  for (const char* n : {"mu0", "mu2", "I0", "b", "I1", "phi0", "bphi", "cphi", "alphac"}) {
    const auto* k = c.Find(n);
    ASSERT_NE(k, nullptr) << n;
    EXPECT_TRUE(k->se.has_value()) << n << ": the paper gives an SE for every core constant";
    EXPECT_FALSE(k->source.empty()) << n;
  }
  for (const char* n : {"qs_a", "qs_s", "aA", "I1_text", "sqrtK_text", "I_qs", "K_fig"})
    EXPECT_NE(c.Find(n), nullptr) << n;
  const auto s = ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath()));
  EXPECT_LT(s.Get("I").min, s.Get("I").max);
  EXPECT_THROW(s.Get("nope"), std::out_of_range);
}

TEST(PaperAudit, ChecksOnTheShippedConstantsMatchIndependentFormulas) {
  const auto c = ReadPaperConstants(DefaultPaperConstantsPath());
  const auto s = ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath()));
  const auto audit = AuditPaper(c, s);
  const double mu0 = c.Value("mu0"), mu2 = c.Value("mu2"), I0 = c.Value("I0");
  const double b = c.Value("b"), I1 = c.Value("I1"), Iq = c.Value("I_qs"), K = c.Value("K_fig");

  const auto* m = audit.Find("mud_at_Iqs_vs_qs_a");
  ASSERT_NE(m, nullptr);
  const double mud = MuD(mu0, mu2, I0, Iq);
  EXPECT_NEAR(m->computed, mud, 1e-12);
  EXPECT_NEAR(*m->quoted, c.Value("qs_a"), 1e-15);
  EXPECT_NEAR(*m->diff, mud - c.Value("qs_a"), 1e-12);
  // Propagated SE by hand: partial derivatives of mu_d, independent SEs.
  const double x = 1 + I0 / Iq;
  const double d0 = 1 - 1 / x, d2 = 1 / x, dI = -(mu2 - mu0) / (Iq * x * x);
  const double se = std::sqrt(std::pow(d0 * *c.Get("mu0").se, 2) + std::pow(d2 * *c.Get("mu2").se, 2) +
                              std::pow(dI * *c.Get("I0").se, 2));
  ASSERT_TRUE(m->computed_se.has_value());
  EXPECT_NEAR(*m->computed_se, se, 1e-6 * se);
  EXPECT_NEAR(*m->z, (mud - c.Value("qs_a")) / se, 1e-5);

  const auto* i1 = audit.Find("I1_text_vs_fit");
  ASSERT_NE(i1, nullptr);
  EXPECT_NEAR(*i1->diff, I1 - c.Value("I1_text"), 1e-15);

  const auto* r = audit.Find("sqrtK_over_I1");
  ASSERT_NE(r, nullptr);
  EXPECT_NEAR(r->computed, std::sqrt(K) / I1, 1e-12);
  EXPECT_NEAR(*r->quoted, c.Value("sqrtK_text") / c.Value("I1_text"), 1e-12);

  const auto* w = audit.Find("W_max");
  ASSERT_NE(w, nullptr);
  EXPECT_NEAR(w->computed, s.Get("C").max * std::sqrt(s.Get("K").max) / s.Get("I").min, 1e-9);
  EXPECT_NEAR(*w->quoted, s.Get("W").max, 1e-12);

  const auto* sa = audit.Find("qs_slope_asymptotic");
  ASSERT_NE(sa, nullptr);
  EXPECT_NEAR(sa->computed, mud * b * std::sqrt(K) / I1, 1e-12);
  EXPECT_NEAR(*sa->quoted, c.Value("qs_s"), 1e-15);
  const auto* se_ = audit.Find("qs_slope_exact");
  ASSERT_NE(se_, nullptr);
  EXPECT_NEAR(se_->computed, mud * b * std::sqrt(K) / (Iq + I1), 1e-12);
  const auto* rel = audit.Find("qs_relative_slope");
  ASSERT_NE(rel, nullptr);
  EXPECT_NEAR(*rel->quoted, c.Value("qs_s") / c.Value("qs_a"), 1e-12);

  const std::string rep = audit.Report();
  for (const auto& ch : audit.checks) EXPECT_NE(rep.find(ch.title), std::string::npos) << ch.id;
}

TEST(PaperAudit, ConsistentMadeUpConstantsGiveZeroMismatch) {
  // Constants built to agree with each other: the audit must then report
  // (near) zero differences, so a wrong formula cannot hide behind the paper's
  // real mismatches.
  const double mu0 = 0.3, mu2 = 0.9, I0 = 0.05, Iq = 0.01, K = 4e-4, I1 = 0.02, b = 0.5;
  const double qs_a = MuD(mu0, mu2, I0, Iq);
  const double qs_s = qs_a * b * std::sqrt(K) / (Iq + I1);
  char buf[2048];
  std::snprintf(buf, sizeof buf,
                "name,value,se,law,source\nmu0,%.17g,0.001,l,s\nmu2,%.17g,0.01,l,s\n"
                "I0,%.17g,0.01,l,s\nb,%.17g,0.01,l,s\nI1,%.17g,0.001,l,s\nqs_a,%.17g,,l,s\n"
                "qs_s,%.17g,,l,s\nI1_text,%.17g,,l,s\nsqrtK_text,%.17g,,l,s\nI_qs,%.17g,,l,s\n"
                "K_fig,%.17g,,l,s\nphi0,0.8,0.001,l,s\nbphi,0.4,0.001,l,s\ncphi,0.01,0.001,l,s\n",
                mu0, mu2, I0, b, I1, qs_a, qs_s, I1, std::sqrt(K), Iq, K);
  const auto cp = WriteTemp("consistent.csv", buf);
  const auto sp = WriteTemp("sampling.csv",
                            "name,min,max,source\nI,0.01,0.5,s\nC,0,5,s\nK,1e-5,4e-4,s\nW,0,10,s\n");
  const auto audit = AuditPaper(ReadPaperConstants(cp), ReadPaperSampling(sp));
  for (const char* id : {"mud_at_Iqs_vs_qs_a", "I1_text_vs_fit", "sqrtK_text", "sqrtK_over_I1",
                         "qs_slope_exact", "qs_relative_slope", "W_max"}) {
    const auto* ch = audit.Find(id);
    ASSERT_NE(ch, nullptr) << id;
    ASSERT_TRUE(ch->diff.has_value()) << id;
    EXPECT_NEAR(*ch->rel_diff, 0.0, 1e-9) << id;
  }
  // The asymptotic slope differs from the exact one by the factor (Iq + I1)/I1.
  const auto* sa = audit.Find("qs_slope_asymptotic");
  EXPECT_NEAR(*sa->rel_diff, (Iq + I1) / I1 - 1, 1e-9);
  fs::remove(cp);
  fs::remove(sp);
}
