// dbhg::process::Child (common/process.h): a missing or non-executable program fails at once
// naming its path, output goes to the log file, the exit status comes back, and destruction
// stops and reaps the child even when it ignores SIGTERM.

#include <catch2/catch.hpp>

#include <cerrno>
#include <fstream>
#include <sstream>
#include <string>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/process.h"

namespace {

using dbhg::process::Child;
using dbhg::process::Spec;
using dbhg::process::StartError;

std::string Dir() {
  static const std::string dir = [] {
    std::string d = "/tmp/dbhg_process_test_" + std::to_string(getpid());
    mkdir(d.c_str(), 0755);
    return d;
  }();
  return dir;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string StartErrorOf(const Spec& spec) {
  try {
    Child c(spec);
  } catch (const StartError& e) {
    return e.what();
  }
  return "";
}

// Whether a process with this pid exists (and is not a zombie waiting for its parent).
bool Alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const std::size_t close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z';
}

}  // namespace

TEST_CASE("a missing or non-executable program fails at once, naming its path", "[process]") {
  const std::string missing = Dir() + "/no_such_program";
  CHECK_THAT(StartErrorOf({{missing, "--help"}}),
             Catch::Contains(missing) && Catch::Contains("no such file"));
  const std::string plain = Dir() + "/not_executable";
  std::ofstream(plain) << "#!/bin/sh\nexit 0\n";
  chmod(plain.c_str(), 0644);
  CHECK_THAT(StartErrorOf({{plain}}), Catch::Contains(plain) && Catch::Contains("not executable"));
  CHECK_THAT(StartErrorOf({{"dbhg_no_such_program_on_path"}}),
             Catch::Contains("dbhg_no_such_program_on_path") && Catch::Contains("PATH"));
  // Executable, but exec itself fails (its interpreter is missing): reported by the constructor,
  // not by a child that exits 127.
  const std::string bad_interpreter = Dir() + "/bad_interpreter";
  std::ofstream(bad_interpreter) << "#!/nonexistent/interpreter\n";
  chmod(bad_interpreter.c_str(), 0755);
  CHECK_THAT(StartErrorOf({{bad_interpreter}}),
             Catch::Contains(bad_interpreter) && Catch::Contains("exec failed"));
  // A log file that cannot be opened names the log.
  CHECK_THAT(StartErrorOf({{"/bin/true"}, Dir() + "/no_dir/x.log"}),
             Catch::Contains("/no_dir/x.log"));
}

TEST_CASE("the child's output goes to its log file and its exit status comes back", "[process]") {
  const std::string log = Dir() + "/both.log";
  {
    Child c({{"/bin/sh", "-c", "echo to-stdout; echo to-stderr >&2; exit 3"}, log});
    CHECK(c.Wait(30.0) == 3);
    CHECK(c.exit_status() == 3);
    CHECK_FALSE(c.Running());
    CHECK(c.name() == "sh");
  }
  CHECK(Slurp(log) == "to-stdout\nto-stderr\n");
  // Appended on a restart; stdout in a file of its own when asked.
  Spec again({"/bin/sh", "-c", "echo again; echo apart >&2"}, log, Dir() + "/out.txt");
  again.append_log = true;
  {
    Child c(again);
    CHECK(c.Wait(30.0) == 0);
  }
  CHECK(Slurp(log) == "to-stdout\nto-stderr\napart\n");
  CHECK(Slurp(Dir() + "/out.txt") == "again\n");
  // A signal that ends it: 128 + the signal.
  Child killed({{"/bin/sh", "-c", "kill -USR1 $$"}});
  CHECK(killed.Wait(30.0) == 128 + SIGUSR1);
}

TEST_CASE("destruction stops and reaps the child, SIGKILL after the grace period", "[process]") {
  pid_t polite = -1;
  pid_t stubborn = -1;
  {
    Child c({{"/bin/sleep", "600"}});
    polite = c.pid();
    REQUIRE(Alive(polite));
    CHECK(c.Wait(0.05) == -1);  // still running
    CHECK(c.Running());
  }
  CHECK_FALSE(Alive(polite));
  {
    // Ignores SIGTERM: the destructor's Stop() must fall back to SIGKILL.
    Child c({{"/bin/sh", "-c", "trap '' TERM; echo ready; while :; do sleep 1; done"},
             Dir() + "/stubborn.log"});
    c.set_stop_grace_s(0.2);
    stubborn = c.pid();
    for (int i = 0; i < 3000 && Slurp(Dir() + "/stubborn.log").empty(); ++i) usleep(1000);
    REQUIRE(Alive(stubborn));
  }
  CHECK_FALSE(Alive(stubborn));
  // Stop() reports how it ended: SIGTERM for an ordinary child.
  Child c({{"/bin/sleep", "600"}});
  CHECK(c.Stop(5.0) == 128 + SIGTERM);
  CHECK(c.pid() == -1);
  CHECK(c.started_pid() > 0);
}
