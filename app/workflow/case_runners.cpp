#include "app/workflow/case_runners.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <thread>

#ifdef GRANRHEO_WITH_MPI
#include <mpi.h>
#endif

namespace fs = std::filesystem;

namespace granrheo::workflow {
namespace {


// Each case in a child process `granrheo simulate ...` (this very binary),
// its stdout and stderr appended to DIR/logs/<case>.log (a resumed case
// keeps its earlier attempts above), which is the case's one log (--log -).
class ProcessRunner : public CaseRunner {
 public:
  ProcessRunner(const std::vector<SweepCase>& cases, std::size_t jobs, fs::path log_dir)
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
    for (auto& w : CaseWords(RequestToRun(cases_[k], cases_))) words.push_back(std::move(w));
    auto argv = ArgvOf(words);  // built before fork: the child only calls async-signal-safe functions
    const std::string log = LogOf(k).string();
    std::cout << std::flush;
    std::cerr << std::flush;
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed for case " + cases_[k].name);
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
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
  const std::vector<SweepCase>& cases_;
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
class MpiRunner : public CaseRunner {
 public:
  MpiRunner(int world, const std::vector<SweepCase>& cases, fs::path log_dir)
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

#endif


}  // namespace

#ifdef GRANRHEO_WITH_MPI
// Ranks 1..R-1: run the cases rank 0 sends, in this process, until told to
// stop. Each case's output goes to its log file, as for a child process.
void RunMpiWorker(const std::vector<SweepCase>& cases, const fs::path& log_dir,
                  const std::function<int(CaseRequest)>& run_here) {
  std::error_code ec;
  fs::create_directories(log_dir, ec);
  for (;;) {
    int index = -1;
    MPI_Recv(&index, 1, MPI_INT, 0, kTagCase, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index < 0) return;
    const SweepCase& c = cases[static_cast<std::size_t>(index)];
    CaseRequest request = RequestToRun(c, cases);
    const std::string log = (log_dir / (fs::path(c.name).stem().string() + ".log")).string();
    std::cout << std::flush;
    std::cerr << std::flush;
    const int saved_out = ::dup(STDOUT_FILENO), saved_err = ::dup(STDERR_FILENO);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    int code = 1;
    try {
      code = run_here(std::move(request));
    } catch (const std::exception& e) {
      std::cerr << "granrheo sweep: case " << c.name << ": " << e.what() << "\n";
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

std::unique_ptr<CaseRunner> MakeProcessRunner(const std::vector<SweepCase>& cases, std::size_t jobs,
                                              const fs::path& log_dir) {
  return std::make_unique<ProcessRunner>(cases, jobs, log_dir);
}

MpiSession::MpiSession() {
#ifdef GRANRHEO_WITH_MPI
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK")) {
    MPI_Init(nullptr, nullptr);
    active_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
#endif
}

MpiSession::~MpiSession() {
#ifdef GRANRHEO_WITH_MPI
  if (active_) MPI_Finalize();
#endif
}

int MpiSession::Share(int code) const {
#ifdef GRANRHEO_WITH_MPI
  if (active_) MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
  return code;
}

std::unique_ptr<CaseRunner> MakeMpiRunner(const MpiSession& mpi, const std::vector<SweepCase>& cases,
                                          const fs::path& log_dir) {
#ifdef GRANRHEO_WITH_MPI
  if (mpi.size() > 1) return std::make_unique<MpiRunner>(mpi.size(), cases, log_dir);
#else
  (void)mpi, (void)cases, (void)log_dir;
#endif
  return nullptr;
}

#ifndef GRANRHEO_WITH_MPI
void RunMpiWorker(const std::vector<SweepCase>&, const fs::path&, const std::function<int(CaseRequest)>&) {}
#endif

// Runs `todo` (already in the order to start them) on the runner's slots;
// returns the number of failed cases. A case with a donor (--warm-start)
// starts only after its donor has ended: from the donor's run file when the
// donor succeeded (or was kept), cold otherwise, said on stderr.
int RunCases(CaseRunner& runner, const std::vector<SweepCase>& cases, const std::vector<std::size_t>& todo,
             const SchedulerEvents& events) {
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
        events.note("case " + cases[k].name + " starts cold: its donor " + cases[*cases[k].donor].name + " failed");
      const std::size_t slot = free_slots.back();
      free_slots.pop_back();
      running[slot] = k;
      runner.Start(slot, k);
      events.started(k);
      ++busy;
    }
    if (busy == 0) break;  // cannot happen: the highest I of every chain has no donor
    const CaseRunner::Done d = runner.WaitOne();
    --busy;
    free_slots.push_back(d.slot);
    const std::size_t k = running[d.slot];
    pending[k] = 0;
    failed_case[k] = d.code != 0;
    events.finished(k, d.code, runner.LogOf(k));
    if (d.code != 0) ++failed;
  }
  return failed;
}

}  // namespace granrheo::workflow
