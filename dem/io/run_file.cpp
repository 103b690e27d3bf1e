#include "dem/io/run_file.hpp"

#include <H5Cpp.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <utility>

#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"
#include "granrheo/version.hpp"

namespace granrheo::dem::io {

namespace {

struct SampleField {
  const char* name;
  double Sample::*member;
};

constexpr SampleField kSampleFields[] = {
    {"strain", &Sample::strain},
    {"time", &Sample::time},
    {"sxx", &Sample::sxx},
    {"syy", &Sample::syy},
    {"sxy", &Sample::sxy},
    {"syx", &Sample::syx},
    {"syy_contact", &Sample::syy_contact},
    {"sxy_contact", &Sample::sxy_contact},
    {"mu", &Sample::mu},
    {"phi", &Sample::phi},
    {"Z", &Sample::Z},
    {"nc", &Sample::nc},
    {"F", &Sample::F},
    {"corr", &Sample::corr},
    {"alpha_l", &Sample::alpha_l},
    {"beta", &Sample::beta},
    {"identity_residual", &Sample::identity_residual},
    {"A", &Sample::A},
    {"A_magnitude", &Sample::A_magnitude},
    {"height", &Sample::height},
    {"width", &Sample::width},
    {"max_overlap", &Sample::max_overlap},
    {"kinetic_energy", &Sample::kinetic_energy},
};

struct EstimateField {
  const char* name;
  Estimate Measurements::*member;
};

constexpr EstimateField kEstimates[] = {
    {"mu", &Measurements::mu},
    {"mu_instantaneous", &Measurements::mu_instantaneous},
    {"sxx", &Measurements::sxx},
    {"syy", &Measurements::syy},
    {"sxy", &Measurements::sxy},
    {"syx", &Measurements::syx},
    {"syy_contact", &Measurements::syy_contact},
    {"sxy_contact", &Measurements::sxy_contact},
    {"phi", &Measurements::phi},
    {"Z", &Measurements::Z},
    {"nc", &Measurements::nc},
    {"F", &Measurements::F},
    {"corr", &Measurements::corr},
    {"alpha_l", &Measurements::alpha_l},
    {"beta", &Measurements::beta},
    {"A", &Measurements::A},
    {"A_magnitude", &Measurements::A_magnitude},
    {"kinetic_energy", &Measurements::kinetic_energy},
    {"height", &Measurements::height},
    {"max_overlap", &Measurements::max_overlap},
    {"identity_residual", &Measurements::identity_residual},
};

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
void AttrStr(H5::Group& g, const std::string& name, const std::string& v) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  g.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, v);
}

void Dataset(H5::Group& g, const std::string& name, const std::vector<double>& v) {
  hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims));
  if (!v.empty()) ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}
void DatasetInt(H5::Group& g, const std::string& name, const std::vector<std::int64_t>& v) {
  hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_INT64, H5::DataSpace(1, dims));
  if (!v.empty()) ds.write(v.data(), H5::PredType::NATIVE_INT64);
}

std::string UtcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void WriteScene(H5::Group g, const Scene& s) {
  Attr(g, "I", s.I);
  Attr(g, "C", s.C);
  Attr(g, "K", s.K);
  Attr(g, "W", s.C * std::sqrt(s.K) / s.I);
  AttrInt(g, "grains", s.grains);
  Attr(g, "polydispersity", s.polydispersity);
  Attr(g, "restitution", s.restitution);
  Attr(g, "friction", s.friction);
  Attr(g, "kt_over_k", s.kt_over_k);
  AttrStr(g, "coulomb_base", s.coulomb_base == CoulombBase::kRepulsive ? "repulsive" : "total");
  AttrInt(g, "steps_per_collision", s.steps_per_collision);
  Attr(g, "barostat_gain", s.barostat_gain);
  Attr(g, "barostat_max_rate", s.barostat_max_rate);
  AttrU64(g, "seed", s.seed);
  const PhysicalParameters p = DeriveParameters(s);
  Attr(g, "shear_rate", p.shear_rate);
  Attr(g, "k_n", p.k_n);
  Attr(g, "k_t", p.k_t);
  Attr(g, "f0", p.f0);
  Attr(g, "dt", p.dt);
  Attr(g, "collision_time", p.collision_time);
  Attr(g, "d_min", p.d_min);
  Attr(g, "d_max", p.d_max);
}

