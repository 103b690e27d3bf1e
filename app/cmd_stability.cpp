// granrheo stability [--profile ci|full] [--out FILE]: maps the stability
// envelope (app/workflow/stability.hpp) and writes it as Markdown (reports/stability.md
// is this command's output at --profile full). Exit: 0 all checks hold,
// 1 a check failed or the report could not be written (the report is still
// written when a check fails), 2 bad input.
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <utility>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "common/format.hpp"
#include "dem/io/atomic_file.hpp"
#include "app/workflow/stability.hpp"
#include "granrheo/version.hpp"

namespace po = boost::program_options;
namespace gd = granrheo::dem;
namespace gw = granrheo::workflow;

namespace {

constexpr const char* kName = "granrheo stability";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

// The profiles: ci is StabilityOptions' defaults (about a minute on one
// core); full is the committed report's size.
gw::StabilityOptions Profile(const std::string& name) {
  gw::StabilityOptions o;
  if (name == "full") {
    o.grains = 1000;
    o.window_strain = 5;
    o.max_transient_strain = 5;
  } else if (name != "ci") {
    throw std::invalid_argument("--profile '" + name + "': expected 'ci' or 'full'");
  }
  return o;
}

std::string Join(const std::vector<double>& v) {
  std::string s;
  for (double x : v) {
    if (!s.empty()) s += ',';
    s += granrheo::format::Sig(x);
  }
  return s;
}

// The flags' values as typed; ApplyFlags turns them into StabilityOptions.
struct StabilityArgs {
  std::string profile = "ci", out = "stability.md", K_list, C_list, steps_list;
  int grains = 0, threads = 1, trend_seeds = gw::StabilityOptions{}.trend_seeds;
  double strain = 0, max_transient = 0;
  std::uint64_t seed = 1;
};

void AddFlags(po::options_description& opts, StabilityArgs& a) {
  opts.add_options()
      ("profile", po::value(&a.profile)->default_value(a.profile),
       "'ci' (200 grains, window 2: a minute or two) or 'full' (1000 grains, window 5: reports/stability.md)")
      ("out", po::value(&a.out)->default_value(a.out), "Markdown report to write (atomically)")
      ("grains", po::value(&a.grains), "grains per run (overrides the profile)")
      ("strain", po::value(&a.strain), "averaging window of every run, strain (overrides the profile)")
      ("max-transient-strain", po::value(&a.max_transient), "give up waiting for steady state after this strain")
      ("K", po::value(&a.K_list), "stiffness numbers of the time-step scan, comma list (default 1e-05,0.001,0.01)")
      ("C", po::value(&a.C_list), "cohesion numbers of the time-step scan, comma list (default 0,10)")
      ("steps", po::value(&a.steps_list),
       "steps per collision to scan, finest first (the reference), comma list (default 100,50,20,10,7,5,4,3,2)")
      ("no-corners", "run the time-step scans only")
      ("seed", po::value(&a.seed)->default_value(a.seed), "random seed of every run")
      ("trend-seeds", po::value(&a.trend_seeds)->default_value(a.trend_seeds),
       "seeds (seed, seed+1, ...) of the runs with n >= 10 that the dt trend is fitted through")
      ("threads", po::value(&a.threads)->default_value(a.threads), "OpenMP threads per run")
      ("help,h", "show this help");
}

void PrintHelp(const po::options_description& opts) {
  std::cout << "usage: granrheo stability [--profile ci|full] [--out FILE]\n\n"
               "The stability envelope. For each (K, C) it shortens the time step dt = t_c / n\n"
               "from n = 100 until a run blows up, and compares mu and phi at each n with n = 100;\n"
               "then it runs the corners of the paper's range (strong cohesion at low I, stiff\n"
               "grains at high I, I = 0.5, soft cohesive grains). The report says where runs blow\n"
               "up, the margin that simulate's refusal of n < "
            << gd::kMinStepsPerCollision
            << " keeps, and each corner's outcome.\n"
               "Exit 1 when a check fails (the report is written all the same).\n\n"
            << opts << "\n";
}

// The profile, then each flag given over it. Returns "" or the bad-input
// message; throws std::invalid_argument for a bad profile or list.
std::string ApplyFlags(const po::variables_map& vm, const StabilityArgs& a, gw::StabilityOptions& o) {
  o = Profile(a.profile);
  if (vm.count("grains")) o.grains = a.grains;
  if (vm.count("strain")) o.window_strain = a.strain;
  if (vm.count("max-transient-strain")) o.max_transient_strain = a.max_transient;
  if (vm.count("K")) o.K = granrheo::app::ParseList("--K", a.K_list);
  if (vm.count("C")) o.C = granrheo::app::ParseList("--C", a.C_list);
  if (vm.count("steps")) {
    o.steps_per_collision.clear();
    for (double n : granrheo::app::ParseList("--steps", a.steps_list)) {
      if (n != std::floor(n) || !(n >= 1 && n <= 1e6))
        return "--steps: '" + granrheo::format::Sig(n) + "' is not a whole number of steps >= 1";
      o.steps_per_collision.push_back(static_cast<int>(n));
    }
  }
  if (vm.count("no-corners")) o.corners.clear();
  o.seed = a.seed;
  o.trend_seeds = a.trend_seeds;
  o.threads = a.threads;
  return "";
}

// IsValid() names fields; say the flag that sets each.
std::string WithFlags(std::string bad) {
  for (const auto& [field, flag] : {std::pair{"steps_per_collision", "steps"}, {"window_strain", "strain"},
                                    {"max_transient_strain", "max-transient-strain"}, {"trend_seeds", "trend-seeds"}})
    if (bad.rfind(field, 0) == 0) bad.replace(0, std::string(field).size(), flag);
  return "--" + bad;
}

// The report's command line: the profile always, then every other word.
std::string CommandLine(const std::string& profile, int argc, char** argv) {
  std::string command = "granrheo stability --profile " + profile;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]).rfind("--profile", 0) != 0 && (i == 1 || std::string(argv[i - 1]) != "--profile"))
      command += std::string(" ") + argv[i];
  return command;
}

