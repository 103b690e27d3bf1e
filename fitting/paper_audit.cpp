#include "fitting/paper_audit.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <utility>

namespace granrheo::fitting {
namespace {

using Values = std::map<std::string, double>;

std::string F(double v, const char* fmt = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

double MuD(double mu0, double mu2, double I0, double I) { return mu0 + (mu2 - mu0) / (1 + I0 / I); }

// First-order SE of f(values) from the paper SEs of `names` (independent).
std::optional<double> Propagate(const std::function<double(const Values&)>& f, const Values& v,
                                const PaperConstants& paper, const std::vector<std::string>& names) {
  double var = 0;
  bool any = false;
  for (const auto& n : names) {
    const auto& c = paper.Get(n);
    if (!c.se) continue;
    any = true;
    const double h = 1e-6 * std::max(std::fabs(c.value), 1e-12);
    Values up = v, dn = v;
    up[n] += h;
    dn[n] -= h;
    const double d = (f(up) - f(dn)) / (2 * h);
    var += d * d * *c.se * *c.se;
  }
  if (!any) return std::nullopt;
  return std::sqrt(var);
}

void Finish(AuditCheck& c) {
  if (!c.quoted) return;
  c.diff = c.computed - *c.quoted;
  if (*c.quoted != 0) c.rel_diff = *c.diff / *c.quoted;
  if (c.computed_se && *c.computed_se > 0) c.z = *c.diff / *c.computed_se;
}

}  // namespace

const AuditCheck* PaperAudit::Find(const std::string& id) const {
  for (const auto& c : checks)
    if (c.id == id) return &c;
  return nullptr;
}

namespace {

// What every check reads, looked up before any check runs: a constant
// missing from the files throws std::out_of_range up front.
struct AuditInputs {
  const PaperConstants& paper;
  Values v;
  double Iq, K;  // the lowest I of Fig. 2b, the K of the figures
  const PaperRange &rI, &rC, &rK, &rW;
};

AuditInputs ReadAuditInputs(const PaperConstants& paper, const PaperSampling& sampling) {
  Values v;
  for (const char* n : {"mu0", "mu2", "I0", "b", "I1", "qs_a", "qs_s", "I1_text", "sqrtK_text",
                        "I_qs", "K_fig", "phi0", "bphi", "cphi"})
    v[n] = paper.Value(n);
  const double Iq = v["I_qs"], K = v["K_fig"];
  // A braced list is evaluated left to right: the first missing of I, C, K, W is named.
  return {paper, std::move(v), Iq, K, sampling.Get("I"), sampling.Get("C"), sampling.Get("K"),
          sampling.Get("W")};
}

// 1. Eq. (eq:mud) at the lowest I vs the C = 0 intercept of Fig. 2b.
AuditCheck CheckMudAtLowestI(const AuditInputs& in) {
  const Values& v = in.v;
  const double Iq = in.Iq;
  auto f = [&](const Values& x) { return MuD(x.at("mu0"), x.at("mu2"), x.at("I0"), Iq); };
  AuditCheck c;
  c.id = "mud_at_Iqs_vs_qs_a";
  c.title = "mu_d(I = " + F(Iq) + ") from Eq. (eq:mud) vs the C = 0 intercept of Fig. 2b";
  c.formula = "mu0 + (mu2 - mu0)/(1 + I0/I)";
  c.computed = f(v);
  c.computed_se = Propagate(f, v, in.paper, {"mu0", "mu2", "I0"});
  c.quoted = v.at("qs_a");
  c.quoted_source = in.paper.Get("qs_a").source;
  Finish(c);
  const double I0_agree = Iq * ((v.at("mu2") - v.at("mu0")) / (v.at("qs_a") - v.at("mu0")) - 1);
  c.details.push_back("I0 that makes mu_d(" + F(Iq) + ") = " + F(v.at("qs_a")) + ": " + F(I0_agree) +
                      " (" + F(I0_agree / v.at("I0"), "%.3g") + " x the paper's I0 = " + F(v.at("I0")) +
                      ")");
  for (double factor : {10.0, 0.1}) {
    Values x = v;
    x["I0"] *= factor;
    c.details.push_back("factor-" + F(factor) + " typo, I0 = " + F(x["I0"]) +
                        ": mu_d(" + F(Iq) + ") = " + F(f(x)) + " (vs " + F(v.at("qs_a")) + ")");
  }
  {
    Values x = v;
    x["I0"] += 2 * *in.paper.Get("I0").se;
    c.details.push_back("I0 + 2 SE = " + F(x["I0"]) + ": mu_d(" + F(Iq) + ") = " + F(f(x)));
  }
  c.details.push_back("mu0 (the I -> 0 limit of Eq. (eq:mud)) = " + F(v.at("mu0")) +
                      ": Fig. 2b's intercept " + F(v.at("qs_a")) + " lies between mu0 and mu_d(" +
                      F(Iq) + ")");
  const double I_at = v.at("I0") / ((v.at("mu2") - v.at("mu0")) / (v.at("qs_a") - v.at("mu0")) - 1);
  c.details.push_back("I at which Eq. (eq:mud) gives " + F(v.at("qs_a")) + ": " + F(I_at) +
                      " (below the paper's lowest I = " + F(in.rI.min) + ")");
  return c;
}

// 2. I1 in the text vs the fitted I1.
AuditCheck CheckI1Text(const AuditInputs& in) {
  AuditCheck c;
  c.id = "I1_text_vs_fit";
  c.title = "I1 quoted in the text vs I1 of the Eq. (eq:g) fit";
  c.formula = "I1 (Eq. (eq:g) fit)";
  c.computed = in.v.at("I1");
  c.computed_se = in.paper.Get("I1").se;
  c.quoted = in.v.at("I1_text");
  c.quoted_source = in.paper.Get("I1_text").source;
  Finish(c);
  return c;
}

// 3. K^1/2 in the text vs sqrt(K) at the figure's K.
AuditCheck CheckSqrtKText(const AuditInputs& in) {
  AuditCheck c;
  c.id = "sqrtK_text";
  c.title = "K^1/2 quoted in the text vs sqrt(K) at K = " + F(in.K);
  c.formula = "sqrt(K)";
  c.computed = std::sqrt(in.K);
  c.quoted = in.v.at("sqrtK_text");
  c.quoted_source = in.paper.Get("sqrtK_text").source;
  Finish(c);
  return c;
}

// 4. K^1/2/I1 "of the order of unity".
AuditCheck CheckSqrtKOverI1(const AuditInputs& in) {
  const Values& v = in.v;
  const double K = in.K;
  auto f = [&](const Values& x) { return std::sqrt(K) / x.at("I1"); };
  AuditCheck c;
  c.id = "sqrtK_over_I1";
  c.title = "K^1/2/I1 at K = " + F(K) + " (text: 'of the order of unity') vs the text's own numbers";
  c.formula = "sqrt(K)/I1";
  c.computed = f(v);
  c.computed_se = Propagate(f, v, in.paper, {"I1"});
  c.quoted = v.at("sqrtK_text") / v.at("I1_text");
  c.quoted_source = "ratio of the text's K^1/2 = " + F(v.at("sqrtK_text")) + " and I1 = " +
                    F(v.at("I1_text"));
  Finish(c);
  c.details.push_back("distance from unity: the ratio is " + F(c.computed, "%.3f") + " = 1/" +
                      F(1 / c.computed, "%.2f") + ", so at the transition I = I1, W = " +
                      F(c.computed, "%.2f") + " C rather than W = C (the text's C = W line)");
  return c;
}

// 5. W range.
AuditCheck CheckWMax(const AuditInputs& in) {
  AuditCheck c;
  c.id = "W_max";
  c.title = "largest W = C_max sqrt(K_max)/I_min vs the text's W range";
  c.formula = "C_max sqrt(K_max)/I_min";
  c.computed = in.rC.max * std::sqrt(in.rK.max) / in.rI.min;
  c.quoted = in.rW.max;
  c.quoted_source = in.rW.source;
  Finish(c);
  return c;
}

// 6. Fig. 2b slope vs Eq. (eq:gC) (and the exact Eq. (eq:g) at I_qs).
double SlopeAsymptotic(const Values& x, double Iq, double K) {
  return MuD(x.at("mu0"), x.at("mu2"), x.at("I0"), Iq) * x.at("b") * std::sqrt(K) / x.at("I1");
}

double SlopeExact(const Values& x, double Iq, double K) {
  // d mu/dC at fixed I, K: mu_d(I) b sqrt(K)/(I + I1), from W/(1 + I1/I) = C sqrt(K)/(I + I1).
  return MuD(x.at("mu0"), x.at("mu2"), x.at("I0"), Iq) * x.at("b") * std::sqrt(K) /
         (Iq + x.at("I1"));
}

// A slope d mu/dC at the quasi-static I, from `slope`, against Fig. 2b's
// qs_s, its SE propagated from the five constants it reads.
AuditCheck SlopeCheck(const AuditInputs& in, const char* id, const std::string& title, const char* formula,
                      double (*slope)(const Values&, double, double)) {
  auto f = [&](const Values& x) { return slope(x, in.Iq, in.K); };
  AuditCheck c;
  c.id = id;
  c.title = title;
  c.formula = formula;
  c.computed = f(in.v);
  c.computed_se = Propagate(f, in.v, in.paper, {"mu0", "mu2", "I0", "b", "I1"});
  c.quoted = in.v.at("qs_s");
  c.quoted_source = in.paper.Get("qs_s").source;
  Finish(c);
  return c;
}

AuditCheck CheckSlopeAsymptotic(const AuditInputs& in) {
  const Values& v = in.v;
  AuditCheck c = SlopeCheck(in, "qs_slope_asymptotic",
                            "slope d mu/dC at I = " + F(in.Iq) + ": Eq. (eq:gC) g(I << I1) times mu_d vs Fig. 2b",
                            "mu_d(I) b sqrt(K)/I1", SlopeAsymptotic);
  c.details.push_back("g slope alone, b sqrt(K)/I1 = " + F(v.at("b") * std::sqrt(in.K) / v.at("I1")));
  return c;
}

AuditCheck CheckSlopeExact(const AuditInputs& in) {
  const Values& v = in.v;
  AuditCheck c = SlopeCheck(in, "qs_slope_exact",
                            "slope d mu/dC at I = " + F(in.Iq) + ": exact Eq. (eq:musplit, eq:g) vs Fig. 2b",
                            "mu_d(I) b sqrt(K)/(I + I1)", SlopeExact);
  const double b_needed = v.at("qs_s") / (v.at("qs_a") * std::sqrt(in.K) / (in.Iq + v.at("I1")));
  c.details.push_back("b that reproduces Fig. 2b's slope/intercept ratio with this I1: " +
                      F(b_needed) + " (paper b = " + F(v.at("b")) + ")");
  return c;
}

AuditCheck CheckRelativeSlope(const AuditInputs& in) {
  const Values& v = in.v;
  const double Iq = in.Iq, K = in.K;
  auto f = [&](const Values& x) { return x.at("b") * std::sqrt(K) / (Iq + x.at("I1")); };
  AuditCheck c;
  c.id = "qs_relative_slope";
  c.title = "relative slope (1/mu) d mu/dC at I = " + F(Iq) + ": law vs Fig. 2b's s/a";
  c.formula = "b sqrt(K)/(I + I1)";
  c.computed = f(v);
  c.computed_se = Propagate(f, v, in.paper, {"b", "I1"});
  c.quoted = v.at("qs_s") / v.at("qs_a");
  c.quoted_source = "Fig. 2b: " + F(v.at("qs_s")) + "/" + F(v.at("qs_a"));
  Finish(c);
  c.details.push_back("asymptotic form b sqrt(K)/I1 = " + F(v.at("b") * std::sqrt(K) / v.at("I1")));
  return c;
}

// 8. Dilatancy law stays physical over the sampled range.
AuditCheck CheckPhiCorner(const AuditInputs& in) {
  AuditCheck c;
  c.id = "phi_corner";
  c.title = "phi at the sampling corner (I_max, C_max) from Eq. (eq:phid)";
  c.formula = "(phi0 - bphi I_max)(1 - cphi C_max)";
  const PaperRange &rI = in.rI, &rC = in.rC;
  auto f = [&](const Values& x) {
    return (x.at("phi0") - x.at("bphi") * rI.max) * (1 - x.at("cphi") * rC.max);
  };
  c.computed = f(in.v);
  c.computed_se = Propagate(f, in.v, in.paper, {"phi0", "bphi", "cphi"});
  c.details.push_back(std::string("within (0,1): ") +
                      (c.computed > 0 && c.computed < 1 ? "yes" : "NO"));
  return c;
}

}  // namespace

// Read the constants, then each check in the report's order.
PaperAudit AuditPaper(const PaperConstants& paper, const PaperSampling& sampling) {
  const AuditInputs in = ReadAuditInputs(paper, sampling);
  using Check = AuditCheck (*)(const AuditInputs&);
  constexpr Check kChecks[] = {CheckMudAtLowestI, CheckI1Text,     CheckSqrtKText,
                               CheckSqrtKOverI1,  CheckWMax,       CheckSlopeAsymptotic,
                               CheckSlopeExact,   CheckRelativeSlope, CheckPhiCorner};
  PaperAudit audit;
  for (const Check check : kChecks) audit.checks.push_back(check(in));
  return audit;
}

std::string PaperAudit::Report() const {
  std::ostringstream o;
  o << "Paper audit: cross-checks of Macaulay & Rognon's own constants\n"
       "(computed SE: first-order propagation of the paper's SEs, taken as independent;\n"
       " quoted values carry no SE, so z = difference / computed SE)\n\n";
  int k = 0;
  for (const auto& c : checks) {
    o << "[" << ++k << "] " << c.title << "\n";
    o << "    computed  " << F(c.computed);
    if (c.computed_se) o << " +- " << F(*c.computed_se);
    o << "   = " << c.formula << "\n";
    if (c.quoted) {
      o << "    quoted    " << F(*c.quoted) << "   (" << c.quoted_source << ")\n";
      o << "    mismatch  " << F(*c.diff, "%+.4g");
      if (c.rel_diff) o << " (" << F(100 * *c.rel_diff, "%+.1f") << "%)";
      if (c.z) o << ", z = " << F(*c.z, "%+.2f");
      o << "\n";
    }
    for (const auto& d : c.details) o << "    - " << d << "\n";
    o << "\n";
  }
  return o.str();
}

}  // namespace granrheo::fitting
