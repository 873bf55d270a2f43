// p2at_sim over real LCM: the lockstep protocol (determinism of a seed across runs, frames
// republished when an answer is missing), device switching and fault injection as the bus shows
// them, the firmware watchdog in real time, and the command line. Every case starts processes:
// ctest runs each through tools/netns-run, so the traffic stays on a private loopback.

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <lcm/lcm.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/process.h"
#include "lcmtypes/bus/bus.h"

namespace {

const char* const kUrl = "udpm://239.255.76.67:7667?ttl=0";

double NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A scratch directory, removed with everything in it when the test case ends.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/dbhg_sim_bus_XXXXXX";
    const char* d = mkdtemp(tmpl);
    REQUIRE(d != nullptr);
    path_ = d;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  operator const std::string&() const { return path_; }  // NOLINT(google-explicit-constructor)

 private:
  std::string path_;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// (channel, frame) -> encoded message, from an LCM log; also counts events per channel.
struct Log {
  std::map<std::pair<std::string, std::int64_t>, std::vector<std::uint8_t>> by_frame;
  std::map<std::string, int> events;
};

// Every message type starts with header_t after the 8-byte fingerprint: utime, seq, frame.
std::int64_t FrameOf(const std::uint8_t* data, int size) {
  if (size < 32) return -1;
  std::int64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | data[24 + i];
  return v;
}

Log ReadLog(const std::string& path) {
  Log log;
  lcm_eventlog_t* l = lcm_eventlog_create(path.c_str(), "r");
  REQUIRE(l != nullptr);
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(l)) {
    const std::string channel(ev->channel, static_cast<std::size_t>(ev->channellen));
    const auto* data = static_cast<const std::uint8_t*>(ev->data);
    log.by_frame[{channel, FrameOf(data, ev->datalen)}] =
        std::vector<std::uint8_t>(data, data + ev->datalen);
    ++log.events[channel];
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(l);
  return log;
}

struct RunResult {
  Log log;
  std::string drive_stderr;
  std::string sim_stderr;
};

RunResult LockstepRun(const std::string& dir, const std::string& name, int seed) {
  const std::string log_path = dir + "/" + name + ".lcmlog";
  const std::string drive_err = dir + "/" + name + ".drive.err";
  const std::string sim_err = dir + "/" + name + ".sim.err";
  dbhg::process::Child drive(
      {{P2AT_DRIVE_PATH, "--script", "wander", "--record", log_path, "--drop-frame", "20",
        "--device", "4.0:laser=off", "--device", "6.0:laser=on", "--gripper", "2.0:close",
        "--idle-timeout", "1.5", "--timeout", "60", "--lcm-url", kUrl},
       drive_err});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  dbhg::process::Child sim({{P2AT_SIM_PATH, "--world", DBHG_WORLDS_DIR "/power.yaml", "--lockstep",
                             "--seed", std::to_string(seed), "--duration", "15", "--lcm-url", kUrl},
                            sim_err});
  REQUIRE(sim.Wait(60) == 0);
  REQUIRE(drive.Wait(30) == 0);
  return RunResult{ReadLog(log_path), Slurp(drive_err), Slurp(sim_err)};
}

int RepublicationsSeen(const std::string& drive_stderr) {
  const auto at = drive_stderr.find("saw ");
  if (at == std::string::npos) return -1;
  return std::atoi(drive_stderr.c_str() + at + 4);
}

}  // namespace

TEST_CASE("bus: lockstep with the same seed gives the identical log, frame by frame",
          "[sim][netns][lockstep]") {
  const TempDir scratch;
  const std::string& dir = scratch;
  const RunResult a = LockstepRun(dir, "a", 7);
  const RunResult b = LockstepRun(dir, "b", 7);
  const RunResult c = LockstepRun(dir, "c", 8);
  INFO("sim a: " << a.sim_stderr << "drive a: " << a.drive_stderr);
  // 15 s is frames 0..150, each closed by P2AT_FRAME and answered once.
  CHECK(a.log.events.at("P2AT_FRAME") == 151);
  CHECK(a.log.events.at("SIM_TRUTH") == 151);
  // The laser was off after frame 40 (4 s) until 1 s after it was switched on at 6 s (the
  // warm-up): frames 41..69 have none.
  CHECK(a.log.events.at("P2AT_LASER") == 151 - 29);
  // Frame 20's answer was dropped once: the simulator republished it after 200 ms and went on.
  CHECK(RepublicationsSeen(a.drive_stderr) >= 1);
  CHECK(RepublicationsSeen(b.drive_stderr) >= 1);
  REQUIRE(a.log.by_frame.size() == b.log.by_frame.size());
  int compared = 0;
  for (const auto& [key, bytes] : a.log.by_frame) {
    INFO(key.first << " frame " << key.second);
    const auto it = b.log.by_frame.find(key);
    REQUIRE(it != b.log.by_frame.end());
    const bool identical = bytes == it->second;
    CHECK(identical);
    ++compared;
  }
  CHECK(compared > 151 * 8);
  // Another seed gives another run (noise, so odometry and ranges differ).
  int differing = 0;
  for (const auto& [key, bytes] : a.log.by_frame) {
    const auto it = c.log.by_frame.find(key);
    if (it == c.log.by_frame.end() || it->second != bytes) ++differing;
  }
  CHECK(differing > 100);
}

