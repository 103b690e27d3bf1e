#pragma once
// Synthetic measurement datasets generated from the paper's laws with known
// constants and Gaussian noise of stated size: the CLI's demo (--synthetic)
// and the pipeline's recovery tests.
//
//   auto opts = granrheo::fitting::SyntheticOptions::FromPaper(paper, sampling);
//   opts.seed = 1;
//   auto ds = granrheo::fitting::MakeSyntheticDataset(opts);

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "fitting/dataset.hpp"
#include "fitting/paper.hpp"

namespace granrheo::fitting {

struct SyntheticOptions {
  std::uint64_t seed = 1;

  // True constants: mu0 mu2 I0 b I1 phi0 bphi cphi alphac aA kappa. FromPaper
  // fills all but kappa from the paper; kappa (F = F0(C) + kappa A) has no
  // number in the paper text, so it is stated here.
  std::map<std::string, double> truth = {{"kappa", 0.1}};

  // Sampling grid. FromPaper: n_I log-spaced I over the paper's range, the C
  // list below capped at the paper's C max, K = the paper's K max for every
  // (I, C), plus the extra K values on every cohesive (C > 0) point.
  std::vector<double> I;
  std::vector<double> C = {0, 1, 2, 4, 7, 10};
  double K = 1e-3;
  std::vector<double> extra_K = {1e-5, 1e-4};

  // Gaussian noise, relative to the true value (sigma = rel * truth). The
  // *_se columns carry exactly this sigma.
  double rel_noise_mu = 0.01;
  double rel_noise_phi = 0.002;
  double rel_noise_F = 0.01;
  double rel_noise_A = 0.01;
  bool write_se = true;  // false: no *_se columns (unweighted fits)

  // Paper constants as truth and the paper's sampling of I, C and K (n_I
  // points in I). Throws std::out_of_range if a constant is missing.
  static SyntheticOptions FromPaper(const PaperConstants& paper, const PaperSampling& sampling,
                                    int n_I = 10);
  std::string Describe() const;  // one line: seed, grid, noise
};

// Columns I C K W mu phi F A (+ mu_se phi_se F_se A_se), seed, banded = 0.
// Throws std::invalid_argument for a missing truth value or empty grid.
Dataset MakeSyntheticDataset(const SyntheticOptions& options);

}  // namespace granrheo::fitting
