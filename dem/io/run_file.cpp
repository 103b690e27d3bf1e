#include "dem/io/run_file.hpp"

#include <H5Cpp.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <string_view>
#include <stdexcept>
#include <charconv>
#include <utility>

#include "dem/h5util.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"
#include "granrheo/version.hpp"

namespace granrheo::dem::io {

namespace {

struct SampleField {
  const char* name;
  double Sample::*member;
  const char* unit;
  const char* description;
};

constexpr SampleField kSampleFields[] = {
#define GRANRHEO_SAMPLE_ENTRY(name, unit, meaning) {#name, &Sample::name, unit, meaning},
    GRANRHEO_SAMPLE_FIELDS(GRANRHEO_SAMPLE_ENTRY)
#undef GRANRHEO_SAMPLE_ENTRY
};

// A new Sample field must be added to kSampleFields (run files, checkpoints).
static_assert(sizeof(Sample) == std::size(kSampleFields) * sizeof(double) + sizeof(std::vector<double>),
              "kSampleFields must list every scalar field of Sample");

struct EstimateField {
  const char* name;
  Estimate Measurements::*member;
  const char* field;  // the Sample field averaged (its unit is the estimate's)
};

constexpr EstimateField kEstimates[] = {
    {"mu", &Measurements::mu, "mu"},
#define GRANRHEO_ESTIMATE_ENTRY(name, field) {#name, &Measurements::name, #field},
    GRANRHEO_ESTIMATES(GRANRHEO_ESTIMATE_ENTRY)
#undef GRANRHEO_ESTIMATE_ENTRY
};

// Time series and measurement columns added after the first run-file format:
// absent from older files, where they read as NaN (an empty CSV cell).
bool IsAddedLater(std::string_view name) {
  for (const char* later : {"alpha_l_cc", "A_filtered", "A_filtered_se", "beta", "beta_se", "corr_se", "mu_se_dof",
                            "phi_se_dof", "Z_se_dof", "nc_se_dof", "F_se_dof", "A_se_dof", "short_window", "Z_touching", "Z_touching_se",
                            "Z_touching_se_dof"})
    if (name == later) return true;
  return false;
}

void Attr(H5::Group& g, const std::string& name, double v) {
  g.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_DOUBLE, &v);
}
void AttrInt(H5::Group& g, const std::string& name, long long v) {
  const std::int64_t x = v;
  g.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_INT64, &x);
}
void AttrU64(H5::Group& g, const std::string& name, std::uint64_t v) {
  g.createAttribute(name, H5::PredType::NATIVE_UINT64, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_UINT64, &v);
}
void AttrStr(H5::H5Object& g, const std::string& name, const std::string& v) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  g.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, v);
}

H5::DataSet Dataset(H5::Group& g, const std::string& name, const std::vector<double>& v) {
  hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims));
  if (!v.empty()) ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
  return ds;
}

// The unit and meaning of a dataset, as attributes h5py and ParaView show.
void Describe(H5::DataSet ds, std::string_view unit, std::string_view meaning) {
  AttrStr(ds, "unit", std::string(unit));
  AttrStr(ds, "description", std::string(meaning));
}

H5::DataSet DatasetInt(H5::Group& g, const std::string& name, const std::vector<std::int64_t>& v) {
  hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_INT64, H5::DataSpace(1, dims));
  if (!v.empty()) ds.write(v.data(), H5::PredType::NATIVE_INT64);
  return ds;
}

// An attribute's unit, as the attribute "<name>.unit" beside it (HDF5
// attributes carry no attributes): "1" a pure number, "" text.
void AttrUnit(H5::Group& g, const std::string& name, std::string_view unit) {
  AttrStr(g, name + ".unit", std::string(unit));
}

void WriteParameter(H5::Group& g, const RecordedParameter& p) {
  if (const auto* d = std::get_if<double>(&p.value)) Attr(g, p.name, *d);
  else if (const auto* i = std::get_if<long long>(&p.value)) AttrInt(g, p.name, *i);
  else if (const auto* u = std::get_if<std::uint64_t>(&p.value)) AttrU64(g, p.name, *u);
  else AttrStr(g, p.name, std::get<std::string>(p.value));
  AttrUnit(g, p.name, p.unit);
}

