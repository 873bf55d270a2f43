// bench_lcm: sensor message to command over one LCM hop each way, in the namespace (run it
// through tools/netns-run). Acts as the simulator: publishes every sensor channel of a frame at
// full capacity, closes it with P2AT_FRAME, and times until the P2AT_CMD answering that frame
// arrives, from two answerers in one run, in alternating blocks of frames so that both see the
// same machine: ubf_controller --lockstep, and a bare echo (this binary with --echo: it
// receives the same messages on the same channels and answers each P2AT_FRAME with a cmd_t,
// decoding nothing and ticking nothing), the limit LCM itself sets. Prints one flat JSON object
// as its last line, with the ratio frame_to_cmd_over_echo of the two p99s.
//   bench_lcm [--controller PATH] [--frames N] [--blocks B] [--lcm-url URL] [--rt]
// --rt runs both sides SCHED_FIFO (the answerer with its priority), as on a robot.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <csignal>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <sched.h>
#include <unistd.h>

#include "common/cli.h"
#include "core/controller/convert.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "test/core/child_process.h"
#include "test/core/sensor_script.h"

namespace {

using Clock = std::chrono::steady_clock;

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
  for (const char* c : {dbhg::bus::kChannelOdometry, dbhg::bus::kChannelSonar,
                        dbhg::bus::kChannelLaser, dbhg::bus::kChannelBlobs,
                        dbhg::bus::kChannelGripper, dbhg::bus::kChannelBumpers,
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
        if (n > 0) lcm_publish(e->lcm, dbhg::bus::kChannelCmd, e->buffer.data(), static_cast<unsigned>(n));
      },
      &echo);
  if (rt) {
    sched_param param{};
    param.sched_priority = 50;
    if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) return 1;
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
  bool rt = false;
  bool echo_mode = false;
  dbhg::cli::Program program(
      "bench_lcm",
      "usage: bench_lcm [--controller PATH] [--frames N] [--blocks B] [--lcm-url URL] [--rt]\n"
      "Times sensor frame to P2AT_CMD from ubf_controller --lockstep and from a bare echo,\n"
      "in B alternating blocks each. Run it inside tools/netns-run.");
  CLI::App& app = program.app();
  app.add_option("--controller", controller_path, "the ubf_controller to time");
  app.add_option("--frames", frames, "frames per block (>= 100, default 5000)")
      ->check(dbhg::cli::Integer(100, 1'000'000'000));
  app.add_option("--blocks", blocks, "alternating blocks (1..100, default 5)")
      ->check(dbhg::cli::Integer(1, 100));
  program.AddLcmUrl(&url);
  app.add_flag("--rt", rt, "run SCHED_FIFO (needs CAP_SYS_NICE)");
  app.add_flag("--echo", echo_mode, "be the bare echo (the benchmark starts itself so)")
      ->group("");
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
  std::int64_t answered = -1;
  Clock::time_point answered_at;
  dbhg::bus::Publisher<dbhg::odometry_t> odometry(bus.get(), dbhg::bus::kChannelOdometry);
  dbhg::bus::Publisher<dbhg::sonar_t> sonar(bus.get(), dbhg::bus::kChannelSonar);
  dbhg::bus::Publisher<dbhg::laser_t> laser(bus.get(), dbhg::bus::kChannelLaser);
  dbhg::bus::Publisher<dbhg::blobs_t> blobs(bus.get(), dbhg::bus::kChannelBlobs);
  dbhg::bus::Publisher<dbhg::gripper_t> gripper(bus.get(), dbhg::bus::kChannelGripper);
  dbhg::bus::Publisher<dbhg::bumpers_t> bumpers(bus.get(), dbhg::bus::kChannelBumpers);
  dbhg::bus::Publisher<dbhg::power_t> power(bus.get(), dbhg::bus::kChannelPower);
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
    const std::int64_t this_frame = k++;
    const Clock::time_point first = Clock::now();
    odometry.Publish(frame->odometry);
    sonar.Publish(frame->sonar);
    laser.Publish(frame->laser);
    blobs.Publish(frame->blobs);
    gripper.Publish(frame->gripper);
    bumpers.Publish(frame->bumpers);
    power.Publish(frame->power);
    const Clock::time_point close = Clock::now();
    frame_pub.Publish(frame->frame);
    for (int waits = 0; answered != this_frame; ++waits) {
      if (waits > 0 && waits % 20 == 0) {
        ++frame->frame.republished;
        frame_pub.Publish(frame->frame);  // lost datagram or not yet listening: republish
        record = false;                   // a republished frame is not a clean measurement
      }
      if (waits > 500) return false;
      bus->Handle(10);
    }
    if (record) {
      hop_us->push_back(std::chrono::duration<double, std::micro>(answered_at - first).count());
      close_us->push_back(std::chrono::duration<double, std::micro>(answered_at - close).count());
    }
    return true;
  };

  // The controller runs a hierarchy of the one behavior every build has, so that a real
  // hierarchy ticks; the echo ignores it.
  auto send_hierarchy = [&](std::int64_t id) {
    dbhg::core::HierarchyDescription d;
    d.id = id;
    d.name.Assign("bench");
    d.data_mask = dbhg::core::Bit(dbhg::core::DataSource::kOdometry);
    dbhg::core::NodeDescription root;
    root.kind = dbhg::core::NodeKind::kArbiter;
    root.type.Assign("highest_activation");
    root.vote_max = 10;
    d.nodes.push(root);
    dbhg::core::NodeDescription leaf;
    leaf.parent = 0;
    leaf.type.Assign("all_stop");
    leaf.name.Assign("AllStop");
    leaf.vote_min = 0;
    leaf.vote_max = 10;
    leaf.controls = 3;
    d.nodes.push(leaf);
    hierarchy.Publish({}, d);
  };

  struct Side {
    const char* name;
    std::vector<std::string> args;
    std::vector<double> hop_us, close_us;
    int exit_status = 0;
  };
  char self[4096] = {};
  if (readlink("/proc/self/exe", self, sizeof self - 1) <= 0) Bad("cannot find my own path");
  Side controller{"ubf_controller --lockstep", {controller_path, "--lockstep", "--lcm-url", url},
                  {}, {}, 0};
  if (rt) controller.args.insert(controller.args.end(), {"--rt-priority", "50"});
  Side echo{"bare echo", {self, "--echo", "--lcm-url", url}, {}, {}, 0};
  if (rt) echo.args.emplace_back("--rt");
  const int per_block = std::max(1, frames / blocks);
  for (int b = 0; b < blocks; ++b) {
    for (Side* side : {&controller, &echo}) {
      dbhg::test::ChildProcess child(side->args);
      if (child.pid() <= 0) Bad("cannot start a child");
      // Until it answers (it may still be starting), then a warm-up.
      if (!step(false, nullptr, nullptr)) {
        std::fprintf(stderr, "bench_lcm: %s never answered\n", side->name);
        return 1;
      }
      send_hierarchy(b + 1);
      for (int i = 0; i < 200; ++i) {
        if (!step(false, nullptr, nullptr)) return 1;
      }
      for (int i = 0; i < per_block; ++i) {
        if (!step(true, &side->hop_us, &side->close_us)) {
          std::fprintf(stderr, "bench_lcm: %s: frame %lld got no answer\n", side->name,
                       static_cast<long long>(k - 1));
          return 1;
        }
      }
      side->exit_status = child.Stop(std::chrono::milliseconds(2000));
    }
  }
  for (const Side* side : {&controller, &echo}) {
    if (side->hop_us.size() < static_cast<std::size_t>(per_block * blocks) / 2) {
      std::fprintf(stderr, "bench_lcm: %s: too many republished frames (%zu clean of %d)\n",
                   side->name, side->hop_us.size(), per_block * blocks);
      return 1;
    }
  }
  std::printf("%d blocks of %d frames each (7 sensor messages, 361 beams, then P2AT_FRAME)%s\n",
              blocks, per_block, rt ? ", both sides SCHED_FIFO" : "");
  for (const Side* side : {&controller, &echo}) {
    std::printf("  %-26s first sensor message -> P2AT_CMD p50 %7.1f us, p99 %7.1f us; "
                "P2AT_FRAME -> P2AT_CMD p50 %7.1f us, p99 %7.1f us (exit status %d)\n",
                side->name, Percentile(side->hop_us, 0.50), Percentile(side->hop_us, 0.99),
                Percentile(side->close_us, 0.50), Percentile(side->close_us, 0.99),
                side->exit_status);
  }
  const double c99 = Percentile(controller.close_us, 0.99);
  const double e99 = Percentile(echo.close_us, 0.99);
  std::printf(
      "{\"lcm_hop_p50_us\":%.1f,\"lcm_hop_p99_us\":%.1f,\"lcm_frame_to_cmd_p99_us\":%.1f,"
      "\"lcm_echo_p99_us\":%.1f,\"lcm_echo_hop_p99_us\":%.1f,\"frame_to_cmd_over_echo\":%.2f}\n",
      Percentile(controller.hop_us, 0.50), Percentile(controller.hop_us, 0.99), c99, e99,
      Percentile(echo.hop_us, 0.99), c99 / e99);
  return 0;
}
