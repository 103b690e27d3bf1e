// libFuzzer: any bytes as an HDF5 run file (dem/io/run_file.hpp) or
// checkpoint (dem/io/checkpoint.hpp), through every public reader. Contract:
// a reader returns, or throws std::runtime_error (ReadCheckpoint also
// CheckpointMismatch, an std::invalid_argument) whose message names the
// file. A crash, another exception, an abort or a sanitizer report is a bug;
// so is an HDF5 error stack on stderr (scripts/run-fuzz.sh fails on
// "HDF5-DIAG" in the log). The corpus holds real 100-grain run files and a
// checkpoint of the request below (so FirstParameterDifference and
// ReadCheckpoint get past the parameter check), truncated and flipped copies.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "app/simulate_request.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/run_file.hpp"

namespace io = granrheo::dem::io;

namespace {

// The request of the seed files:
//   granrheo simulate --grains 100 --strain 1 --I 0.3 --threads 1 --out x.h5
const granrheo::app::SimulateRequest& Request() {
  static const granrheo::app::SimulateRequest r = [] {
    granrheo::app::SimulateRequest q;
    std::string w[] = {"simulate", "--grains", "100", "--strain", "1", "--I", "0.3", "--threads", "1"};
    char* argv[] = {w[0].data(), w[1].data(), w[2].data(), w[3].data(), w[4].data(),
                    w[5].data(), w[6].data(), w[7].data(), w[8].data()};
    if (granrheo::app::ParseSimulate(9, argv, q) != -1) std::abort();
    return q;
  }();
  return r;
}

const std::string& Path() {
  static const std::string p = [] {
    const std::string path = "/tmp/granrheo-fuzz-run_file-" + std::to_string(::getpid()) + ".h5";
    std::atexit([] { std::remove(Path().c_str()); });
    return path;
  }();
  return p;
}

// Runs one reader: it may return or throw a named runtime_error.
template <typename F>
void Check(F&& read) {
  try {
    (void)read();
  } catch (const io::CheckpointMismatch& e) {
    if (std::string(e.what()).find(Path()) == std::string::npos) __builtin_trap();
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(Path()) == std::string::npos) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& q = Request();
  const std::string& path = Path();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) __builtin_trap();
  }
  Check([&] { return io::ReadStringAttribute(path, "/", "format"); });
  Check([&] { return io::ReadAttribute(path, "/run", "steady_strain"); });
  Check([&] { return io::ReadMeasurementsGroup(path); });
  Check([&] { return io::MeasurementsCsvRowOfRunFile(path); });
  Check([&] { return io::ReadTimeSeries(path, "mu"); });
  Check([&] { return io::ReadTimeSeries(path, "velocity_profile"); });
  Check([&] { return io::ReadSamples(path); });
  Check([&] { return io::FirstParameterDifference(path, q.params.scene, q.params.simulation, q.params.run); });
  Check([&] { return io::ReadCheckpoint(path, q.params.scene, q.params.simulation, q.params.run); });
  return 0;
}