// The run's outcome (not a parameter of the request).
void WriteRunOutcome(H5::Group g, const RunResult& r) {
  auto real = [&](const char* name, double v, const char* unit) { Attr(g, name, v), AttrUnit(g, name, unit); };
  auto whole = [&](const char* name, long long v) { AttrInt(g, name, v), AttrUnit(g, name, "1"); };
  auto text = [&](const char* name, const std::string& v) { AttrStr(g, name, v), AttrUnit(g, name, ""); };
  whole("steady_index", static_cast<long long>(r.steady_index));
  real("steady_strain", r.steady_strain, "1");
  whole("steady_state_reached", r.steady_state_reached);
  whole("stopped_on_target", r.stopped_on_target);
  real("target_window_strain", r.target_window_strain, "1");
  whole("target_mu_met", r.target_mu_met);
  whole("target_phi_met", r.target_phi_met);
  real("wall_seconds", r.wall_seconds, "s");
  real("prepare_seconds", r.prepare_seconds, "s");
  whole("steps", r.steps);
  whole("neighbour_rebuilds", r.neighbour_rebuilds);
  std::string warnings;
  for (const auto& w : r.warnings) warnings += (warnings.empty() ? "" : "\n") + w;
  text("warnings", warnings);
  text("warm_start", r.warm_start);  // "" for a run prepared from scratch
}

void WriteTimeSeries(H5::Group g, const std::vector<Sample>& samples) {
  std::vector<double> column(samples.size());
  for (const auto& f : kSampleFields) {
    for (std::size_t i = 0; i < samples.size(); ++i) column[i] = samples[i].*(f.member);
    Describe(Dataset(g, f.name, column), f.unit, f.description);
  }
  const std::size_t bins = samples.empty() ? 0 : samples.front().velocity_profile.size();
  bool uniform = bins > 0;
  for (const auto& s : samples) uniform = uniform && s.velocity_profile.size() == bins;
  if (uniform) {
    std::vector<double> flat;
    flat.reserve(samples.size() * bins);
    for (const auto& s : samples) flat.insert(flat.end(), s.velocity_profile.begin(), s.velocity_profile.end());
    hsize_t dims[2] = {static_cast<hsize_t>(samples.size()), static_cast<hsize_t>(bins)};
    H5::DataSet ds = g.createDataSet("velocity_profile", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims));
    ds.write(flat.data(), H5::PredType::NATIVE_DOUBLE);
    Describe(ds, "gammadot h", "mean x-velocity per horizontal slab (samples x slabs, bottom to top)");
  }
}

// The unit of sample field `name` ("1" if none: no estimate lacks one).
std::string_view SampleUnit(std::string_view name) {
  for (const auto& f : kSampleFields)
    if (name == f.name) return f.unit;
  return "1";
}

void WriteSteady(H5::Group g, const Measurements& m) {
  auto real = [&](const char* name, double v, const char* unit) { Attr(g, name, v), AttrUnit(g, name, unit); };
  auto whole = [&](const char* name, long long v) { AttrInt(g, name, v), AttrUnit(g, name, "1"); };
  whole("samples", static_cast<long long>(m.samples));
  real("window_strain", m.window_strain, "1");
  real("start_strain", m.start_strain, "1");
  real("identity_relative", m.identity_relative, "1");
  whole("banded", m.banded);
  whole("profile_measured", m.profile_measured);
  real("profile_max_deviation", m.profile_max_deviation, "gammadot h");
  real("profile_max_z", m.profile_max_z, "1");
  for (const auto& f : kEstimates) {
    H5::Group q = g.createGroup(f.name);
    // mean, se, se_error and correlation_time's units; the counts are numbers.
    AttrStr(q, "unit", std::string(SampleUnit(f.field)));
    AttrStr(q, "correlation_time.unit", "1");  // in samples
    const Estimate& e = m.*(f.member);
    Attr(q, "mean", e.mean);
    Attr(q, "se", e.se);
    Attr(q, "se_error", e.se_error);
    Attr(q, "se_dof", SeDegreesOfFreedom(e));
    AttrInt(q, "short_window", ShortWindow(e));
    Attr(q, "effective_samples", e.effective_samples);
    AttrInt(q, "plateau_found", e.plateau_found);
    Attr(q, "se_blocking", e.se_blocking);
    Attr(q, "se_spectral", e.se_spectral);
    Attr(q, "correlation_time", e.correlation_time);
  }
  if (m.profile_measured) {
    Describe(Dataset(g, "profile", m.profile), "gammadot h", "time-averaged x-velocity per slab, bottom to top");
    Describe(Dataset(g, "profile_se", m.profile_se), "gammadot h", "SE of profile");
    Describe(Dataset(g, "profile_deviation", m.profile_deviation), "gammadot h", "profile minus the linear one");
  }
}

