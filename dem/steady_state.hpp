#pragma once
// Steady-state statistics: from a sampled time series to means with honest
// standard errors. Three pieces, each usable on its own:
//
//   BlockAverageSeries   Flyvbjerg-Petersen blocking; the plateau is chosen by
//                        a chi-square test that the block means are
//                        uncorrelated (see BlockingOptions).
//   DetectSteadyStart    MSER truncation (White 1997) over several series,
//                        with a minimum transient strain.
//   ComputeMeasurements  every schema quantity of one run (mean, SE), the
//                        mu = beta F identity and the banding flag.
//
// Pure functions of the samples: nothing here runs a simulation, so the
// statistics can be tested on synthetic series. See dem/MEASUREMENTS.md.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dem/observables.hpp"
#include "dem/sample.hpp"
#include "dem/scene.hpp"

namespace granrheo::dem {

// ---------------------------------------------------------------- blocking

// How the SE of a mean is estimated (BlockingOptions::se_method).
enum class SeMethod {
  kBlocking,  // Flyvbjerg-Petersen blocking with the plateau test below
  kSpectral,  // MultiLevelSpectralSE: AR spectral density at zero (default)
};
const char* SeMethodName(SeMethod m);  // "blocking", "spectral"
// Throws std::invalid_argument naming the word and the choices.
SeMethod ParseSeMethod(const std::string& word);

struct BlockingOptions {
  // The SE every Estimate reports. Both are always computed and kept
  // (Estimate::se_blocking, se_spectral). Blocking is low by 15-30% on
  // series only 20-40 correlation times long, as every run at low I is
  // (tests/dem/test_steady_state.cpp measures it); the spectral estimate
  // extrapolates and stays within 5%.
  SeMethod se_method = SeMethod::kSpectral;
  // MultiLevelSpectralSE uses the block-mean series down to this many blocks.
  int spectral_min_blocks = 32;
  // Fewest blocks a level may have and still be used. With m blocks the SE
  // itself is uncertain by 1/sqrt(2(m-1)): 27% at m = 8.
  int min_blocks = 8;
  // Plateau test (after Jonsson 2018): at level j the statistic
  // M_j = sum_{k >= j} m_k r_k^2, with r_k the lag-1 autocorrelation of the
  // m_k block means at level k, is chi-square with (levels - j) degrees of
  // freedom if the block means at all levels >= j are uncorrelated. The
  // plateau is the first level j with M_j below the (1 - significance)
  // quantile.
  double significance = 0.01;
  // Levels added above the first accepted one. Just below the true plateau
  // the block means are correlated by ~tau/b, too little for the test to see
  // with few blocks, yet the SE there is still biased low by ~tau/b. One
  // level more costs a factor sqrt(2) in the SE's own uncertainty.
  int safety_levels = 1;
};

struct BlockingLevel {
  std::size_t block_size = 0;  // samples per block
  std::size_t blocks = 0;      // number of block means m
  double se = 0;               // sqrt(var(block means) / (m - 1))
  double se_error = 0;         // se / sqrt(2 (m - 1))
  double lag1 = 0;             // lag-1 autocorrelation of the block means
};

struct BlockAverage {
  std::size_t n = 0;           // samples
  double mean = 0;
  double se = 0;               // standard error of the mean (plateau level)
  double se_error = 0;         // uncertainty of `se`
  double naive_se = 0;         // std / sqrt(n): valid only for independent samples
  double effective_samples = 0;  // var / se^2 (= n for independent samples)
  double correlation_time = 0;   // integrated autocorrelation time, samples:
                                 // (se / naive_se)^2 / 2
  std::size_t plateau_block_size = 1;
  // false: no level passed the test (series too short for its correlation
  // time); se is then taken at the largest usable block and is a lower bound.
  bool plateau_found = false;
  std::vector<BlockingLevel> levels;