void WriteRun(H5::Group g, const RunResult& r) {
  const RunOptions& o = r.options;
  Attr(g, "sample_strain", o.sample_strain);
  Attr(g, "window_strain", o.window_strain);
  Attr(g, "max_transient_strain", o.max_transient_strain);
  Attr(g, "target_mu_rel_se", o.target_mu_rel_se);
  Attr(g, "min_window_strain", o.min_window_strain);
  Attr(g, "check_strain", o.check_strain);
  AttrInt(g, "profile_bins", o.profile_bins);
  AttrInt(g, "steady.batch_size", o.steady.batch_size);
  Attr(g, "steady.max_truncation_fraction", o.steady.max_truncation_fraction);
  Attr(g, "steady.min_transient_strain", o.steady.min_transient_strain);
  Attr(g, "steady.transient_safety_factor", o.steady.transient_safety_factor);
  AttrInt(g, "blocking.min_blocks", o.blocking.min_blocks);
  Attr(g, "blocking.significance", o.blocking.significance);
  AttrInt(g, "blocking.safety_levels", o.blocking.safety_levels);
  Attr(g, "banding.max_deviation", o.banding.max_deviation);
  Attr(g, "banding.z_threshold", o.banding.z_threshold);
  const SimulationOptions& so = r.simulation_options;
  AttrInt(g, "simulation.threads", so.threads);
  AttrInt(g, "simulation.profile_bins", so.profile_bins);
  Attr(g, "simulation.skin", so.skin);
  Attr(g, "simulation.max_overlap", so.max_overlap);
  Attr(g, "simulation.prepare_loose_fraction", so.prepare_loose_fraction);
  Attr(g, "simulation.prepare_final_fraction", so.prepare_final_fraction);
  Attr(g, "simulation.prepare_compression_rate", so.prepare_compression_rate);
  Attr(g, "simulation.prepare_min_strain", so.prepare_min_strain);
  Attr(g, "simulation.prepare_max_strain", so.prepare_max_strain);
  Attr(g, "simulation.prepare_window", so.prepare_window);
  Attr(g, "simulation.prepare_tolerance", so.prepare_tolerance);
  AttrInt(g, "simulation.sort_every", so.sort_every);

  AttrInt(g, "steady_index", static_cast<long long>(r.steady_index));
  Attr(g, "steady_strain", r.steady_strain);
  AttrInt(g, "steady_state_reached", r.steady_state_reached);
  AttrInt(g, "stopped_on_target", r.stopped_on_target);
  Attr(g, "wall_seconds", r.wall_seconds);
  Attr(g, "prepare_seconds", r.prepare_seconds);
  AttrInt(g, "steps", r.steps);
  AttrInt(g, "neighbour_rebuilds", r.neighbour_rebuilds);
  std::string warnings;
  for (const auto& w : r.warnings) warnings += (warnings.empty() ? "" : "\n") + w;
  AttrStr(g, "warnings", warnings);
}

void WriteTimeSeries(H5::Group g, const std::vector<Sample>& samples) {
  std::vector<double> column(samples.size());
  for (const auto& f : kSampleFields) {
    for (std::size_t i = 0; i < samples.size(); ++i) column[i] = samples[i].*(f.member);
    Dataset(g, f.name, column);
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
  }
}

