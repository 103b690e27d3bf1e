#include "fitting/reference_check.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "common/format.hpp"
#include "fitting/statistics.hpp"

namespace granrheo::fitting {

namespace {

// The columns that name one case; a run and its reference must agree on all.
// Not `strain`: it is the averaging window the run measured, which starts
// where the steady-state detection put it and so moves with the trajectory
// (on another processor 3.00 against 4.51 for one case). Both windows
// estimate the same steady mean.
const std::vector<std::string>& KeyColumns() {
  static const std::vector<std::string> k = {"I", "C", "K", "seed", "grains"};
  return k;
}

bool Same(double a, double b) { return a == b || std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }

bool SameCase(const Dataset& a, std::size_t i, const Dataset& b, std::size_t j) {
  for (const auto& k : KeyColumns())
    if (!Same(a.Column(k)[i], b.Column(k)[j])) return false;
  return true;
}

std::string CaseName(const Dataset& d, std::size_t r) {
  std::ostringstream o;
  o << "I = " << d.Column("I")[r] << ", C = " << d.Column("C")[r] << ", K = " << d.Column("K")[r]
    << ", seed = " << d.Column("seed")[r] << ", grains = " << d.Column("grains")[r]
    << ", strain = " << d.Column("strain")[r];
  return o.str();
}

void Require(const Dataset& d, const std::string& what, const std::vector<std::string>& columns) {
  for (const auto& c : columns)
    if (!d.HasColumn(c)) throw std::invalid_argument(what + " has no column '" + c + "'");
}

// z with its sign always shown (%+.2f): format:: has no signed form.
std::string SignedZ(double z) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.2f", z);
  return b;
}

}  // namespace

bool ReferenceCheckOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  if (columns.empty()) return fail("columns: none given");
  if (!(family_alpha > 0 && family_alpha < 1))
    return fail("family_alpha: must be in (0, 1), got " + format::Sig(family_alpha));
  return true;
}

bool ReferenceCheck::Passed() const {
  if (!unmatched.empty() || comparisons.empty()) return false;
  for (const auto& c : comparisons)
    if (!c.pass) return false;
  return true;
}

std::string ReferenceCheck::Markdown() const {
  std::ostringstream o;
  int failed = 0;
  for (const auto& c : comparisons) failed += !c.pass;
  o << "## Check against the reference\n\n"
    << "Each run's mean against the committed reference run of the same case, z = (x - x_ref) / sqrt(se^2 + "
       "se_ref^2); the band |z| <= "
    << format::Sig(z_max, 3) << " is Bonferroni over the " << comparisons.size()
    << " comparisons (fitting/reference_check.hpp). Verdict: **"
    << (Passed() ? "passed" : "FAILED") << "** (" << failed << " outside the band, " << unmatched.size()
    << " unmatched).\n\n"
    << "| I | C | K | seed | column | value | SE | reference | reference SE | z | in band |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : comparisons)
    o << "| " << format::Sig(c.I) << " | " << format::Sig(c.C) << " | " << format::Sig(c.K) << " | " << c.seed
      << " | " << c.column << " | " << format::Sig(c.value) << " | " << format::Sig(c.se, 2) << " | "
      << format::Sig(c.reference) << " | " << format::Sig(c.reference_se, 2) << " | " << SignedZ(c.z) << " | "
      << (c.pass ? "yes" : "**no**") << " |\n";
  for (const auto& u : unmatched) o << "\n- unmatched: " << u;
  if (!unmatched.empty()) o << "\n";
  return o.str();
}

ReferenceCheck CheckAgainstReference(const Dataset& runs, const Dataset& reference,
                                     const ReferenceCheckOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw std::invalid_argument("reference check: " + why);
  std::vector<std::string> needed = KeyColumns();
  needed.push_back("strain");  // named in the messages
  for (const auto& c : options.columns) {
    needed.push_back(c);
    needed.push_back(c + "_se");
  }
  Require(runs, "the runs", needed);
  Require(reference, "the reference", needed);

  ReferenceCheck check;
  std::vector<bool> used(reference.rows(), false);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t r = 0; r < runs.rows(); ++r) {
    std::size_t match = reference.rows();
    for (std::size_t q = 0; q < reference.rows() && match == reference.rows(); ++q)
      if (!used[q] && SameCase(runs, r, reference, q)) match = q;
    if (match == reference.rows()) {
      check.unmatched.push_back("run " + CaseName(runs, r) + " has no reference case");
      continue;
    }
    used[match] = true;
    pairs.emplace_back(r, match);
  }
  for (std::size_t q = 0; q < reference.rows(); ++q)
    if (!used[q]) check.unmatched.push_back("reference case " + CaseName(reference, q) + " was not run");

  const std::size_t m = pairs.size() * options.columns.size();
  check.z_max = m > 0 ? NormalQuantile(1 - options.family_alpha / (2.0 * m)) : 0;
  for (const auto& [r, q] : pairs)
    for (const auto& col : options.columns) {
      ReferenceComparison c;
      c.I = runs.Column("I")[r];
      c.C = runs.Column("C")[r];
      c.K = runs.Column("K")[r];
      c.seed = static_cast<std::uint64_t>(runs.Column("seed")[r]);
      c.column = col;
      c.value = runs.Column(col)[r];
      c.se = runs.Column(col + "_se")[r];
      c.reference = reference.Column(col)[q];
      c.reference_se = reference.Column(col + "_se")[q];
      const double combined = std::sqrt(c.se * c.se + c.reference_se * c.reference_se);
      const double diff = c.value - c.reference;
      c.z = diff == 0 ? 0 : combined > 0 ? diff / combined : INFINITY;
      c.pass = std::isfinite(c.z) && std::abs(c.z) <= check.z_max;
      check.comparisons.push_back(c);
    }
  return check;
}

}  // namespace granrheo::fitting
