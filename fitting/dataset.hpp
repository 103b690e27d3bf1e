#pragma once
// Measurement datasets: read the schema of fitting/measurement_schema.hpp from
// CSV or HDF5, concatenate several files with per-row provenance, and validate
// the columns a set of laws needs. Every error names file, line and column.
//
//   auto ds = granrheo::fitting::ReadDatasets({"runs.csv", "more.h5"});
//   granrheo::fitting::ValidateForLaws(ds, {"mu_d", "mu"});   // throws DatasetError

#include <cstddef>
#include <istream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace granrheo::fitting {

// Bad input. what() is a complete message, e.g.
//   "runs.csv:12: column 'mu_se': standard error must be > 0 (got 0)".
class DatasetError : public std::runtime_error {
 public:
  DatasetError(std::string file, int line, std::string column, std::string problem);
  const std::string& file() const { return file_; }
  int line() const { return line_; }            // CSV line (1-based); HDF5: row + 1; 0 = whole file
  const std::string& column() const { return column_; }  // empty: not about one column
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, column_, problem_;
  int line_;
};

struct SourceFile {
  std::string path;
  std::string format;                 // "csv" or "hdf5"
  std::vector<std::string> columns;   // schema columns present in this file
  std::size_t rows = 0;
  bool Has(const std::string& column) const;
};

// One row per steady-flow run. Only schema columns are kept; a column absent
// from some file holds NaN on that file's rows (ValidateForLaws reports it).
struct Dataset {
  std::vector<SourceFile> files;
  std::map<std::string, std::vector<double>> columns;
  std::vector<int> row_file;   // index into files
  std::vector<int> row_line;   // CSV line number, or HDF5 row index + 1

  std::size_t rows() const { return row_file.size(); }
  // True when every file has the column (so every row has a value).
  bool HasColumn(const std::string& name) const;
  const std::vector<double>& Column(const std::string& name) const;  // throws if absent
  // "file:line" for a row, for messages.
  std::string Where(std::size_t row) const;
  // "runs.csv (csv, 40 rows); more.h5 (hdf5, 12 rows)".
  std::string Provenance() const;
  // Append other's rows (files and provenance kept).
  void Append(const Dataset& other);
};

// CSV: header by name, '#' comment lines and blank lines skipped, fields may
// be double-quoted, extra (non-schema) columns ignored. Schema columns must
// hold numbers ("nan"/"inf" parse and are rejected later by validation; an
// empty field reads as NaN). Throws DatasetError.
Dataset ReadCsv(const std::string& path);
// The same from a stream; `path` names it in messages and provenance.
Dataset ReadCsvStream(std::istream& in, const std::string& path);
// HDF5: group "/measurements", one 1-D dataset per column, equal lengths;
// integer datasets are converted to double. Throws DatasetError.
Dataset ReadHdf5(const std::string& path);
// By extension: .h5/.hdf5/.hdf -> HDF5, anything else CSV.
Dataset ReadDataset(const std::string& path);
// Reads and concatenates, in order. Throws DatasetError on the first problem
// (also for an empty list).
Dataset ReadDatasets(const std::vector<std::string>& paths);

// Law names understood by the pipeline and the validator.
//   mu_d, mu (alias g), mu_joint, phi, F0, quasi_static, acceleration, kappa
const std::vector<std::string>& KnownLawNames();
// Columns a law needs (required) and its optional SE columns.
std::vector<std::string> RequiredColumns(const std::string& law);
std::vector<std::string> SigmaColumns(const std::string& law);
// Inputs a law reads where the dataset has them (W: the law's own cohesion
// energy number; without it, C sqrt(K)/I).
std::vector<std::string> OptionalColumns(const std::string& law);
// True when every file has the law's required columns.
bool DatasetSupportsLaw(const Dataset& ds, const std::string& law);
// "" when every row has a value in each of the law's required columns, else
// which column is empty in how many rows and where first (e.g. a merge of
// files written before that column existed).
std::string EmptyRequiredValues(const Dataset& ds, const std::string& law);

// Checks, for every row and every column the laws use: present in every file,
// finite, and in the law's domain (I > 0, C >= 0, K > 0, W >= 0, mu > 0,
// phi in (0,1), F > 0, A >= 0, Z >= 0, nc > 0); SE columns, when present,
// finite and > 0. Throws DatasetError naming the first bad file/line/column.
// Unknown law names throw std::invalid_argument.
void ValidateForLaws(const Dataset& ds, const std::vector<std::string>& laws);
// Throws DatasetError naming both rows when two rows are equal in every
// column the files share (the same file given twice, a row pasted twice):
// fitted twice, a run's weight doubles and every SE shrinks by sqrt(2).
// ValidateForLaws calls it.
void RejectDuplicateRows(const Dataset& ds);

// Splits one CSV line (RFC 4180 quoting, no embedded newlines). Throws
// std::invalid_argument on an unterminated quote.
std::vector<std::string> SplitCsvLine(const std::string& line);

// One non-blank, non-comment ('#') CSV line, split into trimmed fields.
struct CsvRecord {
  int line;  // 1-based line number in the file
  std::vector<std::string> fields;
};
struct CsvSyntaxError : std::invalid_argument {
  int line;
  CsvSyntaxError(int l, const std::string& what) : std::invalid_argument(what), line(l) {}
};
// Every record of a CSV stream, header included. Throws CsvSyntaxError.
std::vector<CsvRecord> ReadCsvRecords(std::istream& in);

// Writes a dataset as CSV (columns in schema order), atomically: to a
// temporary file next to `path`, then renamed. Throws std::runtime_error.
void WriteCsv(const Dataset& ds, const std::string& path);

}  // namespace granrheo::fitting
