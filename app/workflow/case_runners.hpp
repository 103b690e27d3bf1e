#pragma once
// Running a sweep's cases: on --jobs child processes (fork + exec of this
// very binary, `granrheo simulate WORDS`, WORDS from CaseWords: exact
// numbers), or under mpirun one case per rank, rank 0 handing them out; and
// the scheduler that starts the longest first and a warm-started case only
// after its donor has ended. What happens is reported through
// SchedulerEvents; app/cmd_sweep.cpp prints it.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/workflow/sweep_plan.hpp"

namespace granrheo::workflow {

// Runs cases on a fixed number of slots; WaitOne blocks until one ends.
class CaseRunner {
 public:
  virtual ~CaseRunner() = default;
  virtual std::size_t Slots() const = 0;
  virtual void Start(std::size_t slot, std::size_t case_index) = 0;
  struct Done {
    std::size_t slot;
    int code;  // simulate's exit code
  };
  virtual Done WaitOne() = 0;
  // Where the case's own output went (empty: this process's stdout).
  virtual std::filesystem::path LogOf(std::size_t case_index) const = 0;
};

// Each case in a child process, its stdout and stderr in log_dir/<case>.log.
// Throws std::runtime_error when the log directory cannot be made.
std::unique_ptr<CaseRunner> MakeProcessRunner(const std::vector<SweepCase>& cases, std::size_t jobs,
                                              const std::filesystem::path& log_dir);

// MPI_Init only when started by mpirun/srun (their environment), so that a
// plain `granrheo sweep` never needs an MPI runtime.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Rank 0's decision (go on: -1, or an exit code) made every rank's.
  int Share(int code) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};


// Under mpirun with more than one rank, rank 0's runner: case indices to
// ranks 1..R-1, and cases of its own in a child process (slot 0). Its
// destructor releases the workers. nullptr without MPI.
std::unique_ptr<CaseRunner> MakeMpiRunner(const MpiSession& mpi, const std::vector<SweepCase>& cases,
                                          const std::filesystem::path& log_dir);

// Ranks 1..R-1: run the cases rank 0 sends with `run_here` (in this
// process, its output in the case's log file) until told to stop.
void RunMpiWorker(const std::vector<SweepCase>& cases, const std::filesystem::path& log_dir,
                  const std::function<int(CaseRequest)>& run_here);

struct SchedulerEvents {
  std::function<void(std::size_t case_index)> started;
  // `log`: where its output went (empty: this process's stdout).
  std::function<void(std::size_t case_index, int exit_code, const std::filesystem::path& log)> finished;
  std::function<void(const std::string&)> note;  // e.g. a case that starts cold
};

// Runs `todo` (already in the order to start them) on the runner's slots;
// returns the number of failed cases. A case with a donor starts only after
// its donor has ended: from the donor's run file when it succeeded (or was
// kept), cold otherwise.
int RunCases(CaseRunner& runner, const std::vector<SweepCase>& cases, const std::vector<std::size_t>& todo,
             const SchedulerEvents& events);

}  // namespace granrheo::workflow
