#include "dem/io/snapshot.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <H5Cpp.h>

#include "dem/h5util.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"

namespace granrheo::dem::io {

namespace {

// Shortest round-trip text of a double (the measurements CSV's formatter).
std::string D(double v) { return FormatCsvNumber(v, false); }

void Commit(const std::filesystem::path& path, const std::string& text) {
  AtomicFile out(path);
  std::ofstream f(out.temp_path(), std::ios::binary);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("snapshot '" + path.string() + "': cannot write '" + out.temp_path().string() + "'");
  out.Commit();
}

template <class T>
void DataArray(std::ostringstream& o, const char* type, const char* name, int components, const std::vector<T>& v) {
  o << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\"";
  if (components > 1) o << " NumberOfComponents=\"" << components << "\"";
  o << " format=\"ascii\">\n          ";
  for (std::size_t k = 0; k < v.size(); ++k) {
    if constexpr (std::is_floating_point_v<T>) o << D(v[k]);
    else o << v[k];
    o << ((k + 1) % 12 == 0 ? "\n          " : " ");
  }
  o << "\n        </DataArray>\n";
}

}  // namespace

SnapshotFrame CaptureFrame(const Engine& e, double strain, double time) {
  SnapshotFrame f;
  const ParticleArrays& p = e.particles();
  const LeesEdwardsBox& b = e.box();
  const int n = p.size();
  f.strain = strain;
  f.time = time;
  f.L = b.L;
  f.h = b.h;
  f.offset = b.offset;
  f.id.assign(p.id.begin(), p.id.end());
  f.x = p.x;
  f.y = p.y;
  f.vx = p.vx;
  f.vy = p.vy;
  f.omega = p.omega;
  f.radius = p.radius;
  for (int i = 0; i < n; ++i) b.Wrap(f.x[i], f.y[i], f.vx[i]);
  const ContactSnapshot c = e.Contacts();
  for (std::size_t k = 0; k < c.size(); ++k) {
    // The separation is wrap-invariant, so the partner's image is taken from
    // i's wrapped position.
    f.ci.push_back(c.i[k]);
    f.cj.push_back(c.j[k]);
    f.xj.push_back(f.x[c.i[k]] - c.dx[k]);
    f.yj.push_back(f.y[c.i[k]] - c.dy[k]);
    f.force_normal.push_back(c.fn[k]);
    f.force_magnitude.push_back(std::hypot(c.fx[k], c.fy[k]));
  }
  return f;
}

namespace {

// A frame's attributes and datasets, one row each: name, unit, meaning
// (dem/MEASUREMENTS.md) and the SnapshotFrame member. WriteFrame and
// ReadFrame go through these rows; each dataset gets `unit` and
// `description` attributes, each attribute a string "<name>.unit" beside it.
struct FrameScalar {
  const char* name;
  const char* unit;
  double SnapshotFrame::*value;
};
constexpr FrameScalar kFrameAttributes[] = {
    {"strain", "1", &SnapshotFrame::strain},  // shear strain since shear start
    {"time", "t_i", &SnapshotFrame::time},    // since shear start, t_i = d sqrt(rho/P)
    {"L", "d", &SnapshotFrame::L},
    {"h", "d", &SnapshotFrame::h},
    {"offset", "d", &SnapshotFrame::offset},  // the image above is shifted by +offset in x, in [0, L)
};
struct FrameArray {
  const char* name;
  const char* unit;
  const char* meaning;
  std::vector<double> SnapshotFrame::*real = nullptr;    // one of the two
  std::vector<std::int32_t> SnapshotFrame::*index = nullptr;
};
const FrameArray kFrameDatasets[] = {
    {"id", "1", "grain id (stable across frames; rows are in the engine's order)", nullptr, &SnapshotFrame::id},
    {"x", "d", "position, wrapped into [0, L)", &SnapshotFrame::x},
    {"y", "d", "position, wrapped into [0, h)", &SnapshotFrame::y},
    {"vx", "d/t_i", "velocity x (of the wrapped position: Lees-Edwards images differ by gammadot h)",
     &SnapshotFrame::vx},
    {"vy", "d/t_i", "velocity y", &SnapshotFrame::vy},
    {"omega", "1/t_i", "angular velocity, counter-clockwise positive", &SnapshotFrame::omega},
    {"radius", "d", "radius", &SnapshotFrame::radius},
    {"contact_i", "1", "row of grain i of each contact", nullptr, &SnapshotFrame::ci},
    {"contact_j", "1", "row of grain j of each contact", nullptr, &SnapshotFrame::cj},
    {"contact_xj", "d", "x of the image of j that touches i (i's wrapped frame)", &SnapshotFrame::xj},
    {"contact_yj", "d", "y of the image of j that touches i (i's wrapped frame)", &SnapshotFrame::yj},
    {"force_normal", "P d",
     "normal contact force on i from j along the unit vector from j to i: > 0 repulsive, < 0 attractive "
     "(adhesion); j feels the opposite",
     &SnapshotFrame::force_normal},
    {"force_magnitude", "P d", "|f| of the whole contact force (normal and tangential) on i from j",
     &SnapshotFrame::force_magnitude},
};

}  // namespace

void WriteFrame(H5::Group& g, const SnapshotFrame& f) {
  using namespace h5;
  for (const FrameScalar& a : kFrameAttributes) {
    const double v = f.*a.value;
    g.createAttribute(a.name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_DOUBLE, &v);
  }
  for (const FrameArray& d : kFrameDatasets) {
    if (d.real) WriteVector(g, d.name, f.*d.real);
    else WriteVector(g, d.name, f.*d.index);
  }
  for (const FrameScalar& a : kFrameAttributes) WriteString(g, std::string(a.name) + ".unit", a.unit);
  for (const FrameArray& d : kFrameDatasets) {
    H5::DataSet ds = g.openDataSet(d.name);
    WriteString(ds, "unit", d.unit);
    WriteString(ds, "description", d.meaning);
  }
}

SnapshotFrame ReadFrame(const H5::Group& g, const std::string& where) {
  using namespace h5;
  SnapshotFrame f;
  try {
    for (const FrameScalar& a : kFrameAttributes)
      g.openAttribute(a.name).read(H5::PredType::NATIVE_DOUBLE, &(f.*a.value));
    for (const FrameArray& d : kFrameDatasets) {
      if (d.real) f.*d.real = ReadVector<double>(g, d.name);
      else f.*d.index = ReadVector<std::int32_t>(g, d.name);
    }
  } catch (const H5::Exception& e) {
    throw std::runtime_error(where + ": not a snapshot frame (" + e.getDetailMsg() + ")");
  }
  const std::size_t n = f.x.size(), m = f.ci.size();
  for (const auto* v : {&f.y, &f.vx, &f.vy, &f.omega, &f.radius})
    if (v->size() != n) throw std::runtime_error(where + ": grain arrays differ in length");
  if (f.id.size() != n) throw std::runtime_error(where + ": id has the wrong length");
  for (const auto* v : {&f.xj, &f.yj, &f.force_normal, &f.force_magnitude})
    if (v->size() != m) throw std::runtime_error(where + ": contact arrays differ in length");
  if (f.cj.size() != m) throw std::runtime_error(where + ": contact_j has the wrong length");
  for (std::size_t k = 0; k < m; ++k)
    if (f.ci[k] < 0 || f.cj[k] < 0 || static_cast<std::size_t>(f.ci[k]) >= n ||
        static_cast<std::size_t>(f.cj[k]) >= n)
      throw std::runtime_error(where + ": contact " + std::to_string(k) + " names a grain outside 0.." +
                               std::to_string(n ? n - 1 : 0));
  return f;
}

namespace {
std::string FrameName(std::size_t k) {
  char buf[24];  // 20 digits of a size_t at most
  std::snprintf(buf, sizeof buf, "%06zu", k);
  return buf;
}
}  // namespace

void WriteFrames(H5::Group& g, const std::vector<SnapshotFrame>& frames) {
  const long long count = static_cast<long long>(frames.size());
  g.createAttribute("count", H5::PredType::NATIVE_LLONG, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_LLONG, &count);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    H5::Group f = g.createGroup(FrameName(k));
    WriteFrame(f, frames[k]);
  }
}

