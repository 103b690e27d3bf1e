// granrheo_bench: ns per particle-step of the DEM engine (public Scene +
// Simulation API), 1 vs 2 threads, with and without cohesion, and side by side
// with LAMMPS on the same prepared packing. See tests/bench/README.md.

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "common/format.hpp"
#include "common/processor.hpp"
#include "dem/scene.hpp"
#include "granrheo/version.hpp"

namespace granrheo::bench {
namespace {

using Clock = std::chrono::steady_clock;

const char* kUsage = R"(granrheo_bench: ns per particle-step of the granrheo DEM engine (and of LAMMPS)

Usage: granrheo_bench [options]
  --grains LIST      grain counts (default 1000,10000,100000; --quick: 1000,10000)
  --threads LIST     thread counts, timed interleaved on the same scene (default 1,2)
  --C LIST           cohesion numbers (default 0,10); C > 0 runs the adhesive kernel
  --I X              inertial number (default 0.1)
  --K X              stiffness number (default 1e-3)
  --steps S          timed steps per run, all N (default ~2e7/N in [500, 10000]; --quick /4)
  --repeats R        repeats per configuration; the median is reported (default 3)
  --quick            small: N = 1000,10000 and a quarter of the steps
  --skin X           our Verlet skin in units of d (default 0.3)
  --steps-per-collision N  dt = t_c/N for both engines (default: the engine's, t_c/40; a coarser
                     step moves grains further per step, so more list rebuilds per step)
  --warmup-strain X  shear strain after Prepare(), before the checkpoint (default 0.1)
  --prepare-min-strain X, --prepare-max-strain X
                     SimulationOptions for Prepare() (default 0.3, 1.0)
  --prepare-threads T  threads for Prepare() and the warm-up (default: the largest of --threads)
  --no-lammps        skip the LAMMPS side by side
  --lmp PATH         LAMMPS binary (default: lmp on PATH)
  --lammps-grains N  grains of the LAMMPS comparison scene (default 10000)
  --lammps-skins LIST  LAMMPS neighbour skins in units of d (default 0.2,0.6)
  --lammps-steps S   timed LAMMPS steps (default: our steps at that N)
  --lammps-warmup S  untimed LAMMPS steps before the timed run (default 200)
  --keep-lammps-files  keep the LAMMPS temp dir (data file, screen output)
  --csv FILE         also write the results as CSV
  --seed S           scene seed (default 1)
  --help
)";

template <class T>
std::vector<T> ParseList(const std::string& s) {
  std::vector<T> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    std::size_t used = 0;
    const double v = std::stod(item, &used);
    if (used != item.size()) throw std::invalid_argument("bad list item '" + item + "'");
    out.push_back(static_cast<T>(v));
  }
  if (out.empty()) throw std::invalid_argument("empty list '" + s + "'");
  return out;
}

double ParseNumber(const std::string& s) {
  std::size_t used = 0;
  const double v = std::stod(s, &used);
  if (used != s.size()) throw std::invalid_argument("bad number '" + s + "'");
  return v;
}

Options ParseArgs(int argc, char** argv) {
  Options o;
  bool grains_given = false;
  for (int k = 1; k < argc; ++k) {
    std::string a = argv[k];
    std::optional<std::string> inline_value;
    if (const auto eq = a.find('='); a.rfind("--", 0) == 0 && eq != std::string::npos) {
      inline_value = a.substr(eq + 1);
      a = a.substr(0, eq);
    }
    auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (k + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++k];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--grains") {
      o.grains = ParseList<int>(value());
      grains_given = true;
    } else if (a == "--threads") {
      o.threads = ParseList<int>(value());
    } else if (a == "--C") {
      o.C = ParseList<double>(value());
    } else if (a == "--I") {
      o.I = ParseNumber(value());
    } else if (a == "--K") {
      o.K = ParseNumber(value());
    } else if (a == "--steps") {
      o.steps = static_cast<long>(ParseNumber(value()));
    } else if (a == "--repeats") {
      o.repeats = static_cast<int>(ParseNumber(value()));
    } else if (a == "--quick") {
      o.quick = true;
    } else if (a == "--steps-per-collision") {
      o.steps_per_collision = static_cast<int>(ParseNumber(value()));
    } else if (a == "--skin") {
      o.skin = ParseNumber(value());
    } else if (a == "--warmup-strain") {
      o.warmup_strain = ParseNumber(value());
    } else if (a == "--prepare-min-strain") {
      o.prepare_min_strain = ParseNumber(value());
    } else if (a == "--prepare-max-strain") {
      o.prepare_max_strain = ParseNumber(value());
    } else if (a == "--prepare-threads") {
      o.prepare_threads = static_cast<int>(ParseNumber(value()));
    } else if (a == "--no-lammps") {
      o.lammps = false;
    } else if (a == "--lmp") {
      o.lmp = value();
    } else if (a == "--lammps-grains") {
      o.lammps_grains = static_cast<int>(ParseNumber(value()));
    } else if (a == "--lammps-skins") {
      o.lammps_skins = ParseList<double>(value());
    } else if (a == "--lammps-steps") {
      o.lammps_steps = static_cast<long>(ParseNumber(value()));
    } else if (a == "--lammps-warmup") {
      o.lammps_warmup = static_cast<long>(ParseNumber(value()));
    } else if (a == "--keep-lammps-files") {
      o.keep_lammps_files = true;
    } else if (a == "--csv") {
      o.csv = value();
    } else if (a == "--seed") {
      o.seed = static_cast<std::uint64_t>(ParseNumber(value()));
    } else {
      throw std::invalid_argument("unknown option " + a + " (see --help)");
    }
  }
  if (o.quick && !grains_given) o.grains = {1000, 10000};
  if (o.repeats < 1) throw std::invalid_argument("--repeats must be >= 1");
  if (o.steps < 0) throw std::invalid_argument("--steps must be >= 0");
  for (int t : o.threads)
    if (t < 1) throw std::invalid_argument("--threads: every entry must be >= 1");
  for (int n : o.grains)
    if (n < 100) throw std::invalid_argument("--grains: every entry must be >= 100");
  return o;
}

