#include "fitting/synthetic.hpp"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

namespace granrheo::fitting {
namespace {

double Truth(const SyntheticOptions& o, const char* name) {
  const auto it = o.truth.find(name);
  if (it == o.truth.end())
    throw std::invalid_argument(std::string("synthetic dataset: no true value for '") + name + "'");
  return it->second;
}

}  // namespace

SyntheticOptions SyntheticOptions::FromPaper(const PaperConstants& paper,
                                             const PaperSampling& sampling, int n_I) {
  SyntheticOptions o;
  for (const char* n : {"mu0", "mu2", "I0", "b", "I1", "phi0", "bphi", "cphi", "alphac", "aA"})
    o.truth[n] = paper.Value(n);
  const auto& ri = sampling.Get("I");
  o.I.clear();
  for (int k = 0; k < n_I; ++k) {
    const double t = n_I > 1 ? double(k) / (n_I - 1) : 0.0;
    o.I.push_back(ri.min * std::pow(ri.max / ri.min, t));
  }
  const double cmax = sampling.Get("C").max;
  std::vector<double> c;
  for (double x : o.C)
    if (x <= cmax) c.push_back(x);
  o.C = c;
  const auto& rk = sampling.Get("K");
  o.K = rk.max;
  std::vector<double> ek;
  for (double x : o.extra_K)
    if (x >= rk.min && x < rk.max) ek.push_back(x);
  o.extra_K = ek;
  return o;
}

std::string SyntheticOptions::Describe() const {
  std::ostringstream s;
  s << "synthetic(seed=" << seed << ", " << I.size() << " I x " << C.size() << " C at K=" << K;
  if (!extra_K.empty()) {
    s << ", cohesive points also at K=";
    for (std::size_t k = 0; k < extra_K.size(); ++k) s << (k ? "," : "") << extra_K[k];
  }
  s << ", relative noise mu " << rel_noise_mu << " phi " << rel_noise_phi << " F " << rel_noise_F
    << " A " << rel_noise_A << ")";
  return s.str();
}

Dataset MakeSyntheticDataset(const SyntheticOptions& o) {
  if (o.I.empty() || o.C.empty()) throw std::invalid_argument("synthetic dataset: empty I or C grid");
  const double mu0 = Truth(o, "mu0"), mu2 = Truth(o, "mu2"), I0 = Truth(o, "I0");
  const double b = Truth(o, "b"), I1 = Truth(o, "I1");
  const double phi0 = Truth(o, "phi0"), bphi = Truth(o, "bphi"), cphi = Truth(o, "cphi");
  const double alphac = Truth(o, "alphac"), aA = Truth(o, "aA"), kappa = Truth(o, "kappa");

  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> z(0.0, 1.0);
  Dataset ds;
  SourceFile src{o.Describe(), "synthetic", {}, 0};
  src.columns = {"I", "C", "K", "W", "mu", "phi", "F", "A", "seed", "banded"};
  if (o.write_se) src.columns.insert(src.columns.end(), {"mu_se", "phi_se", "F_se", "A_se"});
  auto& col = ds.columns;
  for (const auto& c : src.columns) col[c];

  auto add = [&](double I, double C, double K) {
    // The paper's laws, written out here independently of fitting/laws.hpp.
    const double mud = mu0 + (mu2 - mu0) / (1 + I0 / I);
    const double W = C * std::sqrt(K) / I;
    const double mu = mud * (1 + b * W / (1 + I1 / I));
    const double phi = (phi0 - bphi * I) * (1 - cphi * C);
    const double A = aA * I;
    const double F = 1 + alphac * C + kappa * A;
    const double s_mu = o.rel_noise_mu * mu, s_phi = o.rel_noise_phi * phi;
    const double s_F = o.rel_noise_F * F, s_A = o.rel_noise_A * A;
    col["I"].push_back(I);
    col["C"].push_back(C);
    col["K"].push_back(K);
    col["W"].push_back(W);
    col["mu"].push_back(mu + s_mu * z(rng));
    col["phi"].push_back(phi + s_phi * z(rng));
    col["F"].push_back(F + s_F * z(rng));
    col["A"].push_back(A + s_A * z(rng));
    col["seed"].push_back(double(o.seed));
    col["banded"].push_back(0);
    if (o.write_se) {
      col["mu_se"].push_back(s_mu);
      col["phi_se"].push_back(s_phi);
      col["F_se"].push_back(s_F);
      col["A_se"].push_back(s_A);
    }
    ds.row_file.push_back(0);
    ds.row_line.push_back(static_cast<int>(ds.row_line.size() + 1));
  };
  for (double C : o.C)
    for (double I : o.I) add(I, C, o.K);
  for (double K : o.extra_K)
    for (double C : o.C)
      if (C > 0)
        for (double I : o.I) add(I, C, K);
  src.rows = ds.row_file.size();
  ds.files.push_back(src);
  return ds;
}

}  // namespace granrheo::fitting
