#pragma once
// The report's renderings of the comparison table: the summary a reader sees
// first (generated from the verdicts), the constants table with compact
// cells (long explanations as notes below it), and the fit diagnostics for
// a collapsed section. fitting's own comparison.md is left as it is; these
// print its numbers alike (tests/app/workflow/test_report_markdown.cpp).

#include <optional>
#include <string>
#include <vector>

#include "fitting/compare.hpp"

namespace granrheo::workflow {

// What the summary says beside the verdicts: the size of the runs against
// the paper's design, and what the other sections found.
struct SummaryFacts {
  std::size_t runs = 0;
  int grains = 0;          // 0: not planned
  double strain = 0;       // 0: not planned
  std::string seeds;
  int paper_grains = 0;    // the paper's design (data/plans/full.plan), 0: unknown
  double paper_strain = 0;
  std::string paper_design;  // where those come from, e.g. "data/plans/full.plan"
  int short_window = 0;      // rows flagged short_window
  std::vector<std::string> not_identified;  // constants, as the Not identified section lists them
};

// "## Summary" and a paragraph or two: how many constants agree, are in
// tension or disagree, which, and the reasons their rows carry (the law
// misfits, the law describes the points, the runs' size); the joint test;
// the constants without a paper SE or value. `table` null: the fit did not run.
std::string SummaryMarkdown(const fitting::ComparisonTable* table, const std::string& fit_error,
                            const SummaryFacts& facts);

// "## Fitted constants vs Macaulay & Rognon": one row per constant (the
// numbers as comparison.md prints them), footnote marks for the flags, the
// notes and the joint test below.
std::string ConstantsMarkdown(const fitting::ComparisonTable& t);

// Law adequacy, each fit (numbers in the table, its points, warnings and
// notes listed below it), residuals beyond the outlier limit, selection
// notes, how verdicts are made, settings and data. No heading of its own.
std::string DiagnosticsMarkdown(const fitting::ComparisonTable& t);

// "a, b and c" ("" for none).
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace granrheo::workflow