void WriteMeasurements(H5::Group g, const Measurements& m) {
  const auto values = MeasurementValues(m);
  for (std::size_t i = 0; i < kMeasurementColumnCount; ++i) {
    const std::string name(kMeasurementColumns[i].name);
    if (IsIntegerColumn(name)) {
      Describe(DatasetInt(g, name, {name == "seed" ? static_cast<std::int64_t>(m.seed) : std::llround(values[i])}),
               kMeasurementColumns[i].unit, kMeasurementColumns[i].meaning);
    } else {
      Describe(Dataset(g, name, {values[i]}), kMeasurementColumns[i].unit, kMeasurementColumns[i].meaning);
    }
  }
}

// Opens `path` read-only; HDF5 errors and the readers' own complaints (a
// malformed object, h5util.hpp's checks) become std::runtime_error naming it.
template <typename F>
auto WithFile(const std::filesystem::path& path, const std::string& what, F&& f) {
  H5::Exception::dontPrint();
  try {
    H5::H5File file(path.string(), H5F_ACC_RDONLY);
    return f(file);
  } catch (const H5::Exception& e) {
    throw std::runtime_error("run file '" + path.string() + "': cannot read " + what + ": " +
                             e.getDetailMsg());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("run file '" + path.string() + "': " + what + ": " + e.what());
  }
}

}  // namespace

std::vector<RecordedParameter> RecordedParameters(const Scene& s, const SimulationOptions& so,
                                                  const RunOptions& o) {
  return RecordedParametersOf(RunParameters{s, so, o});
}

namespace {

// One recorded attribute, read as the type `like` holds (the table's type
// for that row); throws naming `where` when it is not one value.
RecordedParameter::Value ReadRecordedValue(const H5::Group& g, const std::string& name,
                                           const RecordedParameter::Value& like, const std::string& where) {
  H5::Attribute a = g.openAttribute(name);
  h5::CheckOneValue(a, where);
  if (std::holds_alternative<std::string>(like)) {
    std::string x;
    a.read(a.getStrType(), x);
    return x;
  }
  if (std::holds_alternative<double>(like)) {
    double x = 0;
    a.read(H5::PredType::NATIVE_DOUBLE, &x);
    return x;
  }
  if (std::holds_alternative<long long>(like)) {
    std::int64_t x = 0;
    a.read(H5::PredType::NATIVE_INT64, &x);
    return static_cast<long long>(x);
  }
  std::uint64_t x = 0;
  a.read(H5::PredType::NATIVE_UINT64, &x);
  return x;
}

}  // namespace

RunParameters ReadRunParameters(const std::filesystem::path& path) {
  return WithFile(path, "its parameters", [&](H5::H5File& file) {
    RunParameters p;
    for (const ParameterRow& row : RunParameterTable()) {
      if (!row.set) continue;  // derived or internal: follows from the others
      H5::Group g = file.openGroup(std::string("/") + row.group);
      if (!g.attrExists(row.name)) continue;  // added after the file was written: its default
      const std::string where = std::string(row.group) + "." + row.name;
      const RecordedParameter::Value value = ReadRecordedValue(g, row.name, row.get(p), where);
      if (const std::string bad = row.set(p, ValueText(value)); !bad.empty())
        throw std::runtime_error(where + " = " + ValueText(value) + ": " + bad);
    }
    return p;
  });
}

std::string FirstParameterDifference(const std::filesystem::path& path, const Scene& scene,
                                     const SimulationOptions& simulation, const RunOptions& run) {
  return FirstParameterDifference(path, scene, simulation, run, [](const RecordedParameter&) { return true; });
}

std::string FirstParameterDifference(const std::filesystem::path& path, const Scene& scene,
                                     const SimulationOptions& simulation, const RunOptions& run,
                                     const std::function<bool(const RecordedParameter&)>& compared) {
  const auto want = RecordedParameters(scene, SimulationOptionsAsUsed(scene, simulation, run), run);
  // A parameter added after the file was written: its default is the
  // behaviour from before it existed, so a request at the default matches.
  const auto defaults = RecordedParameters(Scene{}, SimulationOptionsAsUsed(scene, SimulationOptions{}, RunOptions{}),
                                           RunOptions{});
  auto is_default = [&](const RecordedParameter& p) {
    for (const auto& d : defaults)
      if (d.group == p.group && d.name == p.name) return d.value == p.value;
    return false;
  };
  return WithFile(path, "its parameters", [&](H5::H5File& file) -> std::string {
    for (const auto& p : want) {
      if (!compared(p)) continue;
      const std::string where = p.group + "." + p.name;
      H5::Group g = file.openGroup("/" + p.group);
      if (!g.attrExists(p.name)) {
        if (is_default(p)) continue;
        return where + ": not recorded in the run file (requested " + p.Text() + ", not its default)";
      }
      RecordedParameter have = p;
      have.value = ReadRecordedValue(g, p.name, p.value, where);
      if (have.value != p.value) return where + ": run file has " + have.Text() + ", requested " + p.Text();
    }
    return std::string();
  });
}

