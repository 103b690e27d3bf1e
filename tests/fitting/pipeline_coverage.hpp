#pragma once
// Test helper: coverage of the pipeline's reported intervals over seeded
// synthetic datasets from the paper's constants and sampling, with every
// stage estimated (mu_d is fitted, never held at the truth), so the staged
// intervals must carry the mu_d uncertainty to cover.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "fitting/paper.hpp"
#include "fitting/pipeline.hpp"
#include "fitting/synthetic.hpp"

namespace granrheo::fitting::testing {

struct PipelineCoverage {
  int trials = 0;
  std::map<std::string, int> hits;           // truth inside [ci_low, ci_high]
  std::map<std::string, double> sum, sum2;   // estimates
  std::map<std::string, double> sum_se2;     // reported SE^2
};

// `fix`: parameters held at their truth, as fit --fix NAME=TRUTH (only the
// parameter names; the values are each dataset's truth).
inline PipelineCoverage RunPipelineCoverage(MuMode mode, bool profile, int trials, std::uint64_t seed0,
                                            const std::vector<std::string>& fix = {}) {
  const auto paper = ReadPaperConstants(DefaultPaperConstantsPath());
  const auto sampling = ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath()));
  PipelineOptions po;
  po.mode = mode;
  po.laws = {"mu_d", "mu", "phi", "F0"};  // every constant of the paper's table
  po.fit.profile_intervals = profile;
  PipelineCoverage c;
  for (int t = 0; t < trials; ++t) {
    auto so = SyntheticOptions::FromPaper(paper, sampling);
    so.seed = seed0 + t;
    for (const auto& name : fix) po.fix[name] = so.truth.at(name);
    const PipelineResult r = RunPipeline(MakeSyntheticDataset(so), po);
    ++c.trials;
    for (const auto& f : r.fits)
      for (const auto& e : f.summary.parameters) {
        const double truth = so.truth.at(e.name);
        c.hits[e.name] += (e.ci_low <= truth && truth <= e.ci_high);
        c.sum[e.name] += e.value;
        c.sum2[e.name] += e.value * e.value;
        c.sum_se2[e.name] += e.se * e.se;
      }
  }
  return c;
}

// Coverage 95% +- 2% (binomial SD 0.7% at 1000 trials), and the reported SE
// (rms) within `se_band` of the replicas' spread: a wrong covariance moves
// the SE even where coverage alone would not notice.
inline void ExpectPipelineCoverage(const PipelineCoverage& c, const char* label,
                                   const std::vector<std::string>& se_checked, double se_band) {
  for (const auto& [name, hits] : c.hits) {
    const double n = c.trials, frac = hits / n;
    const double mean = c.sum.at(name) / n;
    const double sd = std::sqrt((c.sum2.at(name) / n - mean * mean) * n / (n - 1));
    const double rms_se = std::sqrt(c.sum_se2.at(name) / n);
    std::printf("coverage %-8s %-5s %.3f  sd(estimates) %.4g  rms(SE) %.4g  ratio %.3f\n", label,
                name.c_str(), frac, sd, rms_se, rms_se / sd);
    EXPECT_NEAR(frac, 0.95, 0.02) << label << " " << name;
    for (const auto& s : se_checked)
      if (s == name) EXPECT_NEAR(rms_se / sd, 1.0, se_band) << label << " " << name;
  }
}

}  // namespace granrheo::fitting::testing
