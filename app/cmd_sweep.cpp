// granrheo sweep: the grid I x C x K x seed of `granrheo simulate` runs, one
// HDF5 run file per case in DIR, and DIR/measurements.csv rebuilt from every
// run file in DIR, so the dataset always matches the files.
//
// Every case is checked before the first one runs: its options, and, when its
// run file exists, that the file records exactly the requested parameters (a
// finished file is reused only then). Cases run --jobs at a time, each in its
// own `granrheo simulate` process (fork + exec: no state shared between
// cases, HDF5 stays single-threaded), longest expected first. Under mpirun,
// rank 0 hands cases to the other ranks one at a time (and runs some itself)
// and writes the combined files. Exit: 0 all cases ok, 1 some case failed (the others still
// ran), 2 bad input.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>


#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/simulate_request.hpp"
#include "app/workflow/case_runners.hpp"
#include "app/workflow/check_case.hpp"
#include "app/workflow/plan_cost.hpp"
#include "app/workflow/sweep_files.hpp"
#include "app/workflow/sweep_plan.hpp"
#include "common/format.hpp"
#include "dem/io/run_file.hpp"
#include "dem/scene.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace gd = granrheo::dem;
namespace gw = granrheo::workflow;
namespace format = granrheo::format;

namespace {

constexpr const char* kName = "granrheo sweep";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

using granrheo::app::ParseList;

std::vector<std::uint64_t> ParseSeeds(const std::string& text) {
  std::vector<std::uint64_t> out;
  for (double s : ParseList("--seeds", text)) {
    if (!(s >= 0) || s != std::floor(s) || s >= 18446744073709551616.0)
      throw std::invalid_argument("--seeds: '" + format::Sig(s) + "' is not a non-negative integer");
    out.push_back(static_cast<std::uint64_t>(s));
  }
  return out;
}

// "i/n", 1 <= i <= n; throws std::invalid_argument.
std::pair<std::size_t, std::size_t> ParseShard(const std::string& text) {
  std::size_t i = 0, n = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%zu/%zu%c", &i, &n, &tail) != 2 || n < 1 || i < 1 || i > n)
    throw std::invalid_argument("--shard: '" + text + "' is not i/n with 1 <= i <= n (e.g. 1/4)");
  return {i, n};
}

bool HasFlag(const std::vector<std::string>& words, std::string_view flag) {
  for (const std::string_view w : words)
    if (w.starts_with(flag) && (w.size() == flag.size() || w[flag.size()] == '=')) return true;
  return false;
}


int CountCores() {
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

// The last lines of a case's log, for a failure message.
std::string Tail(const fs::path& log, std::size_t lines) {
  std::ifstream in(log);
  std::deque<std::string> last;
  std::string line;
  while (std::getline(in, line)) {
    last.push_back(line);
    if (last.size() > lines) last.pop_front();
  }
  std::string out;
  for (const auto& l : last) out += "    " + l + "\n";
  return out;
}

// ---------------------------------------------------------------- progress

// Whole-sweep progress: cases done, running and left, and an ETA from the
// expected cost of what is left at the rate the finished cases ran. A status
// line on a terminal; one line per finished case otherwise (logs, batch jobs).
class SweepProgress {
 public:
  SweepProgress(const std::vector<gw::SweepCase>& cases, const std::vector<std::size_t>& todo, bool terminal)
      : cases_(cases), left_(todo.size()), terminal_(terminal), t0_(std::chrono::steady_clock::now()) {
    for (const std::size_t k : todo) cost_left_ += cases[k].cost;
  }
  void Started(std::size_t k) {
    --left_;
    ++running_;
    started_[k] = std::chrono::steady_clock::now();
    if (terminal_) Status("");
  }
  void Finished(std::size_t k, bool ok) {
    --running_;
    ++done_;
    cost_done_ += cases_[k].cost;
    cost_left_ -= cases_[k].cost;
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_[k]).count();
    const std::string what = cases_[k].Label() + (ok ? ": done in " : ": FAILED after ") + format::Duration(took);
    if (terminal_ && ok) Status(what);
    else Line(what);
  }
  void Close() {
    if (terminal_ && shown_) std::cout << "\n" << std::flush;
  }

 private:
  std::string Counts() const {
    std::string eta = "ETA ?";
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    if (cost_done_ > 0) eta = "ETA " + format::Duration(elapsed * cost_left_ / cost_done_);
    if (running_ == 0 && left_ == 0) eta = "took " + format::Duration(elapsed);
    // Appended, not "[" + ...: GCC 12 warns falsely (-Wrestrict) on that once inlined here.
    std::string s = "[";
    s += std::to_string(done_) + " done, " + std::to_string(running_) + " running, " + std::to_string(left_) +
         " left; " + eta + "]";
    return s;
  }
  void Status(const std::string& last) {
    std::string s = Counts() + (last.empty() ? "" : " " + last);
    if (s.size() < 100) s += std::string(100 - s.size(), ' ');
    std::cout << "\r" << s << std::flush;
    shown_ = true;
  }
  void Line(const std::string& what) {
    if (terminal_ && shown_) std::cout << "\n";
    std::cout << Counts() << " " << what << "\n" << std::flush;
    shown_ = false;
  }

  const std::vector<gw::SweepCase>& cases_;
  std::size_t left_, running_ = 0, done_ = 0;
  double cost_left_ = 0, cost_done_ = 0;
  bool terminal_, shown_ = false;
  std::chrono::steady_clock::time_point t0_;
  std::map<std::size_t, std::chrono::steady_clock::time_point> started_;
};

}  // namespace

