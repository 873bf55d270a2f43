// bench_lcm: sensor message to command over one LCM hop each way, in the namespace (run it
// through tools/netns-run). Starts ubf_controller --lockstep, acts as the simulator: publishes
// every sensor channel of a frame at full capacity, closes it with P2AT_FRAME, and times until
// the P2AT_CMD answering that frame arrives. Prints one flat JSON object as its last line.
//   bench_lcm [--controller PATH] [--frames N] [--lcm-url URL] [--rt]
// --rt runs both sides SCHED_FIFO (the controller with --rt-priority), as on a robot.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <sched.h>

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

[[noreturn]] void Bad(const char* message) {
  std::fprintf(stderr, "bench_lcm: %s (see --help)\n", message);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string controller_path = DBHG_UBF_CONTROLLER;
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  int frames = 5000;
  bool rt = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::puts(
          "usage: bench_lcm [--controller PATH] [--frames N (>= 100, default 5000)] [--lcm-url "
          "URL]\n"
          "Run it inside tools/netns-run.");
      return 0;
    }
    if (a == "--rt") {
      rt = true;
      continue;
    }
    if (i + 1 >= argc) Bad("an option needs a value");
    if (a == "--controller") {
      controller_path = argv[++i];
    } else if (a == "--frames") {
      frames = std::atoi(argv[++i]);
      if (frames < 100) Bad("--frames must be >= 100");
    } else if (a == "--lcm-url") {
      url = argv[++i];
    } else {
      Bad("unknown option");
    }
  }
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
  std::vector<std::string> child_args = {controller_path, "--lockstep", "--lcm-url", url};
  if (rt) child_args.insert(child_args.end(), {"--rt-priority", "50"});
  dbhg::test::ChildProcess child(child_args);
  if (child.pid() <= 0) Bad("cannot start the controller");

  // One frame: publish, then wait for its command. @return frame-first-message and frame-close
  // to command, or negative on timeout.
  std::vector<double> hop_us, close_us;
  auto step = [&](std::int64_t k, bool record) {
    frame->Make(k);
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
    for (int waits = 0; answered != k; ++waits) {
      if (waits > 0 && waits % 20 == 0) {
        ++frame->frame.republished;
        frame_pub.Publish(frame->frame);  // lost datagram or not yet listening: republish
        record = false;                   // a republished frame is not a clean measurement
      }
      if (waits > 500) return false;
      bus->Handle(10);
    }
    if (record) {
      hop_us.push_back(std::chrono::duration<double, std::micro>(answered_at - first).count());
      close_us.push_back(std::chrono::duration<double, std::micro>(answered_at - close).count());
    }
    return true;
  };

  // Until the controller answers (it may still be starting), then a hierarchy of the one
  // behavior every build has, so that a real hierarchy ticks.
  std::int64_t k = 0;
  if (!step(k++, false)) {
    std::fprintf(stderr, "bench_lcm: the controller never answered\n");
    return 1;
  }
  {
    dbhg::core::HierarchyDescription d;
    d.id = 1;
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
  }
  for (int i = 0; i < 200; ++i) {
    if (!step(k++, false)) return 1;
  }
  hop_us.reserve(static_cast<std::size_t>(frames));
  close_us.reserve(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    if (!step(k++, true)) {
      std::fprintf(stderr, "bench_lcm: frame %lld got no answer\n", static_cast<long long>(k - 1));
      return 1;
    }
  }
  const int rc = child.Stop(std::chrono::milliseconds(2000));
  if (hop_us.size() < static_cast<std::size_t>(frames) / 2) {
    std::fprintf(stderr, "bench_lcm: too many republished frames (%zu clean of %d)\n",
                 hop_us.size(), frames);
    return 1;
  }
  const double p50 = Percentile(hop_us, 0.50), p99 = Percentile(hop_us, 0.99);
  const double c50 = Percentile(close_us, 0.50), c99 = Percentile(close_us, 0.99);
  std::printf(
      "%zu frames (7 sensor messages, 361 beams, then P2AT_FRAME) to ubf_controller --lockstep%s; "
      "controller exit status %d\n",
      hop_us.size(), rt ? " (both SCHED_FIFO)" : "", rc);
  std::printf("  first sensor message -> P2AT_CMD: p50 %.1f us, p99 %.1f us\n", p50, p99);
  std::printf("  P2AT_FRAME -> P2AT_CMD:            p50 %.1f us, p99 %.1f us\n", c50, c99);
  std::printf(
      "{\"lcm_hop_p50_us\":%.1f,\"lcm_hop_p99_us\":%.1f,\"lcm_frame_to_cmd_p99_us\":%.1f}\n", p50,
      p99, c99);
  return 0;
}
