// p2at_bridge against p2at_sim --serial-pty: the simulated robot and laser on pseudo-terminals,
// the bridge between them and the bus, watched from this process over real LCM. Every case
// starts processes; ctest runs each through tools/netns-run.
//   [bridge]  the bridge publishes the channels and stamps of p2at_sim --realtime, drives the
//             robot, switches devices, and its watchdog stops the robot before the firmware's
//   [cli]     --help and bad input of p2at_bridge and of p2at_sim --serial-pty; a port where no
//             P2OS answers

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>

#include "common/process.h"
#include "dbhg/device_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "sim_ode/wire/serial_port.h"

namespace {

using Clock = std::chrono::steady_clock;

const std::string kWorld = DBHG_WORLDS_DIR "/hallway.yaml";

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Scratch(const std::string& name) {
  const std::string dir = std::string(DBHG_WIRE_RUNS_DIR) + "/" + name;
  REQUIRE(std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str()) == 0);
  return dir;
}

std::unique_ptr<dbhg::bus::Bus> OpenBus() {
  std::string error;
  auto b = dbhg::bus::Bus::Open(dbhg::bus::kDefaultLcmUrl, &error);
  if (b == nullptr) FAIL("cannot open LCM (run through tools/netns-run): " << error);
  return b;
}

// What a process published per frame, as the bus shows it.
struct Watch {
  explicit Watch(dbhg::bus::Bus* bus)
      : frames(bus, dbhg::bus::kChannelFrame,
               [this](const dbhg::frame_t& f) {
                 frame_channels.push_back(f.channels);
                 frame_numbers.push_back(f.header.frame);
                 frame_utime[f.header.frame] = f.header.utime;
                 lockstep = lockstep || f.lockstep;
               }),
        odometry(bus, dbhg::bus::kChannelOdometry,
                 [this](const dbhg::odometry_t& m) {
                   Seen(m.header, dbhg::frame_t::HAS_ODOMETRY);
                   last_odometry = m;
                 }),
        sonar(bus, dbhg::bus::kChannelSonar,
              [this](const dbhg::sonar_t& m) { Seen(m.header, dbhg::frame_t::HAS_SONAR); }),
        laser(bus, dbhg::bus::kChannelLaser,
              [this](const dbhg::laser_t& m) {
                Seen(m.header, dbhg::frame_t::HAS_LASER);
                laser_count = m.count;
                ++lasers;
              }),
        gripper(bus, dbhg::bus::kChannelGripper,
                [this](const dbhg::gripper_t& m) { Seen(m.header, dbhg::frame_t::HAS_GRIPPER); }),
        bumpers(bus, dbhg::bus::kChannelBumpers,
                [this](const dbhg::bumpers_t& m) { Seen(m.header, dbhg::frame_t::HAS_BUMPERS); }),
        power(bus, dbhg::bus::kChannelPower,
              [this](const dbhg::power_t& m) {
                Seen(m.header, dbhg::frame_t::HAS_POWER);
                last_power = m;
              }),
        truth(bus, dbhg::bus::kChannelTruth, [this](const dbhg::truth_t& m) { last_truth = m; }) {}

  void Seen(const dbhg::header_t& h, int bit) {
    seen_bits[h.frame] |= bit;
    stamps_agree =
        stamps_agree && (frame_utime.count(h.frame) == 0 || frame_utime[h.frame] == h.utime);
    utime_by_frame[h.frame].insert(h.utime);
  }
  // The frames whose messages all carried one stamp, and whose bits list exactly them (the
  // messages of a frame arrive before its P2AT_FRAME).
  bool FramesConsistent() const {
    for (std::size_t i = 0; i < frame_numbers.size(); ++i) {
      const auto it = seen_bits.find(frame_numbers[i]);
      const int bits = frame_channels[i] & ~(dbhg::frame_t::HAS_BLOBS | dbhg::frame_t::HAS_TRUTH);
      if (it == seen_bits.end() || it->second != bits) return false;
      const auto u = utime_by_frame.find(frame_numbers[i]);
      if (u == utime_by_frame.end() || u->second.size() != 1 ||
          *u->second.begin() != frame_utime.at(frame_numbers[i])) {
        return false;
      }
    }
    return true;
  }

