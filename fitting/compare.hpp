#pragma once
// Comparison of fitted constants with the paper's: one row per parameter with
// fitted +- SE, 95% CI, paper +- SE, difference, z = difference / combined SE
// and a verdict; plus each fit's n and chi2/dof and the data provenance.
// Rendered as Markdown, CSV and JSON (the JSON shape is a documented contract,
// see fitting/DATASETS.md).
//
//   auto table = granrheo::fitting::Compare(fits, paper, {});
//   std::cout << table.Markdown();
//   granrheo::fitting::WriteComparisonFiles(table, "out/");

#include <optional>
#include <string>
#include <vector>

#include "fitting/fit.hpp"
#include "fitting/paper.hpp"

namespace granrheo::fitting {

// One fit as the pipeline ran it.
struct LawFit {
  std::string law;           // "mu_d", "mu", "mu_joint", "phi", "F0", "quasi_static",
                             // "acceleration", "kappa_C2", ...
  std::string param_suffix;  // appended to parameter names in the table ("_C2" for kappa)
  std::vector<std::string> fixed;  // parameters held fixed (not listed again)
  FitSummary summary;
  std::vector<std::string> notes;  // how the points were selected
};

// What to do when the paper quotes a value without a standard error.
enum class MissingPaperSe {
  kNoVerdict,   // default: z = null, verdict "no paper SE"
  kTreatAsZero  // z = difference / fitted SE
};

struct ComparisonOptions {
  double agree_z = 2.0;    // |z| <= agree_z: "agrees"
  double tension_z = 3.0;  // |z| <= tension_z: "tension"; beyond: "disagrees"
  MissingPaperSe missing_paper_se = MissingPaperSe::kNoVerdict;
};

struct ParameterComparison {
  std::string name;  // e.g. mu0, kappa_C2
  std::string law;
  std::optional<double> value, se, ci_low, ci_high;
  std::string ci_method;  // "profile" or "student-t"
  std::optional<double> paper, paper_se;
  std::string paper_source;
  std::optional<double> diff, z;
  std::string verdict;  // agrees | tension | disagrees | no paper value | no paper SE |
                        // not identifiable | at bound | not converged
  int n = 0;            // the fit's points
  std::optional<double> chi2_dof;
};

struct FitRecord {
  std::string law;
  int n = 0, p = 0;
  std::optional<double> chi2_dof;  // null when n <= p
  bool converged = false, identifiable = false;
  std::string provenance;
  std::vector<std::string> warnings;  // from the fit (bounds, identifiability, ...)
  std::vector<std::string> notes;     // how the points were selected
};

struct ComparisonTable {
  std::vector<ParameterComparison> parameters;
  std::vector<FitRecord> fits;
  std::string provenance;  // the data
  std::string paper_path;
  std::vector<std::string> notes;  // dataset-level selection notes (pipeline)

  std::string Markdown() const;
  std::string Csv() const;
  std::string Json() const;
};

// Verdict for a z value under the thresholds (|z| <= agree_z "agrees", ...).
std::string VerdictForZ(double z, const ComparisonOptions& options = {});

ComparisonTable Compare(const std::vector<LawFit>& fits, const PaperConstants& paper,
                        const ComparisonOptions& options, const std::string& provenance = "");

// Writes content to path via a temporary file in the same directory and a
// rename, so a reader never sees a partial file. Throws std::runtime_error.
void WriteFileAtomically(const std::string& path, const std::string& content);

// DIR/comparison.md, DIR/comparison.csv, DIR/comparison.json (DIR created if
// needed). Throws std::runtime_error.
void WriteComparisonFiles(const ComparisonTable& table, const std::string& dir);

}  // namespace granrheo::fitting
