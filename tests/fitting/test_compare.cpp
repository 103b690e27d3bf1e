// Comparison table: z and verdict thresholds, missing-SE handling, the three
// renderings, and the JSON contract (parsed back with a small checker here).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <variant>

#include <gsl/gsl_cdf.h>

#include "fitting/compare.hpp"

namespace fs = std::filesystem;
using namespace granrheo::fitting;

namespace {

// ---- a minimal JSON reader, enough to check the contract ----
struct Json;
using JsonPtr = std::shared_ptr<Json>;
struct Json {
  enum Kind { kNull, kBool, kNum, kStr, kArr, kObj } kind = kNull;
  bool b = false;
  double num = 0;
  std::string str;
  std::vector<JsonPtr> arr;
  std::map<std::string, JsonPtr> obj;
  std::vector<std::string> keys;  // in order
};

class Parser {
 public:
  explicit Parser(const std::string& s) : s_(s) {}
  JsonPtr Parse() {
    auto v = Value();
    Ws();
    if (i_ != s_.size()) throw std::runtime_error("trailing characters at " + std::to_string(i_));
    return v;
  }

 private:
  void Ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void Expect(char c) {
    Ws();
    if (i_ >= s_.size() || s_[i_] != c)
      throw std::runtime_error(std::string("expected '") + c + "' at " + std::to_string(i_));
    ++i_;
  }
  std::string Str() {
    Expect('"');
    std::string o;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        ++i_;
        const char e = s_[i_];
        if (e == 'n') o += '\n';
        else if (e == 't') o += '\t';
        else if (e == 'r') o += '\r';
        else if (e == 'u') { o += '?'; i_ += 4; }
        else o += e;
        ++i_;
      } else {
        o += s_[i_++];
      }
    }
    Expect('"');
    return o;
  }
  JsonPtr Value() {
    Ws();
    auto v = std::make_shared<Json>();
    if (i_ >= s_.size()) throw std::runtime_error("unexpected end");
    const char c = s_[i_];
    if (c == '{') {
      v->kind = Json::kObj;
      ++i_;
      Ws();
      if (s_[i_] == '}') { ++i_; return v; }
      for (;;) {
        const std::string k = Str();
        Expect(':');
        if (v->obj.count(k)) throw std::runtime_error("duplicate key " + k);
        v->obj[k] = Value();
        v->keys.push_back(k);
        Ws();
        if (s_[i_] == ',') { ++i_; continue; }
        Expect('}');
        return v;
      }
    }
    if (c == '[') {
      v->kind = Json::kArr;
      ++i_;
      Ws();
      if (s_[i_] == ']') { ++i_; return v; }
      for (;;) {
        v->arr.push_back(Value());
        Ws();
        if (s_[i_] == ',') { ++i_; continue; }
        Expect(']');
        return v;
      }
    }
    if (c == '"') { v->kind = Json::kStr; v->str = Str(); return v; }
    if (s_.compare(i_, 4, "null") == 0) { i_ += 4; return v; }
    if (s_.compare(i_, 4, "true") == 0) { i_ += 4; v->kind = Json::kBool; v->b = true; return v; }
    if (s_.compare(i_, 5, "false") == 0) { i_ += 5; v->kind = Json::kBool; return v; }
    std::size_t used = 0;
    v->num = std::stod(s_.substr(i_), &used);  // throws on garbage (e.g. nan)
    const std::string tok = s_.substr(i_, used);
    if (tok.find_first_of("nNiI") != std::string::npos) throw std::runtime_error("not JSON: " + tok);
    v->kind = Json::kNum;
    i_ += used;
    return v;
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

ParameterEstimate Est(const std::string& name, double value, double se,
                      IntervalMethod m = IntervalMethod::kProfileLikelihood) {
  ParameterEstimate e;
  e.name = name;
  e.value = value;
  e.se = se;
  // Normal-quantile interval (dof infinite), so the side SE is se itself.
  e.ci_low = e.t_low = value - 1.959963984540054 * se;
  e.ci_high = e.t_high = value + 1.959963984540054 * se;
  e.ci_method = m;
  return e;
}

LawFit MakeFit(const std::string& law, std::vector<ParameterEstimate> ps, int n = 10) {
  LawFit f;
  f.law = law;
  f.summary.n = n;
  f.summary.p = static_cast<int>(ps.size());
  f.summary.chi2 = 1.7 * (n - f.summary.p);
  f.summary.chi2_dof = 1.7;
  f.summary.converged = true;
  f.summary.identifiable = true;
  f.summary.parameters = std::move(ps);
  f.summary.provenance = "test data";
  return f;
}

PaperConstants Paper() {
  PaperConstants p;
  p.path = "made-up-paper.csv";
  p.constants = {{"x", 1.0, 0.3, "L", "Eq. 1", ""},
                 {"y", 2.0, std::nullopt, "L", "Fig. 2", ""},
                 {"k", 5.0, 0.4, "L", "Eq. 3", ""}};
  return p;
}

const ParameterComparison& Row(const ComparisonTable& t, const std::string& name) {
  for (const auto& r : t.parameters)
    if (r.name == name) return r;
  throw std::runtime_error("no row " + name);
}

}  // namespace