  std::vector<int> frame_channels;
  std::vector<std::int64_t> frame_numbers;
  std::map<std::int64_t, std::int64_t> frame_utime;
  std::map<std::int64_t, int> seen_bits;
  std::map<std::int64_t, std::set<std::int64_t>> utime_by_frame;
  bool stamps_agree = true;
  bool lockstep = false;
  int laser_count = 0;
  int lasers = 0;
  dbhg::odometry_t last_odometry{};
  dbhg::power_t last_power{};
  dbhg::truth_t last_truth{};
  dbhg::bus::Subscriber<dbhg::frame_t> frames;
  dbhg::bus::Subscriber<dbhg::odometry_t> odometry;
  dbhg::bus::Subscriber<dbhg::sonar_t> sonar;
  dbhg::bus::Subscriber<dbhg::laser_t> laser;
  dbhg::bus::Subscriber<dbhg::gripper_t> gripper;
  dbhg::bus::Subscriber<dbhg::bumpers_t> bumpers;
  dbhg::bus::Subscriber<dbhg::power_t> power;
  dbhg::bus::Subscriber<dbhg::truth_t> truth;
};

// Waits for p2at_sim --serial-pty's two lines; @return its stdout so far.
std::string AwaitPaths(const std::string& path) {
  const auto start = Clock::now();
  std::string text;
  while (Since(start) < 10.0) {
    text = Slurp(path);
    if (text.find("lms200: ") != std::string::npos && text.back() == '\n') break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return text;
}

std::string Field(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return "";
  return text.substr(at + key.size(), text.find('\n', at) - at - key.size());
}

void Spin(dbhg::bus::Bus* bus, double seconds) {
  const auto start = Clock::now();
  while (Since(start) < seconds) bus->Handle(20);
}

}  // namespace

