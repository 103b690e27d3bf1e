#pragma once
// Shift check: do two sets of replicas measure the same thing? Each case
// (e.g. a corner of the paper's range) has replicas (other seeds) in a
// reference set (e.g. dt = t_c/100) and in a new one (e.g. the default
// step); the shift of a quantity is the difference of the two sets' means in
// units of one run's SE, measured as the replicas' own spread (the pooled sd
// of one run's mean over both sets). Pure statistics on (case, set, value,
// SE) rows: the run files are read in app/cmd_shift.cpp.
//
// Per case c with n_r reference and n_n new replicas (nu = n_r + n_n - 2):
//   s_c   = pooled sd of one run's mean (nu dof)
//   v_c   = 1/n_r + 1/n_n
//   d_c   = J(nu) (mean_new - mean_ref) / s_c   (the shift in run SEs; Hedges'
//           g: J(nu) = Gamma(nu/2) / (sqrt(nu/2) Gamma((nu-1)/2)) ~ 1 - 3/(4 nu - 1)
//           removes the bias of dividing by an estimated s, 3.5% at nu = 22)
//   SE(d_c)^2 = J^2 nu/(nu-2) (v_c + d_c^2) - d_c^2   (its exact variance under
//           normal replicas, at the true shift d_c)
//   t_c   = (mean_new - mean_ref) / (s_c sqrt(v_c))  (Student t on nu under no shift)
// Pooled over the cases with weights w_c = 1 / v_c, fixed by the seed counts
// (not by the shifts: an inverse-variance weight with the d_c^2 term would
// discount the very case that shifts most):
//   d = sum w_c d_c / sum w_c,   SE(d)^2 = sum w_c^2 SE(d_c)^2 / (sum w_c)^2.
//
// Verdict: a quantity passes when its pooled |d| < limit (the test the issue
// asks for) and no case's |t_c| lies beyond the Bonferroni band
// t_{1 - alpha / (2 M)} over all M (case, quantity) comparisons of the check
// (so that one corner shifting alone is not averaged away by the others).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace granrheo::workflow {

// One quantity of one run.
struct ShiftValue {
  std::string case_key;   // runs with the same key are replicas of one case
  bool is_new = false;    // false: the reference set
  double value = 0;
  double se = 0;          // the run's reported SE (shown beside the spread; not in the test)
};

struct ShiftCheckOptions {
  double limit = 0.3;          // largest accepted pooled |shift|, in run SEs
  double family_alpha = 0.01;  // family-wise false-alarm rate of the per-case band
  int comparisons = 0;         // M of the band; 0: the cases of this one call
  bool IsValid(std::string* why) const;  // false with what is wrong in *why (unless null)
};

struct ShiftRow {
  std::string case_key;   // "" for the pooled row
  int n_ref = 0, n_new = 0;
  double mean_ref = 0, mean_new = 0;  // NaN in the pooled row
  double sd_ref = 0, sd_new = 0;      // spread of one run's mean in each set
  double run_sd = 0;                  // pooled: the unit of the shift
  double rms_se = 0;                  // rms of the runs' reported SEs, both sets
  double shift = 0, shift_se = 0;     // d_c (or d) and its SE, in run SEs
  double t = 0;                       // d_c / sqrt(v_c); pooled: d / SE(d)
  double dof = 0;                     // n_r + n_n - 2 (pooled: the sum)
  double variance_at_zero = 0;        // v_c; pooled: sum w^2 v / (sum w)^2
  double bound = 0;                   // pooled: the limit on |d|; case: the band on |t|
  bool pass = true;                   // pooled: |d| < limit; case: |t| < band
};

struct ShiftResult {
  std::vector<ShiftRow> cases;  // first-seen order, cases with >= 2 replicas in each set
  ShiftRow pooled;
  bool pass = true;             // pooled and every case
};

// Throws std::invalid_argument on invalid options or when no case has >= 2
// replicas in both sets.
ShiftResult CheckShift(const std::vector<ShiftValue>& values, const ShiftCheckOptions& options);

// What the pooled test can see, given each case's replica counts.
struct ShiftPower {
  double se_at_zero = 0;   // SE of the pooled shift when there is none
  // P(pooled |d| >= limit) when the true shift is 0 (the false alarm of one
  // quantity), when it is `limit`, and 2 x limit; normal approximation with
  // each case's exact variance at that shift.
  double false_alarm = 0, at_limit = 0, at_twice = 0;
  // The same by Monte Carlo: `draws` synthetic campaigns of Gaussian
  // replicas with these counts, analysed by CheckShift's own formulas.
  double false_alarm_mc = 0, at_limit_mc = 0, at_twice_mc = 0;
  int draws = 0;
  // The smallest true shift the pooled test flags with probability 0.8 and
  // 0.95 (normal approximation).
  double detect80 = 0, detect95 = 0;
};

// counts: (n_ref, n_new) per case. draws = 0 skips the Monte Carlo.
ShiftPower PowerOfShiftCheck(const std::vector<std::pair<int, int>>& counts, double limit, int draws = 20000,
                             std::uint64_t seed = 1);

}  // namespace granrheo::workflow
