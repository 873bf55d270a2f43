// bench_lcm: sensor message to command over one LCM hop each way, in the namespace (run it
// through tools/netns-run). Acts as the simulator: publishes every sensor channel of a frame at
// full capacity (the laser's scans ray cast in a room along a driven loop, so that the laser
// odometry matches them as on a robot), closes it with P2AT_FRAME, and times until the P2AT_CMD
// answering that frame arrives; then waits --gap-us (the simulator's step) before the next.
// Three answerers in one run, in alternating blocks of frames so that all see the same machine:
// ubf_controller --lockstep running paper Table 6a's Find/Get with the real behaviors with its
// perception after the command (--perceive-after-command, the default), the same with
// --perceive-before-tick (the order before 18 Dec 2026), and a bare
// echo (this binary with --echo: it receives the same messages on the same channels and answers
// each P2AT_FRAME with a cmd_t, decoding nothing and ticking nothing), the limit LCM itself sets.
// Prints one flat JSON object as its last line: the p99s, their ratios to the echo's
// (frame_to_cmd_over_echo), and the controller's phases per frame (p50/p99, the median over the
// blocks of what each controller process printed when it stopped).
//   bench_lcm [--controller PATH] [--frames N] [--blocks B] [--gap-us G] [--lcm-url URL] [--rt]
// --rt runs every side SCHED_FIFO (the answerer with its priority, memory locked), as on a robot.

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include "common/cli.h"
#include "common/json.h"
#include "common/process.h"
#include "core/controller/convert.h"
#include "core/phase_profile.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "test/core/find_get.h"
#include "test/core/laser_scene.h"
#include "test/core/sensor_script.h"

namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The number after "key": in a line of ubf_controller's stderr; nullopt-like: -1 when absent.
double Number(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return -1.0;
  return std::atof(text.c_str() + at + key.size());
}

