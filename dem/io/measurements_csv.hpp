#pragma once
// The measurements CSV: one row per run, columns exactly as
// fitting/measurement_schema.hpp names them (granrheo::kMeasurementColumns).
//
//   io::AppendMeasurementsCsv("out/measurements.csv", result.measurements);
//
// One header line, no comment line: the file loads with the defaults of
// pandas.read_csv, csv.DictReader and numpy.genfromtxt(names=True). Numbers
// print with the shortest digits that round-trip (0.1, not 0.10000000000000001).
//
// The file is created with the header when absent or empty. When present, its
// header must equal the schema's, or the append is refused (nothing written).
// One row per case key (I, C, K, seed): appending a case already present
// replaces its row in place. Every write is a complete copy beside the file
// renamed over the old one, under an exclusive flock() on its directory: a
// crash leaves the old file or the new one, and concurrent writers (processes
// or threads) never lose or interleave rows.

#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dem/steady_state.hpp"
#include "fitting/measurement_schema.hpp"

namespace granrheo::dem::io {

inline constexpr std::size_t kMeasurementColumnCount = kMeasurementColumns.size();

// True for the columns stored as integers (grains, seed, banded).
bool IsIntegerColumn(std::string_view name);

// Values in schema order. "strain" is the averaging window actually used.
std::array<double, kMeasurementColumnCount> MeasurementValues(const Measurements& m);

// One cell: shortest round-trip digits, or an integer for integer columns.
std::string FormatCsvNumber(double v, bool integer);

std::string MeasurementsCsvHeader();                 // "I,C,K,...,banded" (no newline)
std::string MeasurementsCsvRow(const Measurements& m);  // shortest round-trip decimals

// Empty when `path` is absent, empty, or starts with the schema header;
// otherwise why an append would be refused (to check before a long run).
std::string CheckMeasurementsCsv(const std::filesystem::path& path);

enum class AppendResult { kAppended, kReplaced };

// Throws std::runtime_error naming the file (and the first mismatching column
// for a foreign header, or the I/O failure).
AppendResult AppendMeasurementsCsv(const std::filesystem::path& path, const Measurements& m);

// Writes the header and the rows `rows_under_lock()` returns (MeasurementsCsvRow
// texts) as the whole file. The rows are gathered while the lock is held, so
// a writer that lists the files it builds them from cannot overwrite a later
// listing with an older one. Throws std::runtime_error.
void WriteMeasurementsCsv(const std::filesystem::path& path,
                          const std::function<std::vector<std::string>()>& rows_under_lock);

}  // namespace granrheo::dem::io