void WriteParameterGroups(H5::Group& scene_group, H5::Group& run_group, const Scene& scene,
                          const SimulationOptions& simulation, const RunOptions& run) {
  for (const auto& p : RecordedParameters(scene, simulation, run))
    WriteParameter(p.group == "scene" ? scene_group : run_group, p);
}

void WriteTimeSeriesGroup(H5::Group& group, const std::vector<Sample>& samples) { WriteTimeSeries(group, samples); }

void WriteLoopScalars(H5::Group& g, const RunLoopState& loop) {
  h5::WriteScalar(g, "base_strain", loop.base_strain);
  h5::WriteScalar(g, "next_check", loop.next_check);
  h5::WriteScalar(g, "planned", loop.planned);
  h5::WriteScalar(g, "steady_strain", loop.steady_strain);
  h5::WriteScalar(g, "target_window", loop.target_window);
  h5::WriteScalar(g, "prepare_seconds", loop.prepare_seconds);
  h5::WriteScalar(g, "elapsed_seconds", loop.elapsed_seconds);
  h5::WriteScalar(g, "next_frame", loop.next_frame);
}

void ReadLoopScalars(const H5::Group& g, RunLoopState& loop) {
  loop.base_strain = h5::ReadScalar<double>(g, "base_strain");
  loop.next_check = h5::ReadScalar<double>(g, "next_check");
  loop.planned = h5::ReadScalar<double>(g, "planned");
  loop.steady_strain = h5::ReadScalar<double>(g, "steady_strain");
  // Checkpoints from before the two-stage SE targets: no window committed yet.
  // (An attribute: nameExists() looks for links only, so it never found it.)
  if (g.attrExists("target_window")) loop.target_window = h5::ReadScalar<double>(g, "target_window");
  loop.prepare_seconds = h5::ReadScalar<double>(g, "prepare_seconds");
  loop.elapsed_seconds = h5::ReadScalar<double>(g, "elapsed_seconds");
  // Checkpoints from before frames existed.
  if (g.attrExists("next_frame")) loop.next_frame = h5::ReadScalar<double>(g, "next_frame");
}

void RequireFinishedState(const std::filesystem::path& path) {
  const bool has = WithFile(path, "/state and /loop",
                            [](H5::H5File& file) { return file.nameExists("/state") && file.nameExists("/loop"); });
  if (has) return;
  std::string made_by;
  try {
    made_by = ReadStringAttribute(path, "/", "command_line");
  } catch (const std::exception&) {
  }
  std::string why = "run file '";
  why += path.string();
  why += "' holds no final state to go on from (/state and /loop): it was written by a granrheo from before "
         "'simulate --extend'";
  if (!made_by.empty()) why += "; remake it with this version: " + made_by;
  throw NoFinishedState(why);
}

namespace {

// A run file's root or /run string attribute, or `fallback` when absent.
std::string StringOr(const H5::Group& g, const std::string& name, const std::string& fallback) {
  if (!g.attrExists(name)) return fallback;
  H5::Attribute a = g.openAttribute(name);
  h5::CheckOneValue(a, name);
  std::string v;
  a.read(a.getStrType(), v);
  return v;
}

// /loop, the frames it kept, the records of the commands that made the file.
void ReadFinishedRecords(H5::H5File& file, FinishedRun& f) {
  const H5::Group lg = file.openGroup("/loop");
  ReadLoopScalars(lg, f.loop);
  f.frames_kept = static_cast<std::size_t>(h5::ReadScalar<std::int64_t>(lg, "frames_kept"));
  if (f.frames_kept > 0) {
    std::vector<SnapshotFrame> frames = ReadFrames(file.openGroup("/frames"), "/frames");
    if (frames.size() < f.frames_kept) throw std::runtime_error("/loop/frames_kept is more than /frames holds");
    frames.resize(f.frames_kept);
    f.loop.frames = std::move(frames);
  }
  const H5::Group root = file.openGroup("/"), run = file.openGroup("/run");
  f.command_line = StringOr(root, "command_line", "");
  f.command_history = StringOr(root, "command_history", f.command_line);
  f.warm_start = StringOr(run, "warm_start", "");
  if (run.attrExists("extended_by")) {
    const H5::Attribute a = run.openAttribute("extended_by");
    h5::CheckOneValue(a, "extended_by");
    a.read(H5::PredType::NATIVE_DOUBLE, &f.extended_by);
  }
}

}  // namespace

