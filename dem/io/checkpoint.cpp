#include "dem/io/checkpoint.hpp"

#include <H5Cpp.h>

#include "dem/h5util.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/run_file.hpp"
#include "granrheo/version.hpp"

namespace granrheo::dem::io {

void WriteCheckpoint(const std::filesystem::path& path, const Scene& scene, const SimulationOptions& simulation,
                     const RunOptions& run, const Simulation& state, const RunLoopState& loop,
                     const std::string& command_line) {
  H5::Exception::dontPrint();
  AtomicFile out(path);
  try {
    H5::H5File file(out.temp_path().string(), H5F_ACC_TRUNC);
    H5::Group root = file.openGroup("/");
    h5::WriteString(root, "format", "granrheo-checkpoint");
    h5::WriteScalar<std::int64_t>(root, "format_version", 1);
    h5::WriteString(root, "granrheo_version", granrheo::kVersion);
    h5::WriteString(root, "git_describe", granrheo::kGitDescribe);
    h5::WriteString(root, "command_line", command_line);
    H5::Group sg = file.createGroup("/scene");
    H5::Group rg = file.createGroup("/run");
    WriteParameterGroups(sg, rg, scene, SimulationOptionsAsUsed(scene, simulation, run), run);
    H5::Group lg = file.createGroup("/loop");
    WriteLoopScalars(lg, loop);
    H5::Group ts = lg.createGroup("timeseries");
    WriteTimeSeriesGroup(ts, loop.samples);
    H5::Group fg = lg.createGroup("frames");
    WriteFrames(fg, loop.frames);
    H5::Group st = file.createGroup("/state");
    state.Save(st);
    file.close();
  } catch (const H5::Exception& e) {
    throw std::runtime_error("checkpoint '" + path.string() + "': HDF5 error in " + e.getFuncName() + ": " +
                             e.getDetailMsg());
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint '" + path.string() + "': " + e.what());
  }
  out.Commit();
}

Checkpoint ReadCheckpoint(const std::filesystem::path& path, const Scene& scene,
                          const SimulationOptions& simulation, const RunOptions& run) {
  H5::Exception::dontPrint();
  {
    std::string format;
    try {
      format = ReadStringAttribute(path, "/", "format");
    } catch (const std::exception&) {
      throw std::runtime_error("checkpoint '" + path.string() + "': not a readable HDF5 checkpoint");
    }
    if (format != "granrheo-checkpoint")
      throw std::runtime_error("checkpoint '" + path.string() + "': format is '" + format +
                               "', not 'granrheo-checkpoint'");
  }
  std::string diff;
  try {
    diff = FirstParameterDifference(path, scene, simulation, run);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint '" + path.string() + "': " + e.what());
  }
  if (!diff.empty()) {
    const auto at = diff.find("run file has");
    if (at != std::string::npos) diff.replace(at, 12, "checkpoint has");
    throw CheckpointMismatch("checkpoint '" + path.string() + "' is of another run: " + diff);
  }
  Checkpoint c;
  try {
    H5::H5File file(path.string(), H5F_ACC_RDONLY);
    c.command_line = h5::ReadString(file.openGroup("/"), "command_line");
    const H5::Group lg = file.openGroup("/loop");
    ReadLoopScalars(lg, c.loop);
    c.loop.samples = ReadTimeSeriesGroup(lg.openGroup("timeseries"));
    if (c.loop.samples.empty()) throw std::runtime_error("the time series is empty");
    // Checkpoints written before frames existed have none.
    if (lg.nameExists("frames")) c.loop.frames = ReadFrames(lg.openGroup("frames"), "/loop/frames");
    c.simulation = std::make_shared<Simulation>(scene, SimulationOptionsAsUsed(scene, simulation, run));
    c.simulation->Load(file.openGroup("/state"));
  } catch (const H5::Exception& e) {
    throw std::runtime_error("checkpoint '" + path.string() + "': HDF5 error in " + e.getFuncName() + ": " +
                             e.getDetailMsg());
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint '" + path.string() + "': " + e.what());
  }
  return c;
}

}  // namespace granrheo::dem::io