struct Row {
  std::string engine;  // "granrheo" or "lammps"
  int grains = 0;
  double C = 0;
  int threads = 1;
  double skin = 0;
  long steps = 0;
  std::vector<double> ns;        // per repeat
  std::vector<double> rebuilds;  // per repeat, per 1000 steps
  double speedup = std::nan("");         // median of paired t(threads[0]) / t(this)
  double lammps_over_ours = std::nan("");  // LAMMPS rows: median of paired ratios
  double prepare_s = std::nan(""), warmup_s = std::nan("");
};

// 1-minute load average, or NaN.
double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double v = std::nan("");
  if (!(in >> v)) return std::nan("");
  return v;
}

// "-" for a statistic that was not measured.
std::string Fixed(double v, int digits) { return std::isfinite(v) ? format::Fixed(v, digits) : "-"; }

void PrintOursHeader() {
  std::printf("%8s %5s %7s %6s  %22s  %14s  %9s\n", "N", "C", "threads", "steps",
              "ns/particle-step", "rebuilds/1000", "speed-up");
  std::printf("%8s %5s %7s %6s  %22s  %14s  %9s\n", "", "", "", "", "median [min, max]",
              "steps", "t1/tN");
}

void PrintOursRow(const Row& r) {
  const auto [lo, hi] = std::minmax_element(r.ns.begin(), r.ns.end());
  std::string range = Fixed(Median(r.ns), 1) + " [" + Fixed(*lo, 1) + ", " + Fixed(*hi, 1) + "]";
  std::printf("%8d %5g %7d %6ld  %22s  %14s  %9s\n", r.grains, r.C, r.threads, r.steps,
              range.c_str(), Fixed(Median(r.rebuilds), 2).c_str(), Fixed(r.speedup, 2).c_str());
  std::fflush(stdout);
}

void WriteCsv(const std::string& path, const std::vector<Row>& rows, const Options& o) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "engine,grains,C,I,K,threads,skin,steps,repeats,ns_per_particle_step_median,"
         "ns_per_particle_step_min,ns_per_particle_step_max,rebuilds_per_1000_steps,"
         "speedup_vs_threads0,lammps_over_ours,prepare_s,warmup_s,processor\n";
  out.precision(6);
  std::string processor = ProcessorModel();  // quoted in the CSV: a model name may hold a comma
  for (char& c : processor)
    if (c == '"') c = '\'';
  auto num = [&](double v) {
    std::ostringstream s;
    s.precision(6);
    if (std::isfinite(v)) s << v;
    return s.str();
  };
  for (const Row& r : rows) {
    const auto [lo, hi] = std::minmax_element(r.ns.begin(), r.ns.end());
    out << r.engine << "," << r.grains << "," << r.C << "," << o.I << "," << o.K << ","
        << r.threads << "," << r.skin << "," << r.steps << "," << r.ns.size() << ","
        << num(Median(r.ns)) << "," << num(*lo) << "," << num(*hi) << ","
        << num(Median(r.rebuilds)) << "," << num(r.speedup) << "," << num(r.lammps_over_ours)
        << "," << num(r.prepare_s) << "," << num(r.warmup_s) << ",\"" << processor << "\"\n";
  }
}