TEST_CASE("bus: P2AT_DEVICE_CMD switches devices, P2AT_POWER reports them, --fail injects a fault",
          "[sim][netns][devices]") {
  const TempDir scratch;
  const std::string& dir = scratch;
  std::string error;
  auto bus = dbhg::bus::Bus::Open(kUrl, &error);
  REQUIRE(bus);
  dbhg::bus::Publisher<dbhg::cmd_t> cmd_pub(bus.get(), dbhg::bus::kChannelCmd);
  dbhg::bus::Publisher<dbhg::device_cmd_t> dev_pub(bus.get(), dbhg::bus::kChannelDeviceCmd);
  std::map<std::int64_t, dbhg::power_t> power;
  std::map<std::int64_t, int> laser_frames, blob_frames;
  std::int64_t last_frame = -1;
  dbhg::bus::Subscriber<dbhg::power_t> ps(
      bus.get(), dbhg::bus::kChannelPower,
      [&](const dbhg::power_t& m) { power[m.header.frame] = m; });
  dbhg::bus::Subscriber<dbhg::laser_t> ls(
      bus.get(), dbhg::bus::kChannelLaser,
      [&](const dbhg::laser_t& m) { ++laser_frames[m.header.frame]; });
  dbhg::bus::Subscriber<dbhg::blobs_t> bs(
      bus.get(), dbhg::bus::kChannelBlobs,
      [&](const dbhg::blobs_t& m) { ++blob_frames[m.header.frame]; });
  dbhg::bus::Subscriber<dbhg::frame_t> fs(bus.get(), dbhg::bus::kChannelFrame,
                                          [&](const dbhg::frame_t& f) {
                                            if (f.header.frame == 10 && f.republished == 0) {
                                              dbhg::device_cmd_t d{};
                                              d.header = f.header;
                                              d.request_id = 99;
                                              d.count = 1;
                                              d.device[0] = dbhg::device_t::LASER;
                                              d.on[0] = false;
                                              dev_pub.Publish(d);
                                            }
                                            dbhg::cmd_t c{};
                                            c.header = f.header;
                                            cmd_pub.Publish(c);
                                            last_frame = f.header.frame;
                                          });
  dbhg::process::Child sim(
      {{P2AT_SIM_PATH, "--world", DBHG_WORLDS_DIR "/hallway.yaml", "--lockstep", "--fail",
        "camera@1.0", "--duration", "3", "--lcm-url", kUrl},
       dir + "/sim.err"});
  const double end = NowS() + 30;
  while (last_frame < 30 && NowS() < end) bus->Handle(50);
  REQUIRE(sim.Wait(10) == 0);
  REQUIRE(last_frame == 30);
  REQUIRE(power.count(5) == 1);
  REQUIRE(power.count(30) == 1);
  CHECK(power[5].state[dbhg::device_t::LASER] == dbhg::device_t::STATE_PUBLISHING);
  CHECK(power[5].state[dbhg::device_t::CAMERA] == dbhg::device_t::STATE_PUBLISHING);
  // Applied at the step after frame 10: frame 11 on.
  CHECK(power[11].state[dbhg::device_t::LASER] == dbhg::device_t::STATE_OFF);
  CHECK(power[11].last_request_id == 99);
  CHECK(power[11].device_draw_w[dbhg::device_t::LASER] == 0.0F);
  CHECK(power[30].state[dbhg::device_t::LASER] == dbhg::device_t::STATE_OFF);
  CHECK(laser_frames.count(10) == 1);
  CHECK(laser_frames.count(11) == 0);
  CHECK(laser_frames.rbegin()->first == 10);
  // --fail camera@1.0: failed from frame 10, publishing nothing.
  CHECK(power[9].state[dbhg::device_t::CAMERA] == dbhg::device_t::STATE_PUBLISHING);
  CHECK(power[10].state[dbhg::device_t::CAMERA] == dbhg::device_t::STATE_FAILED);
  CHECK(blob_frames.count(9) == 1);
  CHECK(blob_frames.rbegin()->first == 9);
}