TEST(Compare, VerdictThresholds) {
  EXPECT_EQ(VerdictForZ(0.0, 2, 3), "agrees");
  EXPECT_EQ(VerdictForZ(2.0, 2, 3), "agrees");
  EXPECT_EQ(VerdictForZ(-2.0, 2, 3), "agrees");
  EXPECT_EQ(VerdictForZ(2.0001, 2, 3), "tension");
  EXPECT_EQ(VerdictForZ(-3.0, 2, 3), "tension");
  EXPECT_EQ(VerdictForZ(3.0001, 2, 3), "disagrees");
  EXPECT_EQ(VerdictForZ(-40, 2, 3), "disagrees");
  EXPECT_EQ(VerdictForZ(NAN, 2, 3), "not identifiable");
  EXPECT_EQ(VerdictForZ(1.2, 1, 1.5), "tension");
  EXPECT_EQ(VerdictForZ(1.6, 1, 1.5), "disagrees");
}

TEST(Compare, VerdictFollowsThePrintedInterval) {
  // The I0 case: a skewed profile interval [0.01, 0.9] around 0.45 with a
  // small linearised SE. The paper's 0.03 lies inside the printed CI, so
  // with no paper SE the verdict must be "agrees" (the old SE-based z said
  // "disagrees", z = 5.2).
  auto e = Est("y", 0.45, 0.08);
  e.ci_low = 0.01;
  e.ci_high = 0.9;
  ComparisonOptions zero;
  zero.missing_paper_se = MissingPaperSe::kTreatAsZero;
  PaperConstants p = Paper();
  p.constants[1].value = 0.03;
  EXPECT_EQ(Row(Compare({MakeFit("L", {e})}, p, zero), "y").verdict, "agrees");
  // Just outside the low end: beyond the 95% interval, within 99.7%.
  p.constants[1].value = 0.005;
  EXPECT_EQ(Row(Compare({MakeFit("L", {e})}, p, zero), "y").verdict, "tension");
  // An interval open on the paper's side: z from the Student-t side (an
  // open end is no evidence of agreement, and never gives z = 0); JSON
  // writes the open end as null.
  e.t_high = 0.45 + 1.959963984540054 * 0.08;
  e.ci_high = INFINITY;
  e.ci_high_open = true;
  p.constants[1].value = 50;
  const auto t = Compare({MakeFit("L", {e})}, p, zero);
  EXPECT_EQ(Row(t, "y").verdict, "disagrees");
  EXPECT_TRUE(Row(t, "y").z_from_student_t);
  EXPECT_NEAR(*Row(t, "y").z, (0.45 - 50) / 0.08, 1e-6);
  p.constants[1].value = 0.5;  // within the t side: agrees, with a real z
  EXPECT_EQ(Row(Compare({MakeFit("L", {e})}, p, zero), "y").verdict, "agrees");
  EXPECT_NEAR(*Row(Compare({MakeFit("L", {e})}, p, zero), "y").z, -0.05 / 0.08, 1e-6);
  // Neither side finite: no z at all, never z = 0.
  auto open = e;
  open.t_high = INFINITY;
  const auto t_open = Compare({MakeFit("L", {open})}, p, zero);
  const auto& r_open = Row(t_open, "y");
  EXPECT_FALSE(r_open.z.has_value());
  EXPECT_EQ(r_open.verdict, "not identifiable");
  EXPECT_TRUE(Row(t, "y").ci_high_open);
  EXPECT_NE(t.Markdown().find("[0.01, ∞] profile open above"), std::string::npos) << t.Markdown();
  const JsonPtr j = Parser(t.Json()).Parse();
  const auto& row = j->obj["parameters"]->arr[0]->obj;
  EXPECT_DOUBLE_EQ(row.at("ci95")->arr[0]->num, 0.01);
  EXPECT_EQ(row.at("ci95")->arr[1]->kind, Json::kNull);
  EXPECT_TRUE(row.at("ci_high_open")->b);
  EXPECT_FALSE(row.at("ci_low_open")->b);
  // With t quantiles: 4 dof widen the agreement band (t_4 = 2.776).
  auto f = Est("x", 1.0 + 2.5 * 0.3, 0.3);  // paper x = 1 +- 0.3: z = 2.5/sqrt(2) = 1.77
  f.dof = 4;
  f.ci_low = f.value - 2.776445105 * 0.3;
  f.ci_high = f.value + 2.776445105 * 0.3;
  const auto r = Row(Compare({MakeFit("L", {f})}, Paper(), {}), "x");
  // z is the normal deviate of t = 1.768's tail on 4 dof (P(T_4 > 1.768) = 0.0759).
  const double t4 = 0.75 / std::sqrt(0.09 + 0.09);
  EXPECT_NEAR(*r.z, gsl_cdf_ugaussian_Qinv(gsl_cdf_tdist_Q(t4, 4)), 1e-9);
  EXPECT_NEAR(*r.z, 1.433, 1e-3);
  EXPECT_EQ(r.verdict, "agrees");
  // One dof: t = 10.6 is well inside t_1's 95% quantile 12.7; z = 1.88.
  f.dof = 1;
  f.ci_low = f.value - 12.7062047 * 0.3;
  f.ci_high = f.value + 12.7062047 * 0.3;
  f.value = 1.0 + 10.6 * std::sqrt(std::pow(12.7062047 * 0.3 / 12.7062047, 2) + 0.09);
  f.ci_low = f.value - 12.7062047 * 0.3;
  const auto r1 = Row(Compare({MakeFit("L", {f})}, Paper(), {}), "x");
  EXPECT_NEAR(*r1.z, 1.882, 2e-3);
  EXPECT_EQ(r1.verdict, "agrees");
}