FinishedRun ReadFinishedRun(const std::filesystem::path& path) {
  RequireFinishedState(path);
  FinishedRun f;
  f.params = ReadRunParameters(path);
  f.samples = ReadSamples(path);
  if (f.samples.empty()) throw std::runtime_error("run file '" + path.string() + "': /timeseries is empty");
  WithFile(path, "/loop", [&](H5::H5File& file) {
    ReadFinishedRecords(file, f);
    const RunParameters& p = f.params;
    f.simulation = std::make_shared<Simulation>(p.scene, SimulationOptionsAsUsed(p.scene, p.simulation, p.run));
    f.simulation->Load(file.openGroup("/state"));
    return 0;
  });
  return f;
}

std::vector<Sample> ReadTimeSeriesGroup(const H5::Group& group) {
  std::vector<Sample> samples;
  for (const auto& f : kSampleFields) {
    if (!group.nameExists(f.name) && IsAddedLater(f.name)) {
      continue;  // filled with NaN below, once the length is known
    }
    H5::DataSet ds = group.openDataSet(f.name);
    std::vector<double> v(h5::Length1D(ds, f.name, sizeof(double)));
    if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    if (samples.empty()) samples.resize(v.size());
    if (v.size() != samples.size()) throw std::runtime_error(std::string("time series '") + f.name + "' has the wrong length");
    for (std::size_t i = 0; i < v.size(); ++i) samples[i].*(f.member) = v[i];
  }
  for (const auto& f : kSampleFields)
    if (!group.nameExists(f.name))
      for (auto& s : samples) s.*(f.member) = std::numeric_limits<double>::quiet_NaN();
  if (group.nameExists("velocity_profile")) {
    H5::DataSet ds = group.openDataSet("velocity_profile");
    const auto [rows, bins] = h5::Extent2D(ds, "velocity_profile", sizeof(double));
    const hsize_t dims[2] = {rows, bins};
    if (dims[0] != samples.size()) throw std::runtime_error("velocity_profile has the wrong number of rows");
    std::vector<double> flat(dims[0] * dims[1]);
    if (!flat.empty()) ds.read(flat.data(), H5::PredType::NATIVE_DOUBLE);
    for (std::size_t i = 0; i < samples.size(); ++i)
      samples[i].velocity_profile.assign(flat.begin() + i * dims[1], flat.begin() + (i + 1) * dims[1]);
  }
  return samples;
}

std::vector<std::string> TimeSeriesFields() {
  std::vector<std::string> out;
  for (const auto& f : kSampleFields) out.emplace_back(f.name);
  return out;
}

void WriteRunFile(const std::filesystem::path& path, const RunResult& r, const RunFileOptions& options) {
  H5::Exception::dontPrint();
  AtomicFile out(path);
  try {
    {
      H5::H5File file(out.temp_path().string(), H5F_ACC_TRUNC);
      H5::Group root = file.openGroup("/");
      AttrStr(root, "format", "granrheo-run");
      AttrInt(root, "format_version", 1);
      AttrStr(root, "granrheo_version", granrheo::kVersion);
      AttrStr(root, "git_describe", granrheo::kGitDescribe);
      AttrStr(root, "created_utc", UtcNow());
      AttrStr(root, "command_line", options.command_line);
      AttrStr(root, "command_history",
              options.command_history.empty() ? options.command_line : options.command_history);
      H5::Group scene = file.createGroup("/scene");
      H5::Group run = file.createGroup("/run");
      WriteParameterGroups(scene, run, r.scene, r.simulation_options, r.options);
      WriteRunOutcome(run, r);
      Attr(run, "extended_by", options.extended_by);
      AttrUnit(run, "extended_by", "1");  // strain
      WriteTimeSeries(file.createGroup("/timeseries"), r.samples);
      WriteSteady(file.createGroup("/steady"), r.measurements);
      WriteMeasurements(file.createGroup("/measurements"), r.measurements);
      if (!r.frames.empty()) {
        H5::Group frames = file.createGroup("/frames");
        io::WriteFrames(frames, r.frames);
      }
      if (options.save_state) {
        H5::Group state = file.createGroup("/state");
        options.save_state(state);
        // The loop beside the state: both are what an extension goes on from.
        H5::Group loop = file.createGroup("/loop");
        WriteLoopScalars(loop, r.final_loop);
        h5::WriteScalar<std::int64_t>(loop, "frames_kept", static_cast<std::int64_t>(r.loop_frames));
      }
      file.close();
    }
  } catch (const H5::Exception& e) {
    throw std::runtime_error("run file '" + path.string() + "': HDF5 error in " + e.getFuncName() +
                             ": " + e.getDetailMsg());
  } catch (const std::exception& e) {
    throw std::runtime_error("run file '" + path.string() + "': " + e.what());
  }
  out.Commit();
}

