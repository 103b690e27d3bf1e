#pragma once
// Does a law describe its points? Apart from any parameter verdict: the
// fit's chi^2/dof, its p-value, and the intrinsic scatter the law leaves
// beyond the points' SEs, with an interval ("the law describes mu to 2.1%
// [1.6, 2.8]").
//
// The scatter s is fractional, of the model value m_i at the fit: each
// point's variance becomes sigma_i^2 + (s m_i)^2. Its estimate is
// Paule-Mandel's (the s at which the refitted chi^2 equals its dof; 0 when
// chi^2 <= dof already), its interval the Q-profile one (Viechtbauer 2007):
// the s at which the refitted chi^2 equals the chi^2(dof) quantiles at
// (1 +- confidence)/2. Both are exact for a linear law with Gaussian points.

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace granrheo::fitting {

struct Adequacy {
  bool assessed = false;  // weighted fit with dof > 0 and a finite chi^2
  double chi2 = std::numeric_limits<double>::quiet_NaN();
  int dof = 0;
  double p = std::numeric_limits<double>::quiet_NaN();  // P(chi^2_dof >= chi2)
  // Fractional intrinsic scatter: estimate and interval at `confidence`.
  // NaN when not computed (scatter_computed = false).
  bool scatter_computed = false;
  double scatter = std::numeric_limits<double>::quiet_NaN();
  double scatter_low = std::numeric_limits<double>::quiet_NaN();
  double scatter_high = std::numeric_limits<double>::quiet_NaN();
  bool scatter_high_open = false;  // refitted chi^2 stayed above the quantile up to the search's end
  double confidence = 0.95;
  std::string note;  // why not computed, or what limits it

  std::string Text() const;  // "describes the points within their SEs (chi2/dof 1.1, p = 0.3)", ...
};

// chi2_at(s): the minimum chi^2 of the law refitted with the points'
// variances sigma_i^2 + (s m_i)^2; nullopt when that refit failed.
using ScatterChi2 = std::function<std::optional<double>(double s)>;

// chi2 and dof of the fit itself; chi2_at null: no scatter (p only).
// residuals (weighted, as the chi2 sums them) and sigma_dof (each point's
// SE dof; empty or all infinite: exact SEs): p by MisfitPValue.
Adequacy AssessAdequacy(double chi2, int dof, const ScatterChi2& chi2_at, double confidence = 0.95,
                        const std::vector<double>& residuals = {}, const std::vector<double>& sigma_dof = {});

// P of a misfit at least this large under the law, for weighted residuals
// whose SEs are estimates. With sigma_hat_i^2 ~ sigma_i^2 chi2_nu_i / nu_i
// independent of the residual, r_i / sigma_hat_i ~ t_nu_i: each is mapped to
// the normal deviate of the same tail probability, u_i, and sum u_i^2 is
// read on chi2(dof). Calibrated like chi2 on exact SEs, and a point on an SE
// of 1 dof (t_1, Cauchy) cannot hide a misfit of all the others, as a null
// of sum t_nu^2 (whose tail such a point dominates) did. Exact SEs (nu_i
// infinite): u_i = r_i, i.e. chi2(dof).
double MisfitPValue(const std::vector<double>& residuals, int dof, const std::vector<double>& sigma_dof);

}  // namespace granrheo::fitting
