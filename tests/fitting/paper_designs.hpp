#pragma once
// Test helper (fitcore tests only): synthetic designs per law over the
// paper's sampling (data/paper/sampling.csv) with the paper's constants as
// truth (data/paper/constants.csv), Gaussian noise of known sigma.

#include <map>
#include <random>
#include <string>
#include <vector>

#include "fitting/fit.hpp"
#include "tests/fitting/synthetic_truth.hpp"

namespace granrheo::fitting::testing {

struct Design {
  Law law;
  Model model;
  std::vector<double> truth;  // one per model parameter
  LawData points;             // inputs only; y filled by Draw
  std::vector<double> sigma;
  FitOptions options;         // fixed parameters for staged laws
};

// Noise levels are chosen near the paper's precision (relative, per point).
inline Design MakeDesign(Law law) {
  const auto lo = SamplingMin(), hi = SamplingMax();
  const auto c = PaperConstants();
  Design d{law, LawModel(law), {}, {}, {}, {}};
  const std::map<std::string, double> extra = {{"F0", 1 + c.at("alphac") * hi.at("C") / 2},
                                               {"kappa", 0.5}};
  d.truth = Truth(d.model, extra);
  const auto Is = LogSpaced(lo.at("I"), hi.at("I"), 10);
  const auto Cs = LinSpaced(lo.at("C"), hi.at("C"), 6);  // 0, 2, ..., 10
  const auto Ks = LogSpaced(lo.at("K"), hi.at("K"), 3);
  double rel = 0.01;
  auto add = [&](double I, double C, double K, double aux) {
    d.points.I.push_back(I);
    d.points.C.push_back(C);
    d.points.K.push_back(K);
    d.points.aux.push_back(aux);
  };
  switch (law) {
    case Law::kMuD:
      for (double I : Is) add(I, 0, hi.at("K"), 0);
      rel = 0.01;
      break;
    case Law::kMuCohesive:
    case Law::kMuJoint:
      for (double I : Is)
        for (double C : Cs)
          for (double K : Ks) {
            if (law == Law::kMuCohesive && C == 0) continue;
            add(I, C, K, 0);
          }
      rel = 0.02;
      if (law == Law::kMuCohesive)
        d.options.fixed = {{"mu0", d.truth[0]}, {"mu2", d.truth[1]}, {"I0", d.truth[2]}};
      break;
    case Law::kPhi:
      for (double I : Is)
        for (double C : Cs) add(I, C, hi.at("K"), 0);
      rel = 0.002;
      break;
    case Law::kF0:
    case Law::kQuasiStatic:
      for (double C : Cs) add(lo.at("I"), C, hi.at("K"), 0);
      rel = 0.03;
      break;
    case Law::kAcceleration:
      for (double I : Is) add(I, 0, hi.at("K"), 0);
      rel = 0.05;
      break;
    case Law::kKappa:
      for (double I : Is) add(I, hi.at("C") / 2, hi.at("K"), c.at("aA") * I);
      d.options.fixed = {{"F0", d.truth[0]}};
      rel = 0.02;
      break;
  }
  for (size_t i = 0; i < d.points.I.size(); ++i) {
    ModelPoint x{d.points.I[i], d.points.C[i], d.points.K[i], d.points.aux[i]};
    d.sigma.push_back(rel * std::abs(d.model.eval(d.truth.data(), x, nullptr)));
  }
  return d;
}

inline LawData Draw(const Design& d, std::mt19937_64* rng) {
  LawData data = d.points;
  AddNoise(d.model, d.truth, &data, d.sigma, rng, true);
  return data;
}

inline double TruthOf(const Design& d, const std::string& name) {
  for (size_t k = 0; k < d.model.parameter_names.size(); ++k)
    if (d.model.parameter_names[k] == name) return d.truth[k];
  return NAN;
}

}  // namespace granrheo::fitting::testing