std::map<std::string, std::vector<double>> ReadMeasurementsGroup(const std::filesystem::path& path) {
  return WithFile(path, "/measurements", [](H5::H5File& file) {
    std::map<std::string, std::vector<double>> out;
    H5::Group g = file.openGroup("/measurements");
    for (hsize_t i = 0; i < g.getNumObjs(); ++i) {
      const std::string name = g.getObjnameByIdx(i);
      H5::DataSet ds = g.openDataSet(name);
      std::vector<double> v(h5::Length1D(ds, name, sizeof(double)));
      if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);  // converts integers
      out.emplace(name, std::move(v));
    }
    return out;
  });
}

std::string MeasurementsCsvRowOfRunFile(const std::filesystem::path& path) {
  return WithFile(path, "/measurements", [](H5::H5File& file) {
    H5::Group g = file.openGroup("/measurements");
    std::string row;
    for (std::size_t i = 0; i < kMeasurementColumnCount; ++i) {
      const std::string name(kMeasurementColumns[i].name);
      if (!g.nameExists(name) && IsAddedLater(name)) {
        if (i) row += ',';
        continue;  // an empty cell: NaN to the readers
      }
      if (!g.nameExists(name))
        throw std::runtime_error("/measurements has no column '" + name + "'");
      H5::DataSet ds = g.openDataSet(name);
      if (h5::Length1D(ds, name, sizeof(double)) != 1)
        throw std::runtime_error("/measurements/" + name + " is not one value");
      if (i) row += ',';
      if (IsIntegerColumn(name)) {
        std::int64_t x = 0;  // exact, also for seeds beyond 2^53
        ds.read(&x, H5::PredType::NATIVE_INT64);
        // The seed was stored as the int64 of its uint64 bits (WriteMeasurements).
        row += name == "seed" ? std::to_string(static_cast<std::uint64_t>(x)) : std::to_string(x);
      } else {
        double x = 0;
        ds.read(&x, H5::PredType::NATIVE_DOUBLE);
        row += FormatCsvNumber(x, false);
      }
    }
    return row;
  });
}

std::vector<Sample> ReadSamples(const std::filesystem::path& path) {
  return WithFile(path, "/timeseries", [](H5::H5File& file) { return ReadTimeSeriesGroup(file.openGroup("timeseries")); });
}

std::vector<double> ReadTimeSeries(const std::filesystem::path& path, const std::string& field) {
  return WithFile(path, "/timeseries/" + field, [&](H5::H5File& file) {
    H5::DataSet ds = file.openDataSet("/timeseries/" + field);
    std::vector<double> v(h5::Length1D(ds, "/timeseries/" + field, sizeof(double)));
    if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    return v;
  });
}

double ReadAttribute(const std::filesystem::path& path, const std::string& object,
                     const std::string& attribute) {
  return WithFile(path, object + " attribute " + attribute, [&](H5::H5File& file) {
    H5::Group g = file.openGroup(object);
    double v = 0;
    const H5::Attribute a = g.openAttribute(attribute);
    h5::CheckOneValue(a, attribute);
    a.read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  });
}

std::string ReadStringAttribute(const std::filesystem::path& path, const std::string& object,
                                const std::string& attribute) {
  return WithFile(path, object + " attribute " + attribute, [&](H5::H5File& file) {
    H5::Group g = file.openGroup(object);
    H5::Attribute a = g.openAttribute(attribute);
    h5::CheckOneValue(a, attribute);
    std::string v;
    a.read(a.getStrType(), v);
    return v;
  });
}

std::string UtcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace granrheo::dem::io
