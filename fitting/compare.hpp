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

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fitting/adequacy.hpp"
#include "fitting/fit.hpp"
#include "fitting/paper.hpp"

namespace granrheo::fitting {

// One fit as the pipeline ran it.
struct LawFit {
  std::string law;           // "mu_d", "mu", "mu_joint", "phi", "F0", "quasi_static",
                             // "acceleration", "kappa_C2", ...
  std::string param_suffix;  // appended to parameter names in the table ("_C2" for kappa)
  std::vector<std::string> fixed;  // parameters held fixed (not listed again)
  // Of those, the ones the user held (fit --fix): listed in the table at
  // their value, verdict "fixed (--fix)".
  std::map<std::string, double> user_fixed;
  FitSummary summary;
  std::vector<std::string> notes;  // how the points were selected
  LawData data;                    // the points fitted (residual files name their source)
  Adequacy adequacy;               // chi^2 test and intrinsic scatter (pipeline fills it)
  // --- staged fits (pipeline) ---
  // chi^2 with the upstream values held exact; summary.chi2 is then the one
  // that counts their uncertainty (fitting/staged_fit.hpp). NaN: not staged.
  double chi2_conditional = std::numeric_limits<double>::quiet_NaN();
  // The upstream fit whose values this one held: its law, its parameter
  // names (as the table spells them), J = d(theta)/d(upstream) and the
  // upstream covariance used; cov(theta, upstream) = J Sigma_u. Empty: none.
  std::string upstream_law;
  std::vector<std::string> upstream_names;
  Eigen::MatrixXd upstream_jacobian, upstream_covariance;
};

// What to do when the paper quotes a value without a standard error.
enum class MissingPaperSe {
  kNoVerdict,   // default: z = null, verdict "no paper SE"
  kTreatAsZero  // z = difference / fitted SE
};

// The verdict follows from the interval the table prints. With w the
// printed CI's half-width on the side facing the paper's value and q the
// interval's own quantile (t on its dof, at its confidence), the side's SE is
// w/q and t = (fitted - paper)/sqrt((w/q)^2 + paper_se^2); z is the normal
// deviate with the same tail probability. "agrees" when |t| <= q, i.e. |z| <=
// 1.96 (with paper_se = 0: the paper's value lies inside the printed CI),
// "tension" up to tension_confidence, beyond "disagrees". An open profile
// side (w = infinity) takes the Student-t side instead (z_from_student_t);
// no non-finite end gives a z.
// A fit whose chi^2 is implausible for its dof (weighted fits only:
// P(chi^2_dof >= chi^2) < misfit_p) is flagged misfit, in its record and its
// parameters' `misfit`; the verdicts stay the z ones (with the default scaled
// covariance, SEs already carry the law's excess scatter).
// Beside each verdict, a Holm-adjusted one over every constant with a z, and
// one joint test of all of them (ComparisonTable::joint).
struct ComparisonOptions {
  double tension_confidence = 0.997;
  double misfit_p = 0.001;
  double outlier_sigma = 4.0;  // residuals beyond this are listed per fit
  MissingPaperSe missing_paper_se = MissingPaperSe::kNoVerdict;
  bool IsValid(std::string* why) const;
};

struct ParameterComparison {
  std::string name;  // e.g. mu0, kappa_C2
  std::string law;
  std::optional<double> value, se, ci_low, ci_high;
  std::string ci_method;  // "profile" or "student-t"
  std::optional<double> paper, paper_se;
  std::string paper_source;
  std::optional<double> diff, z;
  std::string verdict;  // agrees | tension | disagrees | no paper value |
                        // no paper SE | not identifiable | at bound | not converged
  std::optional<double> p_value;  // two-sided, of z
  std::optional<double> p_holm;   // Holm-adjusted over the table's constants with a z
  std::string verdict_holm;       // the verdict at p_holm (empty without a z)
  bool z_from_student_t = false;  // the profile side facing the paper was open
  int n = 0;            // the fit's points
  std::optional<double> chi2_dof;
  // --- interval details ---
  bool ci_low_open = false, ci_high_open = false;  // that end is unbounded
  std::optional<double> dof;                       // of the interval's quantile (null: normal)
  bool misfit = false;                             // the law's chi^2 is implausible
  std::optional<double> start, lower, upper;       // solver start and bounds
};

// One point of a fit, for DIR/residuals.csv.
struct ResidualRow {
  std::string source;  // file:line of the dataset row
  double I = 0, C = 0, K = 0, aux = 0, y = 0, model = 0;
  std::optional<double> sigma;
  double residual = 0;      // (y - model)/sigma, or y - model unweighted
  double standardized = 0;  // residual / sqrt(s2)
};

struct FitRecord {
  std::string law;
  int n = 0, p = 0;
  std::optional<double> chi2_dof;  // null when n <= p
  bool converged = false, identifiable = false;
  std::string provenance;
  std::vector<std::string> warnings;  // from the fit (bounds, identifiability, ...)
  std::vector<std::string> notes;     // how the points were selected
  // --- quality and reproducibility ---
  std::optional<double> chi2, s2, aic, bic;
  std::optional<double> chi2_p;  // P(chi^2_dof >= chi^2); weighted fits only
  bool weighted = false, misfit = false;
  std::string covariance_method;
  std::vector<std::string> outliers;  // "file:line: residual 5.1 sigma"
  std::vector<std::string> parameter_names;
  Eigen::MatrixXd covariance, correlation;
  std::vector<std::pair<std::string, double>> fixed;
  std::vector<ResidualRow> residuals;
  Adequacy adequacy;
  std::optional<double> chi2_conditional;  // staged: chi^2 with the upstream held exact
};

// All the constants with a z at once: T = d^T (Sigma_fit + diag(paper SE^2))^-1 d
// on k dof, d = fitted - paper, Sigma_fit their joint covariance (one fit's
// covariance; cross terms J Sigma_u between a staged fit and its upstream).
// The fits' SEs are taken as known (chi^2, not Hotelling).
struct JointTest {
  int k = 0;                       // constants tested
  std::vector<std::string> names;
  std::optional<double> chi2, p;   // null when k = 0 or the covariance is singular
  std::string verdict;             // agrees | tension | disagrees | "not tested: ..."
  double expected_non_agree = 0;   // k (1 - confidence): non-"agrees" verdicts chance alone gives
  double p_any_non_agree = 0;      // 1 - confidence^k, if independent
};

struct ComparisonTable {
  std::vector<ParameterComparison> parameters;
  std::vector<FitRecord> fits;
  std::string provenance;  // the data
  double confidence = 0.95;  // of the intervals (the fits'; fit --confidence); JSON's "ci95" holds them whatever it is
  std::string paper_path;  // as DataPathText gives it: "data/paper/constants.csv" for the shipped file
  std::vector<std::string> notes;  // dataset-level selection notes (pipeline)
  JointTest joint;
  double misfit_p = 0.001;  // ComparisonOptions::misfit_p, for the renderings
  // How the table was made (version, mode, loss, ...), in order; the caller
  // fills it, every rendering records it.
  std::vector<std::pair<std::string, std::string>> settings;

  std::string Markdown() const;
  std::string CovarianceCsv() const;  // law,row,column,covariance,correlation
  std::string ResidualsCsv() const;   // one row per fitted point, with its source
  std::string Csv() const;
  std::string Json() const;
};

// Verdict for z: |z| <= q_agree "agrees", <= q_tension "tension", beyond
// "disagrees"; NaN "not identifiable".
std::string VerdictForZ(double z, double q_agree, double q_tension);

ComparisonTable Compare(const std::vector<LawFit>& fits, const PaperConstants& paper,
                        const ComparisonOptions& options, const std::string& provenance = "");

// Writes content to path via a temporary file in the same directory and a
// rename, so a reader never sees a partial file. Throws std::runtime_error.
void WriteFileAtomically(const std::string& path, const std::string& content);

// DIR/comparison.md, .csv, .json, DIR/covariance.csv and DIR/residuals.csv
// (DIR created if needed). Throws std::runtime_error.
void WriteComparisonFiles(const ComparisonTable& table, const std::string& dir);

}  // namespace granrheo::fitting
