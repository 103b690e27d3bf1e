#include "dem/steady_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <gsl/gsl_cdf.h>

namespace granrheo::dem {

namespace {

// Standard normal quantile by bisection on erfc: called a handful of times
// per analysis, so simplicity beats a rational approximation.
double NormalQuantile(double p) {
  double lo = -40, hi = 40;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double cdf = 0.5 * std::erfc(-mid / std::sqrt(2.0));
    (cdf < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Chi-square quantile, Wilson-Hilferty: within ~1% of the exact value for
// dof >= 1 at the tail probabilities used here.
double ChiSquareQuantile(double p, int dof) {
  const double z = NormalQuantile(p);
  const double k = dof;
  const double t = 1.0 - 2.0 / (9.0 * k) + z * std::sqrt(2.0 / (9.0 * k));
  return k * t * t * t;
}

BlockingLevel LevelStats(const std::vector<double>& y, std::size_t block_size) {
  BlockingLevel level;
  level.block_size = block_size;
  level.blocks = y.size();
  const double m = static_cast<double>(y.size());
  double mean = 0;
  for (double v : y) mean += v;
  mean /= m;
  double ss = 0, lag = 0;
  for (std::size_t j = 0; j < y.size(); ++j) {
    const double d = y[j] - mean;
    ss += d * d;
    if (j + 1 < y.size()) lag += d * (y[j + 1] - mean);
  }
  level.se = std::sqrt(ss / (m * (m - 1)));
  level.se_error = level.se / std::sqrt(2.0 * (m - 1));
  level.lag1 = ss > 0 ? lag / ss : 0.0;
  return level;
}


std::vector<double> Extract(const std::vector<Sample>& s, std::size_t start, std::size_t end,
                            double Sample::*field) {
  std::vector<double> out;
  out.reserve(end - start);
  for (std::size_t i = start; i < end; ++i) out.push_back(s[i].*field);
  return out;
}

// mu = mean(sxy)/mean(syy); its SE by the delta method: the block-averaged
// SE of u_i = (sxy_i - mu syy_i) / mean(syy), whose mean is zero by
// construction and whose fluctuations are the linearised ones of the ratio.
Estimate RatioOfMeans(const std::vector<double>& num, const std::vector<double>& den,
                      const BlockingOptions& blocking) {
  double mn = 0, md = 0;
  for (std::size_t i = 0; i < num.size(); ++i) {
    mn += num[i];
    md += den[i];
  }
  mn /= static_cast<double>(num.size());
  md /= static_cast<double>(num.size());
  if (!(md != 0)) throw std::invalid_argument("ratio of means: mean denominator (syy) is zero");
  const double ratio = mn / md;
  std::vector<double> u(num.size());
  for (std::size_t i = 0; i < num.size(); ++i) u[i] = (num[i] - ratio * den[i]) / md;
  Estimate e = EstimateMean(u, blocking);
  e.mean = ratio;
  return e;
}

}  // namespace

// ---------------------------------------------------------------- blocking

std::string BlockAverage::Summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%.6g +- %.2g (SE +- %.1g; n = %zu, n_eff = %.0f, tau = %.3g samples, "
                "block %zu%s)",
                mean, se, se_error, n, effective_samples, correlation_time, plateau_block_size,
                plateau_found ? "" : ", NO PLATEAU: SE is a lower bound");
  return buf;
}

BlockAverage BlockAverageSeries(std::span<const double> x, const BlockingOptions& options) {
  if (options.min_blocks < 2)
    throw std::invalid_argument("BlockingOptions::min_blocks must be >= 2");
  if (!(options.significance > 0 && options.significance < 1))
    throw std::invalid_argument("BlockingOptions::significance must be in (0, 1)");
  const std::size_t need = 2 * static_cast<std::size_t>(options.min_blocks);
  if (x.size() < need) {
    throw std::invalid_argument("block averaging needs at least " + std::to_string(need) +
                                " samples, got " + std::to_string(x.size()));
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]))
      throw std::invalid_argument("block averaging: sample " + std::to_string(i) + " is not finite");
  }

  BlockAverage out;
  out.n = x.size();
  const double n = static_cast<double>(x.size());
  double mean = 0;
  for (double v : x) mean += v;
  mean /= n;
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double var = ss / (n - 1);
  out.mean = mean;
  out.naive_se = std::sqrt(var / n);

  // Halve repeatedly (an odd trailing sample is dropped at each level).
  std::vector<double> y(x.begin(), x.end());
  std::size_t block = 1;
  while (y.size() >= static_cast<std::size_t>(options.min_blocks)) {
    out.levels.push_back(LevelStats(y, block));
    std::vector<double> next(y.size() / 2);
    for (std::size_t j = 0; j < next.size(); ++j) next[j] = 0.5 * (y[2 * j] + y[2 * j + 1]);
    y.swap(next);
    block *= 2;
  }

  const int L = static_cast<int>(out.levels.size());
  int chosen = L - 1;
  for (int j = 0; j < L; ++j) {
    double M = 0;
    for (int k = j; k < L; ++k) {
      const auto& lv = out.levels[k];
      M += static_cast<double>(lv.blocks) * lv.lag1 * lv.lag1;
    }
    if (M < ChiSquareQuantile(1.0 - options.significance, L - j)) {
      chosen = j;
      out.plateau_found = true;
      break;
    }
  }
  // The last level (m close to min_blocks) always has few degrees of freedom;
  // a "plateau" found only there is not one.
  if (out.plateau_found && chosen == L - 1 && L > 1) out.plateau_found = false;
  // The test has little power just below the plateau (block-mean correlation
  // ~ tau/b with few blocks), where the SE is still biased low: step up.
  if (out.plateau_found) chosen = std::min(L - 1, chosen + std::max(0, options.safety_levels));

  const auto& lv = out.levels[chosen];
  out.se = lv.se;
  out.se_error = lv.se_error;
  out.plateau_block_size = lv.block_size;
  out.effective_samples = out.se > 0 ? var / (out.se * out.se) : n;
  out.correlation_time =
      out.naive_se > 0 ? 0.5 * (out.se / out.naive_se) * (out.se / out.naive_se) : 0.5;
  return out;
}

