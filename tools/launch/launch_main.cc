// dbhg_launch: one run of the whole stack (tools/launch/stack.h has the start order and the
// readiness handshake) inside a private network and PID namespace, until the recorder's end
// condition, the deliberator's exit, or a wall-clock timeout. What tools/lib/run_trial.sh runs
// for the experiments, the demo, the fault and load trials.
//
// Every process ends when the launcher ends, even on SIGKILL: outside a namespace made by
// tools/netns-run the launcher starts itself again through it (unshare --net --pid --fork
// --kill-child: the launcher is the namespace's first process, and the kernel kills every other
// one when it ends); inside one (DBHG_NETNS=1, a test, tools/twohost-run) every child has
// PR_SET_PDEATHSIG (common/process.h).

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/cli.h"
#include "common/process.h"
#include "lcmtypes/bus/channels.h"
#include "tools/launch/stack.h"

namespace {

using dbhg::launch::Stack;
using dbhg::launch::StackConfig;
using dbhg::process::MonotonicS;

constexpr char kAbout[] =
    "usage: dbhg_launch --out DIR --world WORLD.yaml --plan PLAN.yaml [--strategy S] [--seed N]\n"
    "                   [--behaviors LIB.yaml]... [--realtime] [--until-delivered N]\n"
    "                   [--until-op NAME] [--until-sim-s T] [--until-ops-done N] [--timeout-s S]\n"
    "                   [--sim-arg ARG]... [--controller-arg ARG]... [--sequencer-arg ARG]...\n"
    "                   [--two-hosts] [--bridge] [--bus-logs] [--quiet] [--kill NAME@T]\n"
    "                   [--key FILE] [--robot NAME] [--rt-priority N] [--build-dir DIR]\n"
    "                   [--ready-timeout-s S] [--exe ROLE=PATH]...\n"
    "\n"
    "Starts p2at_sim, ubf_controller, dbhg_sequencer, dbhg_recorder and dbhg_deliberator over\n"
    "LCM (lockstep unless --realtime) inside a private network and PID namespace: every process\n"
    "ends when the launcher ends, even on SIGKILL. Readiness is a bus handshake (the lockstep\n"
    "roll call; in real time UBF_STATUS, DBHG_STATUS, then P2AT_POWER): a process not ready\n"
    "within --ready-timeout-s is named, one that exits first too, with the end of its log. Logs\n"
    "go to DIR/ROLE.log, pids to DIR/ROLE.pid; the deliberator's output is echoed unless\n"
    "--quiet. --kill NAME@T (lockstep, --quiet, one host): kill -9 NAME (controller, sequencer\n"
    "or deliberator) when the sim clock reaches T s, then start it again (DIR/kill.log).\n"
    "--two-hosts (inside tools/twohost-run): the robot's side on host B, the sequencer and the\n"
    "deliberator on host A; --bus-logs: lcm-logger of the stamped channels on each host.\n"
    "--bridge (real time): p2at_sim --serial-pty behind p2at_bridge. --rt-priority N (real\n"
    "time): the controller and the simulator at SCHED_FIFO N. --exe ROLE=PATH runs PATH for\n"
    "ROLE (sim, controller, sequencer, deliberator, recorder, bridge).\n"
    "Exit: 0 the run ended, 1 the stack did not come up, 2 bad input or a missing executable,\n"
    "3 wall-clock timeout (or the recorder's exit status).";

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

// `--sim-arg --fail` would read --fail as an option: join each pass-through option with its
// value (`--sim-arg=--fail`) before the parser sees them.
std::vector<std::string> JoinPassThrough(int argc, char** argv) {
  std::vector<std::string> r{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--sim-arg" || a == "--controller-arg" || a == "--sequencer-arg") && i + 1 < argc) {
      r.push_back(a + "=" + argv[++i]);
    } else {
      r.push_back(a);
    }
  }
  return r;
}

void WritePid(const std::string& out, const std::string& role, pid_t pid, bool append = false) {
  std::ofstream f(out + "/" + role + ".pid", append ? std::ios::app : std::ios::trunc);
  f << pid << "\n";
}

// The whole file, read with POSIX calls (-1 offset: from the start).
std::string ReadFrom(const std::string& path, std::size_t offset) {
  std::string r;
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return r;
  if (lseek(fd, static_cast<off_t>(offset), SEEK_SET) >= 0) {
    char buf[8192];
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;)
      r.append(buf, static_cast<std::size_t>(n));
  }
  close(fd);
  return r;
}

bool EndedDelivered(const std::string& summary_path) {
  const nlohmann::json j = nlohmann::json::parse(ReadFrom(summary_path, 0), nullptr, false);
  if (!j.is_object()) return false;
  const auto it = j.find("ended_by");
  return it != j.end() && it->is_string() && it->get<std::string>() == "delivered";
}