TEST_CASE("bus: lockstep waits for every named participant, names a silent one, lets one leave",
          "[sim][netns][lockstep]") {
  const TempDir scratch;
  const std::string& dir = scratch;
  std::string error;
  auto bus = dbhg::bus::Bus::Open(kUrl, &error);
  REQUIRE(bus);
  dbhg::bus::Publisher<dbhg::ack_t> ack_pub(bus.get(), dbhg::bus::kChannelAck);
  std::vector<dbhg::frame_t> frames;  // first publications only
  dbhg::bus::Subscriber<dbhg::frame_t> fs(bus.get(), dbhg::bus::kChannelFrame,
                                          [&](const dbhg::frame_t& f) {
                                            if (f.republished == 0) frames.push_back(f);
                                          });
  auto ack = [&](const char* who, const dbhg::frame_t& f, bool leaving) {
    dbhg::ack_t a{};
    a.header = f.header;
    dbhg::bus::SetName(a.participant, who);
    a.leaving = leaving;
    ack_pub.Publish(a);
  };
  // No controller: the simulator waits for `ghost` and `test` only.
  dbhg::process::Child sim(
      {{P2AT_SIM_PATH, "--world", DBHG_WORLDS_DIR "/hallway.yaml", "--lockstep", "--lockstep-with",
        "ghost,test", "--duration", "2", "--lcm-url", kUrl},
       dir + "/sim.err"});
  // `test` acknowledges whatever it gets; `ghost` stays silent: frame 0 is republished and
  // the simulator says whom it waits for, but never steps.
  const double end = NowS() + 20;
  auto stalled_named = [&] {
    return Slurp(dir + "/sim.err").find("for ghost") != std::string::npos;
  };
  while (!stalled_named() && NowS() < end) {
    bus->Handle(50);
    if (!frames.empty()) ack("test", frames.back(), false);
  }
  REQUIRE(stalled_named());
  REQUIRE(frames.size() == 1);  // still frame 0
  CHECK(frames[0].header.frame == 0);
  // A wrong frame number and an unknown name do not count.
  dbhg::frame_t other = frames[0];
  other.header.frame = 5;
  ack("ghost", other, false);
  ack("stranger", frames[0], false);
  for (int i = 0; i < 10; ++i) bus->Handle(20);
  CHECK(frames.size() == 1);
  // `ghost` answers and leaves at once; `test` leaves at frame 1: the run goes on alone.
  ack("ghost", frames[0], true);
  while (frames.size() < 2 && NowS() < end) bus->Handle(20);
  REQUIRE(frames.size() >= 2);
  CHECK(frames[1].header.frame == 1);
  ack("test", frames[1], true);
  REQUIRE(sim.Wait(20) == 0);
  const std::string err = Slurp(dir + "/sim.err");
  INFO(err);
  CHECK(err.find("ghost left the lockstep at frame 0") != std::string::npos);
  CHECK(err.find("test left the lockstep at frame 1") != std::string::npos);
  CHECK(err.find("20 frames, 2.0 s simulated") != std::string::npos);
}

