#include "app/workflow/report_tables.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "common/format.hpp"

namespace gf = granrheo::fitting;

namespace granrheo::workflow {

namespace {

using format::Sig;

// The numbers as fitting's comparison.md prints them (4 significant digits,
// signed differences and z), so that both read the same.
std::string Num(const std::optional<double>& v, int digits = 4) { return v ? Sig(*v, digits) : "n/a"; }

std::string SignedNum(const std::optional<double>& v, const char* fmt) {
  if (!v) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, fmt, *v);
  return b;
}

// A table cell: no pipes or newlines.
std::string Cell(std::string s) {
  for (auto& c : s)
    if (c == '|' || c == '\n') c = ' ';
  return s;
}

// "[a, b]" with enough digits that the ends differ, ∞ for open ends.
std::string Interval(const gf::ParameterComparison& r) {
  if (!((r.ci_low || r.ci_low_open) && (r.ci_high || r.ci_high_open))) return "n/a";
  for (int prec = 4; prec <= 17; ++prec) {
    const std::string lo = r.ci_low ? Num(r.ci_low, prec) : std::string("-∞");
    const std::string hi = r.ci_high ? Num(r.ci_high, prec) : std::string("∞");
    if (lo != hi || prec == 17) return "[" + lo + ", " + hi + "]";
  }
  return "n/a";
}

// The whole line of fitting's Markdown that starts with `prefix` ("" when
// none): its explanations are quoted, not written a second time here.
std::string LineOf(const std::string& md, const std::string& prefix) {
  std::istringstream in(md);
  for (std::string line; std::getline(in, line);)
    if (line.starts_with(prefix)) return line;
  return "";
}

bool HasZ(const gf::ParameterComparison& p) { return p.z.has_value() && !p.verdict_holm.empty(); }

const gf::FitRecord* FitOf(const gf::ComparisonTable& t, const std::string& law) {
  for (const auto& f : t.fits)
    if (f.law == law) return &f;
  return nullptr;
}

// ------------------------------------------------------------ the summary

// Constants with a z by verdict ("agrees", "tension", "disagrees"), in table order.
std::map<std::string, std::vector<std::string>> ByVerdict(const gf::ComparisonTable& t, bool holm) {
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& p : t.parameters)
    if (HasZ(p)) out[holm ? p.verdict_holm : p.verdict].push_back(p.name);
  return out;
}

// "5 agree (a, b), 1 is in tension (c) and 3 disagree (d, e, f)".
std::string CountsText(const std::map<std::string, std::vector<std::string>>& by) {
  std::vector<std::string> parts;
  const auto add = [&](const char* verdict, const char* one, const char* many) {
    const auto it = by.find(verdict);
    if (it == by.end() || it->second.empty()) return;
    const auto& v = it->second;
    parts.push_back("**" + std::to_string(v.size()) + " " + (v.size() == 1 ? one : many) + "** (" +
                    JoinNames(v) + ")");
  };
  add("agrees", "agrees", "agree");
  add("tension", "is in tension", "are in tension");
  add("disagrees", "disagrees", "disagree");
  return parts.empty() ? std::string("none has a verdict") : JoinNames(parts);
}

// Holm's reading where it differs, and the joint test: "; Holm's
// adjustment over the 9 reads I0 as tension, and the joint test of the 9
// disagrees (chi2 = 298 on 9 dof, p = 6.3e-59)."
std::string HolmAndJointText(const gf::ComparisonTable& t, int k) {
  std::vector<std::string> changed;
  for (const auto& p : t.parameters)
    if (HasZ(p) && p.verdict_holm != p.verdict)
      changed.push_back(p.name + (p.verdict_holm == "agrees"      ? " as agreeing"
                                  : p.verdict_holm == "tension" ? " as in tension"
                                                                : " as disagreeing"));
  std::ostringstream o;
  o << "; Holm's adjustment over the " << k << " "
    << (changed.empty() ? std::string("changes no verdict") : "reads " + JoinNames(changed));
  const gf::JointTest& j = t.joint;
  if (j.chi2 && j.p)
    o << ", and the joint test of the " << j.k << " " << (j.verdict == "tension" ? "is in tension" : j.verdict) << " (chi2 = " << Sig(*j.chi2, 3) << " on " << j.k
      << " dof, p = " << Sig(*j.p, 2) << ")";
  else if (!j.verdict.empty())
    o << "; joint test: " << j.verdict;
  o << ".";
  return o.str();
}

