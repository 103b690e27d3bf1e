// Snapshot files read back and checked against the engine they were written
// from: every grain's id, position, radius; every contact's force; and no
// contact line spanning the cell (periodic contacts go to the image).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/file_text.hpp"

#include <H5Cpp.h>

#include <csignal>

#include "dem/io/checkpoint.hpp"
#include "dem/io/snapshot.hpp"
#include "dem/run.hpp"
#include "dem/simulation.hpp"

namespace fs = std::filesystem;
namespace gd = granrheo::dem;

namespace {

using granrheo::testing::Slurp;

// The numbers of <DataArray ... Name="name" ...> in section `after` (e.g.
// "<Lines>"), in order.
std::vector<double> Array(const std::string& xml, const std::string& name, const std::string& after = "") {
  std::size_t from = after.empty() ? 0 : xml.find(after);
  const std::size_t at = xml.find("Name=\"" + name + "\"", from);
  if (at == std::string::npos) return {};
  const std::size_t open = xml.find('>', at) + 1, close = xml.find("</DataArray>", open);
  std::istringstream in(xml.substr(open, close - open));
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

long Attribute(const std::string& xml, const std::string& name) {
  const std::size_t at = xml.find(name + "=\"");
  return std::stol(xml.substr(at + name.size() + 2));
}

class Snapshot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    gd::Scene scene;
    scene.grains = 300;
    scene.I = 0.1;
    scene.C = 2;
    scene.seed = 4;
    gd::SimulationOptions o;
    o.threads = 1;
    sim_ = new gd::Simulation(scene, o);
    sim_->Prepare();
    sim_->Advance(0.5);
  }
  static void TearDownTestSuite() { delete sim_; }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("granrheo_test_snapshot_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  gd::io::SnapshotFrame Frame() const { return gd::io::CaptureFrame(sim_->engine(), sim_->strain(), sim_->time()); }
  // The engine's grains as a snapshot writes them: wrapped into the cell. The
  // engine wraps only at list rebuilds, so a grain may lie just outside it.
  static gd::ParticleArrays Wrapped() {
    gd::ParticleArrays w = sim_->engine().particles();
    for (std::size_t i = 0; i < w.x.size(); ++i) sim_->engine().box().Wrap(w.x[i], w.y[i], w.vx[i]);
    return w;
  }

  static gd::Simulation* sim_;
  fs::path dir_;
};
gd::Simulation* Snapshot::sim_ = nullptr;

}  // namespace

TEST_F(Snapshot, ExtendedXyzHoldsEveryGrainAndTheCell) {
  gd::io::WriteExtendedXyz(dir_ / "s.xyz", Frame());
  const auto& e = sim_->engine();
  const gd::ParticleArrays p = Wrapped();
  std::istringstream in(Slurp(dir_ / "s.xyz"));
  int n = 0;
  in >> n;
  ASSERT_EQ(n, p.size());
  std::string header;
  std::getline(in, header);
  std::getline(in, header);
  std::ostringstream lattice;
  EXPECT_NE(header.find("Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1"), std::string::npos) << header;
  EXPECT_NE(header.find("pbc=\"T T F\""), std::string::npos);
  double L = 0, h = 0, zero = 0, bx = 0;
  std::istringstream lat(header.substr(header.find("Lattice=\"") + 9));
  lat >> L >> zero >> zero >> bx >> h;
  EXPECT_EQ(L, e.box().L);
  EXPECT_EQ(h, e.box().h);
  // The cell is the sheared one: every contact partner's image (where the
  // engine's Lees-Edwards images put it) is the grain moved by whole cell
  // vectors a = (L, 0) and b = (bx, h). An orthogonal cell fails this for
  // the contacts across y = 0 or h once the offset is not a multiple of L.
  ASSERT_GT(std::fmod(e.box().offset, L), 1e-3 * L) << "the test needs a sheared cell";
  EXPECT_LT(std::abs(bx), 0.5 * L + 1e-12);
  const auto frame = Frame();
  int across = 0;
  for (std::size_t k = 0; k < frame.contacts(); ++k) {
    const int j = frame.cj[k];
    const double dx = frame.xj[k] - frame.x[j], dy = frame.yj[k] - frame.y[j];
    const double nb = std::round(dy / h);
    const double na = (dx - nb * bx) / L;
    EXPECT_NEAR(dy, nb * h, 1e-9 * h) << "contact " << k;
    EXPECT_NEAR(na, std::round(na), 1e-9) << "contact " << k << ": image not on the lattice";
    across += nb != 0;
  }
  EXPECT_GT(across, 0) << "no contact across the sheared boundary";
  for (int i = 0; i < n; ++i) {
    long id;
    double x, y, z, vx, vy, vz, r, w;
    ASSERT_TRUE(in >> id >> x >> y >> z >> vx >> vy >> vz >> r >> w) << "row " << i;
    EXPECT_EQ(id, p.id[i]);
    EXPECT_EQ(x, p.x[i]);  // shortest round-trip digits: exact
    EXPECT_EQ(y, p.y[i]);
    EXPECT_EQ(r, p.radius[i]);
    EXPECT_EQ(vx, p.vx[i]);
  }
}

