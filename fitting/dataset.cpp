#include "fitting/dataset.hpp"

#include "fitting/law_table.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <limits>
#include <set>
#include <sstream>

#include "common/format.hpp"
#include "fitting/measurement_schema.hpp"

namespace granrheo::fitting {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Message(const std::string& file, int line, const std::string& column,
                    const std::string& problem) {
  std::ostringstream m;
  m << file;
  if (line > 0) m << ":" << line;
  m << ": ";
  if (!column.empty()) m << "column '" << column << "': ";
  m << problem;
  return m.str();
}

bool IsSchemaColumn(const std::string& name) {
  for (const auto& c : kMeasurementColumns)
    if (c.name == name) return true;
  return false;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Domain of each column a law can use; returns "" when v is acceptable.
std::string DomainProblem(const std::string& column, double v) {
  if (std::isnan(v)) return "value is NaN or empty";
  if (!std::isfinite(v)) return "value is infinite";
  const bool se = column.size() > 3 && column.compare(column.size() - 3, 3, "_se") == 0;
  if (se) return v > 0 ? "" : "standard error must be > 0 (got " + format::Sig(v) + ")";
  if (column == "I" && !(v > 0)) return "inertial number I must be > 0 (got " + format::Sig(v) + ")";
  if (column == "C" && !(v >= 0)) return "cohesion number C must be >= 0 (got " + format::Sig(v) + ")";
  if (column == "K" && !(v > 0)) return "stiffness number K must be > 0 (got " + format::Sig(v) + ")";
  if (column == "W" && !(v >= 0)) return "W must be >= 0 (got " + format::Sig(v) + ")";
  if (column == "mu" && !(v > 0)) return "friction mu must be > 0 (got " + format::Sig(v) + ")";
  if (column == "phi" && !(v > 0 && v < 1))
    return "solid fraction phi must be in (0,1) (got " + format::Sig(v) + ")";
  if (column == "F" && !(v > 0)) return "force fluctuation F must be > 0 (got " + format::Sig(v) + ")";
  if ((column == "A" || column == "A_filtered") && !(v >= 0))
    return "acceleration fluctuation " + column + " must be >= 0 (got " + format::Sig(v) + ")";
  if (column == "Z" && !(v >= 0)) return "coordination Z must be >= 0 (got " + format::Sig(v) + ")";
  if (column == "nc" && !(v > 0)) return "contact density nc must be > 0 (got " + format::Sig(v) + ")";
  return "";
}

}  // namespace

DatasetError::DatasetError(std::string file, int line, std::string column, std::string problem)
    : std::runtime_error(Message(file, line, column, problem)),
      file_(std::move(file)),
      column_(std::move(column)),
      problem_(std::move(problem)),
      line_(line) {}

bool SourceFile::Has(const std::string& column) const {
  return std::find(columns.begin(), columns.end(), column) != columns.end();
}

bool Dataset::HasColumn(const std::string& name) const {
  if (files.empty() || !columns.count(name)) return false;
  for (const auto& f : files)
    if (!f.Has(name)) return false;
  return true;
}

const std::vector<double>& Dataset::Column(const std::string& name) const {
  const auto it = columns.find(name);
  if (it == columns.end()) throw std::out_of_range("dataset has no column '" + name + "'");
  return it->second;
}

std::string Dataset::Where(std::size_t row) const {
  if (row >= rows()) return "?";
  return files[row_file[row]].path + ":" + std::to_string(row_line[row]);
}

std::string Dataset::Provenance() const {
  std::ostringstream o;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (i) o << "; ";
    o << files[i].path << " (" << files[i].format << ", " << files[i].rows << " rows)";
  }
  return o.str();
}

void Dataset::Append(const Dataset& other) {
  const std::size_t old_rows = rows();
  const int file_offset = static_cast<int>(files.size());
  files.insert(files.end(), other.files.begin(), other.files.end());
  for (int f : other.row_file) row_file.push_back(f + file_offset);
  row_line.insert(row_line.end(), other.row_line.begin(), other.row_line.end());
  std::set<std::string> names;
  for (const auto& [n, _] : columns) names.insert(n);
  for (const auto& [n, _] : other.columns) names.insert(n);
  for (const auto& n : names) {
    auto& dst = columns[n];
    dst.resize(old_rows, kNaN);  // new column: NaN on earlier rows
    const auto it = other.columns.find(n);
    if (it != other.columns.end())
      dst.insert(dst.end(), it->second.begin(), it->second.end());
    else
      dst.resize(old_rows + other.rows(), kNaN);
  }
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (ch != '\r') {
      cur += ch;
    }
  }
  if (quoted) throw std::invalid_argument("unterminated quoted field");
  out.push_back(cur);
  return out;
}

