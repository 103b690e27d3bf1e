#pragma once
// Test helper (fitcore tests only): reads a NIST StRD nonlinear-regression
// .dat file (tests/fitting/data/nist) by its labels, and the models as
// templated functors usable with laws::MakeModel (x is passed in ModelPoint::I).

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fitting/fit.hpp"
#include "fitting/laws.hpp"

namespace granrheo::fitting::testing {

struct NistDataset {
  std::string name;
  std::vector<std::string> parameters;
  std::vector<double> start1, start2, certified, certified_sd;
  double rss = 0;
  int observations = 0;
  std::vector<double> x, y;
};

inline NistDataset ReadNist(const std::string& name) {
  const std::string path = std::string(GRANRHEO_SOURCE_DIR) + "/tests/fitting/data/nist/" + name + ".dat";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  NistDataset d;
  d.name = name;
  const std::regex param(R"(^\s*(b\d+)\s*=\s*(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$)");
  std::string line;
  bool in_data = false;
  while (std::getline(in, line)) {
    std::smatch m;
    if (in_data) {
      std::istringstream ss(line);
      double yv, xv;
      if (ss >> yv >> xv) {
        d.y.push_back(yv);
        d.x.push_back(xv);
      }
    } else if (std::regex_match(line, m, param)) {
      d.parameters.push_back(m[1]);
      d.start1.push_back(std::stod(m[2]));
      d.start2.push_back(std::stod(m[3]));
      d.certified.push_back(std::stod(m[4]));
      d.certified_sd.push_back(std::stod(m[5]));
    } else if (line.rfind("Residual Sum of Squares:", 0) == 0) {
      d.rss = std::stod(line.substr(line.find(':') + 1));
    } else if (line.rfind("Number of Observations:", 0) == 0) {
      d.observations = std::stoi(line.substr(line.find(':') + 1));
    } else if (std::regex_search(line, std::regex(R"(^Data:\s+y\s+x)"))) {
      in_data = true;
    }
  }
  if (d.parameters.empty() || d.x.empty() || static_cast<int>(d.x.size()) != d.observations) {
    throw std::runtime_error(path + ": parsed " + std::to_string(d.x.size()) + " rows, header says " +
                             std::to_string(d.observations));
  }
  return d;
}

inline LawData NistData(const NistDataset& d) {
  LawData data;
  data.I = d.x;
  data.y = d.y;
  data.provenance = "NIST StRD " + d.name;
  return data;
}

// Log relative error (digits of agreement), capped at 15 for exact matches.
inline double Lre(double value, double certified) {
  const double rel = std::abs(value - certified) / std::abs(certified);
  return rel == 0 ? 15.0 : std::min(15.0, -std::log10(rel));
}

struct Misra1a {
  static constexpr int kP = 2;
  static constexpr std::array<const char*, kP> kNames{"b1", "b2"};
  template <typename T>
  static T Eval(const T* b, const ModelPoint& p) {
    using std::exp;
    return b[0] * (1.0 - exp(-b[1] * p.I));
  }
};

struct Misra1d {
  static constexpr int kP = 2;
  static constexpr std::array<const char*, kP> kNames{"b1", "b2"};
  template <typename T>
  static T Eval(const T* b, const ModelPoint& p) {
    return b[0] * b[1] * p.I / (1.0 + b[1] * p.I);
  }
};

struct Rat42 {
  static constexpr int kP = 3;
  static constexpr std::array<const char*, kP> kNames{"b1", "b2", "b3"};
  template <typename T>
  static T Eval(const T* b, const ModelPoint& p) {
    using std::exp;
    return b[0] / (1.0 + exp(b[1] - b[2] * p.I));
  }
};

struct Thurber {
  static constexpr int kP = 7;
  static constexpr std::array<const char*, kP> kNames{"b1", "b2", "b3", "b4", "b5", "b6", "b7"};
  template <typename T>
  static T Eval(const T* b, const ModelPoint& p) {
    const double x = p.I;
    return (b[0] + b[1] * x + b[2] * x * x + b[3] * x * x * x) /
           (1.0 + b[4] * x + b[5] * x * x + b[6] * x * x * x);
  }
};

}  // namespace granrheo::fitting::testing