// Why the constants that do not agree differ, from their fits: grouped by
// law, the law either misfits our points or describes them.
std::string ReasonsText(const gf::ComparisonTable& t) {
  std::map<std::string, std::vector<std::string>> by_law;
  std::vector<std::string> order;
  for (const auto& p : t.parameters) {
    if (!HasZ(p) || p.verdict == "agrees") continue;
    if (!by_law.count(p.law)) order.push_back(p.law);
    by_law[p.law].push_back(p.name);
  }
  std::string o;
  for (const auto& law : order) {
    const gf::FitRecord* f = FitOf(t, law);
    const auto& names = by_law[law];
    o += " ";  // appends: GCC 12 warns falsely (-Wrestrict) on " " + std::string
    o += JoinNames(names);
    o += (names.size() == 1 ? " comes from `" : " come from `") + law + "`, ";
    if (f && f->misfit)
      o += "whose law misfits our points (chi2/dof = " + Num(f->chi2_dof) + ", p = " + Num(f->chi2_p, 2) + ").";
    else if (f && f->chi2_dof)
      o += "whose law describes our points (chi2/dof = " + Num(f->chi2_dof) + "): the measurements differ.";
    else
      o += "whose fit has no chi2 test.";
  }
  std::vector<std::string> agree_misfit;
  for (const auto& p : t.parameters)
    if (HasZ(p) && p.verdict == "agrees" && p.misfit) agree_misfit.push_back(p.name);
  if (!agree_misfit.empty()) {
    o += " ";
    o += JoinNames(agree_misfit);
    o += agree_misfit.size() == 1 ? " agrees although its law misfits" : " agree although their laws misfit";
    o += " (their z use the covariance scaled by chi2/dof).";
  }
  return o;
}

// The runs against the paper's design, when they are smaller or shorter.
std::string SizeText(const SummaryFacts& s) {
  std::ostringstream o;  // not string + string: GCC 12 warns falsely (-Wrestrict)
  const bool smaller = s.grains > 0 && s.paper_grains > 0 && s.grains < s.paper_grains;
  const bool shorter = s.strain > 0 && s.paper_strain > 0 && s.strain < s.paper_strain;
  if (smaller || shorter)
    o << " The runs are " << (smaller ? "smaller" : "") << (smaller && shorter ? " and " : "")
      << (shorter ? "shorter" : "") << " than the paper's (" << s.grains << " grains, strain window " << Sig(s.strain)
      << ", against " << s.paper_grains << " and " << Sig(s.paper_strain) << ": " << s.paper_design << ")"
      << (s.short_window > 0 ? ";" : ".");
  if (s.short_window > 0)
    o << (smaller || shorter ? " " : " Of the runs, ") << s.short_window << " of " << s.runs
      << " are flagged short_window (rough SEs).";
  return o.str();
}

// Constants quoted without an SE: is the paper's value inside our interval?
// And those the paper gives no value for.
std::string WithoutSeText(const gf::ComparisonTable& t) {
  std::vector<std::string> inside, outside, no_value;
  for (const auto& p : t.parameters) {
    if (p.verdict.starts_with("no paper value")) no_value.push_back(p.name);
    if (!p.verdict.starts_with("no paper SE") || !p.paper) continue;
    const bool in = (p.ci_low_open || (p.ci_low && *p.ci_low <= *p.paper)) &&
                    (p.ci_high_open || (p.ci_high && *p.paper <= *p.ci_high));
    (in ? inside : outside).push_back(p.name);
  }
  std::ostringstream o;
  if (!inside.empty() || !outside.empty()) {
    o << " Without a paper SE, the paper's value is ";
    if (!inside.empty()) o << "inside our " << Sig(100 * t.confidence, 4) << "% CI for " << JoinNames(inside);
    if (!inside.empty() && !outside.empty()) o << ", ";
    if (!outside.empty()) o << "outside it for " << JoinNames(outside);
    o << ".";
  }
  if (no_value.size() > 3)  // kappa per C: the first and the last
    o << " The paper gives no value for " << no_value.front() << " to " << no_value.back() << " (" << no_value.size()
      << " constants).";
  else if (!no_value.empty())
    o << " The paper gives no value for " << JoinNames(no_value) << ".";
  return o.str();
}

// --------------------------------------------------------- the diagnostics

// The reading of one law's adequacy, in a word or three (the legend below
// the table says what each means).
std::string Reading(const gf::FitRecord& f) {
  const gf::Adequacy& a = f.adequacy;
  if (!a.assessed) return "not assessed";
  if (f.misfit) return "misfit";
  if (a.scatter_computed && a.scatter_low > 0) return "scatter beyond the SEs";
  return "within the SEs";
}