TEST_F(Snapshot, VtpHoldsGrainsAndContactForcesAndNoLineSpansTheCell) {
  gd::io::WriteVtp(dir_ / "s.vtp", Frame());
  const std::string xml = Slurp(dir_ / "s.vtp");
  const auto& e = sim_->engine();
  const gd::ParticleArrays p = Wrapped();
  const auto c = e.Contacts();
  ASSERT_GT(c.size(), 100u);
  const long points = Attribute(xml, "NumberOfPoints");
  EXPECT_EQ(Attribute(xml, "NumberOfVerts"), p.size());
  EXPECT_EQ(Attribute(xml, "NumberOfLines"), static_cast<long>(c.size()));
  const auto pos = Array(xml, "position"), radius = Array(xml, "radius"), fmag = Array(xml, "force_magnitude");
  ASSERT_EQ(pos.size(), static_cast<std::size_t>(3 * points));
  ASSERT_EQ(radius.size(), static_cast<std::size_t>(points));
  for (int i = 0; i < p.size(); ++i) {
    EXPECT_EQ(pos[3 * i], p.x[i]);
    EXPECT_EQ(radius[i], p.radius[i]);
  }
  ASSERT_EQ(fmag.size(), p.size() + c.size());  // cell data: verts, then lines
  const auto conn = Array(xml, "connectivity", "<Lines>");
  ASSERT_EQ(conn.size(), 2 * c.size());
  int crossing = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    EXPECT_NEAR(fmag[p.size() + k], std::hypot(c.fx[k], c.fy[k]), 1e-12 * (1 + std::hypot(c.fx[k], c.fy[k])));
    const auto a = static_cast<std::size_t>(conn[2 * k]), b = static_cast<std::size_t>(conn[2 * k + 1]);
    EXPECT_EQ(a, static_cast<std::size_t>(c.i[k]));
    crossing += b >= static_cast<std::size_t>(p.size());
    // A line joins the two centres in contact: its length is |r_i - r_j(image)|.
    const double len = std::hypot(pos[3 * a] - pos[3 * b], pos[3 * a + 1] - pos[3 * b + 1]);
    EXPECT_NEAR(len, std::hypot(c.dx[k], c.dy[k]), 1e-9) << "contact " << k;
  }
  EXPECT_GT(crossing, 0) << "a sheared periodic cell has contacts across its boundaries";
  EXPECT_EQ(points, p.size() + crossing);
}

