#pragma once
// Profile-likelihood interval ends by bracketing and root finding.
//
// The caller supplies the profile objective S(v): the least-squares objective
// minimised over the other parameters with this one held at v. An interval
// end is where S(v) - S_min crosses `threshold` (see ProfileThreshold in
// fitting/statistics.hpp). The search steps out from the estimate by
// step, 2 step, 4 step, ... until it crosses, then refines by the Illinois
// (regula falsi) method. Kept free of Ceres so it can be tested on its own.

#include <functional>
#include <string>

namespace granrheo::fitting {

struct ProfileOptions {
  double step = 1.0;          // first step out; use the linearised SE
  int max_doublings = 12;     // give up beyond step * 2^max_doublings
  int max_refinements = 100;  // root-finder evaluations
  double rel_tolerance = 1e-9;  // on |S - S_min - threshold| / threshold
};

struct ProfileEnd {
  bool ok = false;            // false: no crossing found (use Student-t)
  bool at_bound = false;      // objective stayed below threshold up to the bound
  bool refit_failed = false;  // a refit failed: this end says nothing (not "open")
  double value = 0;
  int evaluations = 0;
  std::string note;           // why it failed, or "reached bound"
};

// objective(v, &ok) returns S(v); ok = false when the refit failed.
// direction is -1 (lower end) or +1 (upper end); bound is the parameter's
// bound on that side (+-infinity for none).
using ProfileObjective = std::function<double(double v, bool* ok)>;

ProfileEnd FindProfileEnd(const ProfileObjective& objective, double estimate, double s_min,
                          double threshold, int direction, double bound,
                          const ProfileOptions& options = {});

}  // namespace granrheo::fitting