std::string AdequacyMarkdown(const gf::ComparisonTable& t) {
  std::ostringstream o;
  o << "### Law adequacy\n\n| law | n | dof | chi2/dof | p | intrinsic scatter [95% CI] | reading |\n"
       "|---|---|---|---|---|---|---|\n";
  std::vector<std::string> unassessed;
  for (const auto& f : t.fits) {
    const gf::Adequacy& a = f.adequacy;
    std::string sc = "n/a";
    if (a.scatter_computed)
      sc = Num(100 * a.scatter, 2) + "% [" + Num(100 * a.scatter_low, 2) + ", " + (a.scatter_high_open ? ">" : "") +
           Num(100 * a.scatter_high, 2) + "]%";
    if (!a.assessed) unassessed.push_back(f.law + ": " + a.Text());
    o << "| " << Cell(f.law) << " | " << f.n << " | " << (f.n - f.p) << " | " << Num(f.chi2_dof) << " | "
      << (a.assessed ? Num(a.p, 2) : std::string("n/a")) << " | " << sc << " | " << Reading(f) << " |\n";
  }
  const std::string p = Sig(t.misfit_p);
  o << "\nReading: *misfit*, p < " << p << ": the law does not describe the points within their SEs, and its z "
       "use the covariance scaled by chi2/dof; *scatter beyond the SEs*: not a misfit at p = " << p
    << ", but the scatter's interval excludes 0; *within the SEs*: the law describes the points within their SEs.\n";
  if (!unassessed.empty()) {
    o << "\nNot assessed:\n\n";
    for (const auto& u : unassessed) o << "- " << u << "\n";
  }
  return o.str();
}

std::string JoinClauses(const std::vector<std::string>& v) {
  std::string w;
  for (const auto& s : v) w += (w.empty() ? "" : "; ") + s;
  return w;
}

// Each fit: its numbers in the table, its points, warnings and notes (whole
// sentences) in a list below.
std::string FitsMarkdown(const gf::ComparisonTable& t) {
  std::ostringstream o;
  o << "\n### Each fit\n\n| fit | n | p | chi2/dof | chi2 p-value | converged | identifiable |\n"
       "|---|---|---|---|---|---|---|\n";
  for (const auto& f : t.fits)
    o << "| " << Cell(f.law) << " | " << f.n << " | " << f.p << " | " << Num(f.chi2_dof) << " | "
      << (f.chi2_p ? Num(f.chi2_p, 2) + (f.misfit ? " MISFIT" : "") : std::string("n/a")) << " | "
      << (f.converged ? "yes" : "no") << " | " << (f.identifiable ? "yes" : "no") << " |\n";
  o << "\nThe points of each fit, its warnings and notes:\n\n";
  for (const auto& f : t.fits) {
    std::string data = f.provenance.empty() ? std::string("points not recorded") : f.provenance;
    if (data.starts_with(f.law + ": ")) data = data.substr(f.law.size() + 2);
    o << "- **" << f.law << "**: " << data;
    if (!f.warnings.empty()) o << ". Warnings: " << JoinClauses(f.warnings);
    if (!f.notes.empty()) o << ". Notes: " << JoinClauses(f.notes);
    o << "\n";
  }
  return o.str();
}

std::string ResidualsMarkdown(const gf::ComparisonTable& t) {
  bool any = false;
  for (const auto& f : t.fits) any = any || !f.outliers.empty();
  if (!any) return "";
  std::ostringstream o;
  o << "\n### Residuals beyond the outlier limit\n\nEvery point's residual, with its source: "
       "[residuals.csv](residuals.csv).\n\n";
  constexpr std::size_t kShown = 8;  // all of them are in comparison.json and residuals.csv
  for (const auto& f : t.fits) {
    for (std::size_t k = 0; k < f.outliers.size() && k < kShown; ++k) o << "- " << f.law << ": " << f.outliers[k] << "\n";
    if (f.outliers.size() > kShown) o << "- " << f.law << ": " << f.outliers.size() - kShown << " more (residuals.csv)\n";
  }
  return o.str();
}

// Selection notes, how verdicts are made, settings, data and paper files.
std::string ProvenanceMarkdown(const gf::ComparisonTable& t) {
  std::ostringstream o;
  if (!t.notes.empty()) {
    o << "\n### Notes\n\n";
    for (const auto& n : t.notes) o << "- " << n << "\n";
  }
  o << "\n### How the verdicts are made\n\n" << LineOf(t.Markdown(), "Verdict from the printed interval") << "\n\n";
  if (!t.settings.empty()) {
    o << "Settings:";
    for (const auto& [k, v] : t.settings) o << " " << k << "=" << v << ";";
    o << "\n\n";
  }
  o << "Data: " << (t.provenance.empty() ? "(not recorded)" : t.provenance) << "\n\n"
    << "Paper constants: " << t.paper_path << "\n";
  return o.str();
}

}  // namespace