  std::string Summary() const;  // one line
};

// Throws std::invalid_argument for fewer than 2 * min_blocks samples or a
// non-finite value (naming its index).
BlockAverage BlockAverageSeries(std::span<const double> x,
                                const BlockingOptions& options = {});

// ------------------------------------------------------ spectral estimate

// The SE of the mean from an autoregressive model of the series: fit AR(p)
// for p = 0 .. max_order by Burg's method (stable, and less biased than
// Yule-Walker on short series), keep the p with the lowest AIC, and take
// var(mean) = S(0) / n with S(0) = sigma_p^2 / (1 - sum phi)^2 the model's
// spectral density at zero frequency (Heidelberger & Welch 1981; R's
// coda::spectrum0.ar). Unlike blocking it extrapolates: a series only ~10
// correlation times long still gets an SE close to the truth, where blocking
// never reaches its plateau and stays low.
struct SpectralOptions {
  int max_order = 0;  // 0: min(10 log10 n, n / 10)
};

struct SpectralEstimate {
  std::size_t n = 0;
  double mean = 0;
  double se = 0;
  int order = 0;                 // AR order chosen by AIC
  double correlation_time = 0;   // integrated, in samples: S(0) / (2 var)
  // Degrees of freedom of `se`: half the effective samples of the series the
  // SE was read from (var / SE^2, at least 1). For AR(1), S(0) = sigma^2 /
  // (1 - a)^2 has var(log S0) ~ 4 / n_eff (from var(a) = (1 - a^2) / n),
  // i.e. that of chi^2_nu / nu with nu = n_eff / 2.
  double dof = 0;
};

// Short series: when AIC picks AR(1), its coefficient is corrected for the
// small-sample bias of an estimate with the mean removed, E[a_hat] - a ~
// -(1 + 3a) / n (Marriott & Pope 1954; Kendall 1954), which alone makes the
// SE ~20% low on windows of 10 correlation times.
// Throws std::invalid_argument for fewer than 16 samples or a non-finite value.
SpectralEstimate SpectralSE(std::span<const double> x, const SpectralOptions& options = {});

// SpectralSE of the series or of its block means (blocks of 2, 4, ...
// samples, while at least `min_blocks` remain). A low-order AR fit to the raw
// series can miss a slow component of small variance that dominates the
// long-run variance (fast noise plus slow excursions, as mu shows in slow
// cohesive flows); the block means filter the fast part out and expose it.
// A coarser level of m blocks is taken only when its SE, lowered by its own
// noise (1 - 1/sqrt(m)), still exceeds the SE kept so far: the plain maximum
// over levels picked noise and made the SE 4% high on white noise. The dof are those of the level used, counted on its own series:
// behind a slow component the block means carry fewer effective samples
// than the raw series. Falls back to the single fit for series shorter than
// 2 * min_blocks.
SpectralEstimate MultiLevelSpectralSE(std::span<const double> x, int min_blocks = 32);

// ---------------------------------------------------------- steady state

struct SteadyStateOptions {
  // Samples are grouped in batches of this many before MSER ("MSER-5").
  int batch_size = 5;
  // MSER only considers truncations up to this fraction of the series: the
  // rule is unreliable near the end, where few samples remain.
  double max_truncation_fraction = 0.5;
  // Never average before this strain, whatever MSER says (the barostat and
  // the initial profile need about one unit of strain).
  double min_transient_strain = 1.0;
  // The steady window starts at this multiple of the strain MSER detects.
  // MSER minimises bias^2 + variance, so it cuts where the transient is still
  // ~sqrt(2) batch SDs: the mean it keeps is biased by about one SE. For an
  // exponential transient of amplitude A (in batch SDs) a factor f shrinks
  // the remaining amplitude by another (sqrt(2)/A)^(f-1).
  double transient_safety_factor = 2.0;
};

// MSER on one series: the first sample index to keep, i.e. the truncation d
// (a multiple of batch_size) minimising sum_{j>d}(z_j - mean_{>d} z)^2/(B-d)^2
// over the batch means z. Throws std::invalid_argument on too short a series.
std::size_t MserTruncation(std::span<const double> x, const SteadyStateOptions& options = {});

struct SteadyStart {
  std::size_t index = 0;   // first sample of the steady window
  double strain = 0;       // its strain
  std::vector<std::size_t> mser_index;  // per series, before the minimum
};

// Steady state starts when every series has finished its transient: at
// transient_safety_factor times the strain of the largest MSER truncation
// over `series` (but the factor alone never moves it past
// max_truncation_fraction of the series), and not before min_transient_strain.
// `strain[i]` is the strain of sample i; all series have its length.
SteadyStart DetectSteadyStart(std::span<const double> strain,
                              const std::vector<std::span<const double>>& series,
                              const SteadyStateOptions& options = {});

// Series used by default on a run: mu (instantaneous), syy, phi and Z.
SteadyStart DetectSteadyStart(const std::vector<Sample>& samples,
                              const SteadyStateOptions& options = {});

// ------------------------------------------------------------ measurements

struct Estimate {
  double mean = 0;
  double se = 0;                 // by BlockingOptions::se_method
  // Degrees of freedom of `se` (SpectralEstimate::dof; blocks - 1 of the
  // blocking plateau): 95% intervals are mean +- t_{0.975, se_dof} se.
  double se_dof = 0;
  double se_error = 0;           // the reported SE's own uncertainty (by the same method)
  double effective_samples = 0;  // var / se^2
  bool plateau_found = false;    // blocking found its plateau (diagnostic)
  double se_blocking = 0;        // both estimates, whichever is reported
  double se_spectral = 0;
  double correlation_time = 0;   // integrated, samples, from the spectral fit
};

// Mean and SE of one series by `options` (both SEs computed).
Estimate EstimateMean(std::span<const double> x, const BlockingOptions& options = {});

// Degrees of freedom of an SE: Estimate::se_dof, at least 1 (1 when unknown).
// Student-t intervals on it cover 0.93-0.97 on white noise, AR(1) windows of
// 10-80 correlation times and a fast + slow mixture, where +-1.96 SE covers
// 0.87-0.96 (tests/validation/test_se_coverage_slow.cpp). In the run file
// (se_dof) and the CSV (<q>_se_dof), where the fitter's misfit test reads it.
double SeDegreesOfFreedom(const Estimate& e);

// Half-width of the 95% interval of the mean: t_{0.975, se_dof} se.
double Interval95(const Estimate& e);

// A window too short for its own correlation: fewer than ~4 effective
// samples (se_dof < 2). Its SE is a rough guess (a drift as slow as the
// window reads as ~2 effective samples), so runs flag it (summary, run file
// `short_window`, CSV `short_window`) rather than report it as if confident.
constexpr double kShortWindowDof = 2;
bool ShortWindow(const Estimate& e);

struct BandingOptions {
  // A flow is banded when, in some slab b of the time-averaged velocity
  // profile u_b (units gammadot h), the deviation from the linear profile
  // |u_b - y_b - c| (c: fitted offset, slope fixed to 1 by Lees-Edwards)
  // exceeds BOTH `max_deviation` (absolute, a tenth of the velocity jump
  // across the cell by default) AND `z_threshold` standard errors of u_b.
  double max_deviation = 0.1;
  double z_threshold = 4.0;
};

struct Measurements {
  // Control numbers of the scene.
  double I = 0, C = 0, K = 0, W = 0;  // W: CohesionEnergyNumber (C sqrt(K) / I for the constant law)
  int grains = 0;
  std::uint64_t seed = 0;

