#pragma once
// The law registry: everything the fitter, the dataset validator and the
// pipeline know about a law, in one row of LawTable() (the way Ceres's
// examples/nist.cc declares a model once). Adding a law is one functor in
// fitting/laws.hpp, one Law value and one row in fitting/law_table.cpp
// (designated initializers: a field left out takes its default below).

#include <map>
#include <string>
#include <vector>

#include "fitting/fit.hpp"

namespace granrheo::fitting {

// Which dataset rows the pipeline gives a law (options in PipelineOptions).
enum class RowSelection {
  kNonCohesive,  // C <= mu_d_cmax (mu_d)
  kCohesive,     // C > cohesive_cmin (staged mu)
  kAll,          // every row (phi, mu_joint)
  kAtFigureK,    // every row at the figure stiffness (acceleration)
  kLowestIPerC,  // the lowest-I row of each C at the figure stiffness (F0, quasi_static)
  kPerC,         // one fit per C at the figure stiffness (kappa)
};

// An upstream fit whose estimates a law holds fixed (staged fits).
enum class Upstream {
  kNone,
  kMuD,  // mu0, mu2, I0 from the mu_d fit
  kF0,   // F0 = 1 + alphac C from the F0 fit (or the measured F, --kappa-f0 measured)
};

// When the pipeline fits a law without being asked by name.
enum class DefaultUse { kAlways, kWhereColumnsExist, kOnRequest };

// A LawData field that must lie in a domain: > 0 (strict) or >= 0.
struct DomainRule {
  const char* field;  // "I", "C", "K" or "aux"
  bool strictly_positive;
};

struct StartInput {
  const std::vector<ModelPoint>& x;
  const std::vector<double>& y;
  const std::map<std::string, double>& fixed;
};

struct LawSpec {
  Law law;
  const char* name;                       // as --laws and the tables spell it
  std::vector<std::string> aliases = {};  // other accepted names ("g" for mu)
  Model (*make_model)(std::string name);  // laws::MakeModel<Functor>
  std::vector<std::string> fitted;        // free parameters, in the functor's order
  std::vector<std::string> must_fix = {};  // parameters FitOptions::fixed must give
  const char* must_fix_why = "";
  const char* y_column;                   // dataset column fitted
  const char* aux_column = "";            // dataset column passed as ModelPoint::aux, or ""
  // Dataset column read as ModelPoint::W where the dataset has it (the law's
  // own W, e.g. a law acting across a gap); otherwise W = C sqrt(K)/I.
  const char* energy_column = "";
  std::vector<std::string> columns;       // dataset columns required (inputs and y)
  std::vector<DomainRule> domain = {};
  std::map<std::string, double> lower_bounds = {};  // defaults; FitOptions overrides
  std::vector<double> (*start)(const StartInput&);
  RowSelection rows;
  Upstream upstream = Upstream::kNone;
  DefaultUse default_use = DefaultUse::kAlways;
  const char* note = "";  // said beside every fit of this law

  std::string SigmaColumn() const { return std::string(y_column) + "_se"; }
};

// Every law, in the pipeline's order.
const std::vector<LawSpec>& LawTable();
const LawSpec& Spec(Law law);
// By name or alias; nullptr when unknown.
const LawSpec* FindSpec(const std::string& name);

}  // namespace granrheo::fitting
