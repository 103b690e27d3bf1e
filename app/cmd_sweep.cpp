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

#ifdef GRANRHEO_WITH_MPI
#include <mpi.h>
#endif

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/simulate_request.hpp"
#include "app/sweep_files.hpp"
#include "dem/io/run_file.hpp"
#include "dem/scene.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace gd = granrheo::dem;

namespace {

constexpr const char* kName = "granrheo sweep";

using granrheo::app::Text;

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

using granrheo::app::ParseList;

std::vector<std::uint64_t> ParseSeeds(const std::string& text) {
  std::vector<std::uint64_t> out;
  for (double s : ParseList("--seeds", text)) {
    if (!(s >= 0) || s != std::floor(s) || s >= 18446744073709551616.0)
      throw std::invalid_argument("--seeds: '" + Text(s) + "' is not a non-negative integer");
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

struct Case {
  std::size_t grid_index;  // position in the grid (K, C, I, seed nested)
  double I, C, K;
  std::uint64_t seed;
  std::string name;  // run file name
  fs::path file;
  granrheo::app::SimulateRequest request;  // checked (CheckSimulateRequest)
  double cost = 0;  // expected, relative
  // --warm-start: the case of the same C, K and seed at the next higher I,
  // whose final state this one starts from (none for the highest I).
  std::optional<std::size_t> donor;

  std::string Label() const {
    return "I = " + gd::ExactText(I) + ", C = " + gd::ExactText(C) + ", K = " + gd::ExactText(K) + ", seed = " + Text(seed);
  }
};

// Expected cost in grain-steps: the strain to run (window plus the least
// transient) over gammadot dt. Low I and stiff grains (small K) cost most.
double ExpectedCost(const granrheo::app::SimulateRequest& r) {
  const gd::Scene& scene = r.params.scene;
  const gd::PhysicalParameters p = gd::DeriveParameters(scene);
  return scene.grains * (r.params.run.window_strain + r.params.run.steady.min_transient_strain) / (p.shear_rate * p.dt);
}

bool HasFlag(const std::vector<std::string>& words, std::string_view flag) {
  for (const std::string_view w : words)
    if (w.starts_with(flag) && (w.size() == flag.size() || w[flag.size()] == '=')) return true;
  return false;
}

std::vector<char*> Argv(std::vector<std::string>& words) {
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  return argv;
}

// The request a case runs with now: quiet; resumed when an earlier sweep
// left its checkpoint; warm-started from its donor's run file when the donor
// ended well (one that failed wrote none, and the case starts cold).
granrheo::app::SimulateRequest RequestToRun(const Case& c, const std::vector<Case>& cases) {
  granrheo::app::SimulateRequest r = c.request;
  r.quiet = true;
  std::error_code ec;
  if (!r.checkpoint_path.empty() && fs::exists(r.checkpoint_path, ec)) r.resume = true;
  if (c.donor && fs::exists(cases[*c.donor].file, ec)) r.warm_start_path = cases[*c.donor].file.string();
  r.command_line = "granrheo simulate";
  for (const auto& w : granrheo::app::SimulateWords(r)) r.command_line += " " + w;
  return r;
}

int CountCores() {
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

std::string Duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, s / 60 % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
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

// ----------------------------------------------------------------- runners

// Runs cases on a fixed number of slots; WaitOne blocks until one ends.
class Runner {
 public:
  virtual ~Runner() = default;
  virtual std::size_t Slots() const = 0;
  virtual void Start(std::size_t slot, std::size_t case_index) = 0;
  struct Done {
    std::size_t slot;
    int code;  // simulate's exit code
  };
  virtual Done WaitOne() = 0;
  // Where the case's own output went (empty: this process's stdout).
  virtual fs::path LogOf(std::size_t case_index) const = 0;
};

// Each case in a child process `granrheo simulate ...` (this very binary),
// its stdout and stderr in DIR/logs/<case>.log.
class ProcessRunner : public Runner {
 public:
  ProcessRunner(const std::vector<Case>& cases, std::size_t jobs, fs::path log_dir)
      : cases_(cases), jobs_(jobs), log_dir_(std::move(log_dir)) {
    std::error_code ec;
    exe_ = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("cannot find this program's path (/proc/self/exe): " + ec.message());
    fs::create_directories(log_dir_, ec);
    if (ec) throw std::runtime_error("cannot create '" + log_dir_.string() + "': " + ec.message());
    // Side-by-side OpenMP runs stall on libgomp's spin-waits (README).
    ::setenv("OMP_WAIT_POLICY", "passive", /*overwrite=*/0);
  }
  std::size_t Slots() const override { return jobs_; }
  fs::path LogOf(std::size_t k) const override { return log_dir_ / (fs::path(cases_[k].name).stem().string() + ".log"); }

  void Start(std::size_t slot, std::size_t k) override {
    // The typed request as exact words (shortest round-trip numbers).
    std::vector<std::string> words = {"granrheo", "simulate"};
    for (auto& w : granrheo::app::SimulateWords(RequestToRun(cases_[k], cases_))) words.push_back(std::move(w));
    auto argv = Argv(words);  // built before fork: the child only calls async-signal-safe functions
    const std::string log = LogOf(k).string();
    std::cout << std::flush;
    std::cerr << std::flush;
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed for case " + cases_[k].name);
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
      ::execv(exe_.c_str(), argv.data());
      ::_exit(127);
    }
    slot_of_[pid] = slot;
  }

  Done WaitOne() override {
    std::optional<Done> d;
    while (!(d = TryWait(/*block=*/true))) {
    }
    return *d;
  }

  // One ended child, if any (block: wait for one).
  std::optional<Done> TryWait(bool block) {
    for (;;) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, block ? 0 : WNOHANG);
      if (pid == 0) return std::nullopt;
      if (pid < 0) {
        if (errno == EINTR) continue;
        if (errno == ECHILD && !block) return std::nullopt;
        throw std::runtime_error("waitpid failed (no case running?)");
      }
      const auto it = slot_of_.find(pid);
      if (it == slot_of_.end()) continue;
      const std::size_t slot = it->second;
      slot_of_.erase(it);
      return Done{slot, WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)};
    }
  }