// ------------------------------------------------------ spectral estimate

namespace {

// correct_ar1_bias: see SpectralSE. Off for block-mean levels: there the
// correction, convex in 1 - a, made the maximum over levels 10-18% high on AR(1).
SpectralEstimate SpectralSEImpl(std::span<const double> x, const SpectralOptions& options, bool correct_ar1_bias) {
  const std::size_t n = x.size();
  if (n < 16) throw std::invalid_argument("spectral SE needs at least 16 samples, got " + std::to_string(n));
  SpectralEstimate out;
  out.n = n;
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]))
      throw std::invalid_argument("spectral SE: sample " + std::to_string(i) + " is not finite");
    mean += x[i];
  }
  mean /= static_cast<double>(n);
  out.mean = mean;
  std::vector<double> f(n), b(n);  // forward and backward prediction errors
  double var = 0;
  for (std::size_t i = 0; i < n; ++i) {
    f[i] = b[i] = x[i] - mean;
    var += f[i] * f[i];
  }
  var /= static_cast<double>(n);
  if (!(var > 0)) return out;  // a constant series: the mean is exact
  const int pmax = options.max_order > 0
                       ? std::min<int>(options.max_order, static_cast<int>(n) / 2)
                       : std::max(1, std::min(static_cast<int>(10 * std::log10(double(n))),
                                              static_cast<int>(n) / 10));
  // Burg recursion; phi holds the current AR(p) coefficients.
  std::vector<double> phi, best_phi;
  double sigma2 = var, best_sigma2 = var;
  const double nn = static_cast<double>(n);
  double best_aic = nn * std::log(var);
  int best_p = 0;
  for (int p = 1; p <= pmax; ++p) {
    double num = 0, den = 0;
    for (std::size_t t = p; t < n; ++t) {
      num += f[t] * b[t - 1];
      den += f[t] * f[t] + b[t - 1] * b[t - 1];
    }
    if (!(den > 0)) break;
    const double k = 2 * num / den;  // |k| <= 1 by Cauchy-Schwarz
    std::vector<double> next(p);
    for (int j = 0; j < p - 1; ++j) next[j] = phi[j] - k * phi[p - 2 - j];
    next[p - 1] = k;
    phi.swap(next);
    // Descending t: b[t - 1] is still the previous order's when f[t] needs it.
    for (std::size_t t = n - 1; t >= static_cast<std::size_t>(p); --t) {
      const double ft = f[t], bt = b[t - 1];
      f[t] = ft - k * bt;
      b[t] = bt - k * ft;
    }
    sigma2 *= (1 - k * k);
    if (!(sigma2 > 0)) break;
    const double aic = nn * std::log(sigma2) + 2.0 * p;
    if (aic < best_aic) {
      best_aic = aic;
      best_p = p;
      best_phi = phi;
      best_sigma2 = sigma2;
    }
  }
  double sum_phi = 0;
  for (double v : best_phi) sum_phi += v;
  // Innovation variance on the residual degrees of freedom (as R's ar()).
  const double s2 = best_sigma2 * nn / std::max(1.0, nn - (best_p + 1));
  double one_minus = 1 - sum_phi;
  // AR(1) with the mean removed: E[a_hat] ~ a - (1 + 3a) / n. The corrected
  // 1 - a is floored at half the estimate so that a noisy short series
  // cannot blow the SE up.
  if (best_p == 1 && correct_ar1_bias) one_minus = std::max(0.5 * one_minus, one_minus - (1 + 3 * std::max(0.0, sum_phi)) / nn);
  const double s0 = s2 / (one_minus * one_minus);
  out.order = best_p;
  out.se = std::sqrt(s0 / nn);
  out.correlation_time = 0.5 * s0 / var;
  out.dof = std::max(1.0, 0.5 * std::min(nn, var / (out.se * out.se)));
  return out;
}

}  // namespace

