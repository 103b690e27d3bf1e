#pragma once
// The HDF5 run file: everything needed to trace, re-analyse and resume a run.
//
//   /                 attributes: format ("granrheo-run"), format_version,
//                     granrheo_version, git_describe, created_utc, command_line,
//                     command_history (every command that made the file, oldest
//                     first, one a line: the run, then each `simulate --extend`)
//   /scene            attributes: every Scene field, plus derived parameters
//                     (shear_rate, k_n, k_t, f0, dt, collision_time, d_min, d_max)
//   /run              attributes: every RunOptions / SimulationOptions field, and
//                     steady_index, steady_strain, steady_state_reached,
//                     stopped_on_target, wall_seconds, prepare_seconds, steps,
//                     neighbour_rebuilds, warnings (newline-separated),
//                     extended_by (window strain added by `simulate --extend`,
//                     0 if never: window_strain is the whole, so the same
//                     command with --strain window_strain remakes the file)
//   /timeseries       one 1-D dataset per scalar Sample field (strain, time, sxx,
//                     ...), and velocity_profile (samples x bins) when measured
//   /steady           attributes: samples, window_strain, start_strain,
//                     identity_relative, banded, profile_*; one subgroup per
//                     quantity (mu, phi, Z, ...) with attributes mean, se,
//                     se_error, effective_samples, plateau_found; datasets
//                     profile, profile_se, profile_deviation when measured
//   /measurements     one 1-D dataset per schema column (length 1), as
//                     fitting/measurement_schema.hpp lays out
//   /state            the final Simulation::Save(), when a state writer is given
//   /loop             with /state: the run loop's state after the last sample
//                     (RunResult::final_loop), scalars as the checkpoint's /loop
//                     (WriteLoopScalars: base_strain, next_check, planned,
//                     steady_strain, target_window, prepare_seconds,
//                     elapsed_seconds, next_frame) and frames_kept (how many of
//                     /frames the loop kept; the end frame is not one). Its
//                     series is /timeseries. /state and /loop are what
//                     `simulate --extend` continues from (ReadFinishedRun);
//                     /loop, command_history and extended_by add 968 bytes at 400
//                     and at 10,000 grains (/state: 84 KB and 1.7 MB).
//
// Written to a temp file beside `path` and renamed: a failure leaves no file.

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "dem/run.hpp"
#include "dem/run_parameters.hpp"

namespace H5 { class Group; }

namespace granrheo::dem::io {

struct RunFileOptions {
  std::string command_line;  // recorded as a root attribute
  // Root command_history: every command that made the file, oldest first,
  // one a line ("": command_line alone).
  std::string command_history;
  double extended_by = 0;  // /run extended_by: window strain added by extensions
  // Writes the final particle state into /state (e.g. Simulation::Save).
  // Empty: no /state group.
  std::function<void(H5::Group&)> save_state;
};

// Throws std::runtime_error naming the file on any failure (no file is left).
void WriteRunFile(const std::filesystem::path& path, const RunResult& result,
                  const RunFileOptions& options = {});

// Readers (for tests and tools). Throw std::runtime_error naming file and object.
std::map<std::string, std::vector<double>> ReadMeasurementsGroup(const std::filesystem::path& path);
// The run's measurements-CSV row (io::MeasurementsCsvRow of its /measurements),
// formatted exactly as simulate --csv writes it.
std::string MeasurementsCsvRowOfRunFile(const std::filesystem::path& path);
std::vector<double> ReadTimeSeries(const std::filesystem::path& path, const std::string& field);
// The whole /timeseries group as samples (to re-analyse a finished run).
std::vector<Sample> ReadSamples(const std::filesystem::path& path);
double ReadAttribute(const std::filesystem::path& path, const std::string& object,
                     const std::string& attribute);
std::string ReadStringAttribute(const std::filesystem::path& path, const std::string& object,
                                const std::string& attribute);

using dem::RecordedParameter;  // dem/run_parameters.hpp

// Every parameter of a request (scene, simulation options as used, run
// options) in the order written; derived scene parameters included: the rows
// of RunParameterTable().
std::vector<RecordedParameter> RecordedParameters(const Scene& scene, const SimulationOptions& simulation,
                                                  const RunOptions& run);

// Empty when every parameter the run file records equals the request (so the
// file answers it); otherwise the first difference, e.g.
//   "scene.grains: run file has 100, requested 200".
// Throws std::runtime_error when the file cannot be read.
std::string FirstParameterDifference(const std::filesystem::path& path, const Scene& scene,
                                     const SimulationOptions& simulation, const RunOptions& run);
// ... over the parameters `compared` selects only (e.g. the scene but I).
std::string FirstParameterDifference(const std::filesystem::path& path, const Scene& scene,
                                     const SimulationOptions& simulation, const RunOptions& run,
                                     const std::function<bool(const RecordedParameter&)>& compared);

// The parameters a run file records, read back through RunParameterTable():
// every row a flag can set; a row added after the file was written keeps its
// default. Derived rows (k_n, dt, ...) are not read: they follow from these.
// Throws std::runtime_error naming the file and the attribute.
RunParameters ReadRunParameters(const std::filesystem::path& path);

// What a finished run file keeps to go on from (simulate --extend).
struct FinishedRun {
  RunParameters params;            // ReadRunParameters
  std::vector<Sample> samples;     // /timeseries
  RunLoopState loop;               // /loop's scalars and the frames the loop kept (samples empty)
  std::size_t frames_kept = 0;     // /loop/frames_kept
  std::shared_ptr<Simulation> simulation;  // /state, loaded
  std::string command_line;        // the root's
  std::string command_history;     // the root's (files before it: command_line)
  std::string warm_start;          // /run warm_start
  double extended_by = 0;          // /run extended_by (files before it: 0)
};

// The file has no /state or no /loop: written with no state, or by a granrheo
// from before `simulate --extend`. what() says so and names the file.
class NoFinishedState : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws NoFinishedState, or std::runtime_error naming the file and object.
FinishedRun ReadFinishedRun(const std::filesystem::path& path);
// Throws NoFinishedState unless the file has /state and /loop (nothing else
// is read), std::runtime_error when it cannot be read.
void RequireFinishedState(const std::filesystem::path& path);

// Pieces shared with the checkpoint file (dem/io/checkpoint.hpp): the
// parameter attributes of /scene and /run, a lossless time series, and the
// loop's scalars (RunLoopState but its samples and frames).
void WriteParameterGroups(H5::Group& scene_group, H5::Group& run_group, const Scene& scene,
                          const SimulationOptions& simulation, const RunOptions& run);
void WriteLoopScalars(H5::Group& group, const RunLoopState& loop);
// target_window and next_frame are optional (checkpoints from before them: 0).
void ReadLoopScalars(const H5::Group& group, RunLoopState& loop);
void WriteTimeSeriesGroup(H5::Group& group, const std::vector<Sample>& samples);
std::vector<Sample> ReadTimeSeriesGroup(const H5::Group& group);  // throws on a malformed group

// Names of the scalar Sample fields written under /timeseries.
std::vector<std::string> TimeSeriesFields();

// "2026-12-16T15:30:09Z": the UTC time stamp every output file records.
std::string UtcNow();

}  // namespace granrheo::dem::io