// Echoes what the deliberator appended to its log since the last call (tee, without a pipe).
class LogEcho {
 public:
  explicit LogEcho(std::string path) : path_(std::move(path)) {}
  void Poll() {
    const std::string chunk = ReadFrom(path_, offset_);
    if (chunk.empty()) return;
    offset_ += chunk.size();
    std::fwrite(chunk.data(), 1, chunk.size(), stdout);
    std::fflush(stdout);
  }

 private:
  std::string path_;
  std::size_t offset_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  // The namespace first: everything the launcher starts must end with it.
  const char* in_netns = std::getenv("DBHG_NETNS");
  const bool help =
      argc > 1 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0);
  if (!help && (in_netns == nullptr || std::strcmp(in_netns, "1") != 0)) {
    std::vector<std::string> args{DBHG_NETNS_RUN, "/proc/self/exe"};
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) args[1].assign(self, static_cast<std::size_t>(n));
    for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
    std::vector<char*> cargs;
    for (std::string& a : args) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    execv(cargs[0], cargs.data());
    std::fprintf(stderr, "dbhg_launch: cannot run %s: %s\n", DBHG_NETNS_RUN, std::strerror(errno));
    return 2;
  }

  std::vector<std::string> joined = JoinPassThrough(argc, argv);
  std::vector<char*> jargv;
  for (std::string& a : joined) jargv.push_back(a.data());
  jargv.push_back(nullptr);
  int jargc = static_cast<int>(joined.size());
  dbhg::bus::TakeRobotOption(&jargc, jargv.data(), "dbhg_launch");

  StackConfig c;
  double timeout_s = 300.0;
  double ready_timeout_s = 30.0;
  bool quiet = false;
  bool two_hosts = false;
  std::string kill_spec, build_dir;
  std::vector<std::string> exe_overrides;
  std::string until_delivered, until_op, until_sim_s, until_ops_done;
  dbhg::cli::Program program("dbhg_launch", kAbout);
  CLI::App& app = program.app();
  app.add_option("--out", c.out_dir, "directory for every process's log and the recorder's files")
      ->required();
  app.add_option("--world", c.world, "p2at_sim --world")->required();
  app.add_option("--plan", c.plan, "dbhg_deliberator --plan")->required();
  app.add_option("--strategy", c.strategy, "dbhg_deliberator --strategy (default none)");
  app.add_option("--seed", c.seed, "the simulator's seed; lockstep ids derive from it")
      ->check(dbhg::cli::Integer(0, 1000000));
  app.add_option("--behaviors", c.behaviors, "dbhg_sequencer --behaviors (default lib.yaml)");
  app.add_flag("--realtime", c.realtime, "on the wall clock (default lockstep)");
  app.add_option("--until-delivered", until_delivered, "recorder: end after N delivered");
  app.add_option("--until-op", until_op, "recorder: end when the OP NAME completes");
  app.add_option("--until-sim-s", until_sim_s, "recorder: end at sim time T s");
  app.add_option("--until-ops-done", until_ops_done, "recorder: end after N OPs done");
  app.add_option("--timeout-s", timeout_s, "wall-clock limit of the run (default 300)")
      ->check(dbhg::cli::Number(0.0, 1e6, true));
  app.add_option("--ready-timeout-s", ready_timeout_s,
                 "wall-clock limit for the stack to come up (default 30)")
      ->check(dbhg::cli::Number(0.0, 1e6, true));
  app.add_option("--sim-arg", c.sim_args, "one more p2at_sim argument");
  app.add_option("--controller-arg", c.controller_args, "one more ubf_controller argument");
  app.add_option("--sequencer-arg", c.sequencer_args, "one more dbhg_sequencer argument");
  app.add_option("--rt-priority", c.rt_priority, "real time: SCHED_FIFO priority of the robot")
      ->check(dbhg::cli::Integer(1, 99));
  app.add_option("--kill", kill_spec, "NAME@T: kill -9 NAME at sim time T s, then restart it");
  app.add_flag("--two-hosts", two_hosts, "inside tools/twohost-run: two hosts");
  app.add_flag("--bridge", c.bridge, "real time: the simulator behind p2at_bridge");
  app.add_flag("--bus-logs", c.bus_logs, "two hosts: lcm-logger on each host");
  app.add_flag("--quiet", quiet, "do not echo the deliberator's output");
  program.AddKey(&c.key);
  program.AddRobot();
  app.add_option("--build-dir", build_dir, "the build directory of the executables");
  app.add_option("--exe", exe_overrides, "ROLE=PATH: run PATH for ROLE");
  if (auto rc = program.Parse(jargc, jargv.data())) return *rc;

  c.robot = dbhg::bus::Robot();
  if (c.behaviors.empty()) c.behaviors = {std::string(DBHG_SOURCE_DIR) + "/behaviors/lib.yaml"};
  for (const auto& [flag, value] :
       {std::pair{"--until-delivered", until_delivered}, std::pair{"--until-op", until_op},
        std::pair{"--until-sim-s", until_sim_s}, std::pair{"--until-ops-done", until_ops_done}}) {
    if (!value.empty()) c.recorder_args.insert(c.recorder_args.end(), {flag, value});
  }
  c.recorder_wall_timeout_s = timeout_s;
  c.placement = "split";
  if (two_hosts) {
    const char* a = std::getenv("DBHG_HOST_A");
    const char* b = std::getenv("DBHG_HOST_B");
    const char* url = std::getenv("DBHG_TWOHOST_URL");
    if (a == nullptr || b == nullptr || url == nullptr) {
      program.Fail("--two-hosts runs inside tools/twohost-run");
    }
    c.host_a = a;
    c.host_b = b;
    c.url = url;
  }
  std::string kill_role;
  double kill_at_s = -1.0;
  if (!kill_spec.empty()) {
    const std::size_t at = kill_spec.find('@');
    kill_role = kill_spec.substr(0, at);
    if (kill_role != "controller" && kill_role != "sequencer" && kill_role != "deliberator") {
      program.Fail("--kill: unknown process '" + kill_role +
                   "' (controller, sequencer, deliberator)");
    }
    char* end = nullptr;
    const std::string t = at == std::string::npos ? "" : kill_spec.substr(at + 1);
    kill_at_s = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || !(kill_at_s >= 0.0)) {
      program.Fail("--kill: '" + kill_spec + "' is not NAME@T with T >= 0");
    }
    if (!quiet || c.realtime || two_hosts)
      program.Fail("--kill needs --quiet, lockstep and one host");
    c.keep_state = true;
  }
  dbhg::launch::Executables exe = dbhg::launch::Executables::FromBuild(build_dir);
  for (const std::string& o : exe_overrides) {
    const std::size_t eq = o.find('=');
    const std::string role = o.substr(0, eq);
    std::string* slot = role == "sim"           ? &exe.sim
                        : role == "controller"  ? &exe.controller
                        : role == "sequencer"   ? &exe.sequencer
                        : role == "deliberator" ? &exe.deliberator
                        : role == "recorder"    ? &exe.recorder
                        : role == "bridge"      ? &exe.bridge
                                                : nullptr;
    if (slot == nullptr || eq == std::string::npos)
      program.Fail("--exe '" + o + "': not ROLE=PATH");
    *slot = o.substr(eq + 1);
  }
  mkdir(c.out_dir.c_str(), 0755);
  struct stat st {};
  if (stat(c.out_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    program.Fail("--out '" + c.out_dir + "': cannot create the directory");
  }
  for (const char* f : {"controller.state", "sequencer.journal", "deliberator.state",
                        "restarted.pids", "kill.log"}) {
    std::remove((c.out_dir + "/" + f).c_str());
  }

  std::unique_ptr<Stack> stack;
  try {
    stack = std::make_unique<Stack>(c, exe);
  } catch (const std::exception& e) {  // a bad configuration, a missing executable
    std::fprintf(stderr, "dbhg_launch: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::string error;
  // The launcher's own ear on the bus (on host B with two hosts, where the robot is).
  std::unique_ptr<dbhg::bus::Bus> bus;
  std::unique_ptr<dbhg::launch::Readiness> readiness;
  auto open_bus = [&] {
    bus = dbhg::bus::Bus::Open(c.url.empty() ? dbhg::bus::kDefaultLcmUrl : c.url, &error);
    if (!bus) {
      std::fprintf(stderr, "dbhg_launch: cannot open the bus: %s\n", error.c_str());
      std::exit(1);
    }
    readiness = std::make_unique<dbhg::launch::Readiness>(bus.get(), c);
  };
  if (two_hosts) {
    // The launcher listens where the robot is: host B's network namespace (this thread only;
    // the processes of host A enter theirs through ip netns exec).
    const std::string ns = "/var/run/netns/" + c.host_b;
    const int fd = open(ns.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || setns(fd, CLONE_NEWNET) != 0) {
      std::fprintf(stderr, "dbhg_launch: cannot enter %s: %s\n", ns.c_str(), std::strerror(errno));
      return 1;
    }
    close(fd);
  }
  open_bus();
  try {
    stack->Start(
        *readiness, [&](int ms) { bus->Handle(ms); }, ready_timeout_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dbhg_launch: %s\n", e.what());
    return 1;
  }
  for (const char* role : {"controller", "sequencer", "recorder", "sim", "deliberator"}) {
    if (dbhg::process::Child* p = stack->Get(role)) WritePid(c.out_dir, role, p->pid());
  }
  std::fprintf(stderr, "dbhg_launch: ready (%s)\n", c.realtime ? "real time" : "lockstep");
  // Without a kill to time, the launcher stops listening: it must not weigh on the run.
  if (kill_role.empty()) {
    readiness.reset();
    bus.reset();
  }
  LogEcho echo(c.out_dir + "/deliberator.log");
  bool kill_pending = !kill_role.empty();
  // The kill lands on the first frame at or after T: checked after every message handled.
  auto kill_due = [&] {
    return kill_pending && readiness->frames_heard() > 0 &&
           readiness->last_frame_utime() >= static_cast<std::int64_t>(kill_at_s * 1e6);
  };
  auto pump = [&](double s) {
    const double end = MonotonicS() + s;
    do {
      if (bus) {
        bus->Handle(20);
        if (kill_due()) return;
      } else {
        usleep(20000);
      }
      if (!quiet) echo.Poll();
    } while (MonotonicS() < end);
  };
  auto running = [&](const char* role) {
    dbhg::process::Child* p = stack->Get(role);
    return p != nullptr && p->Running();
  };
  const double start = MonotonicS();
  int rc = 0;
  while (g_stop == 0) {
    pump(0.05);
    if (kill_due()) {
      kill_pending = false;
      char seen[96];
      std::snprintf(seen, sizeof seen, "seen_frame=%lld seen_t_s=%.3f",
                    static_cast<long long>(readiness->last_frame()),
                    static_cast<double>(readiness->last_frame_utime()) * 1e-6);
      const pid_t old = stack->Get(kill_role)->pid();
      stack->Get(kill_role)->Signal(SIGKILL);
      stack->Get(kill_role)->Wait(5.0);
      // Dead for a moment: the simulator stalls on the frame the killed process did not answer
      // and republishes it every 200 ms; the first frame heard after that is the stalled one.
      pump(0.3);
      const std::int64_t heard = readiness->frames_heard();
      const double wait_end = MonotonicS() + 5.0;
      while (readiness->frames_heard() == heard && MonotonicS() < wait_end) bus->Handle(20);
      char stalled[96];
      if (readiness->frames_heard() > heard) {
        std::snprintf(stalled, sizeof stalled, "stalled_frame=%lld stalled_t_s=%.3f",
                      static_cast<long long>(readiness->last_frame()),
                      static_cast<double>(readiness->last_frame_utime()) * 1e-6);
      } else {
        std::snprintf(stalled, sizeof stalled, "stalled_frame=-1 stalled_t_s=-1");
      }
      std::ofstream log(c.out_dir + "/kill.log", std::ios::app);
      log << "event=killed process=" << kill_role << " pid=" << old
          << " at_s=" << kill_spec.substr(kill_spec.find('@') + 1) << " " << seen << " " << stalled
          << "\n";
      const dbhg::process::Child* restarted = stack->KillAndRestart(kill_role);
      WritePid(c.out_dir, kill_role, restarted->pid());
      WritePid(c.out_dir, "restarted", restarted->pid(), true);
      log << "event=restarted process=" << kill_role << " pid=" << restarted->pid() << "\n";
      log.flush();
      readiness.reset();
      bus.reset();
    }
    const bool timed_out = MonotonicS() - start > timeout_s + 5;
    if (kill_pending) {  // before the kill only the recorder's end (or the timeout) ends the run
      if (!running("recorder")) {
        rc = stack->Get("recorder")->exit_status();
        break;
      }
      if (timed_out) {
        rc = 3;
        break;
      }
      continue;
    }
    if (!running("recorder")) {
      rc = stack->Get("recorder")->exit_status();
      // Ended on the last delivery: the target is in the area while Drop is still finishing (2
      // to 3 s, wall seconds in real time). Let the deliberator see its mission through, 5 s
      // at most.
      if (EndedDelivered(c.out_dir + "/summary.json")) {
        stack->Get("deliberator")->Wait(5.0);
      }
      break;
    }
    if (!running("deliberator")) {
      // Lockstep: the recorder ends by itself one frame after the deliberator left; real time:
      // let the last status reach the recorder.
      if (c.realtime) pump(1.0);
      dbhg::process::Child* recorder = stack->Get("recorder");
      if (!c.realtime) recorder->Wait(5.0);
      recorder->Stop(5.0);
      break;
    }
    if (timed_out) {
      rc = 3;
      break;
    }
  }
  if (g_stop != 0) rc = 128 + SIGTERM;
  stack->StopAll(1.0);
  if (!quiet) echo.Poll();
  return rc;
}
