// granrheo: measure and fit the rheology of cohesive granular flows.
#include <cstring>
#include <exception>
#include <iostream>
#include <string_view>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "fitting/gsl_errors.hpp"
#include "granrheo/version.hpp"

namespace {

struct Command {
  std::string_view name;
  std::string_view help;
  int (*run)(int, char**);
};

constexpr Command kCommands[] = {
    {"simulate", "run one steady plane-shear DEM experiment", granrheo::app::RunSimulate},
    {"sweep", "run simulate over a grid of I, C, K, seeds; one dataset of all points", granrheo::app::RunSweep},
    {"export", "write a run's snapshot frames for Ovito (extended XYZ) or ParaView (VTP + PVD)", granrheo::app::RunExport},
    {"merge", "join the output directories of sweep shards (--shard i/n) into one dataset", granrheo::app::RunMerge},
    {"fit", "fit the paper's laws to measurements (CSV/HDF5)", granrheo::app::RunFit},
    {"replicas", "check reported SEs against the spread of replicas (runs differing only in seed)", granrheo::app::RunReplicas},
    {"shift", "the pooled shift of each quantity between two replica sets (e.g. two time steps), in run SEs", granrheo::app::RunShift},
    {"stability", "map where runs blow up (time step against K and C) and the corners of the range", granrheo::app::RunStability},
    {"compare-laws", "compare adhesion laws at matched C and W (runs of each law, one verdict per law)", granrheo::app::RunCompareLaws},
    {"reproduce", "the paper in one command: plan -> sweep -> fit -> report (html, figures)", granrheo::app::RunReproduce},
    {"report", "the reproduce report (fit, table, figures) from measurements already made", granrheo::app::RunReport},
};

void PrintUsage(std::ostream& out) {
  out << "usage: granrheo <command> [options]   (granrheo <command> --help)\n\ncommands:\n";
  for (const auto& c : kCommands) out << "  " << c.name << "\t" << c.help << "\n";
  out << "\ngranrheo " << granrheo::kVersion << " (" << granrheo::kGitDescribe << ")\n";
}

}  // namespace

int main(int argc, char** argv) {
  // GSL aborts on any error by default; we check its results instead.
  granrheo::fitting::DisableGslAbort();
  if (argc < 2) {
    PrintUsage(std::cerr);
    return 2;
  }
  std::string_view name = argv[1];
  // `granrheo help simulate` is `granrheo simulate --help` (it printed the command list).
  static char help_flag[] = "--help";
  if (name == "help" && argc >= 3) {
    name = argv[2];
    char* words[] = {argv[2], help_flag, nullptr};
    for (const auto& c : kCommands)
      if (c.name == name) return c.run(2, words);
  }
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "granrheo " << granrheo::kVersion << " (" << granrheo::kGitDescribe << ")\n";
    return 0;
  }
  for (const auto& c : kCommands) {
    if (c.name != name) continue;
    // Every subcommand parses with boost, whose error text loops forever on a
    // word holding a placeholder such as %value% (app/cli.hpp): refuse it here,
    // once for all of them.
    for (int i = 2; i < argc; ++i)
      if (const std::string ph = granrheo::app::BoostPlaceholderIn(argv[i]); !ph.empty()) {
        const std::string command = "granrheo " + std::string(name);
        return granrheo::app::ReportBadInput(command.c_str(), "argument '" + std::string(argv[i]) + "' contains '" +
                                                                  ph + "', which no option takes");
      }
    // Last line of defence: a failure no subcommand anticipated is still a
    // named error with exit 1, never std::terminate's abort.
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const std::exception& e) {
      std::cerr << "granrheo " << name << ": internal error: " << e.what() << "\n";
    } catch (...) {
      std::cerr << "granrheo " << name << ": internal error (unknown exception)\n";
    }
    return 1;
  }
  std::cerr << "granrheo: unknown command '" << name << "'\n\n";
  PrintUsage(std::cerr);
  return 2;
}
