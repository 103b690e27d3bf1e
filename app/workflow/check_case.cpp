#include "app/workflow/check_case.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "common/format.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/run_parameters.hpp"

namespace fs = std::filesystem;
namespace gd = granrheo::dem;

namespace granrheo::workflow {

namespace {

// Rough peak memory of a run, per grain: particle arrays, pair list with
// histories, neighbour and cell lists (measured: peak RSS 20.7 MB at 200
// grains, 22.3 MB at 5000, --threads 1, i.e. ~0.35 kB per grain; taken ~3x),
// plus per-thread force buffers.
constexpr double kBytesPerGrain = 1000, kBytesPerGrainThread = 32;

double PhysicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

std::string Gigabytes(double bytes) {
  return (bytes >= 1e11 ? format::Fixed(bytes / 1e9, 0) : format::Sig(bytes / 1e9, 3)) + " GB";
}

// The parameters as the table checks them, the memory they need, and the
// command's own intervals.
std::string CheckParameters(const CaseRequest& request) {
  const gd::Scene& scene = request.params.scene;
  const gd::SimulationOptions& sim = request.params.simulation;
  // IsValid() names a field; the user typed a flag ("--strain 0: ...", not window_strain).
  if (std::string why; !sim.IsValid(scene, &why)) return gd::WithFlagName(why);
  if (std::string why; !request.params.run.IsValid(&why)) return gd::WithFlagName(why);
  const long cores = ::sysconf(_SC_NPROCESSORS_ONLN);
  const double threads = sim.threads > 0 ? sim.threads : static_cast<double>(cores > 0 ? cores : 1);
  if (const double need = (kBytesPerGrain + kBytesPerGrainThread * threads) * scene.grains,
      have = PhysicalMemoryBytes();
      have > 0 && need > have)
    return "--grains " + std::to_string(scene.grains) + ": needs about " + Gigabytes(need) +
           " of memory; this machine has " + Gigabytes(have);
  for (const auto& [flag, v] : {std::pair{"--checkpoint-every", request.checkpoint_every_seconds},
                                std::pair{"--checkpoint-strain", request.checkpoint_every_strain},
                                std::pair{"--progress-every", request.progress_every_seconds},
                                std::pair{"--thermo", request.thermo_every_strain}})
    if (!(v >= 0) || !std::isfinite(v)) return std::string(flag) + " " + format::Sig(v) + ": must be >= 0";
  return "";
}

// --out, --csv, --snapshot and the frames that need a run file.
std::string CheckOutputs(const CaseRequest& request) {
  const std::string& out_path = request.out_path;
  const std::string& csv_path = request.csv_path;
  if (!out_path.empty()) {
    if (const std::string bad = CheckOutputPath("--out", out_path); !bad.empty()) return bad;
  }
  // Frames live only in the run file: without one they would be computed and lost.
  if (request.params.run.frame_every_strain > 0 && out_path.empty())
    return "--snapshots " + format::Sig(request.params.run.frame_every_strain) +
           ": frames are kept in the run file's /frames group; give --out FILE.h5 (or --snapshot PREFIX "
           "for one final frame as files)";
  if (!csv_path.empty()) {
    if (const std::string bad = CheckOutputPath("--csv", csv_path); !bad.empty()) return bad;
    if (const std::string bad = gd::io::CheckMeasurementsCsv(csv_path); !bad.empty()) return "--csv: " + bad;
  }
  if (!request.snapshot_prefix.empty())
    for (const char* ext : {".vtp", ".xyz", ".contacts.csv"})
      if (const std::string bad = CheckOutputPath("--snapshot", request.snapshot_prefix + ext); !bad.empty())
        return bad;
  if (!out_path.empty() && !csv_path.empty() && fs::absolute(out_path) == fs::absolute(csv_path))
    return "--out and --csv name the same file";
  return "";
}

// The donor must be this scene but for I (and the seed): same grains,
// sizes, C, K and contact parameters. What follows I is not compared: the
// shear rate, W as run, and at a fixed --W a ranged law's w0 and range
// (what sets those, the law, W asked for and energy_K, still is).
std::string CheckWarmStart(const CaseRequest& request) {
  const std::string& donor = request.warm_start_path;
  if (donor.empty()) return "";
  std::error_code ec;
  if (!fs::is_regular_file(donor, ec)) return "--warm-start " + donor + ": no such file";
  if (!request.out_path.empty() && fs::absolute(request.out_path) == fs::absolute(donor))
    return "--warm-start and --out name the same file";
  const gd::RunParameters& p = request.params;
  try {
    const std::string diff = gd::io::FirstParameterDifference(
        donor, p.scene, p.simulation, p.run, [](const gd::io::RecordedParameter& r) {
          if (r.group != "scene") return false;
          for (const char* follows : {"I", "seed", "shear_rate", "W", "w0", "adhesion_range"})
            if (r.name == follows) return false;
          return true;
        });
    if (!diff.empty()) return "--warm-start " + donor + ": " + diff;
  } catch (const std::exception& e) {
    return "--warm-start " + donor + ": " + e.what();
  }
  return "";
}

// The checkpoint and the log, beside the outputs unless given.
std::string CheckCheckpointAndLog(CaseRequest& request) {
  if (request.checkpoint_path.empty()) request.checkpoint_path = DefaultCheckpointPath(request);
  if (request.log_path.empty()) request.log_path = DefaultLogPath(request);
  if (!request.checkpoint_path.empty()) {
    if (const std::string bad = CheckOutputPath("--checkpoint", request.checkpoint_path); !bad.empty()) return bad;
  } else if (request.resume) {
    return "--resume: nothing to resume from (give --out, --csv or --checkpoint)";
  }
  if (!request.log_path.empty() && request.log_path != kLogOnStdout) {
    if (const std::string bad = CheckOutputPath("--log", request.log_path); !bad.empty()) return bad;
  }
  return "";
}

}  // namespace

std::string CheckOutputPath(const std::string& flag, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.filename().empty()) return flag + ": '" + path + "' is a directory, not a file name";
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return flag + ": '" + path + "' is a directory";
  const std::filesystem::path dir = p.parent_path().empty() ? std::filesystem::path(".") : p.parent_path();
  if (!std::filesystem::is_directory(dir, ec)) return flag + ": directory '" + dir.string() + "' does not exist";
  if (::access(dir.c_str(), W_OK) != 0) return flag + ": directory '" + dir.string() + "' is not writable";
  // access() says yes to root everywhere (e.g. /proc): really create a file.
  std::string name = ".";  // appended, not "." + ...: GCC 12 warns falsely (-Wrestrict) on that
  name += p.filename().string();
  name += ".probe-";
  name += std::to_string(::getpid());
  const std::filesystem::path probe = dir / name;
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return flag + ": cannot create a file in '" + dir.string() + "': " + std::strerror(errno);
  const bool wrote = ::write(fd, "x", 1) == 1;
  const int saved = errno;
  ::close(fd);
  ::unlink(probe.c_str());
  if (!wrote) return flag + ": cannot write a file in '" + dir.string() + "': " + std::strerror(saved);
  return {};
}

std::string CheckCaseParameters(const CaseRequest& request) { return CheckParameters(request); }

std::string CheckCaseRequest(CaseRequest& request) {
  for (const auto& check : {CheckParameters, CheckOutputs, CheckWarmStart})
    if (std::string bad = check(request); !bad.empty()) return bad;
  return CheckCheckpointAndLog(request);
}

}  // namespace granrheo::workflow
