#pragma once
// The paper's constants (data/paper/constants.csv) and sampling
// (data/paper/sampling.csv): the one place the paper's numbers enter the code.
//
//   auto paper = granrheo::fitting::ReadPaperConstants(
//       granrheo::fitting::DefaultPaperConstantsPath());
//   double mu0 = paper.Value("mu0");

#include <optional>
#include <string>
#include <vector>

namespace granrheo::fitting {

struct PaperConstant {
  std::string name;
  double value = 0;
  std::optional<double> se;  // absent where the paper quotes no error
  std::string law;           // law or "text"/"figure" for audit-only numbers
  std::string source;        // equation label or figure
  std::string note;
};

struct PaperConstants {
  std::string path;
  std::vector<PaperConstant> constants;

  const PaperConstant* Find(const std::string& name) const;
  // Throws std::out_of_range naming the constant and the file.
  const PaperConstant& Get(const std::string& name) const;
  double Value(const std::string& name) const { return Get(name).value; }
};

// Columns matched by name: name,value,se,law,source,note ('#' lines are
// comments). Throws std::runtime_error naming file and line.
PaperConstants ReadPaperConstants(const std::string& path);

struct PaperRange {
  std::string name;
  double min = 0, max = 0;
  std::string source;
};

struct PaperSampling {
  std::string path;
  std::vector<PaperRange> ranges;
  const PaperRange& Get(const std::string& name) const;  // throws std::out_of_range
};

// Columns name,min,max,source.
PaperSampling ReadPaperSampling(const std::string& path);

// DataDirectory()/paper/constants.csv (common/data_dir.hpp; the CLI's --paper default).
std::string DefaultPaperConstantsPath();
// sampling.csv next to a constants file.
std::string SamplingPathFor(const std::string& constants_path);

}  // namespace granrheo::fitting
