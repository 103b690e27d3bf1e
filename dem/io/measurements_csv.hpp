#pragma once
// The measurements CSV: one row per run, columns exactly as
// fitting/measurement_schema.hpp names them (granrheo::kMeasurementColumns).
//
//   io::AppendMeasurementsCsv("out/measurements.csv", result.measurements);
//
// The file is created with the header when absent or empty. When present, its
// header must equal the schema's, or the append is refused (nothing written).
// The append writes a complete copy beside the file and renames it over the
// old one, so a crash leaves the old file or the new one, never half a row.
// Concurrent appenders to one file must be serialised by the caller.

#include <array>
#include <filesystem>
#include <string>

#include "dem/steady_state.hpp"
#include "fitting/measurement_schema.hpp"

namespace granrheo::dem::io {

inline constexpr std::size_t kMeasurementColumnCount = kMeasurementColumns.size();

// True for the columns stored as integers (grains, seed, banded).
bool IsIntegerColumn(std::string_view name);

// Values in schema order. "strain" is the averaging window actually used.
std::array<double, kMeasurementColumnCount> MeasurementValues(const Measurements& m);

std::string MeasurementsCsvHeader();                 // "I,C,K,...,banded" (no newline)
std::string MeasurementsCsvRow(const Measurements& m);  // shortest round-trip decimals

// Empty when `path` is absent, empty, or starts with the schema header;
// otherwise why an append would be refused (to check before a long run).
std::string CheckMeasurementsCsv(const std::filesystem::path& path);

// Throws std::runtime_error naming the file (and the first mismatching column
// for a foreign header, or the I/O failure).
void AppendMeasurementsCsv(const std::filesystem::path& path, const Measurements& m);

}  // namespace granrheo::dem::io
