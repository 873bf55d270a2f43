// dbhg_launch (tools/launch): no process of the stack survives the launcher, even its SIGKILL,
// whether it made its own namespace or runs in one already; a controller that never comes up
// fails the start with its name within the limit; a missing executable fails before anything
// starts. Each case runs inside tools/netns-run (labels integration;netns).

#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/process.h"

namespace {

using dbhg::process::Child;
using dbhg::process::MonotonicS;

const std::string kSource = DBHG_SOURCE_DIR;
const std::string kLaunch = DBHG_LAUNCH_EXE;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string RunDir(const std::string& name) {
  const std::string dir = std::string(DBHG_INTEGRATION_RUNS_DIR) + "/" + name;
  const std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return dir;
}

// A robot name of this run alone (1 + 3 lowercase letters): every process of its stack carries
// `--robot NAME`, so /proc tells which processes are its.
std::string UniqueRobot() {
  std::random_device rd;
  std::string r = "z";
  for (int i = 0; i < 3; ++i) r += static_cast<char>('a' + rd() % 26);
  return r;
}

// Processes (not zombies: a zombie's cmdline is empty) whose command line has `--robot ROBOT`.
std::vector<std::string> ProcessesOf(const std::string& robot) {
  std::vector<std::string> found;
  DIR* d = opendir("/proc");
  if (d == nullptr) return found;
  const std::string needle = std::string("--robot") + '\0' + robot + '\0';
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    const std::string cmdline = Slurp(std::string("/proc/") + e->d_name + "/cmdline");
    if (cmdline.find(needle) == std::string::npos) continue;
    const std::string program = cmdline.substr(0, cmdline.find('\0'));
    if (program.find("dbhg_launch") != std::string::npos ||
        program.find("netns-run") != std::string::npos ||
        program.find("unshare") != std::string::npos || program == "bash" ||
        program == "/usr/bin/env") {
      continue;  // the launcher and its namespace wrapper
    }
    found.push_back(std::string(e->d_name) + " " + program);
  }
  closedir(d);
  return found;
}

std::vector<std::string> TrialArgs(const std::string& out, const std::string& robot) {
  return {"--out",      out,
          "--world",    kSource + "/sim_ode/worlds/power.yaml",
          "--plan",     kSource + "/tools/plans/collect.yaml",
          "--strategy", "none",
          "--seed",     "1",
          "--robot",    robot,
          "--quiet",    "--until-sim-s",
          "3000",       "--timeout-s",
          "120"};
}

bool WaitFor(const std::function<bool()>& done, double timeout_s) {
  const double end = MonotonicS() + timeout_s;
  while (!done()) {
    if (MonotonicS() > end) return false;
    usleep(20000);
  }
  return true;
}

std::string Joined(const std::vector<std::string>& v) {
  std::string r;
  for (const std::string& s : v) r += "  " + s + "\n";
  return r;
}

void SigkillLeavesNothing(const std::string& name, const std::vector<std::string>& prefix) {
  const std::string out = RunDir(name);
  const std::string robot = UniqueRobot();
  std::vector<std::string> argv = prefix;
  argv.push_back(kLaunch);
  for (const std::string& a : TrialArgs(out, robot)) argv.push_back(a);
  Child launcher({argv, out + "/launch.log"});
  const bool ready = WaitFor(
      [&] {
        return Slurp(out + "/launch.log").find("dbhg_launch: ready") != std::string::npos ||
               !launcher.Running();
      },
      60.0);
  INFO("launch.log:\n" << Slurp(out + "/launch.log"));
  REQUIRE(ready);
  REQUIRE(launcher.Running());
  const std::vector<std::string> before = ProcessesOf(robot);
  INFO("the stack's processes:\n" << Joined(before));
  // sim, controller, sequencer, recorder, deliberator (the deliberator may have left already).
  REQUIRE(before.size() >= 4);
  launcher.Signal(SIGKILL);
  CHECK(launcher.Wait(10.0) == 128 + SIGKILL);
  std::vector<std::string> after;
  const bool gone = WaitFor(
      [&] {
        after = ProcessesOf(robot);
        return after.empty();
      },
      10.0);
  INFO("still there 10 s after the launcher's SIGKILL:\n" << Joined(after));
  CHECK(gone);
}

}  // namespace

TEST_CASE("no process of the stack survives a SIGKILL of the launcher", "[launch]") {
  SECTION("inside a namespace already: every child has PR_SET_PDEATHSIG") {
    SigkillLeavesNothing("launch_sigkill_inside", {});
  }
  SECTION("its own namespace: the kernel ends the PID namespace with its first process") {
    SigkillLeavesNothing("launch_sigkill_own", {"/usr/bin/env", "-u", "DBHG_NETNS"});
  }
}

TEST_CASE("a controller that never comes up fails the start with its name, within the limit",
          "[launch]") {
  const std::string out = RunDir("launch_no_controller");
  const std::string robot = UniqueRobot();
  // Executable, runs, but never joins the bus.
  const std::string silent = out + "/silent_controller";
  std::ofstream(silent) << "#!/bin/sh\nexec sleep 600\n";
  chmod(silent.c_str(), 0755);
  std::vector<std::string> argv{kLaunch};
  for (const std::string& a : TrialArgs(out, robot)) argv.push_back(a);
  argv.insert(argv.end(), {"--exe", "controller=" + silent, "--ready-timeout-s", "3"});
  Child launcher({argv, out + "/launch.log"});
  const int rc = launcher.Wait(60.0);  // not a hang: the limit is 3 s
  const std::string log = Slurp(out + "/launch.log");
  INFO("launch.log:\n" << log);
  CHECK(rc == 1);
  CHECK_THAT(log, Catch::Contains("not ready within 3 s") &&
                      Catch::Contains("ubf_controller (no P2AT_CMD for frame 0)"));
  // Everyone else answered the roll call, so nobody else is named.
  CHECK_THAT(log, !Catch::Contains("dbhg_sequencer (no") && !Catch::Contains("p2at_sim (no"));
  CHECK(ProcessesOf(robot).empty());
}

TEST_CASE("a missing executable fails before anything starts, naming its path", "[launch]") {
  const std::string out = RunDir("launch_missing");
  std::vector<std::string> argv{kLaunch};
  for (const std::string& a : TrialArgs(out, UniqueRobot())) argv.push_back(a);
  argv.insert(argv.end(), {"--exe", "sequencer=/nonexistent/dbhg_sequencer"});
  Child launcher({argv, out + "/launch.log"});
  CHECK(launcher.Wait(60.0) == 2);
  const std::string log = Slurp(out + "/launch.log");
  CHECK_THAT(log,
             Catch::Contains("/nonexistent/dbhg_sequencer") && Catch::Contains("no such file"));
  // Nothing was started: no process wrote a log.
  for (const char* role : {"sim", "controller", "sequencer", "recorder", "deliberator"}) {
    INFO(role);
    CHECK_FALSE(std::ifstream(out + "/" + role + ".log").good());
  }
}
