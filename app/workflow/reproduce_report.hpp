#pragma once
// The report of `granrheo reproduce`: DIR/report.md, a self-contained
// DIR/report.html (figures embedded as base64 PNG) and DIR/figures/ with each
// figure's gnuplot data and script, so a user can re-render or restyle them.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/workflow/report_figures.hpp"
#include "fitting/compare.hpp"
#include "fitting/dataset.hpp"

namespace granrheo::workflow {

struct ReportInput {
  std::string profile;           // profile name or "custom"
  std::string plan_path, plan_text, identifies;
  // SE methods the run files record (blocking.se_method), e.g. "spectral".
  std::string se_methods;
  int grains = 0;
  double strain = 0;
  std::string seeds;
  std::string command_line;
  double sweep_seconds = 0, fit_seconds = 0, total_seconds = 0;
  std::vector<std::string> run_notes;  // failed cases, missing run files, ...
  std::optional<fitting::ComparisonTable> table;  // unset: the fit did not run
  std::string fit_error;                          // why, when unset
  const fitting::Dataset* data = nullptr;         // the runs' rows (may be empty)
  std::optional<double> figure_K;                 // K of the figures (default: most rows)
  std::filesystem::path snapshot_dir;             // the runs' snapshots (Fig. 4d), e.g. DIR/runs/snapshots
  std::string reference_check;                    // Markdown of --check-reference ("" when not asked)
  std::string identity_check;                     // Markdown of the mu = beta F check ("" when not run)
};

// Writes figures/*.dat and *.gp, renders them with gnuplot (GRANRHEO_GNUPLOT
// or `gnuplot` in PATH; a missing gnuplot is named in the report, not fatal),
// then report.md and report.html: the summary from the verdicts, the
// constants, the captioned figures, then the details collapsed; paths
// relative to DIR or to data/, none of this machine's. Returns the figures'
// fate. Throws std::runtime_error when a file cannot be written.
std::vector<FigureResult> WriteReport(const std::filesystem::path& dir, const ReportInput& in);

// The report's own Markdown to one self-contained page (report_html.cpp):
// headings, pipe tables, lists, paragraphs, code blocks, *em*, **strong**,
// `code`, [links](url), <details>/<summary> lines passed through. An image
// "![t](figures/x.png)" is embedded from `base` as a data: URI in a
// <figure>, captioned by the paragraph after it when that starts "**Fig".
std::string MarkdownToHtml(const std::string& markdown, const std::filesystem::path& base);

std::string Base64(const std::string& bytes);

}  // namespace granrheo::workflow