void WriteSteady(H5::Group g, const Measurements& m) {
  AttrInt(g, "samples", static_cast<long long>(m.samples));
  Attr(g, "window_strain", m.window_strain);
  Attr(g, "start_strain", m.start_strain);
  Attr(g, "identity_relative", m.identity_relative);
  AttrInt(g, "banded", m.banded);
  AttrInt(g, "profile_measured", m.profile_measured);
  Attr(g, "profile_max_deviation", m.profile_max_deviation);
  Attr(g, "profile_max_z", m.profile_max_z);
  for (const auto& f : kEstimates) {
    H5::Group q = g.createGroup(f.name);
    const Estimate& e = m.*(f.member);
    Attr(q, "mean", e.mean);
    Attr(q, "se", e.se);
    Attr(q, "se_error", e.se_error);
    Attr(q, "effective_samples", e.effective_samples);
    AttrInt(q, "plateau_found", e.plateau_found);
  }
  if (m.profile_measured) {
    Dataset(g, "profile", m.profile);
    Dataset(g, "profile_se", m.profile_se);
    Dataset(g, "profile_deviation", m.profile_deviation);
  }
}

void WriteMeasurements(H5::Group g, const Measurements& m) {
  const auto values = MeasurementValues(m);
  for (std::size_t i = 0; i < kMeasurementColumnCount; ++i) {
    const std::string name(kMeasurementColumns[i].name);
    if (IsIntegerColumn(name)) {
      DatasetInt(g, name, {name == "seed" ? static_cast<std::int64_t>(m.seed) : std::llround(values[i])});
    } else {
      Dataset(g, name, {values[i]});
    }
  }
}

// Opens `path` read-only; HDF5 errors become std::runtime_error naming it.
template <typename F>
auto WithFile(const std::filesystem::path& path, const std::string& what, F&& f) {
  H5::Exception::dontPrint();
  try {
    H5::H5File file(path.string(), H5F_ACC_RDONLY);
    return f(file);
  } catch (const H5::Exception& e) {
    throw std::runtime_error("run file '" + path.string() + "': cannot read " + what + ": " +
                             e.getDetailMsg());
  }
}

}  // namespace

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
      WriteScene(file.createGroup("/scene"), r.scene);
      WriteRun(file.createGroup("/run"), r);
      WriteTimeSeries(file.createGroup("/timeseries"), r.samples);
      WriteSteady(file.createGroup("/steady"), r.measurements);
      WriteMeasurements(file.createGroup("/measurements"), r.measurements);
      if (options.save_state) {
        H5::Group state = file.createGroup("/state");
        options.save_state(state);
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
      hsize_t dims[1] = {0};
      ds.getSpace().getSimpleExtentDims(dims);
      std::vector<double> v(dims[0]);
      if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);  // converts integers
      out.emplace(name, std::move(v));
    }
    return out;
  });
}

std::vector<double> ReadTimeSeries(const std::filesystem::path& path, const std::string& field) {
  return WithFile(path, "/timeseries/" + field, [&](H5::H5File& file) {
    H5::DataSet ds = file.openDataSet("/timeseries/" + field);
    hsize_t dims[1] = {0};
    ds.getSpace().getSimpleExtentDims(dims);
    std::vector<double> v(dims[0]);
    if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    return v;
  });
}

double ReadAttribute(const std::filesystem::path& path, const std::string& object,
                     const std::string& attribute) {
  return WithFile(path, object + " attribute " + attribute, [&](H5::H5File& file) {
    H5::Group g = file.openGroup(object);
    double v = 0;
    g.openAttribute(attribute).read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  });
}

std::string ReadStringAttribute(const std::filesystem::path& path, const std::string& object,
                                const std::string& attribute) {
  return WithFile(path, object + " attribute " + attribute, [&](H5::H5File& file) {
    H5::Group g = file.openGroup(object);
    H5::Attribute a = g.openAttribute(attribute);
    std::string v;
    a.read(a.getStrType(), v);
    return v;
  });
}

}  // namespace granrheo::dem::io