TEST(Compare, ImplausibleChiSquareMarksTheFitAndItsParametersAsMisfit) {
  // alphac "agreed" at chi2/dof = 4100. A weighted fit with chi2 far beyond
  // its dof is a misfit in the table, the JSON (fit and every parameter),
  // and its large residuals are listed with their source lines. The misfit
  // never replaces a parameter's own verdict (it hid b, I1 and alphac
  // agreeing with the paper in the quick reference).
  auto f = MakeFit("L", {Est("x", 1.05, 0.1), Est("y", 2.1, 0.1), Est("none", 3, 0.1)}, 5);
  f.summary.weighted = true;
  f.summary.chi2 = 4100.0 * 4;
  f.summary.chi2_dof = 4100;
  f.summary.s2 = 4100;
  f.summary.residuals = {120, -3, 2, -60, 0.5};
  f.data.y = {1, 2, 3, 4, 5};
  f.data.sigma = {0.1, 0.1, 0.1, 0.1, 0.1};
  f.data.source = {"a.csv:2", "a.csv:3", "a.csv:4", "b.csv:2", "b.csv:3"};
  const auto t = Compare({f}, Paper(), {});
  // Every parameter of the law, also those without a paper SE or value.
  for (const char* name : {"x", "y", "none"}) {
    EXPECT_NE(Row(t, name).verdict, "misfit") << name;
    EXPECT_TRUE(Row(t, name).misfit) << name;
  }
  EXPECT_EQ(Row(t, "x").verdict, "agrees");  // 1.05 +- 0.1 (scaled) against 1 +- 0.3
  EXPECT_EQ(Row(t, "y").verdict, "no paper SE");
  EXPECT_EQ(Row(t, "none").verdict, "no paper value");
  EXPECT_NE(t.Markdown().find("agrees (law misfits)"), std::string::npos) << t.Markdown();
  ASSERT_EQ(t.fits[0].outliers.size(), 2u);
  EXPECT_EQ(t.fits[0].outliers[0], "a.csv:2: residual +120 sigma");
  EXPECT_EQ(t.fits[0].outliers[1], "b.csv:2: residual -60 sigma");
  JsonPtr root = Parser(t.Json()).Parse();
  EXPECT_TRUE(root->obj["fits"]->arr[0]->obj["misfit"]->b);
  EXPECT_TRUE(root->obj["parameters"]->arr[0]->obj["misfit"]->b);
  EXPECT_NE(t.Markdown().find("MISFIT"), std::string::npos);
  // A plausible chi2 on the same dof is no misfit (p = 0.15 for chi2 = 3.76 on 2).
  f.summary.chi2 = 3.76;
  f.summary.chi2_dof = 0.94;
  f.summary.residuals = {1, -1, 1, -1, 0.5};
  EXPECT_EQ(Row(Compare({f}, Paper(), {}), "x").verdict, "agrees");
  EXPECT_EQ(Row(Compare({f}, Paper(), {}), "y").verdict, "no paper SE");
  // Unweighted fits have no chi2 test.
  f.summary.weighted = false;
  f.summary.chi2 = 1e6;
  EXPECT_FALSE(Compare({f}, Paper(), {}).fits[0].misfit);
}