double Percentile(std::vector<double> v, double q) {
  const auto k =
      std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

[[noreturn]] void Bad(const std::string& message) { dbhg::cli::Fail("bench_lcm", message); }

volatile std::sig_atomic_t g_echo_stop = 0;

// The bare echo: every channel of the frame subscribed raw, P2AT_FRAME answered at once with a
// cmd_t stamped with the frame's header (read from the bytes after the fingerprint).
int RunEcho(const std::string& url, bool rt) {
  std::signal(SIGTERM, [](int) { g_echo_stop = 1; });
  lcm_t* lcm = lcm_create(url.c_str());
  if (lcm == nullptr) return 2;
  struct Echo {
    lcm_t* lcm;
    dbhg::cmd_t cmd{};
    std::vector<std::uint8_t> buffer;
  } echo{lcm, {}, std::vector<std::uint8_t>(1024)};
  auto ignore = [](const lcm_recv_buf_t*, const char*, void*) {};
  for (const char* c :
       {dbhg::bus::kChannelOdometry, dbhg::bus::kChannelSonar, dbhg::bus::kChannelLaser,
        dbhg::bus::kChannelBlobs, dbhg::bus::kChannelGripper, dbhg::bus::kChannelBumpers,
        dbhg::bus::kChannelPower, dbhg::bus::kChannelHierarchy}) {
    lcm_subscribe(lcm, c, ignore, nullptr);
  }
  lcm_subscribe(
      lcm, dbhg::bus::kChannelFrame,
      [](const lcm_recv_buf_t* rbuf, const char*, void* self) {
        auto* e = static_cast<Echo*>(self);
        const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
        if (rbuf->data_size < 32) return;
        auto be64 = [b](int at) {
          std::uint64_t v = 0;
          for (int i = 0; i < 8; ++i) v = (v << 8) | b[at + i];
          return static_cast<std::int64_t>(v);
        };
        e->cmd.header.utime = be64(8);
        e->cmd.header.frame = be64(24);
        ++e->cmd.header.seq;
        const int n = e->cmd.encode(e->buffer.data(), 0, static_cast<int>(e->buffer.size()));
        if (n > 0)
          lcm_publish(e->lcm, dbhg::bus::kChannelCmd, e->buffer.data(), static_cast<unsigned>(n));
      },
      &echo);
  if (rt) {
    sched_param param{};
    param.sched_priority = 50;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0 || sched_setscheduler(0, SCHED_FIFO, &param) != 0)
      return 1;
  }
  while (g_echo_stop == 0) lcm_handle_timeout(lcm, 50);
  lcm_destroy(lcm);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string controller_path = DBHG_UBF_CONTROLLER;
  std::string url;
  int frames = 5000;
  int blocks = 5;
  long gap_us = 300;
  bool rt = false;
  bool echo_mode = false;
  dbhg::cli::Program program(
      "bench_lcm",
      "usage: bench_lcm [--controller PATH] [--frames N] [--blocks B] [--gap-us G]\n"
      "                 [--lcm-url URL] [--rt]\n"
      "Times sensor frame to P2AT_CMD from ubf_controller --lockstep (perception after the\n"
      "command, and before the tick) and from a bare echo, in B alternating blocks each, G us\n"
      "between a command and the next frame. Run it inside tools/netns-run.");
  CLI::App& app = program.app();
  app.add_option("--controller", controller_path, "the ubf_controller to time");
  app.add_option("--frames", frames, "frames per block (>= 100, default 5000)")
      ->check(dbhg::cli::Integer(100, 1'000'000'000));
  app.add_option("--blocks", blocks, "alternating blocks (1..100, default 5)")
      ->check(dbhg::cli::Integer(1, 100));
  app.add_option("--gap-us", gap_us, "us between a command and the next frame (default 300)")
      ->check(dbhg::cli::Integer(0, 100'000));
  program.AddLcmUrl(&url);
  app.add_flag("--rt", rt, "run SCHED_FIFO (needs CAP_SYS_NICE)");
  app.add_flag("--echo", echo_mode, "be the bare echo (the benchmark starts itself so)")->group("");
  if (auto rc = program.Parse(argc, argv)) return *rc;
  if (echo_mode) return RunEcho(url, rt);
  if (std::getenv("DBHG_NETNS") == nullptr) {
    std::fprintf(stderr, "bench_lcm: run me inside tools/netns-run (DBHG_NETNS is not set)\n");
    return 2;
  }

  std::string error;
  auto bus = dbhg::bus::Bus::Open(url, &error);
  if (bus == nullptr) Bad(error.c_str());
  auto frame = std::make_unique<dbhg::test::SensorFrame>();
  // The robot drives two laps of a loop in a room with two boxes (test/core/laser_scene.h); each
  // frame's odometry is the pose and its scan is ray cast from it, so that scans match.
  namespace ls = dbhg::test::laser_scene;
  const std::vector<ls::Segment> room = ls::Room();
  const std::vector<dbhg::core::Pose2> path = ls::Loop(2);
  const std::vector<dbhg::core::LaserData> scans = ls::Scans(room, path);
  std::int64_t answered = -1;
  Clock::time_point answered_at;
  dbhg::test::SensorPublishers sensor_pub(bus.get());
  dbhg::bus::Publisher<dbhg::frame_t> frame_pub(bus.get(), dbhg::bus::kChannelFrame);
  dbhg::bus::HierarchyPublisher hierarchy(bus.get(), dbhg::bus::kChannelHierarchy);
  dbhg::bus::Subscriber<dbhg::cmd_t> cmd(bus.get(), dbhg::bus::kChannelCmd,
                                         [&](const dbhg::cmd_t& m) {
                                           answered = m.header.frame;
                                           answered_at = Clock::now();
                                         });

  if (rt) {
    sched_param param{};
    param.sched_priority = 40;
    if (sched_setscheduler(0, SCHED_FIFO, &param) != 0)
      Bad("--rt: SCHED_FIFO refused (needs CAP_SYS_NICE)");
  }

  // One frame: publish, then wait for its command, recording first-message and frame-close to
  // command unless the frame had to be republished. @return false on timeout.
  std::int64_t k = 0;
  auto step = [&](bool record, std::vector<double>* hop_us, std::vector<double>* close_us) {
    frame->Make(k);
    ls::DriveFrame(path, scans, k, &frame->odometry, &frame->laser);
    const std::int64_t this_frame = k++;
    auto sensors = [&] { sensor_pub.Publish(*frame); };
    const Clock::time_point first = Clock::now();
    sensors();
    const Clock::time_point close = Clock::now();
    frame_pub.Publish(frame->frame);
    for (int waits = 0; answered != this_frame; ++waits) {
      if (waits > 0 && waits % 20 == 0) {
        // A lost datagram, or the answerer not yet listening: the whole frame again, as the
        // simulator does (the controller ticks only on a complete frame).
        ++frame->frame.republished;
        sensors();
        frame_pub.Publish(frame->frame);
        record = false;  // a republished frame is not a clean measurement
      }
      if (waits > 500) return false;
      bus->Handle(10);
    }
    if (record) {
      hop_us->push_back(std::chrono::duration<double, std::micro>(answered_at - first).count());
      close_us->push_back(std::chrono::duration<double, std::micro>(answered_at - close).count());
    }
    // The simulator's step: the answerer has this long before the next frame arrives.
    if (gap_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(gap_us));
    return true;
  };

  // The controller runs paper Table 6a's Find/Get with the real behaviors; the echo ignores it.
  auto send_hierarchy = [&](std::int64_t id) {
    hierarchy.Publish({}, dbhg::test::RealFindGet(id));
  };

  struct Side {
    const char* name;
    const char* key;  // the JSON prefix of its figures
    std::vector<std::string> args;
    bool controller;
    std::vector<double> hop_us, close_us;
    std::map<std::string, std::vector<double>> phases;  // per block, what the controller printed
    double scans_matched = 0, scans_rejected = 0;
    int exit_status = 0;
  };
  char self[4096] = {};
  if (readlink("/proc/self/exe", self, sizeof self - 1) <= 0) Bad("cannot find my own path");
  std::vector<Side> sides = {
      {"ubf_controller --lockstep --perceive-after-command",
       "lcm",
       {controller_path, "--lockstep", "--perceive-after-command", "--lcm-url", url},
       true,
       {},
       {},
       {},
       0,
       0,
       0},
      {"  ... --perceive-before-tick",
       "lcm_before_tick",
       {controller_path, "--lockstep", "--perceive-before-tick", "--lcm-url", url},
       true,
       {},
       {},
       {},
       0,
       0,
       0},
      {"bare echo", "lcm_echo", {self, "--echo", "--lcm-url", url}, false, {}, {}, {}, 0, 0, 0}};
  for (Side& side : sides) {
    if (rt) {
      if (side.controller) {
        side.args.insert(side.args.end(), {"--rt-priority", "50"});
      } else {
        side.args.emplace_back("--rt");
      }
    }
  }
  const std::string err_path = "/tmp/bench_lcm." + std::to_string(getpid()) + ".err";
  const int per_block = std::max(1, frames / blocks);
  for (int b = 0; b < blocks; ++b) {
    for (Side& side : sides) {
      {
        dbhg::process::Child child({side.args, side.controller ? err_path : ""});
        // Until it answers (it may still be starting), then a warm-up.
        if (!step(false, nullptr, nullptr)) {
          std::fprintf(stderr, "bench_lcm: %s never answered\n", side.name);
          return 1;
        }
        send_hierarchy(b + 1);
        for (int i = 0; i < 200; ++i) {
          if (!step(false, nullptr, nullptr)) return 1;
        }
        for (int i = 0; i < per_block; ++i) {
          if (!step(true, &side.hop_us, &side.close_us)) {
            std::fprintf(stderr, "bench_lcm: %s: frame %lld got no answer\n", side.name,
                         static_cast<long long>(k - 1));
            return 1;
          }
        }
        side.exit_status = child.Stop(2.0);
      }
      if (!side.controller) continue;
      // What the controller printed when it stopped: its phases, the scans it matched.
      std::ifstream err(err_path);
      std::string line;
      bool got_phases = false;
      while (std::getline(err, line)) {
        constexpr char kPhases[] = "ubf_controller: phases ";
        if (line.rfind(kPhases, 0) == 0) {
          got_phases = true;
          const auto phases = dbhg::json::Json::parse(line.substr(sizeof kPhases - 1));
          for (int i = 0; i <= dbhg::core::kPhaseCount; ++i) {
            const std::string name = i < dbhg::core::kPhaseCount
                                         ? dbhg::core::PhaseName(static_cast<dbhg::core::Phase>(i))
                                         : "total";
            for (const char* q : {"_p50_us", "_p99_us"}) {
              side.phases[name + q].push_back(phases.value(name + q, -1.0));
            }
          }
        }
        if (line.find("scans matched ") != std::string::npos) {
          side.scans_matched += Number(line, "scans matched ");
          side.scans_rejected += Number(line, "rejected ");
        }
      }
      std::remove(err_path.c_str());
      if (!got_phases) {
        std::fprintf(stderr, "bench_lcm: %s printed no phases (exit status %d)\n", side.name,
                     side.exit_status);
        return 1;
      }
    }
  }
  for (const Side& side : sides) {
    if (side.hop_us.size() < static_cast<std::size_t>(per_block * blocks) / 2) {
      std::fprintf(stderr, "bench_lcm: %s: too many republished frames (%zu clean of %d)\n",
                   side.name, side.hop_us.size(), per_block * blocks);
      return 1;
    }
  }
  std::printf(
      "%d blocks of %d frames each (7 sensor messages, 361 beams, then P2AT_FRAME; %ld us "
      "between a command and the next frame)%s\n",
      blocks, per_block, gap_us, rt ? ", every side SCHED_FIFO, memory locked" : "");
  for (const Side& side : sides) {
    std::printf(
        "  %-30s first sensor message -> P2AT_CMD p50 %7.1f us, p99 %7.1f us; "
        "P2AT_FRAME -> P2AT_CMD p50 %7.1f us, p99 %7.1f us (exit status %d)\n",
        side.name, Percentile(side.hop_us, 0.50), Percentile(side.hop_us, 0.99),
        Percentile(side.close_us, 0.50), Percentile(side.close_us, 0.99), side.exit_status);
    if (!side.controller) continue;
    std::printf("    per frame (median of the blocks), p50 / p99 us:");
    for (const auto& [name, values] : side.phases) {
      std::printf(" %s %.1f", name.c_str(), Median(values));
    }
    std::printf("\n    scans matched %.0f, rejected %.0f\n", side.scans_matched,
                side.scans_rejected);
  }
  const Side& controller = sides[0];
  const Side& before = sides[1];
  const Side& echo = sides[2];
  const double c99 = Percentile(controller.close_us, 0.99);
  const double b99 = Percentile(before.close_us, 0.99);
  const double e99 = Percentile(echo.close_us, 0.99);
  using dbhg::json::Rounded;
  // The medians too: on a loaded machine the p99s are the scheduler's.
  const double c50 = Percentile(controller.close_us, 0.50);
  const double b50 = Percentile(before.close_us, 0.50);
  const double e50 = Percentile(echo.close_us, 0.50);
  dbhg::json::Json json = {
      {"lcm_hop_p50_us", Rounded(Percentile(controller.hop_us, 0.50), 1)},
      {"lcm_hop_p99_us", Rounded(Percentile(controller.hop_us, 0.99), 1)},
      {"lcm_frame_to_cmd_p99_us", Rounded(c99, 1)},
      {"lcm_echo_p99_us", Rounded(e99, 1)},
      {"lcm_echo_hop_p99_us", Rounded(Percentile(echo.hop_us, 0.99), 1)},
      {"frame_to_cmd_over_echo", Rounded(c99 / e99, 2)},
      {"lcm_before_tick_frame_to_cmd_p99_us", Rounded(b99, 1)},
      {"frame_to_cmd_before_tick_over_echo", Rounded(b99 / e99, 2)},
      {"lcm_gap_us", gap_us},
      {"lcm_scan_match_fraction",
       Rounded(controller.scans_matched /
                   std::max(1.0, controller.scans_matched + controller.scans_rejected),
               3)},
      {"lcm_frame_to_cmd_p50_us", Rounded(c50, 1)},
      {"lcm_before_tick_frame_to_cmd_p50_us", Rounded(b50, 1)},
      {"lcm_echo_p50_us", Rounded(e50, 1)},
      {"frame_to_cmd_over_echo_p50", Rounded(c50 / e50, 2)},
      {"frame_to_cmd_before_tick_over_echo_p50", Rounded(b50 / e50, 2)}};
  for (const Side* side : {&controller, &before}) {
    for (const auto& [name, values] : side->phases) {
      json[std::string(side->key) + "_phase_" + name] = Rounded(Median(values), 2);
    }
  }
  std::printf("%s\n", dbhg::json::Dump(json).c_str());
  return 0;
}
