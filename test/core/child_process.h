#pragma once

// Starts and stops a child process for the multi-process tests and benchmarks (always inside
// tools/netns-run). The child is killed if the parent dies (PR_SET_PDEATHSIG), stopped with
// SIGTERM and, after a timeout, SIGKILL, so no test leaves a process behind.

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace dbhg::test {

class ChildProcess {
 public:
  /// Starts `argv[0]` with `argv`; pid() is -1 when fork failed. Non-empty `stdout_path` and
  /// `stderr_path` receive the child's output.
  explicit ChildProcess(const std::vector<std::string>& argv, const std::string& stdout_path = "",
                        const std::string& stderr_path = "") {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      const std::string* paths[2] = {&stdout_path, &stderr_path};
      for (int fd = 1; fd <= 2; ++fd) {
        if (paths[fd - 1]->empty()) continue;
        const int out = open(paths[fd - 1]->c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (out >= 0) dup2(out, fd);
      }
      execv(args[0], args.data());
      _exit(127);
    }
  }
  ~ChildProcess() { Stop(std::chrono::milliseconds(2000)); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// SIGTERM, then SIGKILL after `grace`. @return the exit status (as waitpid gives it), or -1.
  int Stop(std::chrono::milliseconds grace) {
    if (pid_ <= 0) return status_;
    kill(pid_, SIGTERM);
    return Wait(grace, true);
  }
  /// Waits up to `timeout` for the child to exit by itself; kills it when `kill_after`.
  int Wait(std::chrono::milliseconds timeout, bool kill_after) {
    if (pid_ <= 0) return status_;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        status_ = status;
        return status_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!kill_after) return -1;
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    status_ = -1;
    return status_;
  }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

}  // namespace dbhg::test