TEST(Compare, OutputsRecordHowTheyWereMade) {
  auto e = Est("x", 0.81213, 0.00001);
  e.ci_low = 0.812121;
  e.ci_high = 0.812139;
  e.start = 0.8;
  e.lower = 0;
  e.dof = 7;
  auto f = MakeFit("L", {e, Est("k", 5.2, 0.3)}, 10);
  f.summary.s2 = 1.7;
  f.summary.covariance = Eigen::MatrixXd::Identity(2, 2) * 0.01;
  f.summary.covariance(0, 1) = f.summary.covariance(1, 0) = 0.005;
  f.summary.correlation = Eigen::MatrixXd::Identity(2, 2);
  f.summary.correlation(0, 1) = f.summary.correlation(1, 0) = 0.5;
  auto t = Compare({f}, Paper(), {}, "prov");
  t.settings = {{"granrheo_version", "0.1.0"}, {"mode", "staged"}, {"loss", "huber"}};
  // Never a collapsed interval: enough digits for the ends to differ.
  EXPECT_NE(t.Markdown().find("[0.81212, 0.81214]"), std::string::npos) << t.Markdown();
  JsonPtr root = Parser(t.Json()).Parse();
  EXPECT_EQ(root->obj["settings"]->obj["mode"]->str, "staged");
  EXPECT_EQ(root->obj["settings"]->obj["loss"]->str, "huber");
  const auto& fit = root->obj["fits"]->arr[0]->obj;
  for (const char* k : {"s2", "dof", "chi2", "aic", "bic", "covariance", "correlation", "parameters"})
    EXPECT_TRUE(fit.count(k)) << k;
  EXPECT_DOUBLE_EQ(fit.at("s2")->num, 1.7);
  EXPECT_DOUBLE_EQ(fit.at("dof")->num, 8);
  // lmfit's AIC/BIC: n ln(chi2/n) + 2p, + ln(n) p.
  EXPECT_NEAR(fit.at("aic")->num, 10 * std::log(1.7 * 8 / 10) + 4, 1e-9);
  EXPECT_NEAR(fit.at("bic")->num, 10 * std::log(1.7 * 8 / 10) + std::log(10.0) * 2, 1e-9);
  EXPECT_DOUBLE_EQ(fit.at("covariance")->arr[0]->arr[1]->num, 0.005);
  const auto& x = root->obj["parameters"]->arr[0]->obj;
  EXPECT_DOUBLE_EQ(x.at("start")->num, 0.8);
  EXPECT_DOUBLE_EQ(x.at("bounds")->arr[0]->num, 0);
  EXPECT_EQ(x.at("bounds")->arr[1]->kind, Json::kNull);
  EXPECT_DOUBLE_EQ(x.at("dof")->num, 7);
  const std::string cov = t.CovarianceCsv();
  EXPECT_NE(cov.find("L,x,k,0.005,0.5\n"), std::string::npos) << cov;
}

