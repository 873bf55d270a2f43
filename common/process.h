#pragma once

// A child process of a multi-process run (docs/ARCHITECTURE.md, "Starting a multi-process run"):
// the one class every test, benchmark and the launcher (tools/launch) start processes with.
//
//  - Started from an argv whose first element is a path or a name looked up on PATH; a missing
//    or non-executable program fails at once, before anything is forked, naming the path, and an
//    exec that fails anyway (ENOEXEC, a bad interpreter) is reported by the constructor through a
//    close-on-exec pipe, never by a child that silently exits 127.
//  - stdout and stderr go to a log file (truncated or appended), or stdout to a file of its own;
//    stdin is /dev/null.
//  - The child dies with the process that started it (PR_SET_PDEATHSIG, SIGKILL), so a test
//    killed by ctest's TIMEOUT, or a launcher killed with SIGKILL, leaves no process behind.
//  - Destruction stops it (SIGTERM, then SIGKILL after a grace period) and reaps it.
//  - Optional CPU affinity and SCHED_FIFO priority, set in the child before exec.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

namespace dbhg::process {

/// What to start.
struct Spec {
  Spec() = default;
  // NOLINTNEXTLINE(google-explicit-constructor): Child({{"prog", "arg"}, "log"}) reads well
  Spec(std::vector<std::string> argv_, std::string log_path_ = "", std::string stdout_path_ = "")
      : argv(std::move(argv_)),
        log_path(std::move(log_path_)),
        stdout_path(std::move(stdout_path_)) {}

  std::vector<std::string> argv;  ///< argv[0]: a path, or a name looked up on PATH
  std::string log_path;           ///< stdout and stderr (empty: inherited from the parent)
  bool append_log = false;        ///< append to log_path instead of truncating it
  std::string stdout_path;        ///< when set, stdout here and only stderr to log_path
  std::vector<int> cpus;          ///< CPU affinity (empty: wherever the parent may run)
  int fifo_priority = 0;          ///< > 0: SCHED_FIFO at this priority (needs CAP_SYS_NICE)
};

/// The program could not be started: the message names its path.
class StartError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The absolute path `program` runs as: itself when it contains a '/', else the first
/// executable of that name on PATH. Throws StartError naming the path (or the name and PATH)
/// when there is no such executable file.
std::string ResolveExecutable(const std::string& program);

/// Seconds on the monotonic clock.
double MonotonicS();

/// Time [us] the process `pid` (every thread) has spent on a CPU (/proc/PID/task/*/schedstat),
/// -1 when it cannot be read.
std::int64_t CpuUsOf(pid_t pid);

class Child {
 public:
  /// Starts the program; throws StartError when it cannot be started (missing, not executable,
  /// exec failed, fork failed, the log file cannot be opened).
  explicit Child(Spec spec);
  /// Stops the child (Stop(grace_s)) and reaps it.
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// @return true while the child has not exited (reaps it when it has).
  bool Running();
  /// Waits up to `timeout_s` of wall time for it to exit. @return its exit status (128 + signal
  /// when a signal ended it), or -1 on timeout (the child keeps running).
  int Wait(double timeout_s);
  /// SIGTERM, then SIGKILL after `grace_s`; reaps it. @return the exit status as Wait().
  int Stop(double grace_s = 1.0);
  /// Sends `signal` (no-op once it has exited).
  void Signal(int signal);
  /// The exit status once it has exited (as Wait()), -1 before.
  int exit_status() const { return exit_status_; }
  /// The child's pid while it has not been reaped, -1 after.
  pid_t pid() const { return pid_; }
  /// The pid it was started with (kept after it is reaped).
  pid_t started_pid() const { return started_pid_; }
  /// Time [us] the child (every thread) has spent on a CPU so far, -1 once it has gone.
  std::int64_t CpuUs() const;
  /// The program's file name (argv[0] without its directory).
  const std::string& name() const { return name_; }
  const std::string& log_path() const { return spec_.log_path; }
  const Spec& spec() const { return spec_; }
  /// The grace period of the destructor's Stop() [s] (default 1).
  void set_stop_grace_s(double s) { stop_grace_s_ = s; }

 private:
  bool Reap(int options);
  Spec spec_;
  std::string name_;
  pid_t pid_ = -1;
  pid_t started_pid_ = -1;
  int exit_status_ = -1;
  double stop_grace_s_ = 1.0;
};

/// The last `lines` lines of a file, each indented by four spaces and cut at 400 characters,
/// for failure messages ("" when it cannot be read).
std::string TailOf(const std::string& path, int lines);

}  // namespace dbhg::process