void PrintPrepared(const PreparedScene& p) {
  const std::string steps = p.tile_steps > 0 ? "tiled: " + std::to_string(p.tile_steps) + " steps of the tile"
                                              : std::to_string(p.prepare_steps) + " steps";
  std::printf("  prepare N=%d C=%g: Prepare() %.1f s (%s) + warm-up %.1f s on %d threads; "
              "phi %.3f, Z %.2f, mu %.3f, syy %.3f (not timed)\n",
              p.grains, p.C, p.prepare_seconds, steps.c_str(), p.warmup_seconds, p.prepare_threads, p.phi, p.Z,
              p.mu, p.syy);
  std::fflush(stdout);
}

int Main(int argc, char** argv) {
  const auto start = Clock::now();
  const Options o = ParseArgs(argc, argv);
  const int prep_threads = o.prepare_threads > 0
                               ? o.prepare_threads
                               : *std::max_element(o.threads.begin(), o.threads.end());

  {
    const std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M", std::localtime(&now));
    std::printf("granrheo_bench  %s  (git %s, %d cores visible)\nprocessor: %s\n", date, kGitDescribe,
                omp_get_num_procs(), ProcessorModel().c_str());
    const char* wait = std::getenv("OMP_WAIT_POLICY");
    const double load = LoadAverage();
    std::printf("load average %.2f before the bench; OMP_WAIT_POLICY=%s\n", load,
                wait ? wait : "(unset: libgomp spins, then sleeps)");
    if (load > 0.5)
      std::printf("WARNING: the machine is busy; multi-thread figures suffer most (a thread that "
                  "loses its core stalls every parallel region)\n");
    const int n_dt = o.steps_per_collision > 0 ? o.steps_per_collision : dem::Scene{}.steps_per_collision;
    std::printf("scene: I = %g, K = %g, polydispersity 0.2, e_n 0.5, mu_p 0.5, k_t/k 0.5, dt = t_c/%d; "
                "our skin %g d; %d repeats, median; ns/particle-step = wall ns / (N steps)\n\n",
                o.I, o.K, n_dt, o.skin, o.repeats);
  }

  std::vector<Row> rows;
  std::optional<PreparedScene> lammps_scene;
  const bool want_lammps = o.lammps;

  std::printf("granrheo engine (threads timed interleaved from the same checkpoint)\n");
  PrintOursHeader();
  for (int n : o.grains) {
    const long steps = o.steps > 0 ? o.steps : DefaultSteps(n, o.quick);
    for (double C : o.C) {
      PreparedScene scene = PrepareScene(o, n, C, prep_threads);
      std::vector<Row> group(o.threads.size());
      for (std::size_t k = 0; k < o.threads.size(); ++k) {
        Row& r = group[k];
        r.engine = "granrheo";
        r.grains = n;
        r.C = C;
        r.threads = o.threads[k];
        r.skin = o.skin;
        r.steps = steps;
        r.prepare_s = scene.prepare_seconds;
        r.warmup_s = scene.warmup_seconds;
      }
      for (int rep = 0; rep < o.repeats; ++rep) {
        // ABBA order: the thread counts swap places on odd repeats.
        for (std::size_t q = 0; q < o.threads.size(); ++q) {
          const std::size_t k = rep % 2 == 0 ? q : o.threads.size() - 1 - q;
          const TimedRun run = TimeOurs(o, scene, o.threads[k], steps);
          group[k].ns.push_back(run.ns_per_particle_step);
          group[k].rebuilds.push_back(1000.0 * static_cast<double>(run.rebuilds) /
                                      static_cast<double>(run.steps));
        }
      }
      for (std::size_t k = 0; k < group.size(); ++k) {
        if (k > 0) {
          std::vector<double> ratio;
          for (int rep = 0; rep < o.repeats; ++rep) ratio.push_back(group[0].ns[rep] / group[k].ns[rep]);
          group[k].speedup = Median(ratio);
        }
        PrintOursRow(group[k]);
        rows.push_back(group[k]);
      }
      PrintPrepared(scene);
      if (want_lammps && n == o.lammps_grains && C == 0) lammps_scene = std::move(scene);
    }
  }

  if (want_lammps) {
    std::printf("\nLAMMPS side by side\n");
    const std::string lmp = FindLammps(o);
    if (lmp.empty()) {
      std::printf("  skipped: %s\n", o.lmp.empty() ? "lmp not found on PATH" : "--lmp is not executable");
    } else {
      if (!lammps_scene) {
        lammps_scene = PrepareScene(o, o.lammps_grains, 0.0, prep_threads);
        PrintPrepared(*lammps_scene);
      }
      const long steps = o.lammps_steps > 0 ? o.lammps_steps
                         : o.steps > 0     ? o.steps
                                           : DefaultSteps(o.lammps_grains, o.quick);
      const LammpsScene ls = ExportToLammps(o, *lammps_scene);
      std::printf("  %s, 1 MPI rank, OMP_NUM_THREADS=1; deck %s\n", lmp.c_str(), ls.deck.c_str());
      std::printf("  %d disks, C = 0, L = %.4f, h = %.4f (fixed: no barostat), xy tilt %.4f; "
                  "kn %g, kt %g, gamman %.4f (e_n 0.5 at meff %.4f), gammat %g, xmu %g, "
                  "dt %.6g, erate %g\n",
                  ls.atoms, ls.L, ls.h, ls.xy, ls.kn, ls.kt, ls.gamman, ls.mean_pair_mass,
                  ls.gammat, ls.xmu, ls.dt, ls.erate);
      std::printf("  paired repeats: ours (1 thread), then LAMMPS at each skin; %ld timed steps "
                  "(LAMMPS: %ld untimed first; its own Loop time)\n",
                  steps, o.lammps_warmup);
      Row ours;
      ours.engine = "granrheo";
      ours.grains = o.lammps_grains;
      ours.C = 0;
      ours.threads = 1;
      ours.skin = o.skin;
      ours.steps = steps;
      std::vector<Row> lrows(o.lammps_skins.size());
      for (std::size_t k = 0; k < lrows.size(); ++k) {
        lrows[k].engine = "lammps";
        lrows[k].grains = o.lammps_grains;
        lrows[k].threads = 1;
        lrows[k].skin = o.lammps_skins[k];
        lrows[k].steps = steps;
      }
      std::vector<std::vector<double>> ratios(lrows.size());
      bool failed = false;
      int index = 0;
      for (int rep = 0; rep < o.repeats && !failed; ++rep) {
        const TimedRun run = TimeOurs(o, *lammps_scene, 1, steps);
        ours.ns.push_back(run.ns_per_particle_step);
        ours.rebuilds.push_back(1000.0 * static_cast<double>(run.rebuilds) /
                                static_cast<double>(run.steps));
        for (std::size_t k = 0; k < lrows.size(); ++k) {
          const LammpsRun lr = RunLammps(lmp, ls, o.lammps_skins[k], o.lammps_warmup, steps, index++);
          if (!lr.ok) {
            std::printf("  LAMMPS failed (skin %g): %s\n", o.lammps_skins[k], lr.error.c_str());
            failed = true;
            break;
          }
          lrows[k].ns.push_back(lr.ns_per_particle_step);
          lrows[k].rebuilds.push_back(1000.0 * static_cast<double>(lr.rebuilds) /
                                      static_cast<double>(lr.steps));
          ratios[k].push_back(lr.ns_per_particle_step / run.ns_per_particle_step);
        }
      }
      if (!failed) {
        std::printf("  %-9s %7s %22s  %14s  %12s\n", "engine", "skin/d", "ns/particle-step",
                    "rebuilds/1000", "LAMMPS/ours");
        auto line = [&](const Row& r) {
          const auto [lo, hi] = std::minmax_element(r.ns.begin(), r.ns.end());
          std::string range =
              Fixed(Median(r.ns), 1) + " [" + Fixed(*lo, 1) + ", " + Fixed(*hi, 1) + "]";
          std::printf("  %-9s %7g %22s  %14s  %12s\n", r.engine.c_str(), r.skin, range.c_str(),
                      Fixed(Median(r.rebuilds), 2).c_str(), Fixed(r.lammps_over_ours, 2).c_str());
        };
        line(ours);
        rows.push_back(ours);
        for (std::size_t k = 0; k < lrows.size(); ++k) {
          lrows[k].lammps_over_ours = Median(ratios[k]);
          line(lrows[k]);
          rows.push_back(lrows[k]);
        }
      }
      if (o.keep_lammps_files)
        std::printf("  LAMMPS files kept in %s\n", ls.dir.c_str());
      else
        RemoveLammpsScene(ls);
    }
  }

  if (!o.csv.empty()) {
    WriteCsv(o.csv, rows, o);
    std::printf("\nCSV written to %s\n", o.csv.c_str());
  }
  const double total = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("\ntotal bench wall time %.1f s; load average %.2f at the end\n", total,
              LoadAverage());
  return 0;
}

}  // namespace
}  // namespace granrheo::bench

int main(int argc, char** argv) {
  try {
    return granrheo::bench::Main(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "granrheo_bench: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granrheo_bench: %s\n", e.what());
    return 1;
  }
}