TEST(Compare, ZUsesTheCombinedStandardError) {
  // x: fitted 1.8 +- 0.4 vs paper 1.0 +- 0.3: z = 0.8/0.5 = 1.6.
  const auto t = Compare({MakeFit("L", {Est("x", 1.8, 0.4)})}, Paper(), {}, "prov");
  const auto& r = Row(t, "x");
  ASSERT_TRUE(r.z.has_value());
  EXPECT_NEAR(*r.diff, 0.8, 1e-12);
  EXPECT_NEAR(*r.z, 0.8 / std::sqrt(0.4 * 0.4 + 0.3 * 0.3), 1e-9);
  EXPECT_EQ(r.verdict, "agrees");
  // 2.35 +- 0.4: z = 1.35/0.5 = 2.7 -> tension; 2.6: 3.2 -> disagrees.
  EXPECT_EQ(Row(Compare({MakeFit("L", {Est("x", 2.35, 0.4)})}, Paper(), {}), "x").verdict, "tension");
  EXPECT_EQ(Row(Compare({MakeFit("L", {Est("x", 2.6, 0.4)})}, Paper(), {}), "x").verdict, "disagrees");
  EXPECT_EQ(Row(Compare({MakeFit("L", {Est("x", -0.6, 0.4)})}, Paper(), {}), "x").verdict, "disagrees");
}

TEST(Compare, MissingNumbersGetNamedVerdictsNotSilentZ) {
  auto bound = Est("k", 5.1, 0.1);
  bound.at_bound = true;
  const auto t = Compare(
      {MakeFit("L", {Est("y", 2.5, 0.1), Est("unknown", 3.0, 0.1), Est("x", 1.0, NAN), bound})},
      Paper(), {});
  EXPECT_EQ(Row(t, "y").verdict, "no paper SE");
  EXPECT_FALSE(Row(t, "y").z.has_value());
  EXPECT_NEAR(*Row(t, "y").diff, 0.5, 1e-12);
  EXPECT_EQ(Row(t, "unknown").verdict, "no paper value");
  EXPECT_FALSE(Row(t, "unknown").paper.has_value());
  EXPECT_EQ(Row(t, "x").verdict, "not identifiable");
  EXPECT_FALSE(Row(t, "x").z.has_value());
  EXPECT_FALSE(Row(t, "x").value.has_value()) << "no silent number";
  EXPECT_FALSE(Row(t, "x").diff.has_value());
  EXPECT_TRUE(Row(t, "k").value.has_value()) << "an estimate at a bound is still shown";
  EXPECT_EQ(Row(t, "k").verdict, "at bound");
  EXPECT_FALSE(Row(t, "k").z.has_value());

  ComparisonOptions zero;
  zero.missing_paper_se = MissingPaperSe::kTreatAsZero;
  const auto t2 = Compare({MakeFit("L", {Est("y", 2.5, 0.1)})}, Paper(), zero);
  EXPECT_NEAR(*Row(t2, "y").z, 5.0, 1e-9);
  EXPECT_EQ(Row(t2, "y").verdict, "disagrees");

  auto unid = MakeFit("L", {Est("x", 1.1, 0.1)});
  unid.summary.identifiable = false;
  EXPECT_EQ(Row(Compare({unid}, Paper(), {}), "x").verdict, "not identifiable");
  EXPECT_FALSE(Row(Compare({unid}, Paper(), {}), "x").value.has_value());
  auto nc = MakeFit("L", {Est("x", 1.1, 0.1)});
  nc.summary.converged = false;
  EXPECT_EQ(Row(Compare({nc}, Paper(), {}), "x").verdict, "not converged");
}