 private:
  const std::vector<Case>& cases_;
  std::size_t jobs_;
  fs::path log_dir_, exe_;
  std::map<pid_t, std::size_t> slot_of_;
};

#ifdef GRANRHEO_WITH_MPI
constexpr int kTagCase = 1, kTagDone = 2;

// Rank 0 hands case indices to ranks 1..R-1 (slots 1..R-1) and runs cases
// itself too, in a child process (slot 0), so that -n R keeps R cases
// running. It polls with a short sleep rather than a busy MPI wait, so the
// dispatching costs next to no CPU.
class MpiRunner : public Runner {
 public:
  MpiRunner(int world, const std::vector<Case>& cases, fs::path log_dir)
      : world_(world), local_(cases, 1, std::move(log_dir)) {}
  ~MpiRunner() override {
    int stop = -1;
    for (int r = 1; r < world_; ++r) MPI_Send(&stop, 1, MPI_INT, r, kTagCase, MPI_COMM_WORLD);
  }
  std::size_t Slots() const override { return static_cast<std::size_t>(world_); }
  fs::path LogOf(std::size_t k) const override { return local_.LogOf(k); }  // workers write the same name
  void Start(std::size_t slot, std::size_t k) override {
    if (slot == 0) {
      local_.Start(0, k);
      return;
    }
    int index = static_cast<int>(k);
    MPI_Send(&index, 1, MPI_INT, static_cast<int>(slot), kTagCase, MPI_COMM_WORLD);
  }
  Done WaitOne() override {
    for (;;) {
      if (const auto d = local_.TryWait(/*block=*/false)) return *d;
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, kTagDone, MPI_COMM_WORLD, &flag, &st);
      if (flag) {
        int code = 0;
        MPI_Recv(&code, 1, MPI_INT, st.MPI_SOURCE, kTagDone, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        return {static_cast<std::size_t>(st.MPI_SOURCE), code};
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  int world_;
  ProcessRunner local_;
};

// Ranks 1..R-1: run the cases rank 0 sends, in this process, until told to
// stop. Each case's output goes to its log file, as for a child process.
void MpiWorker(const std::vector<Case>& cases, const fs::path& log_dir) {
  std::error_code ec;
  fs::create_directories(log_dir, ec);
  for (;;) {
    int index = -1;
    MPI_Recv(&index, 1, MPI_INT, 0, kTagCase, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index < 0) return;
    const Case& c = cases[static_cast<std::size_t>(index)];
    granrheo::app::SimulateRequest request = RequestToRun(c, cases);
    const std::string log = (log_dir / (fs::path(c.name).stem().string() + ".log")).string();
    std::cout << std::flush;
    std::cerr << std::flush;
    const int saved_out = ::dup(STDOUT_FILENO), saved_err = ::dup(STDERR_FILENO);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    int code = 1;
    try {
      // The donor and the checkpoint are known only now: checked again, as a child would.
      if (const std::string bad = granrheo::app::CheckSimulateRequest(request); !bad.empty()) {
        std::cerr << "granrheo simulate: " << bad << "\n";
        code = 2;
      } else {
        code = granrheo::app::RunSimulateRequest(std::move(request));
      }
    } catch (const std::exception& e) {
      std::cerr << kName << ": case " << c.name << ": " << e.what() << "\n";
    }
    std::cout << std::flush;
    std::cerr << std::flush;
    ::dup2(saved_out, STDOUT_FILENO);
    ::dup2(saved_err, STDERR_FILENO);
    ::close(saved_out);
    ::close(saved_err);
    MPI_Send(&code, 1, MPI_INT, 0, kTagDone, MPI_COMM_WORLD);
  }
}
#endif

// MPI_Init only when started by mpirun/srun (their environment), so that a
// plain `granrheo sweep` never needs an MPI runtime.
class MpiSession {
 public:
  MpiSession() {
#ifdef GRANRHEO_WITH_MPI
    if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK")) {
      MPI_Init(nullptr, nullptr);
      active_ = true;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
      MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
#endif
  }
  ~MpiSession() {
#ifdef GRANRHEO_WITH_MPI
    if (active_) MPI_Finalize();
#endif
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Rank 0's decision (go on: -1, or an exit code) made every rank's.
  int Share(int code) const {
#ifdef GRANRHEO_WITH_MPI
    if (active_) MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
    return code;
  }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

// ---------------------------------------------------------------- progress

// Whole-sweep progress: cases done, running and left, and an ETA from the
// expected cost of what is left at the rate the finished cases ran. A status
// line on a terminal; one line per finished case otherwise (logs, batch jobs).
class SweepProgress {
 public:
  SweepProgress(const std::vector<Case>& cases, const std::vector<std::size_t>& todo, bool terminal)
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
    const std::string what = cases_[k].Label() + (ok ? ": done in " : ": FAILED after ") + Duration(took);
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
    if (cost_done_ > 0) eta = "ETA " + Duration(elapsed * cost_left_ / cost_done_);
    if (running_ == 0 && left_ == 0) eta = "took " + Duration(elapsed);
    return "[" + std::to_string(done_) + " done, " + std::to_string(running_) + " running, " +
           std::to_string(left_) + " left; " + eta + "]";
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

  const std::vector<Case>& cases_;
  std::size_t left_, running_ = 0, done_ = 0;
  double cost_left_ = 0, cost_done_ = 0;
  bool terminal_, shown_ = false;
  std::chrono::steady_clock::time_point t0_;
  std::map<std::size_t, std::chrono::steady_clock::time_point> started_;
};

// Runs `todo` (already in the order to start them) on the runner's slots;
// returns the number of failed cases. A case with a donor (--warm-start)
// starts only after its donor has ended: from the donor's run file when the
// donor succeeded (or was kept), cold otherwise, said on stderr.
int RunCases(Runner& runner, const std::vector<Case>& cases, const std::vector<std::size_t>& todo,
             SweepProgress& progress) {
  std::vector<std::size_t> running(runner.Slots());  // case index per busy slot
  std::vector<std::size_t> free_slots(runner.Slots());
  std::iota(free_slots.rbegin(), free_slots.rend(), std::size_t{0});
  std::vector<char> pending(cases.size(), 0), failed_case(cases.size(), 0);
  for (const std::size_t k : todo) pending[k] = 1;
  std::vector<std::size_t> waiting = todo;
  std::size_t busy = 0;
  int failed = 0;
  while (!waiting.empty() || busy > 0) {
    while (!free_slots.empty()) {
      // The first waiting case (longest expected) whose donor has ended.
      auto it = std::find_if(waiting.begin(), waiting.end(),
                             [&](std::size_t k) { return !cases[k].donor || !pending[*cases[k].donor]; });
      if (it == waiting.end()) break;
      const std::size_t k = *it;
      waiting.erase(it);
      if (cases[k].donor && failed_case[*cases[k].donor])
        std::cerr << kName << ": case " << cases[k].name << " starts cold: its donor "
                  << cases[*cases[k].donor].name << " failed\n";
      const std::size_t slot = free_slots.back();
      free_slots.pop_back();
      running[slot] = k;
      runner.Start(slot, k);
      progress.Started(k);
      ++busy;
    }
    if (busy == 0) break;  // cannot happen: the highest I of every chain has no donor
    const Runner::Done d = runner.WaitOne();
    --busy;
    free_slots.push_back(d.slot);
    const std::size_t k = running[d.slot];
    pending[k] = 0;
    failed_case[k] = d.code != 0;
    progress.Finished(k, d.code == 0);
    if (d.code != 0) {
      ++failed;
      std::cerr << kName << ": case " << cases[k].name << " failed (exit " << d.code << ")";
      const fs::path log = runner.LogOf(k);
      if (log.empty()) std::cerr << "; its messages are above\n";
      else std::cerr << "; the end of " << log.string() << ":\n" << Tail(log, 8);
    }
  }
  return failed;
}

// Which cases to run: missing run files, all with --rerun, and with
// --rerun-changed those whose file records other parameters. Without it,
// such a file stops the sweep: returns the exit code 2 after naming every
// differing case and its first differing parameter; -1 to go on.
int PlanRuns(const std::vector<Case>& cases, const std::vector<std::size_t>& mine, bool rerun,
             bool rerun_changed, std::vector<std::size_t>& todo, std::size_t& kept) {
  std::vector<std::string> changed;
  for (const std::size_t k : mine) {
    const Case& c = cases[k];
    if (!fs::exists(c.file) || rerun) {
      todo.push_back(k);
      continue;
    }
    std::string diff;
    try {
      diff = gd::io::FirstParameterDifference(c.file, c.request.params.scene, c.request.params.simulation,
                                              c.request.params.run);
    } catch (const std::exception& e) {
      diff = e.what();
    }
    if (diff.empty()) {
      ++kept;
    } else if (rerun_changed) {
      std::cout << "case " << c.name << ": run file differs from the request (" << diff << "); running it again\n";
      todo.push_back(k);
    } else {
      changed.push_back("  " + c.file.string() + ": " + diff);
    }
  }
  if (changed.empty()) return -1;
  std::cerr << kName << ": " << changed.size()
            << " finished run file(s) do not answer this request (first differing parameter):\n";
  for (const auto& line : changed) std::cerr << line << "\n";
  std::cerr << "nothing was run; --rerun-changed runs these cases again and replaces their files\n";
  return 2;
}

}  // namespace

int granrheo::app::RunSweep(int argc, char** argv) {
  const MpiSession mpi;
  std::string I_list, C_list = "0", K_list = "1e-3", seed_list = "1", dir, shard_text = "1/1";
  bool rerun = false, rerun_changed = false, snapshots = false, warm_start = false;
  int jobs = 0;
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
      ("rerun", po::bool_switch(&rerun), "run every case again, even when its run file answers the request")
      ("rerun-changed", po::bool_switch(&rerun_changed),
       "run again (and replace) the cases whose run file records other parameters than requested "
       "(default: stop before running anything, naming them)")
      ("help,h", "show this help");

  po::variables_map vm;
  std::vector<std::string> passthrough;
  try {
    // No abbreviations (--gra is not --grains): unknown words go to simulate, which refuses them.
    auto parsed = po::command_line_parser(argc, argv)
                      .options(opts)
                      .style(granrheo::app::kNoGuessing)
                      .allow_unregistered()
                      .run();
    passthrough = po::collect_unrecognized(parsed.options, po::include_positional);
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
  // `sweep --snapshots 0.5` (simulate's form, a strain interval) would leave
  // "0.5" to every simulate run as a stray word: say what the switch is.
  for (std::size_t i = 0; snapshots && i < passthrough.size(); ++i) {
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
  for (const auto& w : passthrough) {
    for (const std::string_view own : {"--out", "--csv", "--seed", "--dry-run", "--snapshot", "--warm-start", "--checkpoint"}) {
      if (HasFlag({w}, own)) return BadInput(w + ": set by the sweep itself (use --dir, --seeds, --snapshots)");
    }
  }
  if (jobs < 0) return BadInput("--jobs: must be >= 0 (0 = the number of cores)");
  if (mpi.size() > 1 && !vm["jobs"].defaulted())
    return BadInput("--jobs: not under mpirun (each rank runs one case at a time; choose -n)");
  if (jobs == 0) jobs = CountCores();
  const bool side_by_side = jobs > 1 || mpi.size() > 1;
  if (side_by_side && !HasFlag(passthrough, "--threads")) {
    passthrough.push_back("--threads");
    passthrough.push_back("1");
  }

  SweepPlan plan;
  try {
    plan.K = ParseList("--K", K_list);
    plan.C = ParseList("--C", C_list);
    plan.I = ParseList("--I", I_list);
    plan.seeds = ParseSeeds(seed_list);
    std::tie(plan.shard_index, plan.shard_count) = ParseShard(shard_text);
  } catch (const std::invalid_argument& e) {
    return BadInput(e.what());
  }
  plan.simulate_options = passthrough;

  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) return BadInput("--dir: cannot create directory '" + dir + "'");
  const fs::path snapshot_dir = fs::path(dir) / "snapshots";
  if (snapshots && (fs::create_directories(snapshot_dir, ec), ec || !fs::is_directory(snapshot_dir)))
    return BadInput("--snapshots: cannot create directory '" + snapshot_dir.string() + "'");

  // simulate's options, read once into a typed request that every case copies.
  granrheo::app::SimulateRequest base;
  {
    std::vector<std::string> words = passthrough;
    words.insert(words.begin(), "simulate");
    auto av = Argv(words);
    if (granrheo::app::ParseSimulateOptions(static_cast<int>(words.size()), av.data(), base) != -1) {
      std::cerr << kName << ": the simulate options are refused (message above); nothing was run\n";
      return 2;
    }
  }

  // The grid, each case checked as simulate would check it, before any runs.
  std::vector<Case> cases;
  std::map<std::string, std::string> label_of_name;
  for (double K : plan.K)
    for (double C : plan.C)
      for (double I : plan.I)
        for (std::uint64_t seed : plan.seeds) {
          Case c{cases.size(), I, C, K, seed, CaseFileName(I, C, K, seed), {}, {}, 0};
          c.file = fs::path(dir) / c.name;
          // Two values that print alike (6 digits) would share one run file.
          if (const auto [it, fresh] = label_of_name.emplace(c.name, c.Label()); !fresh) {
            std::cerr << kName << ": cases " << it->second << " and " << c.Label() << " would both be written to "
                      << c.name << " (file names keep 6 significant digits); nothing was run\n";
            return 2;
          }
          c.request = base;
          c.request.params.scene.I = I;
          c.request.params.scene.C = C;
          c.request.params.scene.K = K;
          c.request.params.scene.seed = seed;
          c.request.out_path = c.file.string();
          if (snapshots) c.request.snapshot_prefix = (snapshot_dir / fs::path(c.name).stem()).string();
          if (const std::string bad = granrheo::app::CheckSimulateRequest(c.request); !bad.empty()) {
            std::cerr << kName << ": case " << c.Label() << " is refused: " << bad << "; nothing was run\n";
            return 2;
          }
          c.cost = ExpectedCost(c.request);
          plan.grid.push_back(c.name);
          cases.push_back(std::move(c));
        }

  if (warm_start)
    for (Case& c : cases) {
      // The same C, K and seed at the smallest I above this one.
      for (std::size_t j = 0; j < cases.size(); ++j) {
        const Case& d = cases[j];
        if (d.C != c.C || d.K != c.K || d.seed != c.seed || !(d.I > c.I)) continue;
        if (!c.donor || d.I < cases[*c.donor].I) c.donor = j;
      }
    }

  // Longest first; shard s of n takes every n-th case of that order, so each
  // shard gets a similar share of long and short cases.
  std::vector<std::size_t> by_cost(cases.size());
  std::iota(by_cost.begin(), by_cost.end(), std::size_t{0});
  std::stable_sort(by_cost.begin(), by_cost.end(),
                   [&](std::size_t a, std::size_t b) { return cases[a].cost > cases[b].cost; });
  std::vector<std::size_t> mine;
  for (std::size_t p = 0; p < by_cost.size(); ++p)
    if (p % plan.shard_count == plan.shard_index - 1) mine.push_back(by_cost[p]);
  {
    std::vector<std::size_t> in_grid_order = mine;
    std::sort(in_grid_order.begin(), in_grid_order.end());
    for (const std::size_t k : in_grid_order) plan.cases.push_back(cases[k].name);
  }

  std::vector<std::size_t> todo;
  std::size_t kept = 0;
  int go = -1;
  if (mpi.rank() == 0) {
    go = PlanRuns(cases, mine, rerun, rerun_changed, todo, kept);
    if (go == -1) {
      try {
        WritePlan(dir, plan);
      } catch (const std::exception& e) {
        std::cerr << kName << ": " << e.what() << "\n";
        go = 1;
      }
    }
  }
  if (const int code = mpi.Share(go); code != -1) return code;

#ifdef GRANRHEO_WITH_MPI
  if (mpi.size() > 1 && mpi.rank() != 0) {
    MpiWorker(cases, fs::path(dir) / "logs");
    return 0;
  }
#endif

  std::cout << kName << ": " << mine.size() << " case(s)"
            << (plan.shard_count > 1 ? " in shard " + shard_text + " of " + Text(cases.size()) : "") << "; "
            << kept << " kept (run file answers the request), " << todo.size() << " to run";
  if (mpi.size() > 1) std::cout << " on " << mpi.size() << " MPI ranks\n";
  else std::cout << ", " << std::min<std::size_t>(jobs, std::max<std::size_t>(todo.size(), 1)) << " at a time\n";

  int failed = 0;
  if (!todo.empty()) {
    try {
      std::unique_ptr<Runner> runner;
#ifdef GRANRHEO_WITH_MPI
      if (mpi.size() > 1) runner = std::make_unique<MpiRunner>(mpi.size(), cases, fs::path(dir) / "logs");
#endif
      if (!runner) runner = std::make_unique<ProcessRunner>(cases, static_cast<std::size_t>(jobs), fs::path(dir) / "logs");
      // mpirun hands rank 0 a pseudo-terminal even in a batch job: per-case lines there.
      SweepProgress progress(cases, todo, ::isatty(STDOUT_FILENO) && mpi.size() == 1);
      failed = RunCases(*runner, cases, todo, progress);
      progress.Close();
    } catch (const std::exception& e) {
      std::cerr << kName << ": " << e.what() << "\n";
      return 1;
    }
  } else if (mpi.size() > 1) {
#ifdef GRANRHEO_WITH_MPI
    MpiRunner stop_workers(mpi.size(), cases, fs::path(dir) / "logs");  // its destructor releases the workers
#endif
  }

  try {
    std::ostringstream notes;
    const std::size_t rows = WriteDataset(dir, plan.grid, notes);
    std::cout << notes.str();
    std::cout << "wrote " << (fs::path(dir) / "measurements.csv").string() << " (" << rows
              << " rows, one per run file in " << dir << ")\n";
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  if (failed) {
    std::cerr << kName << ": " << failed << " of " << todo.size() << " cases failed\n";
    return 1;
  }
  return 0;
}