TEST_CASE("p2at_bridge over p2at_sim --serial-pty looks like p2at_sim --realtime on the bus",
          "[wire][netns][bridge]") {
  const std::string dir = Scratch("bridge");
  auto bus = OpenBus();
  // What p2at_sim --realtime publishes, for comparison.
  std::set<int> sim_bits;
  {
    Watch sim_watch(bus.get());
    dbhg::process::Child sim({{P2AT_SIM_PATH, "--world", kWorld, "--realtime", "--duration", "2"},
                              dir + "/sim_realtime.err"});
    Spin(bus.get(), 2.5);
    REQUIRE(sim.Wait(5.0) == 0);
    REQUIRE(sim_watch.frame_channels.size() > 5);
    for (int bits : sim_watch.frame_channels) sim_bits.insert(bits);
  }

  dbhg::process::Child sim(
      {{P2AT_SIM_PATH, "--world", kWorld, "--serial-pty"}, dir + "/sim.err", dir + "/sim.out"});
  const std::string out = AwaitPaths(dir + "/sim.out");
  INFO("p2at_sim stdout:\n" << out << "stderr:\n" << Slurp(dir + "/sim.err"));
  // The two paths come first, each on a line of its own.
  REQUIRE(out.rfind("p2os: /dev/", 0) == 0);
  const std::string p2os = Field(out, "p2os: ");
  const std::string lms = Field(out, "lms200: ");
  REQUIRE(out.find("\nlms200: /dev/") == out.find('\n'));

  Watch watch(bus.get());
  // The hallway world starts at (0, 0) facing +x.
  dbhg::process::Child bridge(
      {{P2AT_BRIDGE_PATH, "--port", p2os, "--laser-port", lms, "--start-pose", "0,0,0"},
       dir + "/bridge.err"});
  Spin(bus.get(), 3.0);
  INFO("bridge:\n" << Slurp(dir + "/bridge.err"));
  REQUIRE(watch.frame_channels.size() > 10);

  // The frames the bridge closes carry what p2at_sim's do, less the blobfinder and the truth
  // (still published by the simulator, as a camera process and the experiment's eye would).
  const int without = ~(dbhg::frame_t::HAS_BLOBS | dbhg::frame_t::HAS_TRUTH);
  std::set<int> expected;
  for (int bits : sim_bits) expected.insert(bits & without);
  int all = 0;
  for (int bits : expected) all |= bits;
  // Of the last 5 frames, at least one carries what a simulator frame does; none carries
  // anything more. (A scan that the LMS200 line delivers after the P2OS cycle closed its frame
  // leaves that one frame without the laser, as on the real robot: a loaded machine does that.)
  std::set<int> bridge_bits(watch.frame_channels.end() - 5, watch.frame_channels.end());
  INFO("simulator frames carry " << all);
  CHECK(std::any_of(bridge_bits.begin(), bridge_bits.end(),
                    [&](int bits) { return expected.count(bits) == 1; }));
  for (int bits : bridge_bits) CHECK((bits & ~all) == 0);
  CHECK_FALSE(watch.lockstep);
  CHECK(watch.FramesConsistent());
  CHECK(watch.stamps_agree);
  for (std::size_t i = 1; i < watch.frame_numbers.size(); ++i) {
    CHECK(watch.frame_numbers[i] == watch.frame_numbers[i - 1] + 1);
  }
  // Real-time stamps are CLOCK_REALTIME.
  CHECK(static_cast<double>(watch.frame_utime.rbegin()->second) * 1e-6 ==
        Approx(static_cast<double>(std::time(nullptr))).margin(30));
  CHECK(watch.laser_count == 181);
  using D = dbhg::device_t;
  const dbhg::power_t& power = watch.last_power;
  CHECK(power.state[D::ENCODERS] == D::STATE_PUBLISHING);
  CHECK(power.state[D::SONAR] == D::STATE_PUBLISHING);
  CHECK(power.state[D::LASER] == D::STATE_PUBLISHING);
  CHECK(power.state[D::CAMERA] == D::STATE_PUBLISHING);  // P2AT_BLOBS from the simulator
  CHECK(power.state[D::MOTORS] == D::STATE_ON);
  CHECK(power.voltage_v > 11.5);
  CHECK(power.voltage_v < 13.1);
  CHECK(std::abs(power.voltage_v - watch.last_truth.charge_pct * 0.015 - 11.5) < 0.2);

  // Drive forward for 2 s: the odometry the bridge integrates follows the simulated robot.
  dbhg::bus::Publisher<dbhg::cmd_t> cmd_pub(bus.get(), dbhg::bus::kChannelCmd);
  dbhg::cmd_t cmd{};
  cmd.velocity_m_s = 0.3;
  double peak = 0.0;
  const auto drive = Clock::now();
  while (Since(drive) < 2.5) {
    cmd_pub.Publish(cmd);
    Spin(bus.get(), 0.1);
    peak = std::max(peak, watch.last_truth.velocity_m_s);
  }
  CHECK(peak > 0.25);
  CHECK(watch.last_odometry.x_m > 0.3);
  CHECK(watch.last_odometry.x_m == Approx(watch.last_truth.x_m).margin(0.05));
  CHECK(watch.last_odometry.y_m == Approx(watch.last_truth.y_m).margin(0.05));
  CHECK(watch.last_odometry.velocity_m_s > 0.2);
  // Commands stop: the bridge stops the robot after 0.5 s, so it stands still (1 s of braking
  // at 0.3 m/s^2) before the firmware's 2 s would even begin to.
  Spin(bus.get(), 1.9);
  CHECK(std::abs(watch.last_truth.velocity_m_s) < 0.03);

  // Device switches: the laser and the sonar off, then the laser on again.
  dbhg::bus::Publisher<dbhg::device_cmd_t> dev_pub(bus.get(), dbhg::bus::kChannelDeviceCmd);
  dbhg::device_cmd_t off{};
  off.request_id = 7;
  off.count = 2;
  off.device[0] = D::LASER;
  off.device[1] = D::SONAR;
  dev_pub.Publish(off);
  Spin(bus.get(), 0.5);
  const int lasers_after_off = watch.lasers;
  Spin(bus.get(), 1.0);
  CHECK(watch.last_power.last_request_id == 7);
  CHECK(watch.last_power.state[D::LASER] == D::STATE_OFF);
  CHECK(watch.last_power.state[D::SONAR] == D::STATE_OFF);
  CHECK(watch.lasers == lasers_after_off);
  CHECK((watch.frame_channels.back() & (dbhg::frame_t::HAS_LASER | dbhg::frame_t::HAS_SONAR)) == 0);
  dbhg::device_cmd_t on{};
  on.request_id = 8;
  on.count = 1;
  on.device[0] = D::LASER;
  on.on[0] = true;
  dev_pub.Publish(on);
  const auto back = Clock::now();
  while (Since(back) < 6.0 && watch.last_power.state[D::LASER] != D::STATE_PUBLISHING) {
    Spin(bus.get(), 0.1);
  }
  CHECK(watch.last_power.state[D::LASER] == D::STATE_PUBLISHING);  // the scanner started again
  CHECK(watch.lasers > lasers_after_off);

  CHECK(bridge.Stop(3.0) == 0);
  const std::string summary = Slurp(dir + "/bridge.err");
  CHECK(summary.find("1 watchdog stops") != std::string::npos);
  CHECK(summary.find("0 bad checksums") != std::string::npos);
  CHECK(sim.Stop(3.0) == 0);
}