std::vector<CsvRecord> ReadCsvRecords(std::istream& in) {
  std::vector<CsvRecord> out;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    CsvRecord r{lineno, {}};
    try {
      r.fields = SplitCsvLine(line);
    } catch (const std::invalid_argument& e) {
      throw CsvSyntaxError(lineno, e.what());
    }
    for (auto& f : r.fields) f = Trim(f);
    out.push_back(std::move(r));
  }
  return out;
}

Dataset ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DatasetError(path, 0, "", "cannot open file for reading");
  return ReadCsvStream(in, path);
}

Dataset ReadCsvStream(std::istream& in, const std::string& path) {
  Dataset ds;
  SourceFile src{path, "csv", {}, 0};
  std::vector<int> field_to_column;  // -1: ignored
  std::vector<std::string> header;
  std::vector<CsvRecord> records;
  try {
    records = ReadCsvRecords(in);
  } catch (const CsvSyntaxError& e) {
    throw DatasetError(path, e.line, "", e.what());
  }
  bool have_header = false;
  for (auto& [lineno, fields] : records) {
    if (!have_header) {
      have_header = true;
      std::set<std::string> seen;
      for (auto& name : fields) {
        header.push_back(name);
        if (!seen.insert(name).second && IsSchemaColumn(name))
          throw DatasetError(path, lineno, name, "column appears twice in the header");
        if (IsSchemaColumn(name)) {
          field_to_column.push_back(static_cast<int>(src.columns.size()));
          src.columns.push_back(name);
        } else {
          field_to_column.push_back(-1);
        }
      }
      if (src.columns.empty())
        throw DatasetError(path, lineno, "",
                           "header has no measurement-schema column (expected names like I, C, K, mu)");
      for (const auto& c : src.columns) ds.columns[c];
      continue;
    }
    if (fields.size() != header.size())
      throw DatasetError(path, lineno, "",
                         "row has " + std::to_string(fields.size()) + " fields, header has " +
                             std::to_string(header.size()));
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (field_to_column[k] < 0) continue;
      const std::string& text = fields[k];
      double v = kNaN;
      if (!text.empty()) {
        errno = 0;
        char* end = nullptr;
        v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0')
          throw DatasetError(path, lineno, header[k], "not a number: '" + text + "'");
      }
      ds.columns[header[k]].push_back(v);
    }
    ds.row_file.push_back(0);
    ds.row_line.push_back(lineno);
    ++src.rows;
  }
  if (!have_header) throw DatasetError(path, 0, "", "no header line (file empty or only comments)");
  if (src.rows == 0) throw DatasetError(path, 0, "", "no data rows");
  ds.files.push_back(src);
  return ds;
}

