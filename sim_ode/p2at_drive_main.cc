// p2at_drive: a small scripted commander for p2at_sim, for tests, benchmarks and pictures when
// the real controller is not wanted. It answers every P2AT_FRAME with a P2AT_CMD for that frame
// (the lockstep protocol of docs/CONTRACTS.md), from a fixed script or a sonar-reactive wander,
// can switch devices at given times, drop a frame's answer on purpose, and record what it
// received to an LCM log (one copy per channel and frame: republications are duplicates).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "common/cli.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/lcm_log.h"
#include "sim_ode/world.h"

namespace {

constexpr char kAbout[] =
    "Usage: p2at_drive [--script wander|straight|spin|stop] [--velocity V] [--rotation W]\n"
    "                  [--frames N] [--drop-frame K]... [--device T:DEV=on|off]...\n"
    "                  [--gripper T:open|close|up|down|stop]... [--record FILE]\n"
    "                  [--idle-timeout S] [--timeout S] [--lcm-url URL] [--robot NAME]\n"
    "Answers p2at_sim's frames in lockstep. wander: forward 0.4 m/s, turns away from what the\n"
    "front sonars see; straight: --velocity (0.5); spin: --rotation (1.0 rad/s); stop: zero.\n"
    "--frames N stops after answering N frames; --drop-frame K ignores frame K once (the\n"
    "simulator republishes it); --device and --gripper act when a frame at sim time >= T s\n"
    "arrives; --record writes every channel, once per frame, to an LCM log. Exits 0 when done or\n"
    "when no frame came for --idle-timeout (3 s) after the first, 1 on --timeout (120 s).";

struct Timed {
  double at_s;
  std::string what;
  bool done = false;
};

[[noreturn]] void BadInput(const std::string& what) { dbhg::cli::Fail("p2at_drive", what); }

// --device and --gripper: T:ACTION with T a number of seconds.
Timed ParseTimed(const std::string& v) {
  const auto colon = v.find(':');
  return Timed{std::strtod(v.substr(0, colon).c_str(), nullptr), v.substr(colon + 1)};
}

std::string CheckTimed(const std::string& v) {
  const auto colon = v.find(':');
  if (colon == std::string::npos || !dbhg::cli::Number(-1e12, 1e12)(v.substr(0, colon)).empty()) {
    return "expects T:ACTION, got '" + v + "'";
  }
  return "";
}

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

namespace {

int Main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "p2at_drive");  // --robot NAME (channels.h)
  std::string script = "wander";
  double velocity = 0.5;
  double rotation = 1.0;
  long long max_frames = -1;
  std::set<long long> drop;
  std::vector<Timed> device_events;
  std::vector<Timed> gripper_events;
  std::string record;
  double idle_timeout_s = 3.0;
  double timeout_s = 120.0;
  std::string url;
  std::vector<long long> drop_frames;
  std::vector<std::string> devices, grippers;
  dbhg::cli::Program program("p2at_drive", kAbout);
  CLI::App& app = program.app();
  const auto any = dbhg::cli::Number(-1e12, 1e12);
  app.add_option("--script", script, "wander, straight, spin or stop (default wander)")
      ->check(CLI::IsMember({"wander", "straight", "spin", "stop"}));
  app.add_option("--velocity", velocity, "straight: forward speed [m/s] (default 0.5)")->check(any);
  app.add_option("--rotation", rotation, "spin: turn rate [rad/s] (default 1.0)")->check(any);
  app.add_option("--frames", max_frames, "stop after answering N frames");
  app.add_option("--drop-frame", drop_frames, "ignore frame K once (repeatable)")
      ->allow_extra_args(false);
  app.add_option("--device", devices, "T:DEV=on|off: switch a device at sim time T s")
      ->allow_extra_args(false)
      ->check(CLI::Validator(CheckTimed, "T:DEV=on|off"));
  app.add_option("--gripper", grippers, "T:open|close|up|down|stop: a gripper command at T s")
      ->allow_extra_args(false)
      ->check(CLI::Validator(CheckTimed, "T:ACTION"));
  app.add_option("--record", record, "write every channel, once per frame, to an LCM log");
  app.add_option("--idle-timeout", idle_timeout_s,
                 "exit 0 when no frame came for S s after the first (default 3)")
      ->check(any);
  app.add_option("--timeout", timeout_s, "exit 1 after S s (default 120)")->check(any);
  program.AddLcmUrl(&url);
  program.AddRobot();
  if (auto rc = program.Parse(argc, argv)) return *rc;
  drop.insert(drop_frames.begin(), drop_frames.end());
  for (const auto& v : devices) device_events.push_back(ParseTimed(v));
  for (const auto& v : grippers) gripper_events.push_back(ParseTimed(v));

  std::string error;
  auto bus = dbhg::bus::Bus::Open(url, &error);
  if (!bus) BadInput("--lcm-url '" + url + "': " + error);
  dbhg::bus::LcmLogWriter log;
  if (!record.empty() && !log.Open(record))
    BadInput("--record '" + record + "': cannot create the file");

