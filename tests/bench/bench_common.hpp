#pragma once
// Shared pieces of granrheo_bench: options, statistics, and the two
// measurement back ends (our engine: bench_engine.cpp, LAMMPS: bench_lammps.cpp).
// See tests/bench/README.md for what is measured and how.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace granrheo::dem { class Simulation; }
namespace H5 { class H5File; }

namespace granrheo::bench {

struct Options {
  std::vector<int> grains{1000, 10000, 100000};
  std::vector<int> threads{1, 2};
  std::vector<double> C{0.0, 10.0};
  double I = 0.1;
  double K = 1e-3;
  long steps = 0;          // 0: default per N (DefaultSteps)
  int repeats = 3;
  bool quick = false;
  double skin = 0.3;       // our Verlet skin, units of d
  int steps_per_collision = 0;  // dt = t_c / this; 0: the engine's default (dem::Scene)
  double warmup_strain = 0.1;
  // Preparation: a dense sheared packing, not a certified steady state.
  double prepare_min_strain = 0.3;
  double prepare_max_strain = 1.0;
  int prepare_threads = 0;  // 0: the largest of `threads`
  // LAMMPS side by side.
  bool lammps = true;
  std::string lmp;         // empty: look for lmp on PATH
  int lammps_grains = 10000;
  std::vector<double> lammps_skins{0.2, 0.6};
  long lammps_steps = 0;   // 0: same as ours at lammps_grains
  long lammps_warmup = 200;
  bool keep_lammps_files = false;
  std::string csv;
  std::uint64_t seed = 1;
};

// Default timed steps for N grains: ~2e7 particle-steps, within [500, 10000];
// --quick divides by 4.
long DefaultSteps(int grains, bool quick);

double Median(std::vector<double> v);

// One prepared and warmed-up scene, frozen in an in-memory HDF5 checkpoint so
// that every timed run (any thread count, any repeat) starts from the same state.
struct PreparedScene {
  int grains = 0;
  double C = 0;
  double prepare_seconds = 0;  // Simulation::Prepare()
  std::int64_t prepare_steps = 0;
  std::int64_t tile_steps = 0;  // steps of the tile, when Prepare() tiled
  double warmup_seconds = 0;   // the warm-up Advance()
  int prepare_threads = 0;
  double phi = 0, Z = 0, mu = 0, syy = 0;  // Observe() after the warm-up
  std::shared_ptr<H5::H5File> checkpoint;
};

PreparedScene PrepareScene(const Options& o, int grains, double C, int threads);

struct TimedRun {
  double ns_per_particle_step = 0;
  std::int64_t steps = 0;
  std::int64_t rebuilds = 0;
};

// Loads the checkpoint into a fresh Simulation on `threads` threads, runs a
// few untimed steps, then times Advance() over `steps` steps.
TimedRun TimeOurs(const Options& o, const PreparedScene& scene, int threads, long steps);

// LAMMPS side.
struct LammpsScene {
  std::string dir;        // temp directory holding the data file and outputs
  std::string data_file;
  std::string deck;       // tests/bench/lammps/in.shear2d
  double kn = 0, kt = 0, gamman = 0, gammat = 0, xmu = 0, dt = 0, erate = 0;
  double mean_pair_mass = 0;
  double L = 0, h = 0, xy = 0;
  int atoms = 0;
};

// Finds the lmp binary ("" when absent).
std::string FindLammps(const Options& o);

// Writes our prepared scene as a LAMMPS data file in a new temp dir.
LammpsScene ExportToLammps(const Options& o, const PreparedScene& scene);

struct LammpsRun {
  bool ok = false;
  std::string error;
  double ns_per_particle_step = 0;
  double loop_seconds = 0;
  std::int64_t steps = 0, atoms = 0, rebuilds = 0;
};

LammpsRun RunLammps(const std::string& lmp, const LammpsScene& s, double skin, long warmup,
                    long steps, int index);

void RemoveLammpsScene(const LammpsScene& s);

}  // namespace granrheo::bench