Dataset ReadHdf5(const std::string& path) {
  H5::Exception::dontPrint();
  Dataset ds;
  SourceFile src{path, "hdf5", {}, 0};
  if (!std::filesystem::exists(path)) throw DatasetError(path, 0, "", "cannot open file for reading");
  try {
    H5::H5File file(path, H5F_ACC_RDONLY);
    if (H5Lexists(file.getId(), "measurements", H5P_DEFAULT) <= 0)
      throw DatasetError(path, 0, "", "no group '/measurements'");
    H5::Group group = file.openGroup("/measurements");
    bool have_len = false;
    std::size_t len = 0;
    std::string first;
    for (hsize_t i = 0; i < group.getNumObjs(); ++i) {
      const std::string name = group.getObjnameByIdx(i);
      if (!IsSchemaColumn(name)) continue;
      if (group.childObjType(name) != H5O_TYPE_DATASET) continue;
      H5::DataSet d = group.openDataSet(name);
      const H5T_class_t cls = d.getTypeClass();
      if (cls != H5T_FLOAT && cls != H5T_INTEGER)
        throw DatasetError(path, 0, name, "dataset is not numeric");
      H5::DataSpace space = d.getSpace();
      if (space.getSimpleExtentNdims() != 1)
        throw DatasetError(path, 0, name, "dataset must be 1-D");
      hsize_t dims[1] = {0};
      space.getSimpleExtentDims(dims);
      std::vector<double> v(dims[0]);
      if (dims[0] > 0) d.read(v.data(), H5::PredType::NATIVE_DOUBLE);
      if (!have_len) {
        have_len = true;
        len = dims[0];
        first = name;
      } else if (dims[0] != len) {
        throw DatasetError(path, 0, name,
                           "length " + std::to_string(dims[0]) + " differs from column '" + first +
                               "' (" + std::to_string(len) + ")");
      }
      src.columns.push_back(name);
      ds.columns[name] = std::move(v);
    }
    if (src.columns.empty())
      throw DatasetError(path, 0, "", "'/measurements' holds no measurement-schema dataset");
    if (len == 0) throw DatasetError(path, 0, "", "no data rows");
    src.rows = len;
    for (std::size_t r = 0; r < len; ++r) {
      ds.row_file.push_back(0);
      ds.row_line.push_back(static_cast<int>(r + 1));
    }
  } catch (const H5::Exception& e) {
    throw DatasetError(path, 0, "", "HDF5 error: " + e.getDetailMsg());
  }
  ds.files.push_back(src);
  return ds;
}

Dataset ReadDataset(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    const std::filesystem::path in = std::filesystem::path(path) / "measurements.csv";
    throw DatasetError(path, 0, "",
                       "is a directory, not a measurements file" +
                           (std::filesystem::exists(in, ec) ? " (its measurements: " + in.string() + ")"
                                                            : std::string(" (give a CSV or HDF5 file)")));
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".h5" || ext == ".hdf5" || ext == ".hdf") return ReadHdf5(path);
  return ReadCsv(path);
}

Dataset ReadDatasets(const std::vector<std::string>& paths) {
  if (paths.empty()) throw DatasetError("--data", 0, "", "no input file given");
  Dataset all;
  std::vector<std::filesystem::path> seen;
  for (const auto& p : paths) {
    std::error_code ec;
    const auto canonical = std::filesystem::weakly_canonical(p, ec);
    if (!ec && std::find(seen.begin(), seen.end(), canonical) != seen.end())
      throw DatasetError(p, 0, "", "given twice: its rows would be counted twice (halving their variance)");
    if (!ec) seen.push_back(canonical);
    all.Append(ReadDataset(p));
  }
  return all;
}

const std::vector<std::string>& KnownLawNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& spec : LawTable()) {
      v.emplace_back(spec.name);
      v.insert(v.end(), spec.aliases.begin(), spec.aliases.end());
    }
    return v;
  }();
  return names;
}

namespace {
const LawSpec& SpecNamed(const std::string& law) {
  const LawSpec* spec = FindSpec(law);
  if (!spec) throw std::invalid_argument("unknown law '" + law + "'");
  return *spec;
}
}  // namespace

std::vector<std::string> RequiredColumns(const std::string& law) { return SpecNamed(law).columns; }

std::vector<std::string> SigmaColumns(const std::string& law) { return {SpecNamed(law).SigmaColumn()}; }

std::vector<std::string> OptionalColumns(const std::string& law) {
  const LawSpec& s = SpecNamed(law);
  if (*s.energy_column) return {s.energy_column};
  return {};
}

bool DatasetSupportsLaw(const Dataset& ds, const std::string& law) {
  for (const auto& c : RequiredColumns(law))
    if (!ds.HasColumn(c)) return false;
  return true;
}

std::string EmptyRequiredValues(const Dataset& ds, const std::string& law) {
  for (const auto& c : RequiredColumns(law)) {
    if (!ds.HasColumn(c)) continue;
    const auto& v = ds.Column(c);
    std::size_t empty = 0, first = 0;
    for (std::size_t r = 0; r < v.size(); ++r)
      if (std::isnan(v[r]) && empty++ == 0) first = r;
    if (empty > 0)
      return "column '" + c + "' is empty in " + std::to_string(empty) + " of " + std::to_string(v.size()) +
             " rows (first: " + ds.Where(first) + ")";
  }
  return "";
}