TEST_CASE("bus: in real time the firmware stops the motors 2 s after the last command",
          "[sim][netns][realtime]") {
  const TempDir scratch;
  const std::string& dir = scratch;
  std::string error;
  auto bus = dbhg::bus::Bus::Open(kUrl, &error);
  REQUIRE(bus);
  dbhg::bus::Publisher<dbhg::cmd_t> cmd_pub(bus.get(), dbhg::bus::kChannelCmd);
  // (s since the command by the simulator's own real-time stamps, truth m/s): the watchdog is
  // judged on the simulator's clock, not on when this test happened to read the messages.
  std::vector<std::pair<double, double>> speed;
  double sent_at = -1.0;
  double sent_stamp_s = -1.0;
  bool lockstep_seen = false;
  std::int64_t utime = 0;
  dbhg::bus::Subscriber<dbhg::truth_t> ts(
      bus.get(), dbhg::bus::kChannelTruth, [&](const dbhg::truth_t& m) {
        if (sent_stamp_s > 0)
          speed.emplace_back(static_cast<double>(m.header.utime) * 1e-6 - sent_stamp_s,
                             m.velocity_m_s);
      });
  dbhg::bus::Subscriber<dbhg::frame_t> fs(
      bus.get(), dbhg::bus::kChannelFrame, [&](const dbhg::frame_t& f) {
        lockstep_seen = lockstep_seen || f.lockstep;
        utime = f.header.utime;
        if (sent_at < 0) {
          dbhg::cmd_t c{};
          c.header = f.header;
          c.velocity_m_s = 0.5;
          cmd_pub.Publish(c);  // one command, then silence
          sent_at = NowS();
          sent_stamp_s = static_cast<double>(f.header.utime) * 1e-6;
        }
      });
  dbhg::process::Child sim({{P2AT_SIM_PATH, "--world", DBHG_WORLDS_DIR "/hallway.yaml",
                             "--realtime", "--duration", "6", "--lcm-url", kUrl},
                            dir + "/sim.err"});
  const double end = NowS() + 20;
  while ((sent_at < 0 || NowS() - sent_at < 5.0) && NowS() < end) bus->Handle(50);
  REQUIRE(sim.Wait(10) == 0);
  REQUIRE_FALSE(speed.empty());
  CHECK_FALSE(lockstep_seen);
  // Real-time stamps are CLOCK_REALTIME.
  CHECK(static_cast<double>(utime) * 1e-6 ==
        Approx(static_cast<double>(std::time(nullptr))).margin(30));
  double moving = 0.0;
  for (const auto& [t, v] : speed) {
    if (t > 1.6 && t < 1.9) moving = std::max(moving, v);
  }
  double max_after = 0.0;
  for (const auto& [t, v] : speed) {
    if (t > 4.2) max_after = std::max(max_after, std::fabs(v));
  }
  INFO(Slurp(dir + "/sim.err"));
  CHECK(moving > 0.3);
  CHECK(max_after < 0.05);
}

// Regression (found by the integration tests): SIGTERM arriving while p2at_sim waits in
// lcm_handle_timeout (select fails with EINTR) ended it with "LCM handle failed" and exit 1,
// without its summary, instead of the clean stop its --help promises.
TEST_CASE("bus: SIGINT and SIGTERM stop p2at_sim cleanly in lockstep and in real time",
          "[sim][netns][lockstep]") {
  const TempDir scratch;
  const std::string& dir = scratch;
  for (const char* mode : {"--lockstep", "--realtime"}) {
    for (int sig : {SIGTERM, SIGINT}) {
      INFO(mode << ", signal " << sig);
      const std::string err = dir + "/sim_" + std::string(mode + 2) + std::to_string(sig) + ".err";
      dbhg::process::Child sim(
          {{P2AT_SIM_PATH, "--world", DBHG_WORLDS_DIR "/hallway.yaml", mode, "--lcm-url", kUrl},
           err});
      // Lockstep with no controller: it waits in the bus and republishes frame 0 every 200 ms.
      std::this_thread::sleep_for(std::chrono::milliseconds(700));
      sim.Signal(sig);
      const int rc = sim.Wait(10);
      const std::string text = Slurp(err);
      INFO(text);
      CHECK(rc == 0);
      CHECK(text.find("LCM handle failed") == std::string::npos);
      CHECK(text.find(" frames, ") != std::string::npos);  // the summary line
    }
  }
}

TEST_CASE("p2at_sim: --help, and bad input exits 2 naming the line and field", "[sim][cli]") {
  const TempDir scratch;
  const std::string& dir = scratch;
  {
    dbhg::process::Child help({{P2AT_SIM_PATH, "--help"}, dir + "/help.err"});
    CHECK(help.Wait(10) == 0);
  }
  std::ofstream(dir + "/bad.yaml") << "name: bad\nstart: {x_m: 0, y_m: zero}\n";
  {
    dbhg::process::Child bad({{P2AT_SIM_PATH, "--world", dir + "/bad.yaml"}, dir + "/bad.err"});
    CHECK(bad.Wait(10) == 2);
    const std::string err = Slurp(dir + "/bad.err");
    CHECK_THAT(err, Catch::Contains("bad.yaml:2:") && Catch::Contains("start.y_m"));
  }
  {
    dbhg::process::Child flag(
        {{P2AT_SIM_PATH, "--world", DBHG_WORLDS_DIR "/power.yaml", "--fail", "lidar@3"},
         dir + "/flag.err"});
    CHECK(flag.Wait(10) == 2);
    CHECK_THAT(Slurp(dir + "/flag.err"), Catch::Contains("unknown device"));
  }
  {
    dbhg::process::Child none({{P2AT_SIM_PATH}, dir + "/none.err"});
    CHECK(none.Wait(10) == 2);
    CHECK_THAT(Slurp(dir + "/none.err"), Catch::Contains("--world"));
  }
}
