#pragma once
// Dataset -> points per law -> FitLaw, in the paper's order, with every
// selection choice an option (see fitting/DATASETS.md, "Law selection").
//
//   granrheo::fitting::PipelineOptions opts;            // staged, default laws
//   auto result = granrheo::fitting::RunPipeline(dataset, opts);
//   auto table = granrheo::fitting::Compare(result.fits, paper, {}, result.provenance);

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fitting/compare.hpp"
#include "fitting/dataset.hpp"
#include "fitting/fit.hpp"

namespace granrheo::fitting {

enum class MuMode {
  kStaged,  // default, the paper's way: mu_d on C = 0, then b, I1 with mu_d fixed
  kJoint    // mu0, mu2, I0, b, I1 together on all points (uncertainty propagates)
};

// Where kappa's F0(C) comes from (F = F0(C) + kappa A at each C).
enum class KappaF0 {
  kLaw,      // default, as Fig. 5b: F0 = 1 + alphac C with the fitted alphac
  kMeasured  // F measured at the lowest I of that C
};

struct PipelineOptions {
  // Laws to fit, names as KnownLawNames(). Empty (default): mu_d, mu, phi, F0,
  // plus quasi_static, acceleration and kappa where their columns exist.
  std::vector<std::string> laws;
  MuMode mode = MuMode::kStaged;

  // mu_d uses points with C <= mu_d_cmax; default 0 (non-cohesive only).
  double mu_d_cmax = 0;
  // Staged mu uses points with C > cohesive_cmin; default 0 (every C > 0).
  double cohesive_cmin = 0;

  // F0, quasi_static, acceleration and kappa are figure-level fits at one
  // stiffness (the paper's Figs. 2b, 4b, 5: K = 1e-3). Unset (default): the K
  // value that has the most rows.
  std::optional<double> figure_K;
  // "Lowest I of each C" (F0, quasi_static, kappa's measured F0) only counts
  // when that I is <= this; unset (default): the lowest I at figure_K, so a C
  // that was not run at the lowest I is skipped (and said so).
  std::optional<double> quasi_static_imax;

  KappaF0 kappa_f0 = KappaF0::kLaw;
  int kappa_min_points = 3;   // per C

  // Rows with banded != 0 (inhomogeneous flow): kept by default, like the
  // paper's Fig. 2a markers; true drops them before any fit.
  bool drop_banded = false;

  // Staged fits hold upstream estimates fixed (mu_d's mu0, mu2, I0 in mu;
  // F0(C) in kappa). true (default): their covariance is propagated into the
  // downstream SEs by the delta method (J Sigma J^T, J from refits with each
  // upstream value nudged); the CI half-widths are widened by the same
  // factor. false: the plain conditional SEs (what a staged fit reports when
  // the first stage is taken as exact).
  // The same switch makes a staged fit's chi^2 (and so its misfit test and
  // its covariance scale s^2) count the upstream uncertainty
  // (fitting/staged_fit.hpp); false: the conditional chi^2.
  bool propagate_upstream = true;

  // Replicas (rows of one case: same I, C, K and grains, other seeds) are
  // weighted by their pooled SE, sigma^2 = sum nu_i s_i^2 / sum nu_i on
  // sum nu_i dof, where the rows carry <y>_se_dof. Weights 1/s_i^2 from each
  // run's own SE favour the replicas whose SE came out small, and their chi^2
  // runs high (24 seeds at a slow cohesive corner: chi2/dof 1.71 about the
  // weighted mean). false: each row on its own SE.
  bool pool_replica_se = true;

  // Each weighted law's intrinsic scatter beyond the SEs, with its interval
  // (fitting/adequacy.hpp): ~100 refits per law. false: chi^2 test only.
  bool intrinsic_scatter = true;

  // The user's choices by parameter name (fit --fix, --start, --bounds),
  // for every law that has that parameter: held at a value (no SE; a staged
  // law downstream then holds it too), started from one, kept in [lo, hi].
  // Names no law has are refused by IsValid.
  std::map<std::string, double> fix, start;
  std::map<std::string, std::pair<double, double>> bounds;

  // Passed to every FitLaw; `fixed` and `initial` are filled per law.
  FitOptions fit;

  // false with the reason when `fix`, `start` or `bounds` name a parameter
  // no law has, or give a value that is not finite or an empty range.
  bool IsValid(std::string* why) const;
};

// Every parameter name of every law in LawTable(), once, in table order.
std::vector<std::string> KnownParameterNames();

struct PipelineResult {
  std::vector<LawFit> fits;           // in order mu_d, mu|mu_joint, phi, F0, qs, acc, kappa_C*
  std::vector<std::string> laws;      // resolved law list
  std::vector<std::string> notes;     // dataset-level choices (dropped rows, figure K, ...)
  std::string provenance;             // the dataset's
};

// The law list the pipeline will run (default set resolved, aliases mapped,
// duplicates removed, staged mu pulls in mu_d). A default extra whose column
// is empty in some rows is left out, and `notes` (when given) says why.
// Throws std::invalid_argument naming an unknown law.
std::vector<std::string> ResolveLaws(const Dataset& ds, const PipelineOptions& options,
                                     std::vector<std::string>* notes = nullptr);

// Validates the dataset for the resolved laws (throws DatasetError naming
// file, line and column; nothing is fitted then), then fits.
PipelineResult RunPipeline(const Dataset& ds, const PipelineOptions& options);

}  // namespace granrheo::fitting
