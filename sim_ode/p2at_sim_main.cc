// p2at_sim: the ODE simulator of the P2AT on the LCM bus. Adapts dbhg::sim::Simulator to the
// channels and the lockstep protocol of docs/CONTRACTS.md; all physics and sensing live in the
// library.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <poll.h>

#include "common/cli.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/lcm_log.h"
#include "lcmtypes/bus/lockstep.h"
#include "sim_ode/cli.h"
#include "sim_ode/sensor_faults.h"
#include "sim_ode/serial_pty_mode.h"
#include "sim_ode/simulator.h"
#include "sim_ode/wall_clock.h"
#include "sim_ode/world.h"

namespace {

using dbhg::sim::FrameMessages;
using dbhg::sim::MonotonicUs;
using dbhg::sim::RealtimeUs;
using dbhg::sim::Simulator;

std::atomic<bool> g_stop{false};
void OnSignal(int /*sig*/) { g_stop = true; }

constexpr char kAbout[] =
    "Usage: p2at_sim --world WORLD.yaml [--lockstep|--realtime] [--lockstep-with NAMES]\n"
    "                [--seed N] [--duration S]\n"
    "                [--lcm-url URL] [--fail DEVICE@T[:UNTIL]]... [--noise KEY=V[,KEY=V]]\n"
    "                [--stall DEV@T[:U]]... [--repeat DEV@T[:U]]... [--odometry-jump M@T]...\n"
    "                [--laser-readings 181|361] [--battery-capacity-wh WH]\n"
    "                [--battery-initial-pct PCT] [--devices-off DEV[,DEV]] [--log FILE] [--quiet]\n"
    "\n"
    "Simulates a Pioneer P2AT (ODE) in WORLD.yaml and publishes P2AT_ODOMETRY, P2AT_SONAR,\n"
    "P2AT_LASER, P2AT_BLOBS, P2AT_GRIPPER, P2AT_BUMPERS, P2AT_POWER, SIM_TRUTH and P2AT_FRAME\n"
    "every 100 ms frame; obeys P2AT_CMD and P2AT_DEVICE_CMD.\n"
    "Exit status: 0 done, 1 runtime failure, 2 bad input.";

[[noreturn]] void BadInput(const std::string& what) { dbhg::cli::Fail("p2at_sim", what); }

struct Args {
  std::string world;
  bool lockstep = true;
  std::uint64_t seed = 1;
  double duration_s = -1.0;
  std::string lcm_url = dbhg::bus::kDefaultLcmUrl;
  std::vector<std::string> faults;
  std::vector<dbhg::sim::SensorFaultSpec> sensor_faults;
  std::string noise;
  int laser_readings = 0;
  double capacity_wh = -1.0;
  double initial_pct = -1.0;
  std::string devices_off;
  std::string log;
  std::string hold_until;
  std::vector<std::string> lockstep_with{"controller"};
  bool quiet = false;
  bool serial_pty = false;
  bool lockstep_given = false;
  std::string key;
};

// --lockstep-with: participant names of 1 to 31 characters, none twice.
std::string CheckParticipants(const std::string& list) {
  std::vector<std::string> names;
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty() || name.size() > 31) return "participant names of 1 to 31 characters";
    for (const auto& seen : names) {
      if (seen == name) return "names '" + name + "' twice";
    }
    names.push_back(name);
  }
  return names.empty() ? "needs at least one participant" : "";
}

