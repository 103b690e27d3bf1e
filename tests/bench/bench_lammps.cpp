// LAMMPS side of the bench: export our prepared scene as a data file, run
// tests/bench/lammps/in.shear2d on 1 rank / 1 thread, and read LAMMPS's own
// "Loop time of T on 1 procs for S steps with N atoms" line.

#include <H5Cpp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "bench_common.hpp"
#include "dem/contact/pieces.hpp"
#include "dem/engine.hpp"
#include "dem/simulation.hpp"

namespace granrheo::bench {

namespace {

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

bool Executable(const std::string& path) {
  return !path.empty() && ::access(path.c_str(), X_OK) == 0;
}

}  // namespace

std::string FindLammps(const Options& o) {
  if (!o.lmp.empty()) return Executable(o.lmp) ? o.lmp : std::string();
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/lmp";
    if (Executable(candidate)) return candidate;
  }
  return {};
}

LammpsScene ExportToLammps(const Options& o, const PreparedScene& scene) {
  dem::Scene sc;
  sc.I = o.I;
  sc.K = o.K;
  sc.C = scene.C;
  sc.grains = scene.grains;
  sc.seed = o.seed;
  dem::SimulationOptions so;
  so.threads = 1;
  so.skin = o.skin;
  dem::Simulation sim(sc, so);
  sim.Load(scene.checkpoint->openGroup("state"));
  const dem::EngineConfig& cfg = sim.engine().config();
  const dem::LeesEdwardsBox& box = sim.engine().box();
  const auto view = sim.particles();  // wrapped into [0,L) x [0,h)

  LammpsScene s;
  char tmpl[] = "/tmp/granrheo_bench_lammps.XXXXXX";
  if (!::mkdtemp(tmpl)) throw std::runtime_error("bench: cannot create a temp dir for LAMMPS");
  s.dir = tmpl;
  s.data_file = s.dir + "/scene.data";
  s.deck = std::string(GRANRHEO_LAMMPS_DECK_DIR) + "/in.shear2d";
  s.atoms = view.n;
  s.L = box.L;
  s.h = box.h;
  // Lees-Edwards offset (image above shifted by +offset) is the xy tilt, modulo L;
  // LAMMPS wants |xy| <= L/2.
  s.xy = box.offset > 0.5 * box.L ? box.offset - box.L : box.offset;
  s.kn = cfg.k_n;
  s.kt = cfg.k_t;
  s.xmu = cfg.friction;
  s.dt = cfg.dt;
  s.erate = cfg.shear_rate;
  // Our damping is exact per pair: gamma = coef sqrt(k meff). LAMMPS's force is
  // -gamman meff vn with one gamman: pick it for the reduced mass of two grains
  // of the mean mass (rho = 1: m = pi r^2).
  double mean_mass = 0;
  for (int i = 0; i < view.n; ++i) mean_mass += std::numbers::pi * view.radius[i] * view.radius[i];
  mean_mass /= view.n;
  s.mean_pair_mass = 0.5 * mean_mass;
  const auto damping = dem::contact::RestitutionDamping::Make(cfg.restitution, cfg.k_n);
  s.gamman = damping.coef * std::sqrt(cfg.k_n / s.mean_pair_mass);
  s.gammat = 0;  // our tangential law has no dashpot

  std::ofstream out(s.data_file);
  out.precision(17);
  out << "granrheo_bench: prepared sheared packing, " << view.n << " disks, C = " << scene.C
      << "\n\n"
      << view.n << " atoms\n1 atom types\n\n"
      << 0.0 << " " << box.L << " xlo xhi\n"
      << 0.0 << " " << box.h << " ylo yhi\n"
      << -0.5 << " " << 0.5 << " zlo zhi\n"
      << s.xy << " 0 0 xy xz yz\n\n"
      << "Atoms # sphere\n\n";
  // id type diameter density x y z; the deck resets the mass with density/disc.
  std::vector<double> xs(view.n);
  for (int i = 0; i < view.n; ++i) {
    // Into the tilted cell: 0 <= x - xy y/h < L (y is already in [0, h)).
    const double lam = (view.x[i] - s.xy * view.y[i] / box.h) / box.L;
    xs[i] = view.x[i] - box.L * std::floor(lam);
    out << i + 1 << " 1 " << 2 * view.radius[i] << " 1 " << xs[i] << " " << view.y[i] << " 0\n";
  }
  out << "\nVelocities\n\n";
  for (int i = 0; i < view.n; ++i)
    out << i + 1 << " " << view.vx[i] << " " << view.vy[i] << " 0 0 0 " << view.omega[i] << "\n";
  if (!out) throw std::runtime_error("bench: cannot write " + s.data_file);
  return s;
}

LammpsRun RunLammps(const std::string& lmp, const LammpsScene& s, double skin, long warmup,
                    long steps, int index) {
  LammpsRun r;
  const std::string screen = s.dir + "/screen_" + std::to_string(index) + ".txt";
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "cd " << Quote(s.dir) << " && OMP_NUM_THREADS=1 " << Quote(lmp) << " -in "
      << Quote(s.deck) << " -log none -screen " << Quote(screen) << " -var data "
      << Quote(s.data_file) << " -var kn " << s.kn << " -var kt " << s.kt << " -var gamman "
      << s.gamman << " -var gammat " << s.gammat << " -var xmu " << s.xmu << " -var dt " << s.dt
      << " -var erate " << s.erate << " -var skin " << skin << " -var warmup " << warmup
      << " -var steps " << steps << " > /dev/null 2>&1";
  const int rc = std::system(cmd.str().c_str());
  std::ifstream in(screen);
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  if (rc != 0) {
    r.error = "lmp exited with status " + std::to_string(rc);
    const auto e = all.find("ERROR");
    if (e != std::string::npos) r.error += ": " + all.substr(e, all.find('\n', e) - e);
    return r;
  }
  // The last run's loop line and its neighbour-build count.
  const std::regex loop(R"(Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms)");
  const std::regex builds(R"(Neighbor list builds = (\d+))");
  std::smatch m;
  std::string::const_iterator it = all.cbegin();
  std::size_t last_loop_end = std::string::npos;
  while (std::regex_search(it, all.cend(), m, loop)) {
    r.loop_seconds = std::stod(m[1]);
    r.steps = std::stoll(m[3]);
    r.atoms = std::stoll(m[4]);
    last_loop_end = static_cast<std::size_t>(m[0].second - all.cbegin());
    it = m[0].second;
  }
  if (last_loop_end == std::string::npos || r.steps != steps) {
    r.error = "no 'Loop time' line for the timed run in " + screen;
    return r;
  }
  const std::string tail = all.substr(last_loop_end);
  if (std::regex_search(tail, m, builds)) r.rebuilds = std::stoll(m[1]);
  r.ns_per_particle_step =
      r.loop_seconds * 1e9 / (static_cast<double>(r.atoms) * static_cast<double>(r.steps));
  r.ok = true;
  return r;
}

void RemoveLammpsScene(const LammpsScene& s) {
  if (s.dir.empty()) return;
  std::error_code ec;
  std::filesystem::remove_all(s.dir, ec);
}

}  // namespace granrheo::bench
