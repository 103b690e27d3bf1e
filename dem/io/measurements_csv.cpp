#include "dem/io/measurements_csv.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "common/format.hpp"
#include "dem/io/atomic_file.hpp"

namespace granrheo::dem::io {

std::string FormatCsvNumber(double v, bool integer) {
  if (std::isnan(v)) return "";  // not measured: an empty cell (pandas and the fitter read NaN)
  if (integer) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, static_cast<long long>(std::llround(v)));
    return std::string(buf, r.ptr);
  }
  return format::RoundTrip(v);
}

namespace {

std::vector<std::string> SplitCsvLine(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

bool IsIntegerColumn(std::string_view name) {
  return name == "grains" || name == "seed" || name == "banded" || name == "short_window";
}

std::array<double, kMeasurementColumnCount> MeasurementValues(const Measurements& m) {
  std::array<double, kMeasurementColumnCount> v{};
  std::size_t i = 0;
#define GRANRHEO_SCHEMA_VALUE(name, unit, meaning, value) v[i++] = static_cast<double>(value);
  GRANRHEO_MEASUREMENT_COLUMNS(GRANRHEO_SCHEMA_VALUE)
#undef GRANRHEO_SCHEMA_VALUE
  return v;
}

std::string MeasurementsCsvHeader() {
  std::string h;
  for (std::size_t i = 0; i < kMeasurementColumnCount; ++i) {
    if (i) h += ',';
    h += kMeasurementColumns[i].name;
  }
  return h;
}

std::string MeasurementsCsvRow(const Measurements& m) {
  const auto v = MeasurementValues(m);
  std::string row;
  for (std::size_t i = 0; i < kMeasurementColumnCount; ++i) {
    if (i) row += ',';
    const std::string_view name = kMeasurementColumns[i].name;
    // The seed is exact as an integer even beyond 2^53.
    row += name == "seed" ? std::to_string(m.seed) : FormatCsvNumber(v[i], IsIntegerColumn(name));
  }
  return row;
}

namespace {

// Reads `path` (empty string when absent) and checks its header; returns the
// refusal reason or empty.
std::string ReadAndCheck(const std::filesystem::path& path, std::string& content) {
  const std::string where = "measurements CSV '" + path.string() + "'";
  content.clear();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return {};
  std::ifstream in(path, std::ios::binary);
  if (!in) return where + ": cannot open for reading";
  std::ostringstream all;
  all << in.rdbuf();
  content = all.str();
  if (content.empty()) return {};
  const auto have = SplitCsvLine(content.substr(0, content.find('\n')));
  const auto want = SplitCsvLine(MeasurementsCsvHeader());
  for (std::size_t i = 0; i < std::max(have.size(), want.size()); ++i) {
    const std::string h = i < have.size() ? have[i] : "<missing>";
    const std::string w = i < want.size() ? want[i] : "<none>";
    if (h != w) {
      return where + ": header does not match the measurements schema (column " + std::to_string(i + 1) +
             " is '" + h + "', expected '" + w + "'); refusing to append";
    }
  }
  return {};
}

}  // namespace

std::string CheckMeasurementsCsv(const std::filesystem::path& path) {
  std::string content;
  return ReadAndCheck(path, content);
}

namespace {

// Holds an exclusive flock() on the directory of `path` for its lifetime:
// concurrent writers (sweep jobs, array tasks, MPI ranks) take turns, so none
// reads a file another is about to replace. Locking the directory leaves no
// lock file behind (the file itself is replaced by rename, so it cannot hold
// the lock).
class CsvLock {
 public:
  explicit CsvLock(const std::filesystem::path& path) {
    const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error("measurements CSV '" + path.string() + "': cannot open directory '" + dir.string() + "'");
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) {
        ::close(fd_);
        throw std::runtime_error("measurements CSV '" + path.string() + "': cannot lock directory '" + dir.string() + "'");
      }
    }
  }
  ~CsvLock() { ::close(fd_); }  // closing releases the lock
  CsvLock(const CsvLock&) = delete;
  CsvLock& operator=(const CsvLock&) = delete;

 private:
  int fd_ = -1;
};

void WriteWhole(const std::filesystem::path& path, const std::string& content) {
  const std::string where = "measurements CSV '" + path.string() + "'";
  AtomicFile out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(where + ": cannot create '" + out.temp_path().string() + "'");
    f << content;
    f.flush();
    if (!f) throw std::runtime_error(where + ": write failed");
  }
  out.Commit();
}

// The case key of a row: its I, C, K and seed cells (shortest digits, so equal
// numbers have equal text).
std::string RowKey(const std::vector<std::string>& cells) {
  static const std::vector<std::size_t> key = [] {
    std::vector<std::size_t> idx;
    for (const std::string_view c : {"I", "C", "K", "seed"})
      for (std::size_t i = 0; i < kMeasurementColumnCount; ++i)
        if (kMeasurementColumns[i].name == c) idx.push_back(i);
    return idx;
  }();
  std::string k;
  for (const std::size_t i : key) k += (i < cells.size() ? cells[i] : std::string()) + ",";
  return k;
}

}  // namespace

AppendResult AppendMeasurementsCsv(const std::filesystem::path& path, const Measurements& m) {
  const CsvLock lock(path);
  std::string content;
  if (const std::string bad = ReadAndCheck(path, content); !bad.empty()) throw std::runtime_error(bad);
  const std::string row = MeasurementsCsvRow(m);
  const std::string key = RowKey(SplitCsvLine(row));
  std::string out = MeasurementsCsvHeader() + "\n";
  AppendResult result = AppendResult::kAppended;
  std::istringstream in(content);
  std::string line;
  std::getline(in, line);  // the header, checked above
  while (std::getline(in, line)) {
    if (line.empty() || line == "\r") continue;
    if (RowKey(SplitCsvLine(line)) == key) {
      if (result == AppendResult::kAppended) out += row + "\n";  // in place of the first
      result = AppendResult::kReplaced;
      continue;
    }
    out += line + "\n";
  }
  if (result == AppendResult::kAppended) out += row + "\n";
  WriteWhole(path, out);
  return result;
}

void WriteMeasurementsCsv(const std::filesystem::path& path,
                          const std::function<std::vector<std::string>()>& rows_under_lock) {
  const CsvLock lock(path);
  const std::vector<std::string> rows = rows_under_lock();
  std::string content = MeasurementsCsvHeader() + "\n";
  for (const auto& r : rows) content += r + "\n";
  WriteWhole(path, content);
}

}  // namespace granrheo::dem::io
