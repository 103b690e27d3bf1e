#pragma once
// Do other adhesion laws give the paper's rheology at matched C and W?
// Runs of several laws (dem/contact/adhesion_table.hpp) are matched point by
// point on (I, C, W) and seed; at each point every law's steady mean is compared with
// the reference law's (the paper's constant force) as z = difference /
// combined SE. Per law and quantity the points' z are pooled into chi^2 on
// as many dof (the runs are independent); a law differs from the reference
// when any quantity's chi^2 is beyond the alarm level, Bonferroni-adjusted
// over the quantities (so that on data drawn from one law the false-alarm
// rate of the whole verdict is at most `alarm`). Pure statistics: the run
// files are read in app/cmd_compare_laws.cpp.

#include <map>
#include <string>
#include <vector>

namespace granrheo::workflow {

// One steady run of one law.
struct LawRun {
  std::string law;   // the adhesion law's name
  double I = 0, C = 0, K = 0, W = 0;
  unsigned long long seed = 0;  // replicas are matched seed to seed (each reference run is used once per law)
  std::map<std::string, std::pair<double, double>> values;  // quantity -> (mean, SE)
  std::string source;  // the run file, for the tables
};

struct LawComparisonOptions {
  std::string reference_law = "constant";
  std::vector<std::string> quantities = {"mu", "phi", "Z", "F"};
  double alarm = 0.01;  // family-wise false-alarm rate of a law's verdict
  double match_tolerance = 1e-9;  // relative, on I, C and W
  bool match_W = true;  // false: match on I, C and seed only (what K or e_n does at fixed I and C)
  bool IsValid(std::string* why) const;
};

// The paper's regimes: "non-cohesive" when C < 1 or W < 1, else
// "cohesive-strength" (C < W) or "cohesive-energy" (C >= W).
std::string AdhesionRegime(double C, double W);

struct LawDifference {
  double I = 0, C = 0, W = 0;
  unsigned long long seed = 0;
  std::string regime, law, quantity;
  double value = 0, se = 0, ref_value = 0, ref_se = 0, K = 0, ref_K = 0;
  double z = 0;  // (value - ref_value) / sqrt(se^2 + ref_se^2)
};

struct LawVerdict {
  std::string law, quantity;  // quantity "" for the law's overall verdict
  std::string regime;         // "" for all regimes
  int points = 0;
  double chi2 = 0, p = 1;     // p: chi^2 survival on `points` dof
  double max_abs_z = 0;
  double mean_z = 0;          // the sign of a shift
  std::string verdict;        // "agrees", "differs", "n/a"
};

struct LawComparison {
  std::vector<LawDifference> differences;  // by point (in first-seen order), law, quantity
  std::vector<LawVerdict> verdicts;        // per law: each quantity, then overall; all regimes
  std::vector<LawVerdict> by_regime;       // per law, regime and quantity (no overall verdict)
  std::vector<std::string> unmatched;      // runs with no reference run at their point, and why
};

// Throws std::invalid_argument on invalid options.
LawComparison CompareLaws(const std::vector<LawRun>& runs, const LawComparisonOptions& options);

}  // namespace granrheo::workflow