Args ParseArgs(int argc, char** argv) {
  using K = dbhg::sim::SensorFaultSpec::Kind;
  Args a;
  std::string lockstep_with;
  std::vector<std::string> noise, stalls, repeats, jumps;
  bool realtime = false;
  dbhg::cli::Program program("p2at_sim", kAbout);
  CLI::App& app = program.app();
  app.add_option("--world", a.world, "the world file (sim_ode/worlds/)");
  CLI::Option* lockstep =
      app.add_flag("--lockstep", a.lockstep_given,
                   "(default) wait for the P2AT_CMD answering each frame, republish a frame "
                   "after 200 ms of wall time without one");
  app.add_option("--lockstep-with", lockstep_with,
                 "lockstep: the participants that must acknowledge each frame before the next "
                 "(default: controller). `controller` answers with P2AT_CMD, every other name "
                 "with LOCKSTEP_ACK (docs/CONTRACTS.md); a silent one is named on stderr every "
                 "3 s of wall time")
      ->check(CLI::Validator(CheckParticipants, "N,.."));
  app.add_flag("--realtime", realtime, "step on the wall clock, apply the newest command")
      ->excludes(lockstep);
  app.add_option("--seed", a.seed,
                 "noise seed (default 1); the same seed gives the same lockstep run")
      ->check(CLI::Validator(
          [](const std::string& v) -> std::string {
            const bool digits =
                !v.empty() && v.find_first_not_of("0123456789") == std::string::npos;
            return digits ? "" : "expects a non-negative integer, got '" + v + "'";
          },
          "N"));
  app.add_option("--duration", a.duration_s,
                 "stop after S simulated seconds (default: run until SIGINT/SIGTERM)")
      ->check(dbhg::cli::Number(0.0, 1e12, /*lo_open=*/true));
  program.AddLcmUrl(&a.lcm_url);
  app.add_option("--fail", a.faults,
                 "DEV@T[:U]: device fails at T s (until U s); DEV: encoders sonar laser camera "
                 "gripper bumpers motors. Adds to the world file's faults")
      ->allow_extra_args(false);
  app.add_option("--stall", stalls,
                 "DEV@T[:U]: sensor DEV reports publishing but its channel is silent from T "
                 "(to U)")
      ->allow_extra_args(false);
  app.add_option("--repeat", repeats,
                 "DEV@T[:U]: sensor DEV repeats its data of T (fresh headers) from T (to U)")
      ->allow_extra_args(false);
  app.add_option("--odometry-jump", jumps,
                 "M@T: odometry's pose jumps M metres along its heading at T s, and stays "
                 "displaced (sim_ode/sensor_faults.h)")
      ->allow_extra_args(false);
  app.add_option("--noise", noise,
                 "K=V,...: noise levels: sonar_m laser_m odometry_scale odometry_slip blob_px "
                 "blob_range_frac power_scale battery_pct (0 switches one off)")
      ->allow_extra_args(false);
  app.add_option("--laser-readings", a.laser_readings, "181 (1 deg, 10 Hz) or 361 (0.5 deg, 5 Hz)")
      ->check(CLI::IsMember({181, 361}));
  app.add_option("--battery-capacity-wh", a.capacity_wh, "override the world's battery capacity")
      ->check(dbhg::cli::Number(0.0, 1e9, /*lo_open=*/true));
  app.add_option("--battery-initial-pct", a.initial_pct, "override the world's initial charge")
      ->check(dbhg::cli::Number(0.0, 100.0));
  app.add_option("--devices-off", a.devices_off, "devices switched off at start (comma separated)");
  app.add_option("--log", a.log,
                 "write every message published (republications excluded) to an LCM log");
  app.add_option("--hold-until", a.hold_until,
                 "CHAN: lockstep: hold the clock at 0 s (frame 0 republished, devices "
                 "switchable) until the first message on channel CHAN, e.g. DBHG_OP, so that a "
                 "run's time starts with its first objective")
      ->check(CLI::Validator(
          [](const std::string& v) {
            return v.empty() || v.size() > 15 ? "expects a channel name of 1 to 15 characters" : "";
          },
          "CHAN"));
  app.add_flag("--serial-pty", a.serial_pty,
               "real time, the robot as a P2OS device and the laser as an LMS200 on "
               "pseudo-terminals (docs/ROBOT.md); prints 'p2os: PATH' and 'lms200: PATH' "
               "first; LCM keeps P2AT_BLOBS and SIM_TRUTH only");
  app.add_flag("--quiet", a.quiet, "no progress on stderr");
  program.AddKey(&a.key);
  program.AddRobot();
  if (auto rc = program.Parse(argc, argv)) std::exit(*rc);

  a.lockstep = !realtime;
  if (!lockstep_with.empty()) {
    a.lockstep_with.clear();
    std::stringstream in(lockstep_with);
    std::string name;
    while (std::getline(in, name, ',')) a.lockstep_with.push_back(name);
  }
  for (const auto& n : noise) a.noise += (a.noise.empty() ? "" : ",") + n;
  const std::pair<K, const std::vector<std::string>*> sensor_faults[] = {
      {K::kStall, &stalls}, {K::kRepeat, &repeats}, {K::kOdometryJump, &jumps}};
  try {
    for (const auto& [kind, specs] : sensor_faults) {
      for (const auto& spec : *specs) {
        a.sensor_faults.push_back(dbhg::sim::ParseSensorFault(kind, spec));
      }
    }
  } catch (const dbhg::sim::WorldError& e) {
    BadInput(e.what());
  }
  if (a.world.empty()) BadInput("--world WORLD.yaml is required");
  if (a.serial_pty && (a.lockstep_given || !a.hold_until.empty() || !a.log.empty()))
    BadInput("--serial-pty runs in real time: no --lockstep, --hold-until or --log");
  if (a.serial_pty) a.lockstep = false;
  if (a.serial_pty && !a.key.empty()) {
    BadInput(
        "--key with --serial-pty: the bus commands reach the robot through p2at_bridge, "
        "give it the --key");
  }
  return a;
}