SpectralEstimate SpectralSE(std::span<const double> x, const SpectralOptions& options) {
  return SpectralSEImpl(x, options, true);
}

SpectralEstimate MultiLevelSpectralSE(std::span<const double> x, int min_blocks) {
  SpectralEstimate best = SpectralSE(x);
  double var = 0;
  for (double v : x) var += (v - best.mean) * (v - best.mean);
  var /= static_cast<double>(x.size());
  if (!(best.se > 0)) return best;
  // A level's SE less its own noise, 1/sqrt(m) for m block means: a coarser
  // level must beat the kept SE by more than that. (The noise every level
  // shares, ~1/sqrt(n_eff), does not count: penalising it too hid slow
  // components and made phi's SE on real runs another 8% low.)
  auto lowered = [&](double se, std::size_t m) {
    const double noise = 1 / std::sqrt(static_cast<double>(m));
    return se * std::max(0.0, 1 - noise);
  };
  double kept = best.se;  // the raw series' own SE is not lowered
  const std::size_t floor = static_cast<std::size_t>(std::max(16, min_blocks));
  std::vector<double> y(x.begin(), x.end());
  while (y.size() / 2 >= floor) {
    std::vector<double> next(y.size() / 2);
    for (std::size_t j = 0; j < next.size(); ++j) next[j] = 0.5 * (y[2 * j] + y[2 * j + 1]);
    y.swap(next);
    const SpectralEstimate s = SpectralSEImpl(y, {}, false);
    // The block means omit an odd tail; only their SE and dof are used.
    if (lowered(s.se, y.size()) > kept) {
      kept = lowered(s.se, y.size());
      best.se = s.se;
      best.order = s.order;
      best.dof = s.dof;
    }
  }
  best.correlation_time = var > 0 ? 0.5 * best.se * best.se * static_cast<double>(x.size()) / var : 0.0;
  return best;
}