TEST(Compare, SuffixAndFixedParameters) {
  auto f = MakeFit("kappa_C5", {Est("kappa", 0.2, 0.01), Est("F0", 2.0, 0.0)});
  f.param_suffix = "_C5";
  f.fixed = {"F0"};
  const auto t = Compare({f}, Paper(), {});
  ASSERT_EQ(t.parameters.size(), 1u);
  EXPECT_EQ(t.parameters[0].name, "kappa_C5");
  EXPECT_EQ(t.parameters[0].law, "kappa_C5");
}

TEST(Compare, MarkdownAndCsvCarryPaperValuesFitsAndProvenance) {
  const auto t = Compare({MakeFit("L", {Est("x", 1.8, 0.4), Est("y", 2.5, 0.1)}, 12)}, Paper(), {},
                         "runs.csv (csv, 12 rows)");
  const std::string md = t.Markdown();
  EXPECT_NE(md.find("| L | x | 1.8 ± 0.4 |"), std::string::npos) << md;
  EXPECT_NE(md.find("1 ± 0.3"), std::string::npos) << md;  // paper beside fitted
  EXPECT_NE(md.find("agrees"), std::string::npos);
  EXPECT_NE(md.find("no paper SE"), std::string::npos);
  EXPECT_NE(md.find("| L | 12 | 2 | 1.7 | n/a | yes | yes | test data |"), std::string::npos) << md;
  EXPECT_NE(md.find("runs.csv (csv, 12 rows)"), std::string::npos);
  const std::string csv = t.Csv();
  std::istringstream in(csv);
  std::string line;
  std::vector<std::string> data;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') data.push_back(line);
  ASSERT_EQ(data.size(), 3u);  // header + 2 rows
  EXPECT_EQ(data[0].rfind("name,law,value,se,ci_low,ci_high,ci_method,paper,paper_se,diff,z,verdict",
                          0), 0u);
  EXPECT_EQ(data[1].rfind("x,L,1.8,0.4,", 0), 0u) << data[1];
  // One header line, no comment above it: pandas.read_csv reads it as is.
  EXPECT_EQ(csv.find('#'), std::string::npos);
}