std::string JoinNames(const std::vector<std::string>& names) {
  std::string o;
  for (std::size_t k = 0; k < names.size(); ++k)
    o += (k == 0 ? "" : k + 1 == names.size() ? " and " : ", ") + names[k];
  return o;
}

std::string SummaryMarkdown(const gf::ComparisonTable* t, const std::string& fit_error, const SummaryFacts& s) {
  std::ostringstream o;
  o << "## Summary\n\n";
  if (!t) return o.str() + "The fit did not run (" + fit_error + "): no constant is compared with the paper's." +
                 SizeText(s) + "\n\n";
  const auto by = ByVerdict(*t, false);
  int k = 0;
  for (const auto& [v, names] : by) k += static_cast<int>(names.size());
  if (k == 0) o << "No constant has a verdict against the paper (none has both a value and a paper SE).";
  else o << "Of the " << k << " constants the paper quotes with an SE, " << CountsText(by) << " with ours"
         << HolmAndJointText(*t, k);
  o << ReasonsText(*t) << SizeText(s) << WithoutSeText(*t) << " ";
  if (s.not_identified.empty()) o << "Every constant of the table was identified.";
  else o << s.not_identified.size() << " could not be identified (see *Not identified* below).";
  o << "\n\n";
  return o.str();
}

std::string ConstantsMarkdown(const gf::ComparisonTable& t) {
  std::ostringstream o;
  o << "## Fitted constants vs Macaulay & Rognon\n\n"
    << "| law | parameter | fitted ± SE | " << Sig(100 * t.confidence, 4)
    << "% CI | paper ± SE | difference | z | verdict | Holm |\n|---|---|---|---|---|---|---|---|---|\n";
  std::set<std::string> methods;
  bool misfit = false, t_side = false, open = false;
  for (const auto& r : t.parameters) {
    std::string ci = Interval(r);
    if (ci != "n/a" && r.ci_method != "profile") ci += " " + r.ci_method;
    if (r.ci_low_open) ci += " open below";
    if (r.ci_high_open) ci += " open above";
    const std::string pap = r.paper ? Num(r.paper) + " ± " + (r.paper_se ? Num(r.paper_se) : std::string("?")) : "n/a";
    o << "| " << Cell(r.law) << " | " << Cell(r.name) << " | " << Num(r.value) << " ± " << Num(r.se) << " | " << ci
      << " | " << pap << " | " << SignedNum(r.diff, "%+.3g") << " | " << SignedNum(r.z, "%+.2f")
      << (r.z_from_student_t ? " (t side)" : "") << " | " << r.verdict << (r.misfit ? " †" : "") << " | "
      << (r.verdict_holm.empty() ? "-" : r.verdict_holm) << " |\n";
    methods.insert(r.ci_method);
    misfit = misfit || r.misfit;
    t_side = t_side || r.z_from_student_t;
    open = open || r.ci_low_open || r.ci_high_open;
  }
  o << "\n";
  if (misfit)
    o << "- †: the law misfits its points (chi2 test p < " << Sig(t.misfit_p)
      << ", see the fit diagnostics below); its z use the covariance scaled by chi2/dof.\n";
  o << "- " << (methods.count("profile") ? "Intervals: profile likelihood, unless the cell names its method. " : "")
    << (open ? "∞: a profile end that did not close. " : "")
    << (t_side ? "(t side): the profile was open on the side facing the paper's value; z from the Student-t side. " : "")
    << "Holm: the verdict on Holm's step-down adjusted p over every constant with a z.\n"
    << "- " << LineOf(t.Markdown(), "Joint test of the") << "\n"
    << "- The paper's values: " << t.paper_path << "; every column (p-values, solver start and bounds) in "
    << "[comparison.csv](comparison.csv) and [comparison.json](comparison.json), the fits' covariances in "
    << "[covariance.csv](covariance.csv).\n\n";
  return o.str();
}

std::string DiagnosticsMarkdown(const gf::ComparisonTable& t) {
  return AdequacyMarkdown(t) + FitsMarkdown(t) + ResidualsMarkdown(t) + ProvenanceMarkdown(t);
}

}  // namespace granrheo::workflow