namespace {

// sweep's own options; the words it does not know go to every case (simulate's options).
struct SweepArgs {
  std::string I_list, C_list = "0", K_list = "1e-3", seed_list = "1", dir, shard_text = "1/1";
  bool rerun = false, rerun_changed = false, snapshots = false, warm_start = false, dry_run = false;
  int jobs = 0;
  bool jobs_given = false;
  std::vector<std::string> passthrough;
};

// Reads the flags: -1, or the exit code (0 after --help, 2 after bad input).
int ParseSweepArgs(int argc, char** argv, const gw::MpiSession& mpi, SweepArgs& a) {
  std::string& I_list = a.I_list;
  std::string& C_list = a.C_list;
  std::string& K_list = a.K_list;
  std::string& seed_list = a.seed_list;
  std::string& dir = a.dir;
  std::string& shard_text = a.shard_text;
  bool &rerun = a.rerun, &rerun_changed = a.rerun_changed, &snapshots = a.snapshots, &warm_start = a.warm_start;
  int& jobs = a.jobs;
  po::options_description opts("Sweep");
  opts.add_options()
      ("I", po::value(&I_list)->required(), "inertial numbers, comma list (e.g. 0.01,0.03,0.1,0.3)")
      ("C", po::value(&C_list)->default_value(C_list), "cohesion numbers, comma list")
      ("K", po::value(&K_list)->default_value(K_list), "stiffness numbers, comma list")
      ("seeds", po::value(&seed_list)->default_value(seed_list), "seeds, comma list (repeats of every case)")
      ("dir", po::value(&dir)->required(), "output directory: one run file per case + measurements.csv")
      ("jobs", po::value(&jobs)->default_value(jobs, "0"),
       "cases run at once, each its own process (0 = the number of cores); with more than one, "
       "every case gets --threads 1 unless --threads is given. Not with mpirun (one case per rank)")
      ("shard", po::value(&shard_text)->default_value(shard_text),
       "run only shard i of n (1 <= i <= n) of the grid: a deterministic, cost-balanced subset, for "
       "job arrays; join the shards' directories with 'granrheo merge'")
      ("warm-start", po::bool_switch(&warm_start),
       "start each case from the final state of the case of the same C, K and seed at the next higher I "
       "(simulate --warm-start): chains run from high to low I, skipping the preparation; a case whose "
       "donor failed, or runs in another shard, starts cold")
      ("snapshots", po::bool_switch(&snapshots),
       "also write each case's final configuration to DIR/snapshots/<case>.{vtp,xyz,contacts.csv} "
       "(simulate --snapshot: ParaView, Ovito, and the contact table of the reproduce report's Fig. 4d)")
      ("dry-run", po::bool_switch(&a.dry_run),
       "say what the sweep would run and cost (cases, those already done, particle-steps, the expected time "
       "from this machine's measured step rate) and the commands for shards, SLURM and MPI; runs and writes nothing")
      ("rerun", po::bool_switch(&rerun), "run every case again, even when its run file answers the request")
      ("rerun-changed", po::bool_switch(&rerun_changed),
       "run again (and replace) the cases whose run file records other parameters than requested "
       "(default: stop before running anything, naming them)")
      ("help,h", "show this help");

  po::variables_map vm;
  try {
    // No abbreviations (--gra is not --grains): unknown words go to simulate, which refuses them.
    auto parsed = po::command_line_parser(argc, argv)
                      .options(opts)
                      .style(granrheo::app::kNoGuessing)
                      .allow_unregistered()
                      .run();
    a.passthrough = po::collect_unrecognized(parsed.options, po::include_positional);
    po::store(parsed, vm);
    if (vm.count("help")) {
      if (mpi.rank() == 0)
        std::cout << "usage: granrheo sweep --I LIST [--C LIST] [--K LIST] [--seeds LIST] --dir DIR\n"
                     "                      [--jobs N] [--shard i/n] [any 'granrheo simulate' option]\n"
                     "       mpirun -n R granrheo sweep ...   (R cases at a time, handed out by rank 0)\n\n"
                     "Runs 'granrheo simulate' on every case of the grid, longest expected first, and\n"
                     "writes DIR/I<I>_C<C>_K<K>_s<seed>.h5 per case (its output in DIR/logs/). Then\n"
                     "DIR/measurements.csv is rebuilt with one row per granrheo run file present in\n"
                     "DIR -- this grid's first, in grid order, then any other by name -- and\n"
                     "DIR/measurements.json names the run file of each row. DIR/sweep.json records\n"
                     "the plan. A finished run file is kept (an interrupted sweep resumes) only when\n"
                     "every scene and run parameter it records equals the request; otherwise the\n"
                     "sweep stops before running anything and names the case and the parameter\n"
                     "(--rerun-changed replaces such cases). Options not listed here go to every\n"
                     "simulate run (e.g. --grains 2000 --strain 15).\n\n"
                  << opts << "\n";
      return 0;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    return BadInput(e.what());
  }
  a.jobs_given = !vm["jobs"].defaulted();
  return -1;
}

// What goes to every case: refused when it is the sweep's to set; --threads 1
// added when cases run side by side. -1, or the exit code.
int CheckPassthrough(SweepArgs& a, const gw::MpiSession& mpi) {
  std::vector<std::string>& passthrough = a.passthrough;
  // `sweep --snapshots 0.5` (simulate's form, a strain interval) would leave
  // "0.5" to every simulate run as a stray word: say what the switch is.
  for (std::size_t i = 0; a.snapshots && i < passthrough.size(); ++i) {
    const std::string& w = passthrough[i];
    char* end = nullptr;
    std::strtod(w.c_str(), &end);
    const bool number = !w.empty() && end == w.c_str() + w.size();
    const bool a_value = i > 0 && passthrough[i - 1].rfind("--", 0) == 0 &&
                         passthrough[i - 1].find('=') == std::string::npos;
    if (number && !a_value)
      return BadInput("--snapshots " + w + ": sweep's --snapshots is a switch (each case's final configuration in "
                      "DIR/snapshots/); frames every strain interval are not available through sweep");
  }
  for (const auto& w : passthrough)
    for (const std::string_view own : {"--out", "--csv", "--seed", "--snapshot", "--warm-start", "--checkpoint"})
      if (HasFlag({w}, own)) return BadInput(w + ": set by the sweep itself (use --dir, --seeds, --snapshots)");
  if (a.jobs < 0) return BadInput("--jobs: must be >= 0 (0 = the number of cores)");
  if (mpi.size() > 1 && a.jobs_given)
    return BadInput("--jobs: not under mpirun (each rank runs one case at a time; choose -n)");
  if (a.jobs == 0) a.jobs = CountCores();
  const bool side_by_side = a.jobs > 1 || mpi.size() > 1;
  if (side_by_side && !HasFlag(passthrough, "--threads")) {
    passthrough.push_back("--threads");
    passthrough.push_back("1");
  }
  return -1;
}

// The plan and its cases, every case checked as simulate would check it,
// before any runs; `mine` is this shard's, longest first. -1, or the exit code.
int PlanSweep(const SweepArgs& a, gw::SweepPlan& plan, std::vector<gw::SweepCase>& cases,
              std::vector<std::size_t>& mine) {
  try {
    plan.K = ParseList("--K", a.K_list);
    plan.C = ParseList("--C", a.C_list);
    plan.I = ParseList("--I", a.I_list);
    plan.seeds = ParseSeeds(a.seed_list);
    std::tie(plan.shard_index, plan.shard_count) = ParseShard(a.shard_text);
  } catch (const std::invalid_argument& e) {
    return BadInput(e.what());
  }
  plan.simulate_options = a.passthrough;

  std::error_code ec;
  const fs::path snapshot_dir = fs::path(a.dir) / "snapshots";
  if (!a.dry_run) {  // a dry run writes nothing
    fs::create_directories(a.dir, ec);
    if (ec || !fs::is_directory(a.dir)) return BadInput("--dir: cannot create directory '" + a.dir + "'");
    if (a.snapshots && (fs::create_directories(snapshot_dir, ec), ec || !fs::is_directory(snapshot_dir)))
      return BadInput("--snapshots: cannot create directory '" + snapshot_dir.string() + "'");
  }

  // simulate's options, read once into a typed request that every case copies.
  granrheo::app::SimulateRequest base;
  if (granrheo::app::ParseSimulateWords(a.passthrough, base) != -1) {
    std::cerr << kName << ": the simulate options are refused (message above); nothing was run\n";
    return 2;
  }
  const gw::SweepGrid grid{plan.I, plan.C, plan.K, plan.seeds, a.dir, a.snapshots ? snapshot_dir : fs::path()};
  try {
    cases = gw::PlanCases(grid, base, [&](gw::CaseRequest& r) {
      return a.dry_run ? gw::CheckCaseParameters(r) : gw::CheckCaseRequest(r);
    });
  } catch (const std::invalid_argument& e) {
    std::cerr << kName << ": " << e.what() << "; nothing was run\n";
    return 2;
  }
  for (const auto& c : cases) plan.grid.push_back(c.name);
  if (a.warm_start) gw::ChainWarmStarts(cases);
  mine = gw::ShardCases(cases, plan.shard_index, plan.shard_count);
  std::vector<std::size_t> in_grid_order = mine;
  std::sort(in_grid_order.begin(), in_grid_order.end());
  for (const std::size_t k : in_grid_order) plan.cases.push_back(cases[k].name);
  return -1;
}

// A word as a shell reads it back.
std::string ShellWord(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%") ==
                        std::string::npos)
    return w;
  std::string q = "'";
  for (const char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// --dry-run: this shard's cases, those done, their cost at this machine's
// step rate, and how to run them in shards, as a SLURM array or under MPI.
int DryRun(const SweepArgs& a, int argc, char** argv, const std::vector<gw::SweepCase>& cases,
           const std::vector<std::size_t>& mine) {
  const gw::RunPlan runs = gw::PlanRuns(cases, mine, a.rerun, a.rerun_changed);
  std::vector<gw::SweepCase> subset;
  std::vector<std::size_t> todo;
  for (const std::size_t k : mine) {
    if (std::find(runs.todo.begin(), runs.todo.end(), k) != runs.todo.end()) todo.push_back(subset.size());
    subset.push_back(cases[k]);
  }
  const gw::PlanCost cost = gw::CostOf(std::move(subset), std::move(todo));
  gw::StepRate rate;
  try {
    rate = gw::MeasureStepRate(cases[mine.front()].request);
  } catch (const std::exception& e) {
    std::cerr << kName << ": measuring the step rate: " << e.what() << "\n";
    return 1;
  }
  // The words typed but --dry-run; `rest` without --dir and --shard too.
  std::string words = " sweep", rest = " sweep";  // argv[0] is the subcommand
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    if (w == "--dry-run") continue;
    words += " " + ShellWord(w);
    const bool own = w == "--dir" || w == "--shard";
    if (own || w.starts_with("--dir=") || w.starts_with("--shard=")) {
      if (own && i + 1 < argc) words += " " + ShellWord(argv[++i]);
      continue;
    }
    rest += " " + ShellWord(w);
  }
  std::cout << kName << ": dry run; nothing is run or written\n" << gw::DescribeCost(cost, rate, a.jobs, a.dir);
  for (const auto& line : runs.changed) std::cout << "  refused as it stands (--rerun-changed runs it): " << line << "\n";
  const std::string dir = ShellWord(a.dir);
  std::cout << "  here:      granrheo" << words << "\n"
            << "  N shards:  granrheo" << rest << " --shard $i/N --dir " << dir << "/shard$i  (i = 1..N), then\n"
            << "             granrheo merge --dir " << dir << " " << dir << "/shard*\n"
            << "  SLURM:     sbatch --array=1-N --wrap 'granrheo" << rest << " --shard $SLURM_ARRAY_TASK_ID/N --dir "
            << dir << "/shard$SLURM_ARRAY_TASK_ID' (then the merge above; scripts/slurm-sweep.sh)\n"
            << "  MPI:       mpirun -n R granrheo" << words << "  (R cases at a time)\n";
  return 0;
}

// Rank 0 decides which cases run (the reuse policy) and records the plan;
// every rank gets the decision. -1, or the exit code.
int DecideRuns(const SweepArgs& a, const gw::MpiSession& mpi, const gw::SweepPlan& plan,
               const std::vector<gw::SweepCase>& cases, const std::vector<std::size_t>& mine, gw::RunPlan& runs) {
  int go = -1;
  if (mpi.rank() == 0) {
    runs = gw::PlanRuns(cases, mine, a.rerun, a.rerun_changed);
    for (const auto& line : runs.rerun_changed) std::cout << line << "\n";
    if (!runs.changed.empty()) {
      std::cerr << kName << ": " << runs.changed.size()
                << " finished run file(s) do not answer this request (first differing parameter):\n";
      for (const auto& line : runs.changed) std::cerr << "  " << line << "\n";
      std::cerr << "nothing was run; --rerun-changed runs these cases again and replaces their files\n";
      go = 2;
    }
    if (go == -1) {
      try {
        gw::WritePlan(a.dir, plan);
      } catch (const std::exception& e) {
        std::cerr << kName << ": " << e.what() << "\n";
        go = 1;
      }
    }
  }
  return mpi.Share(go);
}

// A case run in this process (an MPI worker): checked again, as a child would
// check it, since its donor and checkpoint are known only now.
int RunHere(gw::CaseRequest r) {
  if (const std::string bad = gw::CheckCaseRequest(r); !bad.empty()) {
    std::cerr << "granrheo simulate: " << bad << "\n";
    return 2;
  }
  return granrheo::app::RunSimulateRequest(std::move(r));
}

// Runs `todo` with progress and failure reports; the number failed, or -1
// when the runner could not start.
int ExecuteCases(const SweepArgs& a, const gw::MpiSession& mpi, const std::vector<gw::SweepCase>& cases,
                 const std::vector<std::size_t>& todo) {
  const fs::path logs = fs::path(a.dir) / "logs";
  if (todo.empty()) {
    if (mpi.size() > 1) gw::MakeMpiRunner(mpi, cases, logs);  // its destructor releases the workers
    return 0;
  }
  try {
    std::unique_ptr<gw::CaseRunner> runner = gw::MakeMpiRunner(mpi, cases, logs);
    if (!runner) runner = gw::MakeProcessRunner(cases, static_cast<std::size_t>(a.jobs), logs);
    // mpirun hands rank 0 a pseudo-terminal even in a batch job: per-case lines there.
    SweepProgress progress(cases, todo, ::isatty(STDOUT_FILENO) && mpi.size() == 1);
    gw::SchedulerEvents events;
    events.started = [&](std::size_t k) { progress.Started(k); };
    events.finished = [&](std::size_t k, int code, const fs::path& log) {
      progress.Finished(k, code == 0);
      if (code == 0) return;
      std::cerr << kName << ": case " << cases[k].name << " failed (exit " << code << ")";
      if (log.empty()) std::cerr << "; its messages are above\n";
      else std::cerr << "; the end of " << log.string() << ":\n" << Tail(log, 8);
    };
    events.note = [](const std::string& line) { std::cerr << kName << ": " << line << "\n"; };
    const int failed = gw::RunCases(*runner, cases, todo, events);
    progress.Close();
    return failed;
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return -1;
  }
}

// DIR/measurements.csv from every run file in DIR. 0, or 1 when it fails.
int WriteSweepDataset(const std::string& dir, const gw::SweepPlan& plan) {
  try {
    std::ostringstream notes;
    const std::size_t rows = gw::WriteDataset(dir, plan.grid, notes);
    std::cout << notes.str();
    std::cout << "wrote " << (fs::path(dir) / "measurements.csv").string() << " (" << rows
              << " rows, one per run file in " << dir << ")\n";
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int granrheo::app::RunSweep(int argc, char** argv) {
  const gw::MpiSession mpi;
  SweepArgs args;
  if (const int code = ParseSweepArgs(argc, argv, mpi, args); code != -1) return code;
  if (const int code = CheckPassthrough(args, mpi); code != -1) return code;
  gw::SweepPlan plan;
  std::vector<gw::SweepCase> cases;
  std::vector<std::size_t> mine;
  if (const int code = PlanSweep(args, plan, cases, mine); code != -1) return code;
  if (args.dry_run) return mpi.rank() == 0 && !mine.empty() ? DryRun(args, argc, argv, cases, mine) : 0;
  gw::RunPlan runs;
  if (const int code = DecideRuns(args, mpi, plan, cases, mine, runs); code != -1) return code;
  if (mpi.size() > 1 && mpi.rank() != 0) {
    gw::RunMpiWorker(cases, fs::path(args.dir) / "logs", RunHere);
    return 0;
  }
  std::cout << kName << ": " << mine.size() << " case(s)"
            << (plan.shard_count > 1 ? " in shard " + args.shard_text + " of " + std::to_string(cases.size()) : "")
            << "; "
            << runs.kept << " kept (run file answers the request), " << runs.todo.size() << " to run";
  if (mpi.size() > 1) std::cout << " on " << mpi.size() << " MPI ranks\n";
  else std::cout << ", " << std::min<std::size_t>(args.jobs, std::max<std::size_t>(runs.todo.size(), 1)) << " at a time\n";
  const int failed = ExecuteCases(args, mpi, cases, runs.todo);
  if (failed < 0) return 1;
  if (const int code = WriteSweepDataset(args.dir, plan); code != 0) return code;
  if (failed) {
    std::cerr << kName << ": " << failed << " of " << runs.todo.size() << " cases failed\n";
    return 1;
  }
  return 0;
}
