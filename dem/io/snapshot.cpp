#include "dem/io/snapshot.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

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

void Require(const SnapshotFrame& f) {
  if (!f.engine) throw std::invalid_argument("snapshot: no engine given");
}

}  // namespace

void WriteVtp(const std::filesystem::path& path, const SnapshotFrame& frame) {
  Require(frame);
  const Engine& e = *frame.engine;
  const ParticleArrays& p = e.particles();
  const int n = p.size();
  const ContactSnapshot c = e.Contacts();
  // Points: the grains, then one image point per contact that crosses a
  // periodic boundary (its partner's position seen from grain i).
  std::vector<double> xyz, radius, vel, omega;
  std::vector<int> id, image;
  for (int i = 0; i < n; ++i) {
    xyz.insert(xyz.end(), {p.x[i], p.y[i], 0.0});
    radius.push_back(p.radius[i]);
    vel.insert(vel.end(), {p.vx[i], p.vy[i], 0.0});
    omega.push_back(p.omega[i]);
    id.push_back(static_cast<int>(p.id[i]));
    image.push_back(0);
  }
  std::vector<int> line_end(c.size());
  std::vector<double> fnorm(n, 0.0), fmag(n, 0.0);  // cell data: verts first, then lines
  for (std::size_t k = 0; k < c.size(); ++k) {
    const int i = c.i[k], j = c.j[k];
    const double xj = p.x[i] - c.dx[k], yj = p.y[i] - c.dy[k];
    if (std::abs(xj - p.x[j]) > 1e-9 * e.box().L || std::abs(yj - p.y[j]) > 1e-9 * e.box().h) {
      line_end[k] = static_cast<int>(radius.size());
      xyz.insert(xyz.end(), {xj, yj, 0.0});
      radius.push_back(p.radius[j]);
      vel.insert(vel.end(), {p.vx[j], p.vy[j], 0.0});
      omega.push_back(p.omega[j]);
      id.push_back(static_cast<int>(p.id[j]));
      image.push_back(1);
    } else {
      line_end[k] = j;
    }
    fnorm.push_back(c.fn[k]);
    fmag.push_back(std::hypot(c.fx[k], c.fy[k]));
  }
  const std::size_t points = radius.size();
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n"
    << "<!-- granrheo snapshot: strain " << D(frame.strain) << ", time " << D(frame.time) << ", cell L = "
    << D(e.box().L) << ", h = " << D(e.box().h) << ", Lees-Edwards offset " << D(e.box().offset)
    << ". Grains: vertices (Glyph by 'radius'); contacts: lines (colour by 'force_magnitude'). -->\n"
    << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n"
    << "    <Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"" << n << "\" NumberOfLines=\"" << c.size()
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
  for (std::size_t k = 0; k < c.size(); ++k) {
    conn.push_back(c.i[k]);
    conn.push_back(line_end[k]);
    off.push_back(static_cast<int>(2 * (k + 1)));
  }
  DataArray(o, "Int32", "connectivity", 1, conn);
  DataArray(o, "Int32", "offsets", 1, off);
  o << "      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  Commit(path, o.str());
}

void WriteExtendedXyz(const std::filesystem::path& path, const SnapshotFrame& frame) {
  Require(frame);
  const Engine& e = *frame.engine;
  const ParticleArrays& p = e.particles();
  const auto& b = e.box();
  std::ostringstream o;
  o << p.size() << "\n"
    << "Lattice=\"" << D(b.L) << " 0 0 0 " << D(b.h) << " 0 0 0 1\" Origin=\"0 0 0\" pbc=\"T T F\" "
    << "Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1:omega:R:1 Time=" << D(frame.time)
    << " strain=" << D(frame.strain) << " lees_edwards_offset=" << D(b.offset) << "\n";
  for (int i = 0; i < p.size(); ++i)
    o << p.id[i] << " " << D(p.x[i]) << " " << D(p.y[i]) << " 0 " << D(p.vx[i]) << " " << D(p.vy[i]) << " 0 "
      << D(p.radius[i]) << " " << D(p.omega[i]) << "\n";
  Commit(path, o.str());
}

void WriteContactsCsv(const std::filesystem::path& path, const SnapshotFrame& frame) {
  Require(frame);
  const Engine& e = *frame.engine;
  const ParticleArrays& p = e.particles();
  const ContactSnapshot c = e.Contacts();
  std::ostringstream o;
  o << "i,j,x1,y1,x2,y2,force_normal,force_magnitude\n";
  for (std::size_t k = 0; k < c.size(); ++k) {
    const int i = c.i[k], j = c.j[k];
    o << p.id[i] << "," << p.id[j] << "," << D(p.x[i]) << "," << D(p.y[i]) << "," << D(p.x[i] - c.dx[k]) << ","
      << D(p.y[i] - c.dy[k]) << "," << D(c.fn[k]) << "," << D(std::hypot(c.fx[k], c.fy[k])) << "\n";
  }
  Commit(path, o.str());
}

}  // namespace granrheo::dem::io