TEST_CASE("p2at_bridge and p2at_sim --serial-pty: --help, bad input exits 2, a silent port 1",
          "[wire][netns][cli]") {
  const std::string dir = Scratch("cli");
  auto run = [&](const std::vector<std::string>& argv) {
    dbhg::process::Child p({argv, dir + "/err", dir + "/out"});
    return p.Wait(15.0);
  };
  CHECK(run({P2AT_BRIDGE_PATH, "--help"}) == 0);
  CHECK(Slurp(dir + "/out").find("Usage: p2at_bridge --port DEV") != std::string::npos);
  CHECK(run({P2AT_BRIDGE_PATH}) == 2);
  CHECK(Slurp(dir + "/err").find("--port DEV is required") != std::string::npos);
  CHECK(run({P2AT_BRIDGE_PATH, "--port", "/nonexistent/ttyS9"}) == 2);
  CHECK(Slurp(dir + "/err").find("/nonexistent/ttyS9") != std::string::npos);
  CHECK(run({P2AT_BRIDGE_PATH, "--port", "/dev/null", "--laser-readings", "100"}) == 2);
  CHECK(run({P2AT_BRIDGE_PATH, "--port", "/dev/null", "--baud", "1234"}) == 2);
  CHECK(run({P2AT_BRIDGE_PATH, "--port", "/dev/null", "--cmd-timeout-s", "3"}) == 2);
  CHECK(run({P2AT_BRIDGE_PATH, "--port", "/dev/null", "--devices-off", "encoders"}) == 2);
  CHECK(run({P2AT_BRIDGE_PATH, "--port", "/dev/null", "--start-pose", "1,2"}) == 2);
  CHECK(run({P2AT_SIM_PATH, "--world", kWorld, "--serial-pty", "--hold-until", "DBHG_OP"}) == 2);
  CHECK(run({P2AT_SIM_PATH, "--world", kWorld, "--serial-pty", "--lockstep"}) == 2);
  CHECK(Slurp(dir + "/err").find("--serial-pty runs in real time") != std::string::npos);

  // A line on which nothing answers the SYNCs: the bridge gives up with exit 1.
  dbhg::wire::PtyPair silent;
  std::string error;
  REQUIRE(silent.Open(&error));
  CHECK(run({P2AT_BRIDGE_PATH, "--port", silent.slave_path(), "--connect-timeout-s", "1"}) == 1);
  CHECK(Slurp(dir + "/err").find("no P2OS handshake") != std::string::npos);
}
