#pragma once
// Cross-checks of the paper's own constants against each other (issue 2,
// "Paper consistency check"). Every number comes from data/paper/*.csv; each
// check reports the size of the mismatch, none is hidden.
//
//   auto audit = granrheo::fitting::AuditPaper(paper, sampling);
//   std::cout << audit.Report();

#include <optional>
#include <string>
#include <vector>

#include "fitting/paper.hpp"

namespace granrheo::fitting {

struct AuditCheck {
  std::string id;        // stable key, e.g. "mud_at_Iqs_vs_qs_a"
  std::string title;     // what is compared
  std::string formula;   // how `computed` is obtained
  double computed = 0;
  // SE of `computed` from the paper's SEs, by first-order propagation with
  // independent constants (the paper gives no covariances); absent when the
  // inputs carry no SE.
  std::optional<double> computed_se;
  std::optional<double> quoted;  // the paper's own number for the same thing
  std::string quoted_source;
  std::optional<double> diff;      // computed - quoted
  std::optional<double> rel_diff;  // diff / quoted
  std::optional<double> z;         // diff / computed_se (quoted values carry no SE)
  std::vector<std::string> details;  // what-ifs (e.g. the I0 that would agree)
};

struct PaperAudit {
  std::vector<AuditCheck> checks;
  const AuditCheck* Find(const std::string& id) const;
  std::string Report() const;  // human-readable, one block per check
};

// Throws std::out_of_range naming a constant missing from the files.
PaperAudit AuditPaper(const PaperConstants& paper, const PaperSampling& sampling);

}  // namespace granrheo::fitting
