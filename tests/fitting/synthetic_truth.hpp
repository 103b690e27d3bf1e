#pragma once
// Test helper (fitcore tests only): the paper's constants and sampling read
// from data/paper/*.csv, and seeded synthetic datasets drawn from the laws
// with Gaussian noise of known sigma. The truth is known exactly, so fits can
// be checked against it.

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fitting/fit.hpp"
#include "fitting/laws.hpp"

namespace granrheo::fitting::testing {

// Column `col` (0-based) of a data/paper CSV, keyed by the first column.
inline std::map<std::string, double> ReadPaperColumn(const std::string& file, int col) {
  std::ifstream in(std::string(GRANRHEO_SOURCE_DIR) + "/data/paper/" + file);
  if (!in) throw std::runtime_error("cannot open data/paper/" + file);
  std::map<std::string, double> out;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (static_cast<int>(cells.size()) > col && !cells[col].empty()) {
      out[cells[0]] = std::stod(cells[col]);
    }
  }
  return out;
}

inline std::map<std::string, double> PaperConstants() { return ReadPaperColumn("constants.csv", 1); }
inline std::map<std::string, double> SamplingMin() { return ReadPaperColumn("sampling.csv", 1); }
inline std::map<std::string, double> SamplingMax() { return ReadPaperColumn("sampling.csv", 2); }

inline std::vector<double> LogSpaced(double lo, double hi, int n) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = lo * std::pow(hi / lo, n == 1 ? 0.0 : double(i) / (n - 1));
  return v;
}
inline std::vector<double> LinSpaced(double lo, double hi, int n) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = lo + (hi - lo) * (n == 1 ? 0.0 : double(i) / (n - 1));
  return v;
}

// Truth vector of Model `m` from the paper's constants (missing: `extra`).
inline std::vector<double> Truth(const Model& m, const std::map<std::string, double>& extra = {}) {
  const auto c = PaperConstants();
  std::vector<double> t;
  for (const auto& n : m.parameter_names) {
    if (extra.count(n)) {
      t.push_back(extra.at(n));
    } else if (c.count(n)) {
      t.push_back(c.at(n));
    } else {
      throw std::runtime_error("no truth for parameter " + n);
    }
  }
  return t;
}

// y_i = f(truth; x_i) + N(0, sigma_i); sigma stored when `weighted`.
inline void AddNoise(const Model& m, const std::vector<double>& truth, LawData* d,
                     const std::vector<double>& sigma, std::mt19937_64* rng, bool weighted) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const size_t n = std::max({d->I.size(), d->C.size(), d->aux.size()});
  d->y.clear();
  for (size_t i = 0; i < n; ++i) {
    ModelPoint x;
    if (!d->I.empty()) x.I = d->I[i];
    if (!d->C.empty()) x.C = d->C[i];
    if (!d->K.empty()) x.K = d->K[i];
    if (!d->aux.empty()) x.aux = d->aux[i];
    d->y.push_back(m.eval(truth.data(), x, nullptr) + sigma[i] * normal(*rng));
  }
  d->sigma = weighted ? sigma : std::vector<double>{};
}

}  // namespace granrheo::fitting::testing