dbhg::sim::WorldSpec BuildWorld(const Args& a) {
  dbhg::sim::WorldSpec w;
  try {
    w = dbhg::sim::LoadWorld(a.world);
    for (const std::string& f : a.faults) w.faults.push_back(dbhg::sim::ParseFaultOverride(f));
    if (!a.noise.empty()) dbhg::sim::ApplyNoiseOverrides(a.noise, &w.noise);
  } catch (const dbhg::sim::WorldError& e) {
    BadInput(e.what());
  }
  if (a.laser_readings != 0) w.laser_readings = a.laser_readings;
  if (a.capacity_wh > 0.0) w.battery.capacity_wh = a.capacity_wh;
  if (a.initial_pct >= 0.0) w.battery.initial_pct = a.initial_pct;
  const auto off = dbhg::sim::cli::SwitchableDevices("p2at_sim", "--devices-off", a.devices_off);
  for (int i = 0; i < dbhg::sim::kDeviceCount; ++i) {
    if (off[i]) w.initially_on[i] = false;
  }
  return w;
}

// Publishers for every channel of a frame; the log sees first publications only.
class FramePublisher {
 public:
  FramePublisher(dbhg::bus::Bus* bus, dbhg::bus::LcmLogWriter* log)
      : log_(log),
        odometry_(bus, dbhg::bus::kChannelOdometry),
        sonar_(bus, dbhg::bus::kChannelSonar),
        laser_(bus, dbhg::bus::kChannelLaser),
        blobs_(bus, dbhg::bus::kChannelBlobs),
        gripper_(bus, dbhg::bus::kChannelGripper),
        bumpers_(bus, dbhg::bus::kChannelBumpers),
        power_(bus, dbhg::bus::kChannelPower),
        truth_(bus, dbhg::bus::kChannelTruth),
        frame_(bus, dbhg::bus::kChannelFrame) {}

  void Publish(const FrameMessages& m, bool first) {
    using F = dbhg::frame_t;
    Send(m.channels & F::HAS_ODOMETRY, odometry_, m.odometry, first);
    Send(m.channels & F::HAS_SONAR, sonar_, m.sonar, first);
    Send(m.channels & F::HAS_LASER, laser_, m.laser, first);
    Send(m.channels & F::HAS_BLOBS, blobs_, m.blobs, first);
    Send(m.channels & F::HAS_GRIPPER, gripper_, m.gripper, first);
    Send(m.channels & F::HAS_BUMPERS, bumpers_, m.bumpers, first);
    Send(m.channels & F::HAS_POWER, power_, m.power, first);
    Send(m.channels & F::HAS_TRUTH, truth_, m.truth, first);
    Send(true, frame_, m.frame, first);
  }
  std::uint64_t failures() const {
    return odometry_.failures() + sonar_.failures() + laser_.failures() + blobs_.failures() +
           gripper_.failures() + bumpers_.failures() + power_.failures() + truth_.failures() +
           frame_.failures();
  }

