#pragma once
// The parameters of a run, one row each: the run file's /scene and /run
// attributes, the reuse comparison (io::FirstParameterDifference), simulate's
// flags and INI keys, their help, the flag named in a validation message and
// the words a sweep hands to each case are all generated from this table.
//
// Adding a parameter: its field (Scene, SimulationOptions or RunOptions, with
// its default), its check in that struct's IsValid(), one row in
// run_parameters.cpp, and its use. Nothing else lists parameters.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "dem/run.hpp"

namespace granrheo::dem {

// What RunSteadyShear takes: everything that defines a run's result.
struct RunParameters {
  Scene scene;
  SimulationOptions simulation;
  RunOptions run;
};

// One scene or run parameter as the run file records it, under /<group>.
struct RecordedParameter {
  using Value = std::variant<double, long long, std::uint64_t, std::string>;
  std::string group;  // "scene" or "run"
  std::string name;   // attribute name, e.g. "grains", "steady.min_transient_strain"
  Value value;
  std::string unit;  // as the run file's "<name>.unit" attribute beside it
  std::string Text() const;  // shortest round-trip digits; strings quoted
};

enum class ParameterSection { kScene, kRun, kOutput };  // simulate --help's groups

struct ParameterRow {
  const char* group;  // run-file group: "scene" or "run"
  const char* name;   // attribute there; IsValid() messages start with it (without "simulation.")
  // simulate's flag and INI key, without "--"; nullptr: recorded only
  // (derived from others, or an internal setting no flag reaches).
  const char* flag;
  ParameterSection section;
  // In d = rho = P = 1 units: "1" for a pure number (strains too), "t_i",
  // "d", "P", "P d", "1/t_i"; "" for a pure number as well (written "1")
  // and for a choice (a string, written "").
  const char* unit;
  const char* help;
  RecordedParameter::Value (*get)(const RunParameters&);
  // Reads `text` into the field: "" or why it cannot (nullptr for recorded-only rows).
  std::string (*set)(RunParameters&, std::string_view text);
};

// Every row, in the order the run file records them.
std::span<const ParameterRow> RunParameterTable();
// The row of flag `flag` (without "--"), of attribute `group`/`name`; nullptr if none.
const ParameterRow* ParameterByFlag(std::string_view flag);
const ParameterRow* ParameterByName(std::string_view group, std::string_view name);

// The row an IsValid() message ("field = value: reason", dem/field_error.hpp)
// is about; nullptr when its field has no row.
const ParameterRow* ParameterOfMessage(std::string_view message);

// `message` with its field named by the flag that sets it, as a user typed
// it: "window_strain = 0: must be > 0" -> "--strain 0: must be > 0".
std::string WithFlagName(const std::string& message);

// The value as a flag takes it back: shortest round-trip digits for reals
// (format::RoundTripG: 0.0123456789 stays 0.0123456789), names for choices.
std::string ValueText(const RecordedParameter::Value& value);

// The recorded rows of `p`, simulation options as given (callers pass them
// as used, SimulationOptionsAsUsed).
std::vector<RecordedParameter> RecordedParametersOf(const RunParameters& p);

}  // namespace granrheo::dem