const char* SeMethodName(SeMethod m) { return m == SeMethod::kBlocking ? "blocking" : "spectral"; }

SeMethod ParseSeMethod(const std::string& word) {
  if (word == "blocking") return SeMethod::kBlocking;
  if (word == "spectral") return SeMethod::kSpectral;
  throw std::invalid_argument("unknown SE method '" + word + "' (choices: spectral, blocking)");
}

double SeDegreesOfFreedom(const Estimate& e) {
  return std::isfinite(e.se_dof) && e.se_dof > 1 ? e.se_dof : 1.0;
}

double Interval95(const Estimate& e) { return gsl_cdf_tdist_Pinv(0.975, SeDegreesOfFreedom(e)) * e.se; }

bool ShortWindow(const Estimate& e) { return std::isfinite(e.se) && SeDegreesOfFreedom(e) < kShortWindowDof; }

Estimate EstimateMean(std::span<const double> x, const BlockingOptions& options) {
  const BlockAverage b = BlockAverageSeries(x, options);
  Estimate e;
  e.mean = b.mean;
  e.se_error = b.se_error;
  e.plateau_found = b.plateau_found;
  e.se_blocking = b.se;
  const SpectralEstimate s = MultiLevelSpectralSE(x, options.spectral_min_blocks);
  e.se_spectral = s.se;
  e.correlation_time = s.correlation_time;
  const bool spectral = options.se_method == SeMethod::kSpectral;
  e.se = spectral ? e.se_spectral : e.se_blocking;
  const double var = b.naive_se * b.naive_se * static_cast<double>(b.n);
  e.effective_samples = e.se > 0 ? var / (e.se * e.se) : static_cast<double>(b.n);
  if (spectral) {
    e.se_dof = e.se > 0 ? s.dof : static_cast<double>(b.n);
    // SE^2 ~ chi2_nu / nu: sd(SE) / SE ~ 1/sqrt(2 nu).
    e.se_error = e.se / std::sqrt(2 * SeDegreesOfFreedom(e));
  } else {
    const std::size_t blocks = b.se > 0 ? static_cast<std::size_t>(std::llround(
                                              static_cast<double>(b.n) / static_cast<double>(b.plateau_block_size)))
                                        : b.n;
    e.se_dof = std::max(1.0, static_cast<double>(blocks) - 1);
  }
  return e;
}

// ---------------------------------------------------------- steady state

std::size_t MserTruncation(std::span<const double> x, const SteadyStateOptions& options) {
  if (options.batch_size < 1) throw std::invalid_argument("SteadyStateOptions::batch_size must be >= 1");
  if (!(options.max_truncation_fraction > 0 && options.max_truncation_fraction < 1))
    throw std::invalid_argument("SteadyStateOptions::max_truncation_fraction must be in (0, 1)");
  const std::size_t batch = static_cast<std::size_t>(options.batch_size);
  const std::size_t B = x.size() / batch;
  if (B < 4) {
    throw std::invalid_argument("MSER needs at least 4 batches of " + std::to_string(batch) +
                                " samples, got " + std::to_string(x.size()) + " samples");
  }
  // Batch means, centred on the overall mean to avoid cancellation below.
  std::vector<double> z(B);
  double centre = 0;
  for (std::size_t j = 0; j < B; ++j) {
    double s = 0;
    for (std::size_t i = 0; i < batch; ++i) s += x[j * batch + i];
    z[j] = s / static_cast<double>(batch);
    centre += z[j];
  }
  centre /= static_cast<double>(B);
  for (double& v : z) v -= centre;

  // Suffix sums give every truncation in O(B).
  std::vector<double> s1(B + 1, 0.0), s2(B + 1, 0.0);
  for (std::size_t j = B; j-- > 0;) {
    s1[j] = s1[j + 1] + z[j];
    s2[j] = s2[j + 1] + z[j] * z[j];
  }
  const std::size_t dmax =
      std::min(B - 2, static_cast<std::size_t>(options.max_truncation_fraction * static_cast<double>(B)));
  std::size_t best = 0;
  double best_value = 0;
  for (std::size_t d = 0; d <= dmax; ++d) {
    const double cnt = static_cast<double>(B - d);
    const double ss = std::max(0.0, s2[d] - s1[d] * s1[d] / cnt);
    const double value = ss / (cnt * cnt);
    if (d == 0 || value < best_value) {
      best = d;
      best_value = value;
    }
  }
  return best * batch;
}

