#pragma once
// One function per subcommand. Each parses its own flags (argv[0] is the
// subcommand name) and returns the process exit code: 0 success, 1 runtime
// failure, 2 bad input. No physics or statistics lives in app/.

namespace granrheo::app {

int RunSimulate(int argc, char** argv);  // app/cmd_simulate.cpp
int RunFit(int argc, char** argv);       // app/cmd_fit.cpp
int RunSweep(int argc, char** argv);     // app/cmd_sweep.cpp
int RunMerge(int argc, char** argv);     // app/cmd_merge.cpp
int RunReproduce(int argc, char** argv); // app/cmd_reproduce.cpp
int RunReport(int argc, char** argv);    // app/cmd_reproduce.cpp (the fit and report stages alone)
int RunReplicas(int argc, char** argv);  // app/cmd_replicas.cpp
int RunShift(int argc, char** argv);     // app/cmd_shift.cpp
int RunStability(int argc, char** argv); // app/cmd_stability.cpp
int RunExport(int argc, char** argv);    // app/cmd_export.cpp
int RunCompareLaws(int argc, char** argv);  // app/cmd_compare_laws.cpp

}  // namespace granrheo::app
