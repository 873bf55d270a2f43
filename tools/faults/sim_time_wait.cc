// dbhg_sim_time_wait: waits on the bus until the simulator's clock (P2AT_FRAME's header.utime)
// reaches a time, then prints the frame and exits. tools/faults uses it to kill a process of a
// lockstep run at a sim time. It only listens: it is no lockstep participant, so the frame at
// which the caller acts after it returns depends on wall timing (a few frames at most).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "common/cli.h"
#include "dbhg/frame_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/channels.h"

namespace {

constexpr char kAbout[] =
    "usage: dbhg_sim_time_wait --at-s T [--lcm-url URL] [--wall-timeout-s S] [--robot NAME]\n"
    "\n"
    "Exits 0 as soon as a P2AT_FRAME with header.utime >= T s arrives, printing\n"
    "'frame=K t_s=T'; exits 1 after S s of wall time without one (default 600).\n"
    "Exit: 0 reached, 1 timed out or bus failure, 2 bad input.";

}  // namespace

int main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "dbhg_sim_time_wait");  // --robot NAME (channels.h)
  double at_s = -1.0;
  double timeout_s = 600.0;
  std::string url;
  dbhg::cli::Program program("dbhg_sim_time_wait", kAbout);
  CLI::App& app = program.app();
  app.add_option("--at-s", at_s, "the sim time to wait for [s] (required)")
      ->check(dbhg::cli::Number(0.0, 1e9));
  app.add_option("--wall-timeout-s", timeout_s, "give up after S s of wall time (default 600)")
      ->check(dbhg::cli::Number(0.0, 1e9));
  program.AddLcmUrl(&url);
  program.AddRobot();
  if (auto rc = program.Parse(argc, argv)) return *rc;
  if (at_s < 0.0) program.Fail("--at-s is required");
  std::string error;
  auto bus = dbhg::bus::Bus::Open(url, &error);
  if (!bus) program.Fail("--lcm-url '" + url + "': " + error);
  const auto at_us = static_cast<std::int64_t>(at_s * 1e6);
  bool reached = false;
  dbhg::bus::Subscriber<dbhg::frame_t> sub(
      bus.get(), dbhg::bus::kChannelFrame, [&](const dbhg::frame_t& f) {
        if (reached || f.header.utime < at_us) return;
        reached = true;
        std::printf("frame=%lld t_s=%.3f\n", static_cast<long long>(f.header.frame),
                    static_cast<double>(f.header.utime) * 1e-6);
        std::fflush(stdout);
      });
  const auto start = std::chrono::steady_clock::now();
  while (!reached) {
    if (bus->Handle(50) < 0) {
      std::cerr << "dbhg_sim_time_wait: LCM handle failed\n";
      return 1;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        timeout_s) {
      std::cerr << "dbhg_sim_time_wait: no frame at " << at_s << " s within " << timeout_s
                << " s of wall time\n";
      return 1;
    }
  }
  return 0;
}