  // One copy per channel and frame goes to the log.
  std::vector<long long> last_frame(16, -1);
  auto keep = [&](int channel_index, std::int64_t frame) {
    if (frame <= last_frame[channel_index]) return false;
    last_frame[channel_index] = frame;
    return true;
  };
  dbhg::sonar_t sonar{};
  bool have_sonar = false;
  auto rec = [&](int idx, const char* channel, const auto& m) {
    if (log.is_open() && keep(idx, m.header.frame)) log.Write(channel, m);
  };
  using namespace dbhg;
  bus::Subscriber<odometry_t> s0(bus.get(), bus::kChannelOdometry,
                                 [&](const odometry_t& m) { rec(0, bus::kChannelOdometry, m); });
  bus::Subscriber<sonar_t> s1(bus.get(), bus::kChannelSonar, [&](const sonar_t& m) {
    rec(1, bus::kChannelSonar, m);
    sonar = m;
    have_sonar = true;
  });
  bus::Subscriber<laser_t> s2(bus.get(), bus::kChannelLaser,
                              [&](const laser_t& m) { rec(2, bus::kChannelLaser, m); });
  bus::Subscriber<blobs_t> s3(bus.get(), bus::kChannelBlobs,
                              [&](const blobs_t& m) { rec(3, bus::kChannelBlobs, m); });
  bus::Subscriber<gripper_t> s4(bus.get(), bus::kChannelGripper,
                                [&](const gripper_t& m) { rec(4, bus::kChannelGripper, m); });
  bus::Subscriber<bumpers_t> s5(bus.get(), bus::kChannelBumpers,
                                [&](const bumpers_t& m) { rec(5, bus::kChannelBumpers, m); });
  bus::Subscriber<power_t> s6(bus.get(), bus::kChannelPower,
                              [&](const power_t& m) { rec(6, bus::kChannelPower, m); });
  bus::Subscriber<truth_t> s7(bus.get(), bus::kChannelTruth,
                              [&](const truth_t& m) { rec(7, bus::kChannelTruth, m); });

  bus::Publisher<cmd_t> cmd_pub(bus.get(), bus::kChannelCmd);
  bus::Publisher<device_cmd_t> dev_pub(bus.get(), bus::kChannelDeviceCmd);
  cmd_t cmd{};
  std::int64_t answered_frame = -1;
  long long answered = 0;
  long long republished_seen = 0;
  std::int64_t request_id = 0;
  bool stop = false;
  std::set<long long> dropped;

  bus::Subscriber<frame_t> s8(bus.get(), bus::kChannelFrame, [&](const frame_t& f) {
    if (f.republished == 0) rec(8, bus::kChannelFrame, f);
    if (f.republished > 0) ++republished_seen;
    if (f.header.frame == answered_frame) {
      cmd_pub.Publish(cmd);  // a republication gets the same answer
      return;
    }
    if (drop.count(f.header.frame) != 0 && dropped.count(f.header.frame) == 0) {
      dropped.insert(f.header.frame);
      return;
    }
    const double t = static_cast<double>(f.header.utime) * 1e-6;
    for (Timed& e : device_events) {
      if (e.done || t + 1e-9 < e.at_s) continue;
      e.done = true;
      const auto eq = e.what.find('=');
      const auto d = sim::ParseDevice(e.what.substr(0, eq));
      if (!d || eq == std::string::npos) continue;
      device_cmd_t dc{};
      dc.header = f.header;
      dc.request_id = ++request_id;
      dc.count = 1;
      dc.device[0] = static_cast<std::int8_t>(*d);
      dc.on[0] = e.what.substr(eq + 1) == "on";
      dev_pub.Publish(dc);
    }
    cmd = cmd_t{};
    cmd.header = f.header;
    for (Timed& e : gripper_events) {
      if (e.done || t + 1e-9 < e.at_s) continue;
      e.done = true;
      cmd.gripper_set = true;
      cmd.gripper = e.what == "open"    ? cmd_t::GRIPPER_OPEN
                    : e.what == "close" ? cmd_t::GRIPPER_CLOSE
                    : e.what == "up"    ? cmd_t::GRIPPER_LIFT_UP
                    : e.what == "down"  ? cmd_t::GRIPPER_LIFT_DOWN
                                        : cmd_t::GRIPPER_STOP;
    }
    if (script == "straight") {
      cmd.velocity_m_s = velocity;
    } else if (script == "spin") {
      cmd.rotation_velocity_rad_s = rotation;
    } else if (script == "wander" && have_sonar && sonar.header.frame == f.header.frame) {
      float front = sonar.max_range_m;
      for (int i = 2; i <= 5; ++i) front = std::min(front, sonar.range_m[i]);
      const double left =
          static_cast<double>(std::min({sonar.range_m[0], sonar.range_m[1], sonar.range_m[2]}));
      const double right =
          static_cast<double>(std::min({sonar.range_m[5], sonar.range_m[6], sonar.range_m[7]}));
      if (front < 0.8F) {
        cmd.velocity_m_s = 0.0;
        cmd.rotation_velocity_rad_s = left >= right ? 0.8 : -0.8;
      } else {
        cmd.velocity_m_s = 0.4;
        cmd.rotation_velocity_rad_s = std::clamp(0.4 * (left - right), -0.5, 0.5);
      }
    }
    cmd_pub.Publish(cmd);
    answered_frame = f.header.frame;
    ++answered;
    if (max_frames > 0 && answered >= max_frames) stop = true;
  });

  const std::int64_t start = NowMs();
  std::int64_t last_frame_ms = -1;
  std::uint64_t frames_seen = 0;
  while (!stop) {
    const int r = bus->Handle(100);
    if (r < 0) {
      std::cerr << "p2at_drive: LCM handle failed\n";
      return 1;
    }
    if (s8.counters().accepted != frames_seen) {
      frames_seen = s8.counters().accepted;
      last_frame_ms = NowMs();
    }
    if (last_frame_ms >= 0 &&
        NowMs() - last_frame_ms > static_cast<std::int64_t>(idle_timeout_s * 1000))
      break;
    if (NowMs() - start > static_cast<std::int64_t>(timeout_s * 1000)) {
      std::cerr << "p2at_drive: timeout after " << timeout_s << " s\n";
      return 1;
    }
  }
  std::fprintf(stderr, "p2at_drive: answered %lld frames, saw %lld republications\n", answered,
               republished_seen);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return dbhg::cli::Guarded("p2at_drive", Main, argc, argv); }
