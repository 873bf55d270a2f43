#include "tools/launch/stack.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <sched.h>
#include <signal.h>
#include <yaml-cpp/yaml.h>

#include "dbhg/ack_t.hpp"
#include "dbhg/cmd_t.hpp"
#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/frame_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/channels.h"

namespace dbhg::launch {

namespace {

// The program name of a role, for messages ("ubf_controller", not "controller").
std::string ProgramOf(const std::string& role) {
  if (role == "sim") return "p2at_sim";
  if (role == "controller") return "ubf_controller";
  if (role == "listener") return "listener (the caller's)";
  if (role == "bridge") return "p2at_bridge";
  if (role.rfind("logger_", 0) == 0) return "lcm-logger (host " + role.substr(7) + ")";
  return "dbhg_" + role;
}

// Lockstep CPU placement (StackConfig::placement): per role, the CPUs it may run on. `split`,
// the default: the simulator wakes every participant with each message it sends; kept off its
// CPU, they no longer preempt it mid-frame (1.5-2x the frames per second on 2 cores;
// docs/RUNTIME.md).
std::map<std::string, std::vector<int>> PlaceOnCpus(std::string placement) {
  if (placement == "split") placement = "sim:controller,sequencer,deliberator,recorder";
  if (placement == "controller") placement = "controller:sim,sequencer,deliberator,recorder";
  std::map<std::string, std::vector<int>> p;
  if (placement == "none") return p;
  const std::size_t colon = placement.find(':');
  if (colon == std::string::npos) {
    throw std::invalid_argument("placement '" + placement +
                                "' is none of split, controller, none, FIRST:REST");
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return p;
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  if (cpus.size() < 2) return p;
  const std::vector<int> first(cpus.begin(), cpus.begin() + 1);
  const std::vector<int> others(cpus.begin() + 1, cpus.end());
  auto assign = [&p](const std::string& names, const std::vector<int>& on) {
    std::stringstream in(names);
    for (std::string name; std::getline(in, name, ',');) p[name] = on;
  };
  assign(placement.substr(0, colon), first);
  assign(placement.substr(colon + 1), others);
  return p;
}

void Append(std::vector<std::string>* a, const std::vector<std::string>& b) {
  a->insert(a->end(), b.begin(), b.end());
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Executables

Executables Executables::FromBuild(const std::string& build_dir) {
  Executables e{DBHG_EXE_SIM,         DBHG_EXE_CONTROLLER, DBHG_EXE_SEQUENCER,
                DBHG_EXE_DELIBERATOR, DBHG_EXE_RECORDER,   DBHG_EXE_BRIDGE};
  std::string dir = build_dir;
  if (dir.empty()) {
    const char* env = std::getenv("DBHG_BUILD_DIR");
    if (env != nullptr) dir = env;
  }
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  const std::string configured = DBHG_CONFIGURED_BUILD_DIR;
  if (!dir.empty() && dir != configured) {
    for (std::string* p :
         {&e.sim, &e.controller, &e.sequencer, &e.deliberator, &e.recorder, &e.bridge}) {
      if (p->compare(0, configured.size(), configured) == 0) {
        *p = dir + p->substr(configured.size());
      }
    }
  }
  return e;
}

// ---------------------------------------------------------------------------------------------
// The start order

std::vector<std::string> Participants(const StackConfig& c) {
  std::vector<std::string> p{"controller", "sequencer", "deliberator"};
  if (c.with_recorder) p.emplace_back("recorder");
  Append(&p, c.extra_participants);
  return p;
}

std::vector<ProcessPlan> StartOrder(const StackConfig& c, const Executables& exe) {
  if (c.out_dir.empty() || c.world.empty() || c.plan.empty()) {
    throw std::invalid_argument("the out directory, the world and the plan are required");
  }
  if (c.behaviors.empty()) throw std::invalid_argument("no --behaviors library");
  if (c.bridge && !c.realtime) throw std::invalid_argument("--bridge needs --realtime");
  if (c.rt_priority > 0 && !c.realtime) {
    throw std::invalid_argument("--rt-priority needs --realtime");
  }
  const bool two_hosts = !c.host_a.empty() || !c.host_b.empty();
  if (two_hosts && (c.host_a.empty() || c.host_b.empty())) {
    throw std::invalid_argument("two hosts need both host namespaces");
  }
  if (c.bus_logs && !two_hosts) throw std::invalid_argument("--bus-logs needs --two-hosts");
  const std::string url = c.url.empty() ? bus::kDefaultLcmUrl : c.url;
  const std::string& out = c.out_dir;
  std::vector<std::string> common{"--lcm-url", url};
  if (!c.robot.empty()) Append(&common, {"--robot", c.robot});
  std::vector<std::string> key;
  if (!c.key.empty()) key = {"--key", c.key};
  // Lockstep: ids derive from the seed, so one seed gives the same messages on every channel.
  const std::string id_base = std::to_string(static_cast<std::int64_t>(c.seed) * 1'000'000'000 + 1);
  const auto cpus = c.realtime || two_hosts ? std::map<std::string, std::vector<int>>{}
                                            : PlaceOnCpus(c.placement);
  std::vector<ProcessPlan> order;
  auto add = [&](const std::string& role, const std::string& program, std::vector<std::string> args,
                 const std::string& host, bool before_sim) {
    ProcessPlan p;
    p.role = role;
    p.program = program;
    if (!host.empty()) p.spec.argv = {"ip", "netns", "exec", host};
    p.spec.argv.push_back(program);
    Append(&p.spec.argv, args);
    p.spec.log_path = out + "/" + role + ".log";
    const auto it = cpus.find(role);
    if (it != cpus.end()) p.spec.cpus = it->second;
    p.before_sim = before_sim;
    order.push_back(std::move(p));
    return &order.back();
  };
  if (c.bus_logs) {
    const std::string stamped =
        "P2AT_POWER|P2AT_FRAME|P2AT_ODOMETRY|P2AT_DEVICE_CMD|UBF_STATUS|UBF_HIERARCHY|DBHG_.*";
    for (const auto& [side, host] : {std::pair{"a", c.host_a}, std::pair{"b", c.host_b}}) {
      add(std::string("logger_") + side, "lcm-logger",
          {"-f", "-q", "--lcm-url=" + url, "--channel=" + stamped,
           out + "/bus_" + side + ".lcmlog"},
          host, true);
    }
  }
  // The controller: an odometry jump of more than 0.5 m is a glitch the estimate does not
  // follow (the P2AT makes 0.07 m per message at most; docs/RELIABILITY.md).
  std::vector<std::string> a = common;
  if (!c.realtime) a.emplace_back("--lockstep");
  Append(&a, {"--max-odometry-step-m", "0.5"});
  Append(&a, key);
  Append(&a, c.controller_args);
  if (c.rt_priority > 0) Append(&a, {"--rt-priority", std::to_string(c.rt_priority)});
  if (c.keep_state) Append(&a, {"--state-file", out + "/controller.state"});
  add("controller", exe.controller, a, c.host_b, true);
  // The sequencer (with --kill and no key it keeps its inputs in a journal to take up again).
  a = common;
  Append(&a, key);
  for (const std::string& b : c.behaviors) Append(&a, {"--behaviors", b});
  if (!c.realtime) Append(&a, {"--lockstep", "--id-base", id_base});
  Append(&a, c.sequencer_args);
  if (c.keep_state && c.key.empty()) Append(&a, {"--journal", out + "/sequencer.journal"});
  add("sequencer", exe.sequencer, a, c.host_a, true);
  // The recorder writes every message to bus.lcmlog and ends one frame after its condition, or
  // when the deliberator has left; in real time it counts wall-clock stamps from its first one.
  if (c.with_recorder) {
    a = common;
    Append(&a, {"--out", out});
    if (c.recorder_wall_timeout_s > 0) {
      std::ostringstream t;
      t << c.recorder_wall_timeout_s;
      Append(&a, {"--wall-timeout-s", t.str()});
    }
    if (c.realtime) {
      a.emplace_back("--realtime");
    } else {
      a.emplace_back("--lockstep");
      if (c.recorder_trial_mode) {
        Append(&a, {"--until-left", "deliberator", "--bus-log", out + "/bus.lcmlog"});
      }
    }
    Append(&a, c.recorder_args);
    add("recorder", exe.recorder, a, c.host_b, true);
  }
  // The simulator; in lockstep it waits for every participant at every frame, frame 0 being the
  // roll call (docs/CONTRACTS.md, "Lockstep").
  a = common;
  if (c.bridge) {
    Append(&a, {"--world", c.world, "--seed", std::to_string(c.seed), "--serial-pty"});
    Append(&a, c.sim_args);
    ProcessPlan* sim = add("sim", exe.sim, a, c.host_b, false);
    sim->spec.stdout_path = out + "/sim.out";  // the pseudo-terminals' paths
    // p2at_bridge --port and --laser-port and --start-pose are added by Stack::StartBridge.
    std::vector<std::string> b = common;
    Append(&b, key);
    add("bridge", exe.bridge, b, c.host_b, false);
  } else {
    Append(&a, key);
    Append(&a, {"--world", c.world, "--seed", std::to_string(c.seed)});
    if (c.realtime) {
      a.emplace_back("--realtime");
    } else {
      std::string with;
      for (const std::string& p : Participants(c)) with += (with.empty() ? "" : ",") + p;
      Append(&a, {"--lockstep", "--lockstep-with", with});
    }
    Append(&a, c.sim_args);
    ProcessPlan* sim = add("sim", exe.sim, a, c.host_b, false);
    sim->spec.fifo_priority = c.rt_priority;  // standing in for the robot's hardware
  }
  // The deliberator: the mission (with --kill, where it stands in a state file).
  a = common;
  Append(&a, key);
  Append(&a, {"--plan", c.plan, "--strategy", c.strategy});
  if (!c.realtime) Append(&a, {"--lockstep", "--op-id-base", id_base});
  if (c.keep_state) Append(&a, {"--state-file", out + "/deliberator.state"});
  Append(&a, {"--json-summary", out + "/deliberator.json"});
  add("deliberator", exe.deliberator, a, c.host_a, false);
  return order;
}

// ---------------------------------------------------------------------------------------------
// Readiness

struct Readiness::Subscriptions {
  std::unique_ptr<bus::Subscriber<ack_t>> ack;
  std::unique_ptr<bus::Subscriber<cmd_t>> cmd;
  std::unique_ptr<bus::Subscriber<frame_t>> frame;
  std::unique_ptr<bus::Subscriber<ubf_status_t>> ubf_status;
  std::unique_ptr<bus::Subscriber<dbhg_status_t>> dbhg_status;
  std::unique_ptr<bus::Subscriber<power_t>> power;
};

Readiness::Readiness(bus::Bus* bus, const StackConfig& config)
    : config_(config), participants_(Participants(config)) {
  for (const std::string& p : participants_) acked_roll_call_[p] = false;
  subs_ = std::make_unique<Subscriptions>();
  subs_->ack =
      std::make_unique<bus::Subscriber<ack_t>>(bus, bus::kChannelAck, [this](const ack_t& m) {
        const std::string name(
            reinterpret_cast<const char*>(m.participant),
            strnlen(reinterpret_cast<const char*>(m.participant), sizeof m.participant));
        const auto it = acked_roll_call_.find(name);
        if (it != acked_roll_call_.end() && m.header.frame == 0) it->second = true;
      });
  subs_->cmd =
      std::make_unique<bus::Subscriber<cmd_t>>(bus, bus::kChannelCmd, [this](const cmd_t& m) {
        if (m.header.frame == 0) controller_answered_ = true;
      });
  subs_->frame =
      std::make_unique<bus::Subscriber<frame_t>>(bus, bus::kChannelFrame, [this](const frame_t& m) {
        frame_ = std::max(frame_, m.header.frame);
        last_frame_ = m.header.frame;
        last_frame_utime_ = m.header.utime;
        ++frames_heard_;
      });
  subs_->ubf_status = std::make_unique<bus::Subscriber<ubf_status_t>>(
      bus, bus::kChannelUbfStatus, [this](const ubf_status_t&) { ++ubf_status_; });
  subs_->dbhg_status = std::make_unique<bus::Subscriber<dbhg_status_t>>(
      bus, bus::kChannelDbhgStatus, [this](const dbhg_status_t&) { ++dbhg_status_; });
  subs_->power = std::make_unique<bus::Subscriber<power_t>>(bus, bus::kChannelPower,
                                                            [this](const power_t&) { ++power_; });
}

Readiness::~Readiness() = default;

std::vector<std::string> Readiness::NotReady() const {
  std::vector<std::string> r;
  if (config_.realtime) {
    if (ubf_status_ == 0) r.emplace_back("ubf_controller (no UBF_STATUS)");
    if (dbhg_status_ == 0) r.emplace_back("dbhg_sequencer (no DBHG_STATUS)");
    if (power_ == 0) r.emplace_back("p2at_sim (no P2AT_POWER)");
    return r;
  }
  if (frame_ < 0) {
    r.emplace_back("p2at_sim (no P2AT_FRAME)");
    return r;
  }
  for (const std::string& p : participants_) {
    if (p == "controller") {
      if (!controller_answered_) r.emplace_back("ubf_controller (no P2AT_CMD for frame 0)");
    } else if (!acked_roll_call_.at(p)) {
      r.push_back(ProgramOf(p) + " (no LOCKSTEP_ACK of frame 0)");
    }
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Stack

Stack::Stack(StackConfig config, Executables exe)
    : config_(std::move(config)), exe_(std::move(exe)), order_(StartOrder(config_, exe_)) {
  // A missing executable fails before anything starts, naming its path.
  for (const ProcessPlan& p : order_) {
    process::ResolveExecutable(p.program);
    process::ResolveExecutable(p.spec.argv[0]);
  }
}

Stack::~Stack() { StopAll(); }

void Stack::StartOne(const ProcessPlan& plan) {
  if (plan.role == "bridge") {
    StartBridge(plan);
    return;
  }
  children_.emplace_back(plan.role, std::make_unique<process::Child>(plan.spec));
}

std::string Stack::ExitedBeforeReady() {
  for (auto& [role, child] : children_) {
    if (!child->Running()) {
      return ProgramOf(role) + " exited with status " + std::to_string(child->exit_status()) +
             " before the stack was ready (log " + child->log_path() + ")";
    }
  }
  return "";
}

void Stack::FailStart(const std::string& why) {
  const std::string tails = LogTails();
  StopAll(0.5);
  throw std::runtime_error(why + "\n" + tails);
}

void Stack::StartBridge(ProcessPlan plan) {
  // The simulator prints its pseudo-terminals' paths ("p2os: PATH", "lms200: PATH") once they
  // exist; the bridge starts on them, its odometry at the robot's pose in the world.
  process::Child* sim = Get("sim");
  if (sim == nullptr) throw std::logic_error("the bridge starts after the simulator");
  const std::string sim_out = sim->spec().stdout_path;
  std::string p2os, lms;
  const double end = process::MonotonicS() + 5.0;
  while (lms.empty()) {
    std::ifstream in(sim_out);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("p2os: ", 0) == 0) p2os = line.substr(6);
      if (line.rfind("lms200: ", 0) == 0) lms = line.substr(8);
    }
    if (!lms.empty()) break;
    if (!sim->Running()) FailStart(ExitedBeforeReady());
    if (process::MonotonicS() > end) FailStart("p2at_sim --serial-pty printed no paths in 5 s");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (p2os.empty()) FailStart("p2at_sim --serial-pty printed no p2os path");
  const YAML::Node start = YAML::LoadFile(config_.world)["start"];
  char pose[96];
  std::snprintf(pose, sizeof pose, "%g,%g,%g", start["x_m"].as<double>(), start["y_m"].as<double>(),
                start["theta_deg"].as<double>() * M_PI / 180.0);
  Append(&plan.spec.argv, {"--port", p2os, "--laser-port", lms, "--start-pose", pose});
  children_.emplace_back(plan.role, std::make_unique<process::Child>(plan.spec));
}

void Stack::Start(const Readiness& readiness, const Pump& pump, double timeout_s) {
  const double end = process::MonotonicS() + timeout_s;
  auto wait_for = [&](const std::function<bool()>& ready, const char* stage) {
    while (!ready()) {
      const std::string exited = ExitedBeforeReady();
      if (!exited.empty()) FailStart(exited);
      if (process::MonotonicS() >= end) {
        std::string who;
        for (const std::string& n : readiness.NotReady()) who += (who.empty() ? "" : ", ") + n;
        std::ostringstream s;
        s << "the stack was not ready within " << timeout_s << " s (" << stage
          << "); not ready: " << (who.empty() ? "?" : who);
        FailStart(s.str());
      }
      pump(20);
    }
  };
  try {
    if (!config_.realtime) {
      // Lockstep: everything at once; the roll call waits for every participant.
      for (const ProcessPlan& p : order_) StartOne(p);
      wait_for([&] { return readiness.LockstepUp(); }, "lockstep roll call");
      return;
    }
    for (const ProcessPlan& p : order_) {
      if (p.before_sim) StartOne(p);
    }
    wait_for([&] { return readiness.ControllerReady() && readiness.SequencerReady(); },
             "controller and sequencer");
    bool sim_started = false;
    for (const ProcessPlan& p : order_) {
      if (p.before_sim) continue;
      if (sim_started && p.role == "deliberator") {
        wait_for([&] { return readiness.SimReady(); }, "the robot's P2AT_POWER");
      }
      StartOne(p);
      sim_started = sim_started || p.role == "sim";
    }
  } catch (const process::StartError& e) {
    FailStart(e.what());
  }
}

process::Child* Stack::Get(const std::string& role) {
  for (auto& [r, child] : children_) {
    if (r == role) return child.get();
  }
  return nullptr;
}

std::vector<process::Child*> Stack::Processes() {
  std::vector<process::Child*> all;
  for (auto& [role, child] : children_) all.push_back(child.get());
  return all;
}

process::Child* Stack::KillAndRestart(const std::string& role) {
  for (auto& [r, child] : children_) {
    if (r != role) continue;
    child->Signal(SIGKILL);
    child->Wait(5.0);
    process::Spec spec = child->spec();
    spec.append_log = true;
    child = std::make_unique<process::Child>(spec);
    return child.get();
  }
  throw std::invalid_argument("no process '" + role + "' to restart");
}

void Stack::StopAll(double grace_s) {
  for (const char* role : {"deliberator", "recorder", "sequencer", "controller", "bridge", "sim",
                           "logger_a", "logger_b"}) {
    if (process::Child* c = Get(role)) c->Stop(grace_s);
  }
}

std::vector<std::pair<std::string, int>> Stack::ExitStatuses() const {
  std::vector<std::pair<std::string, int>> r;
  for (const auto& [role, child] : children_) r.emplace_back(ProgramOf(role), child->exit_status());
  return r;
}

std::string Stack::LogTails(int lines) const {
  std::ostringstream s;
  for (const auto& [role, child] : children_) {
    s << "  --- " << ProgramOf(role) << " (" << child->log_path() << "), exit "
      << child->exit_status() << ":\n"
      << process::TailOf(child->log_path(), lines);
  }
  return s.str();
}

}  // namespace dbhg::launch