 private:
  template <class T>
  void Send(bool present, dbhg::bus::Publisher<T>& pub, const T& msg, bool first) {
    if (!present) return;
    pub.Publish(msg);
    if (first && log_ != nullptr) log_->Write(pub.channel(), msg);
  }
  dbhg::bus::LcmLogWriter* log_;
  dbhg::bus::Publisher<dbhg::odometry_t> odometry_;
  dbhg::bus::Publisher<dbhg::sonar_t> sonar_;
  dbhg::bus::Publisher<dbhg::laser_t> laser_;
  dbhg::bus::Publisher<dbhg::blobs_t> blobs_;
  dbhg::bus::Publisher<dbhg::gripper_t> gripper_;
  dbhg::bus::Publisher<dbhg::bumpers_t> bumpers_;
  dbhg::bus::Publisher<dbhg::power_t> power_;
  dbhg::bus::Publisher<dbhg::truth_t> truth_;
  dbhg::bus::Publisher<dbhg::frame_t> frame_;
};

void StampRealtime(std::int64_t utime, FrameMessages* m) {
  m->odometry.header.utime = utime;
  m->sonar.header.utime = utime;
  m->laser.header.utime = utime;
  m->blobs.header.utime = utime;
  m->gripper.header.utime = utime;
  m->bumpers.header.utime = utime;
  m->power.header.utime = utime;
  m->truth.header.utime = utime;
  m->frame.header.utime = utime;
}

}  // namespace

