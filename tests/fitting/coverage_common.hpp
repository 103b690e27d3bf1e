#pragma once
// Test helper (fitcore tests only): coverage of the intervals FitSummary
// reports over many seeded synthetic datasets.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>

#include "fitting/fit.hpp"
#include "fitting/statistics.hpp"
#include "tests/fitting/paper_designs.hpp"

namespace granrheo::fitting::testing {

struct Coverage {
  int trials = 0;
  std::map<std::string, int> reported;   // ci_low..ci_high (what FitSummary reports)
  std::map<std::string, int> naive;      // value +- 1.96 se (the under-covering rule)
  std::map<std::string, int> profiled;   // how often ci_method was the profile
};

inline Coverage RunCoverage(Law law, int trials, bool profile, unsigned seed) {
  const Design design = MakeDesign(law);
  std::mt19937_64 rng(seed);
  Coverage cov;
  const double z = NormalQuantile(0.975);
  for (int t = 0; t < trials; ++t) {
    const LawData data = Draw(design, &rng);
    FitOptions o = design.options;
    o.profile_intervals = profile;
    const FitSummary s = FitLaw(law, data, o);
    ++cov.trials;
    for (const auto& e : s.parameters) {
      const double truth = TruthOf(design, e.name);
      cov.reported[e.name] += (e.ci_low <= truth && truth <= e.ci_high);
      cov.naive[e.name] += (std::abs(e.value - truth) <= z * e.se);
      cov.profiled[e.name] += (e.ci_method == IntervalMethod::kProfileLikelihood);
    }
  }
  return cov;
}

// 95% +- 3% for every parameter; prints the numbers for the README.
inline void ExpectCoverage(Law law, const Coverage& cov, bool profile) {
  for (const auto& [name, hits] : cov.reported) {
    const double frac = double(hits) / cov.trials;
    std::printf("coverage %-12s %-7s %s: %.3f (naive +-1.96 SE: %.3f; profile used %d/%d)\n",
                LawName(law).c_str(), name.c_str(), profile ? "profile" : "student-t", frac,
                double(cov.naive.at(name)) / cov.trials, cov.profiled.at(name), cov.trials);
    EXPECT_NEAR(frac, 0.95, 0.03) << LawName(law) << " " << name;
  }
}

}  // namespace granrheo::fitting::testing