  std::size_t samples = 0;     // samples in the steady window
  double window_strain = 0;    // strain of the steady window
  double start_strain = 0;     // strain at its first sample

  // mu = mean(sxy) / mean(syy) (ratio of means, as the paper averages the
  // stresses); SE by the delta method on block means.
  Estimate mu;
  // The mean of one Sample field each (dem/observables.hpp, GRANRHEO_ESTIMATES).
#define GRANRHEO_ESTIMATE_MEMBER(name, field) Estimate name;
  GRANRHEO_ESTIMATES(GRANRHEO_ESTIMATE_MEMBER)
#undef GRANRHEO_ESTIMATE_MEMBER

  // mu = beta F: |mean identity_residual| / |mean sxy_contact|.
  double identity_relative = 0;

  // Time-averaged velocity profile (units gammadot h, slab centres
  // y_b = (b + 1/2)/B - 1/2), its SE, and its deviation from the linear one.
  std::vector<double> profile, profile_se, profile_deviation;
  double profile_max_deviation = 0;   // max_b |deviation_b|
  double profile_max_z = 0;           // max_b |deviation_b| / se_b
  bool banded = false;
  bool profile_measured = false;      // false when samples carry no profile
};

// The fitted quantities (mu, phi, Z, nc, F, A) whose window is ShortWindow.
std::vector<std::string> ShortWindowQuantities(const Measurements& m);

// Statistics of samples[start, end). Throws std::invalid_argument when the
// window is too short for blocking (fewer than 2 * min_blocks samples).
Measurements ComputeMeasurements(const Scene& scene, const std::vector<Sample>& samples,
                                 std::size_t start, std::size_t end,
                                 const BlockingOptions& blocking = {},
                                 const BandingOptions& banding = {});

// mu (ratio of means) and any one sample field over samples[start, end): the
// estimates of ComputeMeasurements, for early-stopping checks.
Estimate MuEstimate(const std::vector<Sample>& samples, std::size_t start, std::size_t end,
                    const BlockingOptions& blocking = {});
Estimate FieldEstimate(const std::vector<Sample>& samples, std::size_t start, std::size_t end,
                       double Sample::*field, const BlockingOptions& blocking = {});

// Relative SE of mu on samples[start, end) (cheap check for early stopping).
double MuRelativeSE(const std::vector<Sample>& samples, std::size_t start, std::size_t end,
                    const BlockingOptions& blocking = {});

}  // namespace granrheo::dem