TEST(Compare, JsonFollowsTheContract) {
  auto bound = Est("k", 5.1, 0.1, IntervalMethod::kStudentT);
  bound.at_bound = true;
  auto f1 = MakeFit("L", {Est("x", 1.8, 0.4), Est("y", 2.5, 0.1)}, 12);
  f1.summary.warnings = {"a \"quoted\" warning\nwith newline"};
  auto f2 = MakeFit("M", {bound, Est("nan", NAN, NAN)}, 2);  // n == p: chi2/dof null
  const auto t = Compare({f1, f2}, Paper(), {}, "prov \\ with backslash");
  const std::string text = t.Json();
  JsonPtr root;
  ASSERT_NO_THROW(root = Parser(text).Parse()) << text;
  ASSERT_EQ(root->kind, Json::kObj);
  ASSERT_TRUE(root->obj.count("parameters"));
  ASSERT_TRUE(root->obj.count("fits"));
  const auto& ps = root->obj["parameters"]->arr;
  ASSERT_EQ(ps.size(), 4u);
  for (const auto& p : ps) {
    ASSERT_EQ(p->kind, Json::kObj);
    for (const char* k : {"name", "value", "se", "ci95", "paper", "paper_se", "z", "verdict", "law"})
      EXPECT_TRUE(p->obj.count(k)) << k;
    EXPECT_EQ(p->obj["name"]->kind, Json::kStr);
    EXPECT_EQ(p->obj["verdict"]->kind, Json::kStr);
    const auto ci = p->obj["ci95"];
    EXPECT_TRUE(ci->kind == Json::kNull || (ci->kind == Json::kArr && ci->arr.size() == 2));
  }
  const auto& x = ps[0]->obj;
  EXPECT_EQ(x.at("name")->str, "x");
  EXPECT_EQ(x.at("law")->str, "L");
  EXPECT_DOUBLE_EQ(x.at("value")->num, 1.8);
  EXPECT_DOUBLE_EQ(x.at("se")->num, 0.4);
  EXPECT_DOUBLE_EQ(x.at("ci95")->arr[0]->num, 1.8 - 1.959963984540054 * 0.4);
  EXPECT_DOUBLE_EQ(x.at("ci95")->arr[1]->num, 1.8 + 1.959963984540054 * 0.4);
  EXPECT_DOUBLE_EQ(x.at("paper")->num, 1.0);
  EXPECT_DOUBLE_EQ(x.at("paper_se")->num, 0.3);
  EXPECT_NEAR(x.at("z")->num, 1.6, 1e-9);
  EXPECT_EQ(x.at("verdict")->str, "agrees");
  // Missing numbers are null, never a number.
  const auto& y = ps[1]->obj;
  EXPECT_EQ(y.at("paper_se")->kind, Json::kNull);
  EXPECT_EQ(y.at("z")->kind, Json::kNull);
  const auto& k = ps[2]->obj;
  EXPECT_EQ(k.at("verdict")->str, "at bound");
  EXPECT_EQ(k.at("z")->kind, Json::kNull);
  const auto& nn = ps[3]->obj;
  EXPECT_EQ(nn.at("value")->kind, Json::kNull);
  EXPECT_EQ(nn.at("se")->kind, Json::kNull);
  EXPECT_EQ(nn.at("ci95")->kind, Json::kNull);
  EXPECT_EQ(nn.at("paper")->kind, Json::kNull);

  const auto& fits = root->obj["fits"]->arr;
  ASSERT_EQ(fits.size(), 2u);
  for (const auto& f : fits)
    for (const char* key : {"law", "n", "chi2_dof"}) EXPECT_TRUE(f->obj.count(key)) << key;
  EXPECT_EQ(fits[0]->obj["law"]->str, "L");
  EXPECT_DOUBLE_EQ(fits[0]->obj["n"]->num, 12);
  EXPECT_DOUBLE_EQ(fits[0]->obj["chi2_dof"]->num, 1.7);
  EXPECT_EQ(fits[0]->obj["warnings"]->arr[0]->str, "a \"quoted\" warning\nwith newline");
  EXPECT_EQ(fits[1]->obj["chi2_dof"]->kind, Json::kNull);
  EXPECT_EQ(root->obj["provenance"]->str, "prov \\ with backslash");
}

TEST(Compare, FilesAreWrittenCompletelyAndWithoutTemporaries) {
  const fs::path dir = fs::temp_directory_path() /
                        ("granrheo_compare_test_out_" + std::to_string(::getpid())) / "nested";
  fs::remove_all(dir.parent_path());
  const auto t = Compare({MakeFit("L", {Est("x", 1.8, 0.4)})}, Paper(), {}, "prov");
  WriteComparisonFiles(t, dir.string());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(slurp(dir / "comparison.md"), t.Markdown());
  EXPECT_EQ(slurp(dir / "comparison.csv"), t.Csv());
  EXPECT_EQ(slurp(dir / "comparison.json"), t.Json());
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++n;
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
  }
  EXPECT_EQ(n, 5);  // comparison.{md,csv,json}, covariance.csv, residuals.csv
  // An output "directory" that is a file: error, not a partial write.
  const fs::path file = dir / "comparison.md";
  EXPECT_THROW(WriteComparisonFiles(t, (file / "sub").string()), std::runtime_error);
  fs::remove_all(dir.parent_path());
}