TEST_F(Snapshot, ContactsCsvJoinsTouchingGrainsWithTheirForce) {
  gd::io::WriteContactsCsv(dir_ / "s.contacts.csv", Frame());
  std::ifstream in(dir_ / "s.contacts.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "i,j,x1,y1,x2,y2,force_normal,force_magnitude");
  const gd::ParticleArrays p = Wrapped();
  std::vector<int> at(p.size());  // id -> index
  for (int k = 0; k < p.size(); ++k) at[p.id[k]] = k;
  double total = 0;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::vector<double> v;
    for (std::string cell; std::getline(s, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 8u) << line;
    const int i = at[static_cast<int>(v[0])], j = at[static_cast<int>(v[1])];
    EXPECT_EQ(v[2], p.x[i]);
    EXPECT_EQ(v[3], p.y[i]);
    // The segment ends at j's image in contact with i: touching, so its length
    // is at most the sum of the radii (and no line spans the cell).
    const double len = std::hypot(v[4] - v[2], v[5] - v[3]);
    EXPECT_LE(len, p.radius[i] + p.radius[j] + 1e-12) << "contact " << rows;
    EXPECT_GT(len, 0.5 * (p.radius[i] + p.radius[j])) << "contact " << rows;
    // The far end is grain j or its image one cell period above or below.
    const double h = sim_->engine().box().h, dy = v[5] - p.y[j];
    EXPECT_LT(std::min({std::abs(dy), std::abs(dy - h), std::abs(dy + h)}), 1e-9) << "contact " << rows;
    EXPECT_GE(v[7], std::abs(v[6]) - 1e-12);
    total += v[7];
    ++rows;
  }
  EXPECT_EQ(rows, sim_->engine().Contacts().size());
  EXPECT_GT(total, 0);
}

TEST(Frames, RunKeepsThemThroughACheckpointAndTheyReadBackExactly) {
  gd::Scene scene;
  scene.grains = 150;
  scene.I = 0.3;
  scene.seed = 6;
  gd::SimulationOptions so;
  so.threads = 1;
  gd::RunOptions ro;
  ro.window_strain = 1;
  ro.steady.min_transient_strain = 0.5;
  ro.frame_every_strain = 0.3;
  const gd::RunResult whole = gd::RunSteadyShear(scene, so, ro);
  ASSERT_GE(whole.frames.size(), 6u);
  EXPECT_EQ(whole.frames.front().strain, 0.0);
  EXPECT_EQ(whole.frames.back().strain, whole.simulation->strain());

  // Interrupted at strain ~0.7 (after frames 0, 0.3, 0.6), then resumed.
  const fs::path ckpt = fs::temp_directory_path() / ("granrheo_frames_" + std::to_string(::getpid()) + ".h5");
  volatile std::sig_atomic_t stop = 0;
  gd::RunOptions ro_stop = ro;
  ro_stop.progress = [&](const gd::RunProgress& p) { if (p.strain >= 0.7) stop = 1; };
  gd::RunControl control;
  control.stop = &stop;
  control.checkpoint = [&](const gd::Simulation& sim, const gd::RunLoopState& st) {
    gd::io::WriteCheckpoint(ckpt, scene, so, ro, sim, st, "test");
  };
  const gd::RunResult first = gd::RunSteadyShear(scene, so, ro_stop, control);
  ASSERT_TRUE(first.interrupted);
  gd::io::Checkpoint c = gd::io::ReadCheckpoint(ckpt, scene, so, ro);
  ASSERT_EQ(c.loop.frames.size(), 3u);
  gd::RunControl resume;
  resume.resume_simulation = c.simulation;
  resume.resume_state = c.loop;
  const gd::RunResult rest = gd::RunSteadyShear(scene, so, ro, resume);
  fs::remove(ckpt);
  ASSERT_EQ(rest.frames.size(), whole.frames.size());
  for (std::size_t k = 0; k < whole.frames.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(rest.frames[k].strain, whole.frames[k].strain);
    EXPECT_EQ(rest.frames[k].x, whole.frames[k].x);
    EXPECT_EQ(rest.frames[k].force_magnitude, whole.frames[k].force_magnitude);
  }

  // HDF5 round trip, and a frame's grains lie in the cell.
  const fs::path h5 = fs::temp_directory_path() / ("granrheo_frames_rt_" + std::to_string(::getpid()) + ".h5");
  {
    H5::H5File file(h5.string(), H5F_ACC_TRUNC);
    H5::Group g = file.createGroup("/frames");
    gd::io::WriteFrames(g, whole.frames);
  }
  H5::H5File file(h5.string(), H5F_ACC_RDONLY);
  const auto back = gd::io::ReadFrames(file.openGroup("/frames"), "test");
  fs::remove(h5);
  ASSERT_EQ(back.size(), whole.frames.size());
  const auto& f = back.back();
  EXPECT_EQ(f.id, whole.frames.back().id);
  EXPECT_EQ(f.y, whole.frames.back().y);
  EXPECT_EQ(f.ci, whole.frames.back().ci);
  EXPECT_EQ(f.offset, whole.frames.back().offset);
  // Units on every dataset and attribute of a frame, and the force's sign.
  {
    H5::Group g0 = file.openGroup("/frames").openGroup("000000");
    for (hsize_t k = 0; k < g0.getNumObjs(); ++k) {
      const std::string name = g0.getObjnameByIdx(k);
      EXPECT_TRUE(g0.openDataSet(name).attrExists("unit")) << name;
    }
    for (const char* a : {"strain", "time", "L", "h", "offset"}) EXPECT_TRUE(g0.attrExists(std::string(a) + ".unit")) << a;
    std::string d;
    H5::Attribute desc = g0.openDataSet("force_normal").openAttribute("description");
    desc.read(desc.getStrType(), d);
    EXPECT_NE(d.find("> 0 repulsive"), std::string::npos) << d;
  }
  for (std::size_t i = 0; i < f.grains(); ++i) {
    ASSERT_GE(f.x[i], 0);
    ASSERT_LT(f.x[i], f.L);
    ASSERT_GE(f.y[i], 0);
    ASSERT_LT(f.y[i], f.h);
  }
}