// Maps the envelope, writes the report, says the verdict: 0 all checks
// hold, 1 a check failed or the map or the report failed.
int MapAndReport(gw::StabilityOptions o, const std::string& command, const std::string& out) {
  std::cerr << kName << ": " << o.K.size() * o.C.size() << " time-step scans (K " << Join(o.K) << "; C "
            << Join(o.C) << ") and " << o.corners.size() << " corners at " << o.grains << " grains\n";
  o.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  gw::StabilityEnvelope env;
  try {
    env = gw::MapStabilityEnvelope(o);
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  const std::string version = std::string(granrheo::kVersion) + ", " + granrheo::kGitDescribe;
  const std::string md = env.Markdown(command, version);
  try {
    gd::io::WriteTextAtomically(out, md);
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n" << md;
    return 1;
  }
  const auto failures = env.Failures();
  std::cout << "wrote " << out << " (" << env.wall_seconds << " s); "
            << (failures.empty() ? "all checks hold" : std::to_string(failures.size()) + " check(s) fail") << "\n";
  for (const auto& f : failures) std::cerr << kName << ": " << f << "\n";
  return failures.empty() ? 0 : 1;
}

}  // namespace

// Parse, apply over the profile, validate, check --out, then map and report.
int granrheo::app::RunStability(int argc, char** argv) {
  StabilityArgs a;
  po::options_description opts("Stability");
  AddFlags(opts, a);
  po::variables_map vm;
  gw::StabilityOptions o;
  try {
    if (const std::string unused = ParseStrictly(argc, argv, opts, vm); !unused.empty())
      return BadInput("unexpected argument '" + unused + "'");
    if (vm.count("help")) {
      PrintHelp(opts);
      return 0;
    }
    if (const std::string bad = ApplyFlags(vm, a, o); !bad.empty()) return BadInput(bad);
  } catch (const po::error& e) {
    return BadInput(e.what());
  } catch (const std::invalid_argument& e) {
    return BadInput(e.what());
  }
  if (std::string bad; !o.IsValid(&bad)) return BadInput(WithFlags(bad));
  // Fail before an hour of runs, not after (an existing report is left as it is).
  if (const std::string bad = CheckOutputPath("--out '" + a.out + "'", a.out); !bad.empty()) {
    std::cerr << kName << ": " << bad << "\n";
    return 1;
  }
  return MapAndReport(std::move(o), CommandLine(a.profile, argc, argv), a.out);
}