void ValidateForLaws(const Dataset& ds, const std::vector<std::string>& laws) {
  std::vector<std::string> used;  // required columns, then SE columns
  std::vector<std::string> need_by;
  auto add = [&](const std::string& c, const std::string& law) {
    if (std::find(used.begin(), used.end(), c) == used.end()) {
      used.push_back(c);
      need_by.push_back(law);
    }
  };
  for (const auto& law : laws)
    for (const auto& c : RequiredColumns(law)) add(c, law);
  // Missing required columns: report per file, before any value check.
  for (std::size_t k = 0; k < used.size(); ++k)
    for (const auto& f : ds.files)
      if (!f.Has(used[k]))
        throw DatasetError(f.path, 0, used[k],
                           "missing required column (needed by law '" + need_by[k] + "')");
  // SE columns and a law's optional inputs (W) are optional, but a file that
  // lacks one while another has it would mix weighted and unweighted points,
  // or W as run with C sqrt(K)/I: reject that too.
  std::vector<std::string> sigma;
  for (const auto& law : laws) {
    std::vector<std::string> optional = SigmaColumns(law);
    for (const auto& c : OptionalColumns(law)) optional.push_back(c);
    for (const auto& c : optional) {
      bool any = false;
      for (const auto& f : ds.files) any = any || f.Has(c);
      if (!any || std::find(sigma.begin(), sigma.end(), c) != sigma.end()) continue;
      for (const auto& f : ds.files)
        if (!f.Has(c))
          throw DatasetError(f.path, 0, c,
                             c.size() > 3 && c.ends_with("_se")
                                 ? "missing, but other input files have it (all files or none must carry "
                                   "standard errors)"
                                 : "missing, but other input files have it (all files or none must carry it)");
      sigma.push_back(c);
      used.push_back(c);
    }
  }
  for (std::size_t r = 0; r < ds.rows(); ++r)
    for (const auto& c : used) {
      const std::string problem = DomainProblem(c, ds.Column(c)[r]);
      if (!problem.empty())
        throw DatasetError(ds.files[ds.row_file[r]].path, ds.row_line[r], c, problem);
    }
  if (ds.rows() == 0) throw DatasetError("--data", 0, "", "no data rows");
  RejectDuplicateRows(ds);
}

void RejectDuplicateRows(const Dataset& ds) {
  // Compared on every column all files carry, bit for bit (NaN included).
  std::vector<const std::vector<double>*> cols;
  for (const auto& [name, values] : ds.columns)
    if (ds.HasColumn(name)) cols.push_back(&values);
  if (cols.empty()) return;
  std::map<std::vector<std::uint64_t>, std::size_t> first;
  for (std::size_t r = 0; r < ds.rows(); ++r) {
    std::vector<std::uint64_t> key;
    key.reserve(cols.size());
    for (const auto* c : cols) key.push_back(std::bit_cast<std::uint64_t>((*c)[r]));
    const auto [it, fresh] = first.emplace(std::move(key), r);
    if (!fresh)
      throw DatasetError(ds.files[ds.row_file[r]].path, ds.row_line[r], "",
                         "the same row as " + ds.Where(it->second) +
                             " (every column equal): a run counted twice halves its variance and sharpens every "
                             "verdict; remove one");
  }
}

void WriteCsv(const Dataset& ds, const std::string& path) {
  std::vector<std::string> cols;
  for (const auto& c : kMeasurementColumns)
    if (ds.columns.count(std::string(c.name))) cols.emplace_back(c.name);
  const std::filesystem::path target(path);
  const std::filesystem::path tmp =
      target.parent_path() / ("." + target.filename().string() + ".tmp");
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    // One header line and no comment above it (pandas, csv.DictReader and
    // numpy.genfromtxt read it with their defaults); shortest round-trip digits.
    for (std::size_t k = 0; k < cols.size(); ++k) out << (k ? "," : "") << cols[k];
    out << "\n";
    for (std::size_t r = 0; r < ds.rows(); ++r) {
      for (std::size_t k = 0; k < cols.size(); ++k) {
        if (k) out << ",";
        const double v = ds.columns.at(cols[k])[r];
        if (std::isnan(v)) continue;
        out << format::RoundTrip(v);
      }
      out << "\n";
    }
    if (!out.flush()) throw std::runtime_error("write failed: " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path + ": " + ec.message());
  }
}

}  // namespace granrheo::fitting