namespace {

int Main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "p2at_sim");  // --robot NAME (channels.h)
  const Args args = ParseArgs(argc, argv);
  const dbhg::sim::WorldSpec world = BuildWorld(args);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  std::string error;
  std::unique_ptr<dbhg::bus::Bus> bus = dbhg::bus::Bus::Open(args.lcm_url, &error);
  if (!bus) BadInput("--lcm-url '" + args.lcm_url + "': " + error);
  dbhg::bus::LcmLogWriter log;
  if (!args.log.empty() && !log.Open(args.log))
    BadInput("--log '" + args.log + "': cannot create the file");

  dbhg::sim::SimOptions options;
  options.seed = args.seed;
  Simulator sim(world, options);
  if (args.serial_pty) {
    return dbhg::sim::RunSerialPty(&sim, bus.get(), {args.duration_s, args.quiet}, g_stop);
  }
  auto msgs = std::make_unique<FrameMessages>();
  dbhg::sim::SensorFaults sensor_faults(args.sensor_faults);
  FramePublisher publisher(bus.get(), log.is_open() ? &log : nullptr);

  // Commands: in lockstep only the answer to the current frame counts; device commands are
  // applied at the next frame boundary (before the step), in arrival order.
  auto cmd = std::make_unique<dbhg::cmd_t>();
  bool answered = false;
  bool have_cmd = false;
  std::deque<dbhg::device_cmd_t> device_cmds;
  std::uint64_t stale_cmds = 0;
  dbhg::bus::Subscriber<dbhg::cmd_t> cmd_sub(bus.get(), dbhg::bus::kChannelCmd,
                                             [&](const dbhg::cmd_t& c) {
                                               if (args.lockstep) {
                                                 if (c.header.frame != sim.frame() || answered) {
                                                   ++stale_cmds;
                                                   return;
                                                 }
                                                 answered = true;
                                               }
                                               *cmd = c;
                                               have_cmd = true;
                                             });
  // The other participants' acknowledgements of the current frame (docs/CONTRACTS.md).
  std::vector<std::string> participants;
  bool controller_participates = false;
  for (const auto& name : args.lockstep_with) {
    if (name == "controller") {
      controller_participates = true;
    } else {
      participants.push_back(name);
    }
  }
  std::set<std::string> waiting(participants.begin(), participants.end());
  std::int64_t frame_utime = 0;
  dbhg::bus::Subscriber<dbhg::ack_t> ack_sub(
      bus.get(), dbhg::bus::kChannelAck, [&](const dbhg::ack_t& a) {
        if (!args.lockstep || a.header.frame != sim.frame() || a.header.utime != frame_utime)
          return;
        const std::string name(dbhg::bus::GetName(a.participant));
        waiting.erase(name);
        if (a.leaving) {
          participants.erase(std::remove(participants.begin(), participants.end(), name),
                             participants.end());
          if (!args.quiet) {
            std::cerr << "p2at_sim: " << name << " left the lockstep at frame " << a.header.frame
                      << "\n";
          }
        }
      });
  dbhg::bus::Subscriber<dbhg::device_cmd_t> dev_sub(bus.get(), dbhg::bus::kChannelDeviceCmd,
                                                    [&](const dbhg::device_cmd_t& d) {
                                                      if (device_cmds.size() < 64)
                                                        device_cmds.push_back(d);
                                                    });
  std::unique_ptr<dbhg::bus::auth::Session> auth;
  if (!args.key.empty()) {
    auth = dbhg::bus::auth::OpenOrExit(args.key, "p2at_sim",
                                       args.lockstep ? dbhg::bus::auth::CounterMode::kSequence
                                                     : dbhg::bus::auth::CounterMode::kClock);
    cmd_sub.Authenticate(auth->MakeVerifier(dbhg::bus::kChannelCmd));
    dev_sub.Authenticate(auth->MakeVerifier(dbhg::bus::kChannelDeviceCmd));
  }

  // The start gate: any message on the channel opens it (raw subscription, nothing decoded).
  bool gate_open = args.hold_until.empty();
  lcm_subscription_t* gate = nullptr;
  if (!gate_open) {
    gate = bus->Subscribe(
        args.hold_until.c_str(),
        [](const lcm_recv_buf_t*, const char*, void* open) { *static_cast<bool*>(open) = true; },
        &gate_open);
    if (gate == nullptr) BadInput("--hold-until '" + args.hold_until + "': cannot subscribe");
    if (!args.lockstep) BadInput("--hold-until needs --lockstep");
  }
  // Its own sensor datagrams never wake it (docs/RUNTIME.md, "The lockstep stack").
  dbhg::bus::ConfigureReceive(bus.get(), "p2at_sim", dbhg::bus::ReceiveMode::kFilter);

  const std::int64_t wall_start = MonotonicUs();
  std::uint64_t republications = 0;
  std::uint64_t overruns = 0;
  auto done = [&] {
    return g_stop.load() || (args.duration_s > 0.0 && sim.now_s() >= args.duration_s - 1e-9);
  };
  if (!args.quiet) {
    std::cerr << "p2at_sim: world '" << world.name << "' (" << world.path << "), "
              << (args.lockstep ? "lockstep" : "realtime") << ", seed " << args.seed << ", laser "
              << world.laser_readings << " beams, battery " << world.battery.capacity_wh
              << " Wh at " << world.battery.initial_pct << " %\n";
  }

  if (args.lockstep) {
    sim.BuildFrame(true, msgs.get());
    sensor_faults.Apply(sim.now_s(), msgs.get());
    frame_utime = msgs->frame.header.utime;
    publisher.Publish(*msgs, true);
    std::int64_t published_at = MonotonicUs();
    std::int64_t frame_started_at = published_at;
    std::int64_t last_stall_log = published_at;
    // Every participant is done with the frame: the controller answered (when it takes part)
    // and every other participant acknowledged.
    auto all_done = [&] { return (answered || !controller_participates) && waiting.empty(); };
    while (!done()) {
      const std::int64_t waited_us = MonotonicUs() - published_at;
      const int timeout_ms =
          static_cast<int>(std::max<std::int64_t>(0, (200000 - waited_us + 999) / 1000));
      // A signal interrupts the wait (select: EINTR): that is a stop, not an LCM failure.
      if (bus->Handle(std::min(timeout_ms, 50)) < 0 && !g_stop.load()) {
        std::cerr << "p2at_sim: LCM handle failed\n";
        return 1;
      }
      if (!all_done() && MonotonicUs() - last_stall_log >= 3000000) {
        // A silent participant stalls the run: say who, never hang silently.
        std::string who = (!answered && controller_participates) ? "controller" : "";
        for (const auto& name : waiting) who += (who.empty() ? "" : ", ") + name;
        std::fprintf(stderr, "p2at_sim: frame %lld (%.1f s) waiting %.0f s for %s\n",
                     static_cast<long long>(sim.frame()), sim.now_s(),
                     static_cast<double>(MonotonicUs() - frame_started_at) * 1e-6, who.c_str());
        last_stall_log = MonotonicUs();
      }
      if (all_done() && !gate_open) {
        // Held at the start: devices switch, time does not pass. The republication below
        // keeps frame 0 (with P2AT_POWER) in front of whoever waits for it.
        while (!device_cmds.empty()) {
          sim.ApplyDeviceCommand(device_cmds.front());
          device_cmds.pop_front();
        }
      }
      if (all_done() && gate_open) {
        while (!device_cmds.empty()) {
          sim.ApplyDeviceCommand(device_cmds.front());
          device_cmds.pop_front();
        }
        if (have_cmd) sim.SetCommand(*cmd);
        sim.Step();
        answered = false;
        waiting.insert(participants.begin(), participants.end());
        sim.BuildFrame(true, msgs.get());
        sensor_faults.Apply(sim.now_s(), msgs.get());
        frame_utime = msgs->frame.header.utime;
        publisher.Publish(*msgs, true);
        published_at = MonotonicUs();
        frame_started_at = published_at;
        last_stall_log = published_at;
      } else if (MonotonicUs() - published_at >= 200000) {
        ++msgs->frame.republished;
        ++republications;
        publisher.Publish(*msgs, false);
        published_at = MonotonicUs();
      }
    }
  } else {
    std::int64_t next = MonotonicUs();
    sim.BuildFrame(false, msgs.get());
    sensor_faults.Apply(sim.now_s(), msgs.get());
    StampRealtime(RealtimeUs(), msgs.get());
    publisher.Publish(*msgs, true);
    while (!done()) {
      next += Simulator::kPeriodUs;
      for (;;) {
        const std::int64_t left = next - MonotonicUs();
        if (left <= 0) break;
        if (bus->Handle(static_cast<int>((left + 999) / 1000)) < 0) {
          if (g_stop.load()) break;  // interrupted by SIGINT/SIGTERM: stop cleanly
          std::cerr << "p2at_sim: LCM handle failed\n";
          return 1;
        }
        while (!device_cmds.empty()) {
          sim.ApplyDeviceCommand(device_cmds.front());
          device_cmds.pop_front();
        }
        if (have_cmd) {
          sim.SetCommand(*cmd);
          have_cmd = false;
        }
      }
      if (g_stop.load()) break;
      sim.Step();
      sim.BuildFrame(false, msgs.get());
      sensor_faults.Apply(sim.now_s(), msgs.get());
      StampRealtime(RealtimeUs(), msgs.get());
      publisher.Publish(*msgs, true);
      // More than a period late (a stalled machine): start the schedule again rather than
      // stepping in a burst to catch up.
      if (MonotonicUs() - next > Simulator::kPeriodUs) {
        next = MonotonicUs();
        ++overruns;
      }
    }
  }

  const double wall_s = static_cast<double>(MonotonicUs() - wall_start) * 1e-6;
  if (!args.quiet) {
    std::fprintf(
        stderr,
        "p2at_sim: %lld frames, %.1f s simulated in %.2f s wall (%.1fx), %llu republications, "
        "%llu ignored commands, %llu real-time overruns, charge %.1f %%, %llu publish failures\n",
        static_cast<long long>(sim.frame()), sim.now_s(), wall_s,
        wall_s > 0 ? sim.now_s() / wall_s : 0.0, static_cast<unsigned long long>(republications),
        static_cast<unsigned long long>(stale_cmds), static_cast<unsigned long long>(overruns),
        sim.battery().charge_pct(), static_cast<unsigned long long>(publisher.failures()));
  }
  if (auth) std::cerr << auth->Report();
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return dbhg::cli::Guarded("p2at_sim", Main, argc, argv); }
