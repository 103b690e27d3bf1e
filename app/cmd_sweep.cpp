// granrheo sweep: the grid I x C x K x seed of `granrheo simulate` runs, one
// HDF5 run file per point in DIR, and DIR/measurements.csv rebuilt from every
// run file present, so the dataset always matches the files. Existing run
// files are kept (an interrupted sweep resumes where it stopped). Every
// point is checked before the first one runs. Exit: 0 all points ok,
// 1 some point failed (the others still ran), 2 bad input.
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "fitting/dataset.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

constexpr const char* kName = "granrheo sweep";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

// "0.01,0.03,0.1" -> numbers; throws std::invalid_argument naming the flag.
std::vector<double> ParseList(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      throw std::invalid_argument(flag + ": '" + item + "' is not a number (expected a comma list)");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument(flag + ": empty list");
  return out;
}

using granrheo::app::Text;

struct Point {
  double I, C, K;
  std::uint64_t seed;
  std::string file;
};

// Runs `granrheo simulate` in-process with the given words.
int Simulate(std::vector<std::string> words) {
  words.insert(words.begin(), "simulate");
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  return granrheo::app::RunSimulate(static_cast<int>(words.size()), argv.data());
}

}  // namespace

int granrheo::app::RunSweep(int argc, char** argv) {
  std::string I_list, C_list = "0", K_list = "1e-3", seed_list = "1", dir;
  bool rerun = false;
  po::options_description opts("Sweep");
  opts.add_options()
      ("I", po::value(&I_list)->required(), "inertial numbers, comma list (e.g. 0.01,0.03,0.1,0.3)")
      ("C", po::value(&C_list)->default_value(C_list), "cohesion numbers, comma list")
      ("K", po::value(&K_list)->default_value(K_list), "stiffness numbers, comma list")
      ("seeds", po::value(&seed_list)->default_value(seed_list), "seeds, comma list (repeats of every point)")
      ("dir", po::value(&dir)->required(), "output directory: one run file per point + measurements.csv")
      ("rerun", po::bool_switch(&rerun), "run points whose run file exists again (default: keep it)")
      ("help,h", "show this help");

  po::variables_map vm;
  std::vector<std::string> passthrough;
  try {
    auto parsed = po::command_line_parser(argc, argv).options(opts).allow_unregistered().run();
    passthrough = po::collect_unrecognized(parsed.options, po::include_positional);
    po::store(parsed, vm);
    if (vm.count("help")) {
      std::cout << "usage: granrheo sweep --I LIST [--C LIST] [--K LIST] [--seeds LIST] --dir DIR\n"
                   "                      [any 'granrheo simulate' option]\n\n"
                   "Runs 'granrheo simulate' on every point of the grid, writes DIR/I<I>_C<C>_K<K>_s<seed>.h5\n"
                   "per point and rebuilds DIR/measurements.csv from all run files present (the\n"
                   "dataset 'granrheo fit --data DIR/measurements.csv' reads). Existing run files are\n"
                   "kept, so an interrupted sweep resumes. Options not listed here go to every\n"
                   "simulate run (e.g. --grains 2000 --strain 15 --threads 2).\n\n"
                << opts << "\n";
      return 0;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    return BadInput(e.what());
  }
  for (const auto& w : passthrough) {
    for (const std::string_view own : {"--out", "--csv", "--seed", "--dry-run"}) {
      const std::string_view v(w);
      if (v.starts_with(own) && (v.size() == own.size() || v[own.size()] == '='))
        return BadInput(w + ": set by the sweep itself (use --dir, --seeds)");
    }
  }

  std::vector<Point> points;
  try {
    for (double K : ParseList("--K", K_list))
      for (double C : ParseList("--C", C_list))
        for (double I : ParseList("--I", I_list))
          for (double s : ParseList("--seeds", seed_list)) {
            if (!(s >= 0) || s != std::floor(s))
              throw std::invalid_argument("--seeds: '" + Text(s) + "' is not a non-negative integer");
            const auto seed = static_cast<std::uint64_t>(s);
            std::ostringstream file;
            file << "I" << I << "_C" << C << "_K" << K << "_s" << seed << ".h5";
            points.push_back({I, C, K, seed, (fs::path(dir) / file.str()).string()});
          }
  } catch (const std::invalid_argument& e) {
    return BadInput(e.what());
  }

  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) return BadInput("--dir: cannot create directory '" + dir + "'");

  auto words = [&](const Point& p) {
    std::vector<std::string> w = passthrough;
    for (const std::string& x : {std::string("--I"), Text(p.I), std::string("--C"), Text(p.C),
                                 std::string("--K"), Text(p.K), std::string("--seed"), Text(p.seed),
                                 std::string("--out"), p.file})
      w.push_back(x);
    return w;
  };
  // Refuse the whole grid before running any of it.
  for (const auto& p : points) {
    auto w = words(p);
    w.push_back("--dry-run");
    if (Simulate(w) != 0) {
      std::cerr << kName << ": point I = " << p.I << ", C = " << p.C << ", K = " << p.K
                << ", seed = " << p.seed << " is refused (message above); nothing was run\n";
      return 2;
    }
  }

  int failed = 0;
  std::vector<std::string> present;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto& p = points[k];
    std::cout << "[" << k + 1 << "/" << points.size() << "] I = " << p.I << ", C = " << p.C
              << ", K = " << p.K << ", seed = " << p.seed << ": ";
    if (fs::exists(p.file) && !rerun) {
      std::cout << "kept existing " << p.file << "\n";
    } else {
      std::cout << "running\n" << std::flush;
      if (Simulate(words(p)) != 0) {
        ++failed;
        std::cerr << kName << ": point " << k + 1 << " failed (message above)\n";
      }
    }
    if (fs::exists(p.file)) present.push_back(p.file);
  }

  const std::string csv = (fs::path(dir) / "measurements.csv").string();
  if (!present.empty()) {
    try {
      granrheo::fitting::WriteCsv(granrheo::fitting::ReadDatasets(present), csv);
      std::cout << "wrote " << csv << " (" << present.size() << " rows, one per run file)\n";
    } catch (const std::exception& e) {
      std::cerr << kName << ": " << e.what() << "\n";
      return 1;
    }
  }
  if (failed) {
    std::cerr << kName << ": " << failed << " of " << points.size() << " points failed\n";
    return 1;
  }
  return 0;
}