SteadyStart DetectSteadyStart(std::span<const double> strain,
                              const std::vector<std::span<const double>>& series,
                              const SteadyStateOptions& options) {
  SteadyStart out;
  const std::size_t n = strain.size();
  std::size_t index = n;
  if (!(options.transient_safety_factor >= 1))
    throw std::invalid_argument("SteadyStateOptions::transient_safety_factor must be >= 1");
  std::size_t latest = 0;
  for (const auto& s : series) {
    if (s.size() != n) throw std::invalid_argument("DetectSteadyStart: series lengths differ from strain");
    const std::size_t d = MserTruncation(s, options);
    out.mser_index.push_back(d);
    latest = std::max(latest, d);
  }
  // Strain is measured from the start of shear, where the transient starts.
  // The factor never pushes the start past max_truncation_fraction of the
  // series: on a stationary series MSER cuts noise at random, and doubling
  // that could discard almost everything.
  double detected = 0;
  if (n) {
    const double cap = strain[0] + options.max_truncation_fraction * (strain[n - 1] - strain[0]);
    detected = std::max(strain[latest], std::min(strain[latest] * options.transient_safety_factor, cap));
  }
  const double wanted = std::max(detected, options.min_transient_strain);
  for (std::size_t i = 0; i < n; ++i) {
    if (strain[i] >= wanted) {
      index = i;
      break;
    }
  }
  out.index = index;
  out.strain = index < n ? strain[index] : (n ? strain[n - 1] : 0.0);
  return out;
}

SteadyStart DetectSteadyStart(const std::vector<Sample>& samples, const SteadyStateOptions& options) {
  const std::size_t n = samples.size();
  const auto strain = Extract(samples, 0, n, &Sample::strain);
  const auto mu = Extract(samples, 0, n, &Sample::mu);
  const auto syy = Extract(samples, 0, n, &Sample::syy);
  const auto phi = Extract(samples, 0, n, &Sample::phi);
  const auto Z = Extract(samples, 0, n, &Sample::Z);
  return DetectSteadyStart(strain, {mu, syy, phi, Z}, options);
}

// ------------------------------------------------------------ measurements

Estimate MuEstimate(const std::vector<Sample>& samples, std::size_t start, std::size_t end,
                    const BlockingOptions& blocking) {
  return RatioOfMeans(Extract(samples, start, end, &Sample::sxy), Extract(samples, start, end, &Sample::syy),
                      blocking);
}

Estimate FieldEstimate(const std::vector<Sample>& samples, std::size_t start, std::size_t end,
                       double Sample::*field, const BlockingOptions& blocking) {
  return EstimateMean(Extract(samples, start, end, field), blocking);
}

double MuRelativeSE(const std::vector<Sample>& samples, std::size_t start, std::size_t end,
                    const BlockingOptions& blocking) {
  const Estimate mu = MuEstimate(samples, start, end, blocking);
  return mu.mean != 0 ? std::abs(mu.se / mu.mean) : INFINITY;
}

std::vector<std::string> ShortWindowQuantities(const Measurements& m) {
  std::vector<std::string> out;
  const std::pair<const char*, const Estimate*> fitted[] = {{"mu", &m.mu}, {"phi", &m.phi}, {"Z", &m.Z},
                                                           {"nc", &m.nc}, {"F", &m.F},   {"A", &m.A}};
  for (const auto& [name, e] : fitted)
    if (ShortWindow(*e)) out.emplace_back(name);
  return out;
}

