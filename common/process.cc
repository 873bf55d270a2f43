#include "common/process.h"

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace dbhg::process {

namespace {

bool IsExecutableFile(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(path.c_str(), X_OK) == 0;
}

// What the child reports through the close-on-exec pipe when it fails before or in exec.
struct ChildFailure {
  int stage;  // 0 log file, 1 stdout file, 2 affinity, 3 scheduler, 4 exec
  int error;
};

[[noreturn]] void ChildFail(int fd, int stage) {
  const ChildFailure f{stage, errno};
  ssize_t ignored = write(fd, &f, sizeof f);
  (void)ignored;
  _exit(127);
}

}  // namespace

std::string ResolveExecutable(const std::string& program) {
  if (program.empty()) throw StartError("cannot start a program with an empty name");
  if (program.find('/') != std::string::npos) {
    if (IsExecutableFile(program)) return program;
    struct stat st {};
    const bool exists = stat(program.c_str(), &st) == 0;
    throw StartError("cannot start " + program + ": " +
                     (!exists                ? "no such file"
                      : !S_ISREG(st.st_mode) ? "not a regular file"
                                             : "not executable"));
  }
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env != nullptr ? path_env : "/usr/bin:/bin";
  std::stringstream dirs(path);
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + program;
    if (IsExecutableFile(candidate)) return candidate;
  }
  throw StartError("cannot start " + program + ": not found on PATH (" + path + ")");
}

double MonotonicS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::int64_t CpuUsOf(pid_t pid) {
  // Each thread's time on a CPU [ns], the first field of /proc/PID/task/TID/schedstat.
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return -1;
  std::int64_t ns = 0;
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream in(dir + "/" + e->d_name + "/schedstat");
    long long on_cpu_ns = 0;
    if (in >> on_cpu_ns) ns += on_cpu_ns;
  }
  closedir(d);
  return ns / 1000;
}

Child::Child(Spec spec) : spec_(std::move(spec)) {
  if (spec_.argv.empty()) throw StartError("cannot start a process without a command");
  const std::string path = ResolveExecutable(spec_.argv[0]);
  name_ = spec_.argv[0].substr(spec_.argv[0].find_last_of('/') + 1);
  // Everything the child needs is prepared here: between fork and exec it only makes system
  // calls (the parent may have threads, e.g. LCM's).
  std::vector<char*> argv;
  for (std::string& a : spec_.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  for (int c : spec_.cpus) CPU_SET(c, &cpus);
  const int log_flags = O_WRONLY | O_CREAT | O_CLOEXEC | (spec_.append_log ? O_APPEND : O_TRUNC);
  int report[2];
  if (pipe2(report, O_CLOEXEC) != 0) {
    throw StartError("cannot start " + path + ": pipe: " + std::strerror(errno));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    close(report[0]);
    close(report[1]);
    throw StartError("cannot start " + path + ": fork: " + std::strerror(e));
  }
  if (pid == 0) {
    close(report[0]);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before the line above
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, 0);
    if (!spec_.log_path.empty()) {
      const int fd = open(spec_.log_path.c_str(), log_flags, 0644);
      if (fd < 0) ChildFail(report[1], 0);
      dup2(fd, 1);
      dup2(fd, 2);
    }
    if (!spec_.stdout_path.empty()) {
      const int fd = open(spec_.stdout_path.c_str(), log_flags, 0644);
      if (fd < 0) ChildFail(report[1], 1);
      dup2(fd, 1);
    }
    if (!spec_.cpus.empty() && sched_setaffinity(0, sizeof cpus, &cpus) != 0) {
      ChildFail(report[1], 2);
    }
    if (spec_.fifo_priority > 0) {
      sched_param param{};
      param.sched_priority = spec_.fifo_priority;
      if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) ChildFail(report[1], 3);
    }
    execv(path.c_str(), argv.data());
    ChildFail(report[1], 4);
  }
  close(report[1]);
  ChildFailure failure{};
  ssize_t n;
  do {
    n = read(report[0], &failure, sizeof failure);
  } while (n < 0 && errno == EINTR);
  close(report[0]);
  pid_ = pid;
  started_pid_ = pid;
  if (n == static_cast<ssize_t>(sizeof failure)) {
    Reap(0);
    static const char* const kStage[] = {"cannot open its log ", "cannot open its stdout ",
                                         "cannot set its CPU affinity", "cannot take SCHED_FIFO",
                                         "exec failed"};
    std::string what = kStage[failure.stage >= 0 && failure.stage <= 4 ? failure.stage : 4];
    if (failure.stage == 0) what += spec_.log_path;
    if (failure.stage == 1) what += spec_.stdout_path;
    throw StartError("cannot start " + path + ": " + what + ": " + std::strerror(failure.error));
  }
}

Child::~Child() { Stop(stop_grace_s_); }

bool Child::Reap(int options) {
  if (pid_ <= 0) return true;
  int status = 0;
  pid_t r;
  do {
    r = waitpid(pid_, &status, options);
  } while (r < 0 && errno == EINTR);
  if (r == pid_ || (r < 0 && errno == ECHILD)) {
    exit_status_ = r != pid_           ? 128 + SIGKILL  // reaped by someone else: unknown
                   : WIFEXITED(status) ? WEXITSTATUS(status)
                                       : 128 + WTERMSIG(status);
    pid_ = -1;
    return true;
  }
  return false;
}

bool Child::Running() { return !Reap(WNOHANG); }

std::int64_t Child::CpuUs() const { return pid_ > 0 ? CpuUsOf(pid_) : -1; }

int Child::Wait(double timeout_s) {
  const double end = MonotonicS() + timeout_s;
  while (!Reap(WNOHANG)) {
    if (MonotonicS() >= end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return exit_status_;
}

void Child::Signal(int signal) {
  if (pid_ > 0) kill(pid_, signal);
}

int Child::Stop(double grace_s) {
  if (pid_ <= 0) return exit_status_;
  kill(pid_, SIGTERM);
  if (Wait(grace_s) >= 0 || pid_ <= 0) return exit_status_;
  kill(pid_, SIGKILL);
  Reap(0);
  return exit_status_;
}

std::string TailOf(const std::string& path, int lines) {
  std::ifstream in(path);
  std::deque<std::string> last;
  for (std::string line; std::getline(in, line);) {
    if (line.size() > 400) line = line.substr(0, 400) + " ...";
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string r;
  for (const std::string& l : last) r += "    " + l + "\n";
  return r;
}

}  // namespace dbhg::process