std::vector<SnapshotFrame> ReadFrames(const H5::Group& g, const std::string& where) {
  long long count = 0;
  try {
    g.openAttribute("count").read(H5::PredType::NATIVE_LLONG, &count);
  } catch (const H5::Exception&) {
    throw std::runtime_error(where + ": no 'count' attribute (not a frame sequence)");
  }
  if (count < 0) throw std::runtime_error(where + ": negative frame count");
  std::vector<SnapshotFrame> out;
  for (long long k = 0; k < count; ++k) {
    const std::string name = FrameName(static_cast<std::size_t>(k));
    if (!g.nameExists(name)) throw std::runtime_error(where + ": frame " + name + " of " + std::to_string(count) + " is missing");
    out.push_back(ReadFrame(g.openGroup(name), where + "/" + name));
  }
  return out;
}

void WriteVtp(const std::filesystem::path& path, const SnapshotFrame& f) {
  const int n = static_cast<int>(f.grains());
  // Points: the grains, then one image point per contact that crosses a
  // periodic boundary (its partner's position seen from grain i).
  std::vector<double> xyz, radius, vel, omega;
  std::vector<int> id, image;
  for (int i = 0; i < n; ++i) {
    xyz.insert(xyz.end(), {f.x[i], f.y[i], 0.0});
    radius.push_back(f.radius[i]);
    vel.insert(vel.end(), {f.vx[i], f.vy[i], 0.0});
    omega.push_back(f.omega[i]);
    id.push_back(static_cast<int>(f.id[i]));
    image.push_back(0);
  }
  std::vector<int> line_end(f.contacts());
  std::vector<double> fnorm(n, 0.0), fmag(n, 0.0);  // cell data: verts first, then lines
  for (std::size_t k = 0; k < f.contacts(); ++k) {
    const int j = f.cj[k];
    const double xj = f.xj[k], yj = f.yj[k];
    if (std::abs(xj - f.x[j]) > 1e-9 * f.L || std::abs(yj - f.y[j]) > 1e-9 * f.h) {
      line_end[k] = static_cast<int>(radius.size());
      xyz.insert(xyz.end(), {xj, yj, 0.0});
      radius.push_back(f.radius[j]);
      vel.insert(vel.end(), {f.vx[j], f.vy[j], 0.0});
      omega.push_back(f.omega[j]);
      id.push_back(static_cast<int>(f.id[j]));
      image.push_back(1);
    } else {
      line_end[k] = j;
    }
    fnorm.push_back(f.force_normal[k]);
    fmag.push_back(f.force_magnitude[k]);
  }
  const std::size_t points = radius.size();
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n"
    << "<!-- granrheo snapshot: strain " << D(f.strain) << ", time " << D(f.time) << ", cell L = "
    << D(f.L) << ", h = " << D(f.h) << ", Lees-Edwards offset " << D(f.offset)
    << ". Grains: vertices (Glyph by 'radius'); contacts: lines (colour by 'force_magnitude'). "
    << "force_normal: the normal force on the line's first grain from its second, along the unit vector from the "
    << "second to the first, > 0 repulsive, < 0 attractive (adhesion); units d = rho = P = 1 (forces in P d). -->\n"
    << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n"
    << "    <Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"" << n << "\" NumberOfLines=\"" << f.contacts()
    << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  o << "      <Points>\n";
  DataArray(o, "Float64", "position", 3, xyz);
  o << "      </Points>\n      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  DataArray(o, "Float64", "radius", 1, radius);
  DataArray(o, "Int32", "id", 1, id);
  DataArray(o, "Float64", "velocity", 3, vel);
  DataArray(o, "Float64", "omega", 1, omega);
  DataArray(o, "UInt8", "periodic_image", 1, image);
  o << "      </PointData>\n      <CellData Scalars=\"force_magnitude\">\n";
  DataArray(o, "Float64", "force_normal", 1, fnorm);
  DataArray(o, "Float64", "force_magnitude", 1, fmag);
  o << "      </CellData>\n      <Verts>\n";
  std::vector<int> conn, off;
  for (int i = 0; i < n; ++i) conn.push_back(i), off.push_back(i + 1);
  DataArray(o, "Int32", "connectivity", 1, conn);
  DataArray(o, "Int32", "offsets", 1, off);
  o << "      </Verts>\n      <Lines>\n";
  conn.clear();
  off.clear();
  for (std::size_t k = 0; k < f.contacts(); ++k) {
    conn.push_back(f.ci[k]);
    conn.push_back(line_end[k]);
    off.push_back(static_cast<int>(2 * (k + 1)));
  }
  DataArray(o, "Int32", "connectivity", 1, conn);
  DataArray(o, "Int32", "offsets", 1, off);
  o << "      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  Commit(path, o.str());
}