Measurements ComputeMeasurements(const Scene& scene, const std::vector<Sample>& samples,
                                 std::size_t start, std::size_t end,
                                 const BlockingOptions& blocking, const BandingOptions& banding) {
  if (end > samples.size() || start >= end) {
    throw std::invalid_argument("ComputeMeasurements: window [" + std::to_string(start) + ", " +
                                std::to_string(end) + ") is empty or beyond the " +
                                std::to_string(samples.size()) + " samples");
  }
  Measurements m;
  m.I = scene.I;
  m.C = scene.C;
  m.K = scene.K;
  m.W = CohesionEnergyNumber(scene);  // C sqrt(K) / I for the constant law
  m.grains = scene.grains;
  m.seed = scene.seed;
  m.samples = end - start;
  m.start_strain = samples[start].strain;
  m.window_strain = samples[end - 1].strain - samples[start].strain;

  // A series that is NaN throughout was not measured (A_filtered with the
  // filter off, a field older run files lack): its estimate is NaN. A NaN
  // among finite values is still an error (EstimateMean names it).
  auto est = [&](double Sample::*field) {
    const auto x = Extract(samples, start, end, field);
    if (!x.empty() && std::all_of(x.begin(), x.end(), [](double v) { return std::isnan(v); })) {
      constexpr double nan = std::numeric_limits<double>::quiet_NaN();
      Estimate e;
      e.mean = e.se = e.se_error = e.effective_samples = e.se_blocking = e.se_spectral = e.correlation_time = e.se_dof = nan;
      return e;
    }
    return EstimateMean(x, blocking);
  };
  m.mu = RatioOfMeans(Extract(samples, start, end, &Sample::sxy),
                      Extract(samples, start, end, &Sample::syy), blocking);
#define GRANRHEO_ESTIMATE_MEAN(name, field) m.name = est(&Sample::field);
  GRANRHEO_ESTIMATES(GRANRHEO_ESTIMATE_MEAN)
#undef GRANRHEO_ESTIMATE_MEAN
  m.identity_relative = m.sxy_contact.mean != 0
                            ? std::abs(m.identity_residual.mean / m.sxy_contact.mean)
                            : std::abs(m.identity_residual.mean);

  // Velocity profile and banding.
  const std::size_t bins = samples[start].velocity_profile.size();
  bool uniform = bins > 0;
  for (std::size_t i = start; i < end && uniform; ++i)
    uniform = samples[i].velocity_profile.size() == bins;
  if (bins > 0 && !uniform)
    throw std::invalid_argument("ComputeMeasurements: velocity_profile length changes within the window");
  if (uniform) {
    m.profile_measured = true;
    m.profile.resize(bins);
    m.profile_se.resize(bins);
    m.profile_deviation.resize(bins);
    std::vector<double> series(end - start);
    for (std::size_t b = 0; b < bins; ++b) {
      for (std::size_t i = start; i < end; ++i) series[i - start] = samples[i].velocity_profile[b];
      const Estimate e = EstimateMean(series, blocking);
      m.profile[b] = e.mean;
      m.profile_se[b] = e.se;
    }
    // Lees-Edwards fixes the slope (1 in these units); only the offset is fitted.
    double offset = 0;
    auto centre = [&](std::size_t b) { return (static_cast<double>(b) + 0.5) / static_cast<double>(bins) - 0.5; };
    for (std::size_t b = 0; b < bins; ++b) offset += m.profile[b] - centre(b);
    offset /= static_cast<double>(bins);
    for (std::size_t b = 0; b < bins; ++b) {
      const double dev = m.profile[b] - centre(b) - offset;
      m.profile_deviation[b] = dev;
      const double z = m.profile_se[b] > 0 ? std::abs(dev) / m.profile_se[b] : (dev != 0 ? INFINITY : 0.0);
      m.profile_max_deviation = std::max(m.profile_max_deviation, std::abs(dev));
      m.profile_max_z = std::max(m.profile_max_z, z);
      if (std::abs(dev) > banding.max_deviation && z > banding.z_threshold) m.banded = true;
    }
  }
  return m;
}

}  // namespace granrheo::dem
