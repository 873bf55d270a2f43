// ubf_controller as a process over real LCM UDP in the namespace (run through tools/netns-run):
// command line, lockstep answers with a repeated frame, hierarchy echo and rejection in
// UBF_STATUS, the stale-data watchdog in sim time, and a clean exit on SIGTERM.

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "common/process.h"
#include "core/controller/convert.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/hierarchy_codec.h"

namespace dbhg::test {
namespace {

constexpr char kUrl[] = "udpm://239.255.76.67:7667?ttl=0";
using S = dbhg::ubf_status_t;

int ExitCode(const std::string& args) {
  const std::string command = std::string(DBHG_UBF_CONTROLLER) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Output(const std::string& args) {
  const std::string command = std::string(DBHG_UBF_CONTROLLER) + " " + args;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  std::string out;
  char buffer[256];
  while (pipe != nullptr && std::fgets(buffer, sizeof(buffer), pipe.get()) != nullptr)
    out += buffer;
  return out;
}

TEST_CASE("ubf_controller: --help, --list-behaviors, exit 2 on bad input", "[controller]") {
  CHECK(ExitCode("--help") == 0);
  CHECK(Output("--help").find("--lockstep") != std::string::npos);
  CHECK(Output("--list-behaviors").find("all_stop\n") != std::string::npos);
  CHECK(ExitCode("--period-ms 0") == 2);
  CHECK(ExitCode("--period-ms abc") == 2);
  CHECK(ExitCode("--stale-limit-s -1") == 2);
  CHECK(ExitCode("--stale-limit-s nan") == 2);
  CHECK(ExitCode("--lcm-url") == 2);
  CHECK(ExitCode("--lcm-url bogus://x") == 2);
  CHECK(ExitCode("--rt-priority 100") == 2);
  CHECK(ExitCode("--frobnicate") == 2);
}

struct Sim {
  std::unique_ptr<bus::Bus> b;
  std::unique_ptr<bus::Publisher<dbhg::frame_t>> frame;
  std::unique_ptr<bus::Publisher<dbhg::odometry_t>> odometry;
  std::unique_ptr<bus::HierarchyPublisher> hierarchy;
  std::unique_ptr<bus::Subscriber<dbhg::cmd_t>> cmd;
  std::unique_ptr<bus::Subscriber<dbhg::ubf_status_t>> status;
  std::vector<dbhg::cmd_t> cmds;
  std::vector<dbhg::ubf_status_t> statuses;

  Sim() {
    std::string error;
    b = bus::Bus::Open(kUrl, &error);
    REQUIRE(b != nullptr);
    frame = std::make_unique<bus::Publisher<dbhg::frame_t>>(b.get(), bus::kChannelFrame);
    odometry = std::make_unique<bus::Publisher<dbhg::odometry_t>>(b.get(), bus::kChannelOdometry);
    hierarchy = std::make_unique<bus::HierarchyPublisher>(b.get(), bus::kChannelHierarchy);
    cmd = std::make_unique<bus::Subscriber<dbhg::cmd_t>>(
        b.get(), bus::kChannelCmd, [this](const dbhg::cmd_t& m) { cmds.push_back(m); });
    status = std::make_unique<bus::Subscriber<dbhg::ubf_status_t>>(
        b.get(), bus::kChannelUbfStatus,
        [this](const dbhg::ubf_status_t& m) { statuses.push_back(m); });
  }
  // Publishes frame k (odometry, then P2AT_FRAME) until a command for it arrives (<= 5 s).
  bool Frame(std::int64_t k, int republished = 0) {
    const std::size_t before = cmds.size();
    for (int attempt = 0; attempt < 25; ++attempt) {
      dbhg::odometry_t o{};
      o.header.utime = k * 100'000;
      o.header.frame = k;
      o.motors_enabled = true;
      odometry->Publish(o);
      dbhg::frame_t f{};
      f.header.utime = k * 100'000;
      f.header.frame = k;
      f.period_us = 100'000;
      f.lockstep = true;
      f.republished = republished + attempt;
      f.channels = dbhg::frame_t::HAS_ODOMETRY;
      frame->Publish(f);
      for (int w = 0; w < 20; ++w) {
        b->Handle(10);
        for (std::size_t i = before; i < cmds.size(); ++i) {
          if (cmds[i].header.frame == k) return true;
        }
      }
    }
    return false;
  }
  void Settle() {
    while (b->Handle(30) > 0) {
    }
  }
};

std::unique_ptr<core::HierarchyDescription> AllStopHierarchy(std::int64_t id, const char* behavior,
                                                             std::int32_t data_mask) {
  auto p = std::make_unique<core::HierarchyDescription>();
  core::HierarchyDescription& d = *p;
  d.id = id;
  d.name.Assign("ProcessTest");
  d.data_mask = data_mask;
  core::NodeDescription root;
  root.kind = core::NodeKind::kArbiter;
  root.type.Assign("highest_activation");
  root.vote_max = 10;
  d.nodes.push(root);
  core::NodeDescription leaf;
  leaf.parent = 0;
  leaf.type.Assign(behavior);
  leaf.name.Assign("AllStop");
  leaf.vote_max = 10;
  leaf.controls = 3;
  d.nodes.push(leaf);
  return p;
}

TEST_CASE("ubf_controller: lockstep over UDP, hierarchies, watchdog, SIGTERM", "[controller]") {
  Sim sim;
  dbhg::process::Child controller({{DBHG_UBF_CONTROLLER, "--lockstep", "--lcm-url", kUrl}});
  REQUIRE(controller.pid() > 0);
  REQUIRE(sim.Frame(0));  // answers once it listens
  sim.Settle();
  const dbhg::cmd_t first = sim.cmds.back();
  CHECK(first.hierarchy_id == 0);  // AllStop
  CHECK(first.velocity_m_s == 0.0);
  CHECK(first.header.utime == 0);
  REQUIRE_FALSE(sim.statuses.empty());
  CHECK(sim.statuses.back().state == S::STATE_ALL_STOP);
  CHECK(sim.statuses.back().mode == S::MODE_LOCKSTEP);

  // A repeated frame: the same command (same seq), no new status.
  const std::size_t statuses = sim.statuses.size();
  const std::size_t cmds = sim.cmds.size();
  REQUIRE(sim.Frame(0, 1));
  sim.Settle();
  CHECK(sim.cmds.size() == cmds + 1);
  CHECK(sim.cmds.back().header.seq == first.header.seq);
  CHECK(sim.statuses.size() == statuses);

  // A hierarchy is echoed from the next tick on.
  sim.hierarchy->Publish({},
                         *AllStopHierarchy(41, "all_stop", dbhg::ubf_hierarchy_t::DATA_ODOMETRY));
  sim.Settle();
  REQUIRE(sim.Frame(1));
  sim.Settle();
  CHECK(sim.statuses.back().hierarchy_id == 41);
  CHECK(sim.statuses.back().state == S::STATE_RUNNING);
  CHECK(sim.statuses.back().node_count == 2);
  CHECK(sim.statuses.back().winner[0] == 1);
  CHECK(sim.cmds.back().hierarchy_id == 41);
  CHECK(sim.cmds.back().header.frame == 1);
  CHECK(sim.cmds.back().header.utime == 100'000);

  // An unknown behavior is rejected with its reason; 41 keeps running.
  sim.hierarchy->Publish({},
                         *AllStopHierarchy(42, "moonwalk", dbhg::ubf_hierarchy_t::DATA_ODOMETRY));
  sim.Settle();
  REQUIRE(sim.Frame(2));
  sim.Settle();
  CHECK(sim.statuses.back().hierarchy_id == 41);
  CHECK(sim.statuses.back().last_rejected_id == 42);
  CHECK(sim.statuses.back().reject_reason == S::REJECT_UNKNOWN_BEHAVIOR);
  CHECK(bus::GetName(sim.statuses.back().reject_detail).find("moonwalk") != std::string_view::npos);

  // A hierarchy needing the laser, which never comes: stale stop once 0.5 s of sim time pass.
  sim.hierarchy->Publish({}, *AllStopHierarchy(43, "all_stop", dbhg::ubf_hierarchy_t::DATA_LASER));
  sim.Settle();
  REQUIRE(sim.Frame(3));
  sim.Settle();
  CHECK(sim.statuses.back().hierarchy_id == 43);
  CHECK(sim.statuses.back().state == S::STATE_STALE_STOP);
  CHECK(sim.statuses.back().stale_mask == dbhg::ubf_hierarchy_t::DATA_LASER);
  CHECK(sim.cmds.back().stale_stop);

  CHECK(controller.Stop(3.0) == 0);
}

}  // namespace
}  // namespace dbhg::test
