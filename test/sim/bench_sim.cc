// bench_sim: how much faster than real time the simulator runs the power world, headless and in
// lockstep, with every device on. Each run steps 150 s (the paper's mission) under a
// sonar-reactive wander, builds every frame and encodes every message as p2at_sim does before
// publishing; the figure is the median of 5 runs. Prints one JSON object as its last line:
//   {"sim_realtime_factor": ...}
// Usage: bench_sim [--world W.yaml] [--runs N] [--seconds S] [--lcm-url URL]
// --lcm-url (or --publish) also sends laser, sonar and frame over LCM (inside tools/netns-run).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/json.h"
#include "lcmtypes/bus/bus.h"
#include "sim_ode/simulator.h"
#include "sim_ode/world.h"

namespace {

using dbhg::sim::FrameMessages;

struct Encoder {
  std::vector<std::uint8_t> buffer = std::vector<std::uint8_t>(65536);
  std::size_t bytes = 0;
  template <class T>
  void Add(bool present, const T& m) {
    if (!present) return;
    const int n = m.getEncodedSize();
    m.encode(buffer.data(), 0, n);
    bytes += static_cast<std::size_t>(n);
  }
  void All(const FrameMessages& m) {
    using F = dbhg::frame_t;
    Add(m.channels & F::HAS_ODOMETRY, m.odometry);
    Add(m.channels & F::HAS_SONAR, m.sonar);
    Add(m.channels & F::HAS_LASER, m.laser);
    Add(m.channels & F::HAS_BLOBS, m.blobs);
    Add(m.channels & F::HAS_GRIPPER, m.gripper);
    Add(m.channels & F::HAS_BUMPERS, m.bumpers);
    Add(m.channels & F::HAS_POWER, m.power);
    Add(m.channels & F::HAS_TRUTH, m.truth);
    Add(true, m.frame);
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string world_path = DBHG_WORLDS_DIR "/power.yaml";
  int runs = 5;
  double seconds = 150.0;
  std::string publish_url;
  dbhg::cli::Program program("bench_sim",
                             "usage: bench_sim [--world W.yaml] [--runs N] [--seconds S] "
                             "[--lcm-url URL]\n"
                             "Prints {\"sim_realtime_factor\": median} as its last line.");
  CLI::App& app = program.app();
  app.add_option("--world", world_path, "the world (default: power.yaml)");
  app.add_option("--runs", runs, "runs, the figure is their median (default 5)")
      ->check(dbhg::cli::Integer(1, 1000));
  app.add_option("--seconds", seconds, "simulated seconds per run (default 150)")
      ->check(dbhg::cli::Number(0.0, 1e6, /*lo_open=*/true));
  app.add_option("--lcm-url,--publish", publish_url,
                 "also publish every frame on this LCM URL (default: no bus)");
  if (auto rc = program.Parse(argc, argv)) return *rc;
  dbhg::sim::WorldSpec world;
  try {
    world = dbhg::sim::LoadWorld(world_path);
  } catch (const dbhg::sim::WorldError& e) {
    std::cerr << "bench_sim: " << e.what() << "\n";
    return 2;
  }
  world.initially_on.fill(true);  // all sensors on

  std::unique_ptr<dbhg::bus::Bus> bus;
  if (!publish_url.empty()) {
    std::string error;
    bus = dbhg::bus::Bus::Open(publish_url, &error);
    if (!bus) {
      std::cerr << "bench_sim: " << error << "\n";
      return 2;
    }
  }

  std::vector<double> factors;
  const int frames = static_cast<int>(seconds * 10.0 + 0.5);
  for (int run = 0; run < runs; ++run) {
    auto msgs = std::make_unique<FrameMessages>();
    Encoder enc;
    std::unique_ptr<dbhg::bus::Publisher<dbhg::laser_t>> laser_pub;
    std::unique_ptr<dbhg::bus::Publisher<dbhg::sonar_t>> sonar_pub;
    std::unique_ptr<dbhg::bus::Publisher<dbhg::frame_t>> frame_pub;
    if (bus) {
      laser_pub = std::make_unique<dbhg::bus::Publisher<dbhg::laser_t>>(bus.get(),
                                                                        dbhg::bus::kChannelLaser);
      sonar_pub = std::make_unique<dbhg::bus::Publisher<dbhg::sonar_t>>(bus.get(),
                                                                        dbhg::bus::kChannelSonar);
      frame_pub = std::make_unique<dbhg::bus::Publisher<dbhg::frame_t>>(bus.get(),
                                                                        dbhg::bus::kChannelFrame);
    }
    const auto start = std::chrono::steady_clock::now();
    dbhg::sim::SimOptions options;
    options.seed = static_cast<std::uint64_t>(run + 1);
    dbhg::sim::Simulator sim(world, options);
    sim.BuildFrame(true, msgs.get());
    enc.All(*msgs);
    int blobs_seen = 0;
    for (int k = 0; k < frames; ++k) {
      float front = 10.0F;
      for (int i = 2; i <= 5; ++i) front = std::min(front, msgs->sonar.range_m[i]);
      const float left =
          std::min({msgs->sonar.range_m[0], msgs->sonar.range_m[1], msgs->sonar.range_m[2]});
      const float right =
          std::min({msgs->sonar.range_m[5], msgs->sonar.range_m[6], msgs->sonar.range_m[7]});
      dbhg::cmd_t cmd{};
      cmd.header = msgs->frame.header;
      if (front < 0.8F) {
        cmd.rotation_velocity_rad_s = left >= right ? 0.8 : -0.8;
      } else {
        cmd.velocity_m_s = 0.4;
        cmd.rotation_velocity_rad_s =
            std::clamp(0.4 * static_cast<double>(left - right), -0.5, 0.5);
      }
      sim.SetCommand(cmd);
      sim.Step();
      sim.BuildFrame(true, msgs.get());
      enc.All(*msgs);
      blobs_seen += msgs->blobs.count;
      if (bus) {
        laser_pub->Publish(msgs->laser);
        sonar_pub->Publish(msgs->sonar);
        frame_pub->Publish(msgs->frame);
      }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double factor = sim.now_s() / wall;
    factors.push_back(factor);
    std::fprintf(stderr,
                 "bench_sim: run %d: %.1f s simulated in %.3f s wall: %.1fx real time "
                 "(%zu bytes encoded, path %.1f m, %d collisions, %d blobs seen)\n",
                 run + 1, sim.now_s(), wall, factor, enc.bytes, sim.path_length_m(),
                 sim.collisions(), blobs_seen);
  }
  std::sort(factors.begin(), factors.end());
  const double median = factors[factors.size() / 2];
  std::printf("%s\n",
              dbhg::json::Dump({{"sim_realtime_factor", dbhg::json::Rounded(median, 1)}}).c_str());
  return 0;
}
