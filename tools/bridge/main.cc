// p2at_bridge: the real P2AT on the bus. Talks P2OS to the robot's microcontroller and the LMS200
// protocol to its laser, and publishes and subscribes what p2at_sim does in real time
// (docs/CONTRACTS.md), so the controller, sequencer and deliberator cannot tell them apart.
// docs/ROBOT.md: how to run it, what it maps, what differs from the simulator.

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <poll.h>
#include <time.h>

#include "dbhg/blobs_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "sim_ode/cli.h"
#include "sim_ode/wall_clock.h"
#include "sim_ode/world.h"
#include "tools/bridge/bridge.h"
#include "tools/bridge/links.h"

namespace {

using dbhg::bridge::Bridge;
using dbhg::bridge::BridgeConfig;
using dbhg::bridge::BridgeFrame;
using dbhg::sim::MonotonicUs;
using dbhg::sim::RealtimeUs;

std::atomic<bool> g_stop{false};
void OnSignal(int /*sig*/) { g_stop = true; }

constexpr char kAbout[] =
    "Usage: p2at_bridge --port DEV [--laser-port DEV] [--baud N] [--laser-baud N]\n"
    "                   [--laser-readings 181|361] [--laser-power-digout N|none]\n"
    "                   [--start-pose X,Y,THETA] [--cmd-timeout-s S] [--battery-capacity-wh WH]\n"
    "                   [--devices-off DEV[,DEV]] [--connect-timeout-s S] [--duration S]\n"
    "                   [--lcm-url URL] [--quiet]\n"
    "\n"
    "Bridges a Pioneer P2AT to the bus: P2OS on --port (the microcontroller), SICK LMS200\n"
    "telegrams on --laser-port. Publishes P2AT_ODOMETRY, P2AT_SONAR, P2AT_LASER, P2AT_GRIPPER,\n"
    "P2AT_BUMPERS, P2AT_POWER and P2AT_FRAME once per SIP (100 ms) as p2at_sim --realtime does;\n"
    "obeys P2AT_CMD and P2AT_DEVICE_CMD; watches P2AT_BLOBS to report the camera.\n"
    "Exit status: 0 done, 1 runtime failure (no robot, lost robot), 2 bad input.";

[[noreturn]] void BadInput(const std::string& what) { dbhg::cli::Fail("p2at_bridge", what); }

struct Args {
  std::string port;
  std::string laser_port;
  int baud = 9600;
  int laser_baud = 38400;
  int laser_readings = 181;
  double connect_timeout_s = 10.0;
  double duration_s = -1.0;
  std::string lcm_url = dbhg::bus::kDefaultLcmUrl;
  bool quiet = false;
  std::string key;
  BridgeConfig config;
};

// A line speed the serial port supports.
std::string CheckBaud(const std::string& text) {
  if (dbhg::cli::Integer(1, 1'000'000)(text).empty() &&
      dbhg::wire::SupportedBaud(std::stoi(text))) {
    return "";
  }
  return "unsupported speed '" + text + "' (9600 19200 38400 57600 115200 500000)";
}

Args ParseArgs(int argc, char** argv) {
  Args a;
  std::string digout, start_pose, devices_off;
  dbhg::cli::Program program("p2at_bridge", kAbout);
  CLI::App& app = program.app();
  const auto positive = dbhg::cli::Number(0.0, 1e12, /*lo_open=*/true);
  app.add_option("--port", a.port, "the robot's serial port, e.g. /dev/ttyS0 (required)");
  app.add_option("--laser-port", a.laser_port,
                 "the laser's serial port, e.g. /dev/ttyS1 (none: laser failed)");
  app.add_option("--baud", a.baud, "P2OS line speed (default 9600)")
      ->check(CLI::Validator(CheckBaud, "N"));
  app.add_option("--laser-baud", a.laser_baud,
                 "LMS200 speed after start-up: 9600 19200 38400 500000 (38400)")
      ->check(CLI::Validator(CheckBaud, "N"))
      ->check(CLI::Validator(
          [](const std::string& v) {
            return v == "57600" || v == "115200" ? "the LMS200 offers 9600, 19200, 38400 or 500000"
                                                 : "";
          },
          ""));
  app.add_option("--laser-readings", a.laser_readings,
                 "181 (1 deg) or 361 (0.5 deg) beams (default 181)")
      ->check(CLI::IsMember({181, 361}));
  app.add_option("--laser-power-digout", digout,
                 "digital output 0-7 that powers the laser (default 0), or none")
      ->check(CLI::Validator(
          [](const std::string& v) {
            return v == "none" || dbhg::cli::Integer(0, 7)(v).empty()
                       ? ""
                       : "expects 0..7 or none, got '" + v + "'";
          },
          "N|none"));
  app.add_option("--start-pose", start_pose,
                 "the robot's world pose at start [m, m, rad] (default 0,0,0)")
      ->check(CLI::Validator(
          [](const std::string& v) {
            std::stringstream in(v);
            std::string part;
            int n = 0;
            while (std::getline(in, part, ',')) {
              if (!dbhg::cli::Number(-1e12, 1e12)(part).empty()) return "expects X,Y,THETA";
              ++n;
            }
            return n == 3 ? "" : "expects X,Y,THETA";
          },
          "X,Y,TH"));
  app.add_option("--cmd-timeout-s", a.config.cmd_timeout_s,
                 "no P2AT_CMD for S s: the bridge stops the motors (default 0.5; the firmware's "
                 "own watchdog is 2 s, and S stays below it)")
      ->check(dbhg::cli::Number(0.0, 2.0, /*lo_open=*/true, /*hi_open=*/true));
  app.add_option("--battery-capacity-wh", a.config.capacity_wh,
                 "reported capacity (default 259: three 12 V 7.2 Ah)")
      ->check(positive);
  app.add_option("--devices-off", devices_off,
                 "devices off at start: sonar laser camera gripper bumpers motors");
  app.add_option("--connect-timeout-s", a.connect_timeout_s,
                 "give up the P2OS handshake after S s (default 10)")
      ->check(positive);
  app.add_option("--duration", a.duration_s, "stop after S s (default: until SIGINT/SIGTERM)")
      ->check(positive);
  program.AddLcmUrl(&a.lcm_url);
  app.add_flag("--quiet", a.quiet, "no progress on stderr");
  program.AddKey(&a.key);
  program.AddRobot();
  if (auto rc = program.Parse(argc, argv)) std::exit(*rc);

  if (!digout.empty()) a.config.laser_digout = digout == "none" ? -1 : std::stoi(digout);
  if (!start_pose.empty()) {
    std::stringstream in(start_pose);
    std::string part;
    std::vector<double> v;
    while (std::getline(in, part, ',')) v.push_back(std::stod(part));
    a.config.start_x_m = v[0];
    a.config.start_y_m = v[1];
    a.config.start_theta_rad = v[2];
  }
  if (!devices_off.empty()) {
    const auto off = dbhg::sim::cli::SwitchableDevices("p2at_bridge", "--devices-off", devices_off);
    for (int d = 0; d < dbhg::sim::kDeviceCount; ++d) {
      if (off[d]) a.config.initially_on[d] = false;
    }
  }
  if (a.port.empty()) BadInput("--port DEV is required");
  a.config.have_laser = !a.laser_port.empty();
  return a;
}

class FramePublisher {
 public:
  explicit FramePublisher(dbhg::bus::Bus* bus)
      : odometry_(bus, dbhg::bus::kChannelOdometry),
        sonar_(bus, dbhg::bus::kChannelSonar),
        laser_(bus, dbhg::bus::kChannelLaser),
        gripper_(bus, dbhg::bus::kChannelGripper),
        bumpers_(bus, dbhg::bus::kChannelBumpers),
        power_(bus, dbhg::bus::kChannelPower),
        frame_(bus, dbhg::bus::kChannelFrame) {}

