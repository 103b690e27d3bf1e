#pragma once
// Replica check: is the SE a run reports the spread its mean really has?
// Independent replicas of one case (same scene, other seeds) scatter with a
// standard deviation sd; if each run's SE is right, sd / rms(SE) is 1 within
// chi-square noise. Pure statistics on (case, value, SEs) rows: the run
// files are read, and the SEs recomputed by every method, in app/cmd_replicas.cpp.

#include <string>
#include <vector>

namespace granrheo::workflow {

// One quantity of one run.
struct ReplicaValue {
  std::string case_key;          // rows with the same key are replicas
  double value = 0;
  std::vector<double> se;        // one SE per method, in ReplicaCheckOptions::methods order
};

struct ReplicaCheckOptions {
  std::vector<std::string> methods;  // names of the SE columns, e.g. {"spectral", "blocking"}
  double confidence = 0.90;          // of the interval on the ratio sd / rms(SE)
  // A method's SE is "low" at a case when the whole interval lies above
  // 1 / (1 - tolerance) (SE low by more than `tolerance`), "high" when it lies
  // below 1 / (1 + tolerance); otherwise consistent.
  double tolerance = 0.10;
  bool IsValid(std::string* why) const;  // false with what is wrong in *why (unless null)
};

struct ReplicaRatio {
  double rms_se = 0;      // sqrt(mean(SE^2)) over the replicas
  double ratio = 0;       // sd / rms_se
  // Interval on the true ratio: ratio^2 / true^2 ~ F(dof, se_dof), the
  // spread's chi-square on dof and rms(SE)^2's own noise on se_dof (moment
  // matched from the replicas' SE^2: 2 mean^2 / var(mean); infinite when
  // the SEs are all equal). The SEs are estimates too: with few effective
  // samples per run their mean is uncertain, and an interval that took it as
  // exact called such SEs low too often.
  double low = 0, high = 0;
  double se_dof = 0;
  // How often a run's mean +- 1.96 sqrt(SE^2 + sd_others^2 / (n - 1)) holds
  // the mean of the other replicas (leave one out): 0.95 when SEs are right.
  double coverage = 0;
  int covered_runs = 0;   // runs scored for coverage
  std::string verdict;    // "consistent", "SE low", "SE high", "n/a"
};

struct ReplicaRow {
  std::string case_key;   // "" for the pooled row
  int replicas = 0;
  double dof = 0;         // replicas - 1 (pooled: the sum)
  double mean = 0, sd = 0;
  std::vector<ReplicaRatio> by_method;
};

// One row per case with at least 2 replicas, in first-seen order, then the
// pooled row (case_key ""): ratio^2 = sum (n-1) sd^2 / rms_se^2 / sum (n-1)
// over the cases whose SEs of that method are all finite (a case with a NaN
// SE adds neither to the sum nor to the dof); se_dof pools as
// 1 / sum (w_c^2 / se_dof_c), w_c = (n_c - 1) / sum (n - 1); coverage pools
// over the runs.
// Throws std::invalid_argument on invalid options or a row whose SE count
// differs from the methods.
std::vector<ReplicaRow> CheckReplicas(const std::vector<ReplicaValue>& values,
                                      const ReplicaCheckOptions& options);

}  // namespace granrheo::workflow
