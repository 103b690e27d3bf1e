#include "fitting/paper.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include "common/data_dir.hpp"
#include "fitting/dataset.hpp"

namespace granrheo::fitting {
namespace {

double ParseNumber(const std::string& text, const std::string& path, int line,
                   const std::string& column) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0')
    throw std::runtime_error(path + ":" + std::to_string(line) + ": column '" + column +
                             "': not a number: '" + text + "'");
  return v;
}

// Rows of a small CSV as name -> field maps, with line numbers.
struct Row {
  int line;
  std::map<std::string, std::string> f;
};

std::vector<Row> ReadTable(const std::string& path, const std::vector<std::string>& required) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open paper file for reading");
  std::vector<std::string> header;
  std::vector<Row> rows;
  std::vector<CsvRecord> records;
  try {
    records = ReadCsvRecords(in);
  } catch (const CsvSyntaxError& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.line) + ": " + e.what());
  }
  for (auto& [lineno, fields] : records) {
    if (header.empty()) {
      header = fields;
      for (const auto& r : required) {
        bool found = false;
        for (const auto& h : header) found = found || h == r;
        if (!found)
          throw std::runtime_error(path + ":" + std::to_string(lineno) + ": column '" + r +
                                   "': missing from header");
      }
      continue;
    }
    if (fields.size() > header.size())
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": row has " +
                               std::to_string(fields.size()) + " fields, header has " +
                               std::to_string(header.size()));
    Row row{lineno, {}};
    for (std::size_t k = 0; k < header.size(); ++k)
      row.f[header[k]] = k < fields.size() ? fields[k] : "";
    rows.push_back(std::move(row));
  }
  if (header.empty()) throw std::runtime_error(path + ": no header line");
  return rows;
}

}  // namespace

const PaperConstant* PaperConstants::Find(const std::string& name) const {
  for (const auto& c : constants)
    if (c.name == name) return &c;
  return nullptr;
}

const PaperConstant& PaperConstants::Get(const std::string& name) const {
  if (const auto* c = Find(name)) return *c;
  throw std::out_of_range(path + ": no paper constant named '" + name + "'");
}

PaperConstants ReadPaperConstants(const std::string& path) {
  PaperConstants out;
  out.path = path;
  for (const auto& row : ReadTable(path, {"name", "value", "se", "law", "source"})) {
    PaperConstant c;
    c.name = row.f.at("name");
    if (c.name.empty())
      throw std::runtime_error(path + ":" + std::to_string(row.line) + ": column 'name': empty");
    if (out.Find(c.name))
      throw std::runtime_error(path + ":" + std::to_string(row.line) + ": constant '" + c.name +
                               "' defined twice");
    c.value = ParseNumber(row.f.at("value"), path, row.line, "value");
    if (!row.f.at("se").empty()) {
      c.se = ParseNumber(row.f.at("se"), path, row.line, "se");
      if (!(*c.se > 0))
        throw std::runtime_error(path + ":" + std::to_string(row.line) +
                                 ": column 'se': must be > 0 or empty");
    }
    c.law = row.f.at("law");
    c.source = row.f.at("source");
    if (row.f.count("note")) c.note = row.f.at("note");
    out.constants.push_back(std::move(c));
  }
  return out;
}

const PaperRange& PaperSampling::Get(const std::string& name) const {
  for (const auto& r : ranges)
    if (r.name == name) return r;
  throw std::out_of_range(path + ": no sampling range named '" + name + "'");
}

PaperSampling ReadPaperSampling(const std::string& path) {
  PaperSampling out;
  out.path = path;
  for (const auto& row : ReadTable(path, {"name", "min", "max"})) {
    PaperRange r;
    r.name = row.f.at("name");
    r.min = ParseNumber(row.f.at("min"), path, row.line, "min");
    r.max = ParseNumber(row.f.at("max"), path, row.line, "max");
    if (row.f.count("source")) r.source = row.f.at("source");
    out.ranges.push_back(std::move(r));
  }
  return out;
}

std::string DefaultPaperConstantsPath() { return (DataDirectory() / "paper" / "constants.csv").string(); }

std::string SamplingPathFor(const std::string& constants_path) {
  return (std::filesystem::path(constants_path).parent_path() / "sampling.csv").string();
}

}  // namespace granrheo::fitting