  void Publish(const BridgeFrame& m) {
    using F = dbhg::frame_t;
    if (m.channels & F::HAS_ODOMETRY) odometry_.Publish(m.odometry);
    if (m.channels & F::HAS_SONAR) sonar_.Publish(m.sonar);
    if (m.channels & F::HAS_LASER) laser_.Publish(m.laser);
    if (m.channels & F::HAS_GRIPPER) gripper_.Publish(m.gripper);
    if (m.channels & F::HAS_BUMPERS) bumpers_.Publish(m.bumpers);
    if (m.channels & F::HAS_POWER) power_.Publish(m.power);
    frame_.Publish(m.frame);
  }

 private:
  dbhg::bus::Publisher<dbhg::odometry_t> odometry_;
  dbhg::bus::Publisher<dbhg::sonar_t> sonar_;
  dbhg::bus::Publisher<dbhg::laser_t> laser_;
  dbhg::bus::Publisher<dbhg::gripper_t> gripper_;
  dbhg::bus::Publisher<dbhg::bumpers_t> bumpers_;
  dbhg::bus::Publisher<dbhg::power_t> power_;
  dbhg::bus::Publisher<dbhg::frame_t> frame_;
};

}  // namespace

int main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "p2at_bridge");  // --robot NAME (channels.h)
  const Args args = ParseArgs(argc, argv);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  namespace p2os = dbhg::wire::p2os;

  std::string error;
  std::unique_ptr<dbhg::bus::auth::Session> auth;
  if (!args.key.empty())
    auth =
        dbhg::bus::auth::OpenOrExit(args.key, "p2at_bridge", dbhg::bus::auth::CounterMode::kClock);
  std::unique_ptr<dbhg::bus::Bus> bus = dbhg::bus::Bus::Open(args.lcm_url, &error);
  if (!bus) BadInput("--lcm-url '" + args.lcm_url + "': " + error);
  dbhg::wire::SerialPort robot_port;
  if (!robot_port.Open(args.port, args.baud, &error))
    BadInput("--port '" + args.port + "': " + error);
  dbhg::wire::SerialPort laser_port;
  if (!args.laser_port.empty() && !laser_port.Open(args.laser_port, 9600, &error))
    BadInput("--laser-port '" + args.laser_port + "': " + error);

  p2os::PacketReader reader;
  dbhg::bridge::RobotIdentity identity;
  if (!dbhg::bridge::P2osHandshake(&robot_port, &reader, args.connect_timeout_s, &identity,
                                   &error)) {
    std::cerr << "p2at_bridge: " << args.port << ": " << error << "\n";
    return 1;
  }
  if (!args.quiet) {
    std::cerr << "p2at_bridge: connected to '" << identity.name << "' (" << identity.robot_class
              << " " << identity.subclass << ") on " << args.port << "\n";
    if (identity.subclass != "p2at" && identity.subclass != "P2AT")
      std::cerr << "p2at_bridge: warning: not a p2at; conversion factors are the P2AT's\n";
  }

  Bridge bridge(args.config);
  std::vector<std::uint8_t> out;
  auto flush = [&] {
    if (!out.empty() && !robot_port.Write(out))
      std::cerr << "p2at_bridge: write to the robot failed\n";
    out.clear();
  };
  bridge.Start(MonotonicUs(), &out);
  flush();

  dbhg::bus::Subscriber<dbhg::cmd_t> cmd_sub(bus.get(), dbhg::bus::kChannelCmd,
                                             [&](const dbhg::cmd_t& c) {
                                               bridge.OnCommand(c, MonotonicUs(), &out);
                                               flush();
                                             });
  dbhg::bus::Subscriber<dbhg::device_cmd_t> dev_sub(
      bus.get(), dbhg::bus::kChannelDeviceCmd, [&](const dbhg::device_cmd_t& d) {
        bridge.OnDeviceCommand(d, MonotonicUs(), &out);
        flush();
      });
  if (auth) {
    cmd_sub.Authenticate(auth->MakeVerifier(dbhg::bus::kChannelCmd));
    dev_sub.Authenticate(auth->MakeVerifier(dbhg::bus::kChannelDeviceCmd));
  }
  dbhg::bus::Subscriber<dbhg::blobs_t> blobs_sub(
      bus.get(), dbhg::bus::kChannelBlobs,
      [&](const dbhg::blobs_t& /*b*/) { bridge.OnBlobs(MonotonicUs()); });
  FramePublisher publisher(bus.get());
  dbhg::bridge::LaserLink laser(&laser_port, args.laser_readings, args.laser_baud);

  auto frame = std::make_unique<BridgeFrame>();
  std::vector<std::uint8_t> in;
  std::vector<std::vector<std::uint16_t>> scans;
  p2os::Packet packet;
  p2os::Sip sip;
  const std::int64_t start_us = MonotonicUs();
  std::int64_t last_sip_us = start_us;
  std::uint64_t reconnects = 0;
  bool laser_refused = false;
  while (!g_stop.load()) {
    const std::int64_t now = MonotonicUs();
    if (args.duration_s > 0 && now - start_us >= static_cast<std::int64_t>(args.duration_s * 1e6))
      break;
    pollfd fds[3] = {
        {bus->fileno(), POLLIN, 0}, {robot_port.fd(), POLLIN, 0}, {laser_port.fd(), POLLIN, 0}};
    ::poll(fds, laser_port.is_open() ? 3 : 2, 20);
    if (fds[0].revents & POLLIN) bus->Drain();
    // The laser first: a scan that arrived with a SIP goes out in that SIP's frame.
    if (laser_port.is_open()) {
      scans.clear();
      laser.Tick(MonotonicUs(), bridge.laser_wanted(), &scans);
      for (const auto& s : scans) bridge.OnScan(s, MonotonicUs());
      if (!laser_refused && laser.refusals() > 0) {
        laser_refused = true;  // said once; the summary counts the restarts
        std::cerr << "p2at_bridge: the LMS200 refused a start-up request: check "
                     "--laser-readings and --laser-baud\n";
      }
    }
    in.clear();
    if (robot_port.Read(&in) < 0 || (fds[1].revents & (POLLHUP | POLLERR))) {
      std::cerr << "p2at_bridge: " << args.port << ": the line hung up\n";
      return 1;
    }
    reader.Feed(in.data(), in.size());
    while (reader.Next(&packet)) {
      if (!p2os::DecodeSip(packet, &sip)) continue;  // other packet types: not used
      last_sip_us = MonotonicUs();
      bridge.OnSip(sip, last_sip_us, RealtimeUs(), frame.get(), &out);
      flush();
      publisher.Publish(*frame);
    }
    bridge.KeepAlive(MonotonicUs(), &out);
    flush();
    if (MonotonicUs() - last_sip_us > 2000000) {
      // No SIP for two cycles of the firmware's watchdog: connect again.
      std::cerr << "p2at_bridge: no SIP for 2 s, connecting again\n";
      if (!dbhg::bridge::P2osHandshake(&robot_port, &reader, args.connect_timeout_s, &identity,
                                       &error)) {
        std::cerr << "p2at_bridge: lost the robot: " << error << "\n";
        return 1;
      }
      ++reconnects;
      bridge.Start(MonotonicUs(), &out);
      flush();
      last_sip_us = MonotonicUs();
    }
  }
  // Stop the wheels and close the server, as a client leaving P2OS does.
  out = p2os::EncodeCommandInt(p2os::cmd::kVel, 0);
  for (const auto& bytes :
       {p2os::EncodeCommandInt(p2os::cmd::kRvel, 0), p2os::EncodeCommand(p2os::cmd::kClose)}) {
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  flush();
  if (laser_port.is_open()) {
    laser_port.Write(
        dbhg::wire::lms200::EncodeModeChange(dbhg::wire::lms200::mode::kStopContinuous));
  }
  if (!args.quiet) {
    const auto& c = bridge.counters();
    const auto& rc = reader.counters();
    const auto& lc = laser.reader_counters();
    std::fprintf(
        stderr,
        "p2at_bridge: %llu frames, %llu commands, %llu watchdog stops, %llu scans (%llu "
        "dropped), p2os %llu bad checksums %llu skipped bytes, lms200 %llu bad CRCs, %llu "
        "laser restarts, %llu reconnects\n",
        static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.commands),
        static_cast<unsigned long long>(c.watchdog_stops), static_cast<unsigned long long>(c.scans),
        static_cast<unsigned long long>(c.scans_dropped),
        static_cast<unsigned long long>(rc.bad_checksum),
        static_cast<unsigned long long>(rc.skipped_bytes),
        static_cast<unsigned long long>(lc.bad_crc),
        static_cast<unsigned long long>(laser.restarts()),
        static_cast<unsigned long long>(reconnects));
  }
  if (auth) std::cerr << auth->Report();
  return 0;
}