namespace {

// The x shift of the cell's second vector: the Lees-Edwards offset taken
// to [-L/2, L/2), the least skewed cell with the same periodic images.
double ShearedCellShift(const SnapshotFrame& f) { return f.offset >= 0.5 * f.L ? f.offset - f.L : f.offset; }

}  // namespace

// One frame of extended XYZ (Ovito, ASE): the cell is the sheared one,
// a = (L, 0, 0) and b = (shift, h, 0), so Ovito draws the periodic images
// where Lees-Edwards puts them; positions stay wrapped into [0, L) x [0, h),
// so some grains lie just outside the drawn parallelogram.
std::string ExtendedXyzText(const SnapshotFrame& f) {
  std::ostringstream o;
  o << f.grains() << "\n"
    << "Lattice=\"" << D(f.L) << " 0 0 " << D(ShearedCellShift(f)) << " " << D(f.h) << " 0 0 0 1\" Origin=\"0 0 0\" pbc=\"T T F\" "
    << "Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:omega:R:1 Time=" << D(f.time)
    << " strain=" << D(f.strain) << " lees_edwards_offset=" << D(f.offset) << "\n";
  for (std::size_t i = 0; i < f.grains(); ++i)
    o << f.id[i] << " " << D(f.x[i]) << " " << D(f.y[i]) << " 0 " << D(f.vx[i]) << " " << D(f.vy[i]) << " 0 "
      << D(f.radius[i]) << " " << D(f.omega[i]) << "\n";
  return o.str();
}

void WriteExtendedXyz(const std::filesystem::path& path, const SnapshotFrame& f) { Commit(path, ExtendedXyzText(f)); }

void WriteContactsCsv(const std::filesystem::path& path, const SnapshotFrame& f) {
  std::ostringstream o;
  o << "i,j,x1,y1,x2,y2,force_normal,force_magnitude\n";
  for (std::size_t k = 0; k < f.contacts(); ++k) {
    const int i = f.ci[k], j = f.cj[k];
    o << f.id[i] << "," << f.id[j] << "," << D(f.x[i]) << "," << D(f.y[i]) << "," << D(f.xj[k]) << ","
      << D(f.yj[k]) << "," << D(f.force_normal[k]) << "," << D(f.force_magnitude[k]) << "\n";
  }
  Commit(path, o.str());
}

}  // namespace granrheo::dem::io