TEST(Compare, HolmAdjustsThePValuesOfEveryConstantWithAZ) {
  // Three constants with two-sided p = 0.01, 0.04, 0.03 (z from the normal
  // quantile, paper SE 0 so z = diff/SE). Holm: sorted 0.01, 0.03, 0.04 ->
  // 3 x 0.01 = 0.03, max(0.03, 2 x 0.03) = 0.06, max(0.06, 0.04) = 0.06.
  ComparisonOptions zero;
  zero.missing_paper_se = MissingPaperSe::kTreatAsZero;
  PaperConstants p;
  p.path = "p.csv";
  p.constants = {{"a", 0, std::nullopt, "L", "", ""}, {"b", 0, std::nullopt, "L", "", ""},
                 {"c", 0, std::nullopt, "L", "", ""}};
  const double za = gsl_cdf_ugaussian_Qinv(0.005), zb = gsl_cdf_ugaussian_Qinv(0.02),
               zc = gsl_cdf_ugaussian_Qinv(0.015);
  const auto t = Compare({MakeFit("L", {Est("a", za, 1), Est("b", zb, 1), Est("c", zc, 1)})}, p, zero);
  EXPECT_NEAR(*Row(t, "a").p_value, 0.01, 1e-9);
  EXPECT_NEAR(*Row(t, "a").p_holm, 0.03, 1e-9);
  EXPECT_NEAR(*Row(t, "c").p_holm, 0.06, 1e-9);
  EXPECT_NEAR(*Row(t, "b").p_holm, 0.06, 1e-9);
  EXPECT_EQ(Row(t, "a").verdict, "tension");       // raw p = 0.01
  EXPECT_EQ(Row(t, "a").verdict_holm, "tension");  // 0.03
  EXPECT_EQ(Row(t, "b").verdict, "tension");       // raw p = 0.04
  EXPECT_EQ(Row(t, "b").verdict_holm, "agrees");   // 0.06
  EXPECT_EQ(t.joint.k, 3);
  EXPECT_NEAR(t.joint.expected_non_agree, 0.15, 1e-12);
  EXPECT_NEAR(t.joint.p_any_non_agree, 1 - std::pow(0.95, 3), 1e-12);
  // Independent constants: T is the sum of z^2.
  EXPECT_NEAR(*t.joint.chi2, za * za + zb * zb + zc * zc, 1e-9);
  EXPECT_NEAR(*t.joint.p, gsl_cdf_chisq_Q(za * za + zb * zb + zc * zc, 3), 1e-12);
  EXPECT_NE(t.Markdown().find("Joint test of the 3 constants"), std::string::npos);
}

TEST(Compare, JointTestCarriesTheStagedCrossCovariance) {
  // Upstream fit U: u = 1.2 +- 0.1 against the paper's 1 +- 0.05. Staged
  // fit D: d = 2.3 with conditional-plus-propagated variance 0.04, staged on
  // u with J = dd/du = 1.5, so cov(d, u) = J var(u) = 0.015. Paper d = 2 +- 0.1.
  PaperConstants p;
  p.path = "p.csv";
  p.constants = {{"u", 1.0, 0.05, "U", "", ""}, {"d", 2.0, 0.1, "D", "", ""}};
  LawFit up = MakeFit("U", {Est("u", 1.2, 0.1)});
  up.summary.covariance = Eigen::MatrixXd::Constant(1, 1, 0.01);
  LawFit down = MakeFit("D", {Est("d", 2.3, 0.2)});
  down.summary.covariance = Eigen::MatrixXd::Constant(1, 1, 0.04);
  down.upstream_law = "U";
  down.upstream_names = {"u"};
  down.upstream_jacobian = Eigen::MatrixXd::Constant(1, 1, 1.5);
  down.upstream_covariance = Eigen::MatrixXd::Constant(1, 1, 0.01);
  const auto t = Compare({up, down}, p, {});
  // M = [[0.01 + 0.0025, 0.015], [0.015, 0.04 + 0.01]], d = (0.2, 0.3).
  const double m11 = 0.0125, m12 = 0.015, m22 = 0.05, det = m11 * m22 - m12 * m12;
  const double T = (m22 * 0.04 - 2 * m12 * 0.06 + m11 * 0.09) / det;
  ASSERT_TRUE(t.joint.chi2.has_value()) << t.joint.verdict;
  EXPECT_NEAR(*t.joint.chi2, T, 1e-9);
  // Without the cross term it would be the sum of squares, which differs.
  EXPECT_GT(std::fabs(T - (0.04 / m11 + 0.09 / m22)), 0.5);
  EXPECT_EQ(t.joint.k, 2);
}
