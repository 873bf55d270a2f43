// The controller without a process: message conversion, AllStop, the swap, every rejection's
// status, the stale-data watchdog (sim time), and the node's lockstep protocol over memq://.

#include "core/controller/controller.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "core/controller/controller_node.h"
#include "core/controller/convert.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/limits.h"
#include "lcmtypes/bus/ubf_status.h"
#include "test/common/hierarchy_wire.h"
#include "test/core/describe.h"
#include "test/core/fake_behaviors.h"
#include "test/core/laser_scene.h"

namespace dbhg::test {
namespace {

using controller::Controller;
using controller::ControllerConfig;
using controller::Mode;
using S = dbhg::ubf_status_t;

constexpr int kV = 1, kW = 2;

core::Registry& Reg() {
  static core::Registry r = [] {
    core::Registry x;
    RegisterFakes(&x);
    return x;
  }();
  return r;
}

// root highest_activation { slow (vote 2), fast (vote 4, gated on x-above 1) }, needs odometry.
// On the heap: a description at the controller's capacities is about 1 MB, and ASan gives every
// temporary its own stack slot, so a test case holding several by value overflows the stack.
std::unique_ptr<core::HierarchyDescription> Desc(std::int64_t id) {
  auto d = std::make_unique<core::HierarchyDescription>();
  d->id = id;
  d->name.Assign("Test/OP");
  d->data_mask = core::Bit(core::DataSource::kOdometry);
  d->nodes.push(Arbiter("highest_activation", -1));
  d->nodes.push(Leaf(0, 1, {{"vote", 2}, {"v", 0.3}, {"w", 0.1}}, kV | kW));
  d->nodes.push(Leaf(0, 1, {{"vote", 4}, {"v", 0.6}}, kV | kW));
  d->conditions.push(Cond("x-above", {{"x", 1.0}}));
  d->nodes[2].gates.push({0, true});
  return d;
}

// Desc() that also needs the laser, which the stale-data watchdog then watches.
std::unique_ptr<core::HierarchyDescription> LaserDesc(std::int64_t id) {
  auto d = Desc(id);
  d->data_mask |= core::Bit(core::DataSource::kLaser);
  return d;
}

dbhg::odometry_t Odometry(std::int64_t utime, double x) {
  dbhg::odometry_t m{};
  m.header.utime = utime;
  m.x_m = x;
  m.motors_enabled = true;
  return m;
}

struct Out {
  Out() { bus::ReserveUbfStatus(&status); }  // as the controller's node does at configure time
  dbhg::cmd_t cmd{};
  dbhg::ubf_status_t status{};
};

TEST_CASE("convert: the laser scan carries cos/sin of every bearing, refreshed with the geometry",
          "[controller]") {
  core::State state;
  dbhg::laser_t m{};
  m.count = 181;
  m.angle_min_rad = -1.5F;
  m.angle_increment_rad = 3.0F / 180.0F;
  m.mount_yaw_rad = 0.1F;
  controller::Fill(m, 0, &state);
  for (int i : {0, 90, 180}) {
    const double b = static_cast<double>(state.laser.BearingRad(i));
    CHECK(state.laser.cos_bearing[i] == Approx(std::cos(b)).margin(1e-6));
    CHECK(state.laser.sin_bearing[i] == Approx(std::sin(b)).margin(1e-6));
  }
  CHECK(state.laser.BearingsCurrent());
  m.count = 361;  // the 0.5-degree mode
  m.angle_increment_rad = 3.0F / 360.0F;
  controller::Fill(m, 0, &state);
  const double last = static_cast<double>(state.laser.BearingRad(360));
  CHECK(state.laser.cos_bearing[360] == Approx(std::cos(last)).margin(1e-6));
  CHECK(state.laser.sin_bearing[360] == Approx(std::sin(last)).margin(1e-6));
}

TEST_CASE("controller: AllStop until a hierarchy arrives, then the swap at the next tick",
          "[controller]") {
  Controller c(&Reg(), ControllerConfig{Mode::kLockstep, 100'000, 500'000, {}});
  Out o;
  c.Tick(0, 0, 0, &o.cmd, &o.status);
  CHECK(o.status.state == S::STATE_ALL_STOP);
  CHECK(o.status.hierarchy_id == 0);
  CHECK(o.cmd.hierarchy_id == 0);
  CHECK(o.cmd.velocity_m_s == 0.0);
  CHECK(o.cmd.rotation_velocity_rad_s == 0.0);
  CHECK(o.status.node_count == 0);
  CHECK(o.status.winner[0] == -1);

  c.OnOdometry(Odometry(100'000, 0.0), 0);
  c.OnHierarchy({}, *Desc(5));
  CHECK(c.running_id() == 0);  // staged, not yet running
  c.Tick(100'000, 100'000, 1, &o.cmd, &o.status);
  CHECK(o.status.state == S::STATE_RUNNING);
  CHECK(o.status.hierarchy_id == 5);
  CHECK(o.cmd.hierarchy_id == 5);
  CHECK(bus::GetName(o.status.hierarchy_name) == "Test/OP");
  CHECK(o.status.hierarchies_accepted == 1);
  CHECK(o.cmd.velocity_m_s == 0.3);
  CHECK(o.cmd.rotation_velocity_rad_s == 0.1);
  CHECK(o.cmd.header.frame == 1);
  CHECK(o.cmd.header.utime == 100'000);
  CHECK(o.status.node_count == 3);
  CHECK(o.status.node_vote[1] == 2.0F);
  CHECK(o.status.node_vote[2] == 0.0F);
  CHECK(o.status.node_gate[1]);
  CHECK_FALSE(o.status.node_gate[2]);
  CHECK(o.status.winner[0] == 1);
  CHECK(o.status.winner[1] == 1);
  CHECK(o.status.winner[2] == -1);
  CHECK(o.status.condition_count == 1);
  CHECK(o.status.condition_value[0] == S::COND_FALSE);
  CHECK(o.status.data_mask == dbhg::ubf_hierarchy_t::DATA_ODOMETRY);

  c.OnOdometry(Odometry(200'000, 2.0), 0);
  c.Tick(200'000, 200'000, 2, &o.cmd, &o.status);
  CHECK(o.status.condition_value[0] == S::COND_TRUE);
  CHECK(o.status.node_gate[2]);
  CHECK(o.status.winner[0] == 2);
  CHECK(o.cmd.velocity_m_s == 0.6);
  CHECK(o.cmd.rotation_velocity_rad_s == 0.0);  // the winner's whole action: it sets no rotation
  CHECK(o.status.tick == 2);                    // 0-based: the third tick
  CHECK(o.status.tick_us_max >= o.status.tick_us_p50);

  SECTION("clear returns to AllStop at the next tick") {
    bus::HierarchyEnvelope clear;
    clear.clear = true;
    core::HierarchyDescription none;
    none.id = 6;
    c.OnHierarchy(clear, none);
    c.Tick(300'000, 300'000, 3, &o.cmd, &o.status);
    CHECK(o.status.state == S::STATE_ALL_STOP);
    CHECK(o.cmd.velocity_m_s == 0.0);
    CHECK(o.status.hierarchy_id == 0);
  }
}

TEST_CASE(
    "controller: in lockstep a hierarchy sent at frame k runs from frame k+1, also when "
    "it arrives before the tick of k",
    "[controller]") {
  // The controller ticks frame 7 only at its republication (it missed one of the frame's
  // datagrams), after the sequencer's hierarchy of frame 7 arrived: it still runs from frame 8,
  // as in every other run of the seed (CI failure of 17 Dec 2026, docs/CONTRACTS.md).
  Controller c(&Reg(), ControllerConfig{Mode::kLockstep, 100'000, 500'000, {}});
  Out o;
  // Frame k: its odometry, then its tick.
  auto frame = [&o](Controller* controller, std::int64_t k) {
    controller->OnOdometry(Odometry(k * 100'000, 0.0), 0);
    controller->Tick(k * 100'000, k * 100'000, k, &o.cmd, &o.status);
  };
  for (std::int64_t k = 1; k <= 6; ++k) frame(&c, k);
  bus::HierarchyEnvelope sent_at_7;
  sent_at_7.frame = 7;
  c.OnHierarchy(sent_at_7, *Desc(5));
  frame(&c, 7);
  CHECK(o.status.hierarchy_id == 0);
  frame(&c, 8);
  CHECK(o.status.hierarchy_id == 5);

  SECTION("one sent at frame k and received after the tick of k runs from k+1") {
    bus::HierarchyEnvelope sent_at_8;
    sent_at_8.frame = 8;
    c.OnHierarchy(sent_at_8, *Desc(6));
    frame(&c, 9);
    CHECK(o.status.hierarchy_id == 6);
  }
  SECTION("in real time a hierarchy runs from the next tick, whatever its frame") {
    Controller rt(&Reg(), ControllerConfig{Mode::kRealtime, 100'000, 500'000, {}});
    frame(&rt, 1);
    bus::HierarchyEnvelope e;
    e.frame = 2;
    rt.OnHierarchy(e, *Desc(7));
    frame(&rt, 2);
    CHECK(o.status.hierarchy_id == 7);
  }
}

TEST_CASE("controller: the derived pose-estimate and map are watched through the odometry",
          "[controller]") {
  // A hierarchy that declares only the derived data (docs/LIBRARY.md, "Derived data") stops
  // when the odometry they are made from goes silent, and reports them stale by their own bits.
  Controller c(&Reg(), ControllerConfig{Mode::kLockstep, 100'000, 500'000, {}});
  Out o;
  auto d = Desc(5);
  d->data_mask = core::Bit(core::DataSource::kPoseEstimate) | core::Bit(core::DataSource::kMap);
  c.OnHierarchy({}, *d);
  c.OnOdometry(Odometry(0, 0.0), 0);
  for (int k = 0; k <= 10; ++k) {
    const std::int64_t t = k * 100'000;
    if (k <= 2) c.OnOdometry(Odometry(t, 0.0), 0);  // silent after 0.2 s
    c.Tick(t, t, k, &o.cmd, &o.status);
    if (k <= 7) CHECK(o.status.state == S::STATE_RUNNING);  // age <= 0.5 s
  }
  CHECK(o.status.state == S::STATE_STALE_STOP);
  CHECK(o.status.stale_mask ==
        (dbhg::ubf_hierarchy_t::DATA_POSE_ESTIMATE | dbhg::ubf_hierarchy_t::DATA_MAP));
  CHECK(o.cmd.velocity_m_s == 0.0);
}

TEST_CASE("controller: stale needed data stops the robot within 3 ticks, in sim time",
          "[controller]") {
  Controller c(&Reg(), ControllerConfig{Mode::kLockstep, 100'000, 500'000, {}});
  Out o;
  c.OnHierarchy({}, *LaserDesc(5));
  dbhg::laser_t laser{};
  laser.count = 181;
  laser.header.utime = 0;
  c.OnLaser(laser, 0);
  // Odometry every frame; the laser goes silent after t = 0.
  int stopped_at = -1;
  for (int k = 0; k <= 12; ++k) {
    const std::int64_t t = k * 100'000;
    c.OnOdometry(Odometry(t, 0.0), 0);
    c.Tick(t, t, k, &o.cmd, &o.status);
    if (k <= 5) {  // age <= 0.5 s: not stale yet
      CHECK(o.status.state == S::STATE_RUNNING);
      CHECK_FALSE(o.cmd.stale_stop);
      CHECK(o.cmd.velocity_m_s == 0.3);
    }
    if (o.cmd.stale_stop && stopped_at < 0) stopped_at = k;
  }
  // The limit is crossed between frames 5 and 6: zero velocity from the first tick after.
  REQUIRE(stopped_at >= 6);
  CHECK(stopped_at - 5 <= 3);
  CHECK(o.status.state == S::STATE_STALE_STOP);
  CHECK(o.status.stale_mask == dbhg::ubf_hierarchy_t::DATA_LASER);
  CHECK(o.cmd.velocity_m_s == 0.0);
  CHECK(o.cmd.rotation_velocity_rad_s == 0.0);

  SECTION("fresh data recovers") {
    laser.header.utime = 1'300'000;
    c.OnLaser(laser, 0);
    c.OnOdometry(Odometry(1'300'000, 0.0), 0);
    c.Tick(1'300'000, 1'300'000, 13, &o.cmd, &o.status);
    CHECK(o.status.state == S::STATE_RUNNING);
    CHECK(o.cmd.velocity_m_s == 0.3);
  }
  SECTION("a device switched off on purpose does not trip it; a failed one does") {
    dbhg::power_t power{};
    power.count = dbhg::device_t::COUNT;
    for (int i = 0; i < power.count; ++i) {
      power.device[i] = static_cast<std::int8_t>(i);
      power.state[i] = dbhg::device_t::STATE_PUBLISHING;
    }
    power.state[dbhg::device_t::LASER] = dbhg::device_t::STATE_OFF;
    c.OnPower(power);
    c.OnOdometry(Odometry(1'300'000, 0.0), 0);
    c.Tick(1'300'000, 1'300'000, 13, &o.cmd, &o.status);
    CHECK(o.status.state == S::STATE_RUNNING);
    CHECK(o.status.off_mask == dbhg::ubf_hierarchy_t::DATA_LASER);
    CHECK(o.status.stale_mask == 0);
    CHECK(o.cmd.velocity_m_s == 0.3);
    power.state[dbhg::device_t::LASER] = dbhg::device_t::STATE_FAILED;
    c.OnPower(power);
    c.Tick(1'300'000, 1'300'000, 14, &o.cmd, &o.status);
    CHECK(o.status.state == S::STATE_STALE_STOP);
    CHECK(o.cmd.stale_stop);
  }
  SECTION("data the hierarchy does not need is not watched") {
    core::HierarchyDescription other = *Desc(6);  // odometry only
    c.OnHierarchy({}, other);
    c.OnOdometry(Odometry(1'300'000, 0.0), 0);
    c.Tick(1'300'000, 1'300'000, 13, &o.cmd, &o.status);
    CHECK(o.status.hierarchy_id == 6);
    CHECK(o.status.state == S::STATE_RUNNING);
  }
}

TEST_CASE(
    "controller: a laser repeating its scan while the robot moves counts as silent; "
    "standing still it does not",
    "[controller]") {
  Controller c(&Reg(), ControllerConfig{Mode::kLockstep, 100'000, 500'000, {}});
  Out o;
  c.OnHierarchy({}, *LaserDesc(5));
  dbhg::laser_t laser{};
  laser.count = 181;
  laser.range_max_m = 8.19F;
  laser.angle_increment_rad = 0.0174533F;
  for (int i = 0; i < laser.count; ++i) laser.range_m[i] = 2.0F + 0.01F * static_cast<float>(i);
  const auto frame = [&](int k, double x) {
    const std::int64_t t = k * 100'000;
    laser.header.utime = t;
    c.OnOdometry(Odometry(t, x), 0);
    c.OnLaser(laser, 0);
    c.Tick(t, t, k, &o.cmd, &o.status);
  };
  SECTION("moving: the repeats are old data, the watchdog stops the robot; a new scan resumes") {
    int stopped_at = -1;
    for (int k = 0; k <= 12; ++k) {
      frame(k, 0.1 * k);                          // 1 m/s along x, the same scan every frame
      if (k <= 5) CHECK_FALSE(o.cmd.stale_stop);  // the last real scan is 0.5 s old at most
      if (o.cmd.stale_stop && stopped_at < 0) stopped_at = k;
    }
    REQUIRE(stopped_at >= 6);
    CHECK(stopped_at - 5 <= 3);
    CHECK(o.status.state == S::STATE_STALE_STOP);
    CHECK(o.status.stale_mask == dbhg::ubf_hierarchy_t::DATA_LASER);
    CHECK(c.frozen_scan().frozen_runs() == 1);
    CHECK(c.frozen_scan().frozen_scans() == 12);
    laser.range_m[90] = 3.5F;  // the laser measures again
    frame(13, 1.3);
    CHECK(o.status.state == S::STATE_RUNNING);
    CHECK_FALSE(o.cmd.stale_stop);
  }
  SECTION("standing still: a repeated scan is what a noise-free scene gives, and is news") {
    for (int k = 0; k <= 12; ++k) frame(k, 0.0);
    CHECK(o.status.state == S::STATE_RUNNING);
    CHECK(c.frozen_scan().frozen_runs() == 0);
  }
  SECTION("a scan of maximum ranges only looks the same anywhere, and is news") {
    for (int i = 0; i < laser.count; ++i) laser.range_m[i] = laser.range_max_m;
    for (int k = 0; k <= 12; ++k) frame(k, 0.1 * k);
    CHECK(o.status.state == S::STATE_RUNNING);
    CHECK(c.frozen_scan().frozen_runs() == 0);
  }
}

// A ControllerNode on memq:// with a test-side publisher and a command listener on the same bus.
struct MemqRig {
  std::unique_ptr<controller::ControllerNode> node;
  std::unique_ptr<bus::Publisher<dbhg::frame_t>> frame_pub;
  std::unique_ptr<bus::Publisher<dbhg::odometry_t>> odom_pub;
  std::unique_ptr<bus::HierarchyPublisher> hier_pub;
  std::unique_ptr<bus::Publisher<dbhg::ubf_hierarchy_t>> raw_hier_pub;
  std::unique_ptr<bus::Subscriber<dbhg::cmd_t>> cmd_sub;
  std::unique_ptr<bus::Subscriber<dbhg::ubf_status_t>> status_sub;
  std::vector<dbhg::cmd_t> cmds;
  std::vector<dbhg::ubf_status_t> statuses;

  explicit MemqRig(Mode mode, std::int64_t period_us = 100'000) {
    std::string error;
    node = controller::ControllerNode::Create(
        "memq://", &Reg(), ControllerConfig{mode, period_us, 500'000, {}}, &error);
    REQUIRE(node != nullptr);
    bus::Bus* b = node->bus();
    frame_pub = std::make_unique<bus::Publisher<dbhg::frame_t>>(b, bus::kChannelFrame);
    odom_pub = std::make_unique<bus::Publisher<dbhg::odometry_t>>(b, bus::kChannelOdometry);
    hier_pub = std::make_unique<bus::HierarchyPublisher>(b, bus::kChannelHierarchy);
    raw_hier_pub =
        std::make_unique<bus::Publisher<dbhg::ubf_hierarchy_t>>(b, bus::kChannelHierarchy);
    cmd_sub = std::make_unique<bus::Subscriber<dbhg::cmd_t>>(
        b, bus::kChannelCmd, [this](const dbhg::cmd_t& m) { cmds.push_back(m); });
    status_sub = std::make_unique<bus::Subscriber<dbhg::ubf_status_t>>(
        b, bus::kChannelUbfStatus, [this](const dbhg::ubf_status_t& m) { statuses.push_back(m); });
  }
  void Drain() {
    while (node->HandleFor(0) > 0) {
    }
  }
  void Frame(std::int64_t k, int republished = 0) {
    dbhg::frame_t f{};
    f.header.utime = k * 100'000;
    f.header.frame = k;
    f.header.seq = k;
    f.period_us = 100'000;
    f.lockstep = true;
    f.republished = republished;
    f.channels = dbhg::frame_t::HAS_ODOMETRY;
    // The frame's odometry, stamped with the frame (the node ticks only on a complete frame).
    dbhg::odometry_t odometry = Odometry(k * 100'000, 0.0);
    odometry.header.frame = k;
    odometry.header.seq = k;
    odom_pub->Publish(odometry);
    frame_pub->Publish(f);
    Drain();
  }
};

TEST_CASE("node: lockstep ticks once per frame; a repeated frame gets the same command",
          "[controller]") {
  MemqRig rig(Mode::kLockstep);
  rig.hier_pub->Publish({}, *Desc(21));
  rig.Drain();
  rig.Frame(0);
  REQUIRE(rig.cmds.size() == 1);
  REQUIRE(rig.statuses.size() == 1);
  CHECK(rig.cmds[0].header.frame == 0);
  CHECK(rig.cmds[0].hierarchy_id == 21);
  CHECK(rig.cmds[0].velocity_m_s == 0.3);
  rig.Frame(1);
  REQUIRE(rig.cmds.size() == 2);
  CHECK(rig.cmds[1].header.frame == 1);
  CHECK(rig.cmds[1].header.utime == 100'000);
  CHECK(rig.node->controller().ticks() == 2);

  rig.Frame(1, 1);  // republication of frame 1
  REQUIRE(rig.cmds.size() == 3);
  CHECK(rig.node->controller().ticks() == 2);  // no tick
  CHECK(rig.node->repeated_frames() == 1);
  CHECK(rig.cmds[2].header.frame == 1);
  CHECK(rig.cmds[2].header.seq == rig.cmds[1].header.seq);  // the very same command
  CHECK(rig.statuses.size() == 2);                          // status only for ticks

  rig.Frame(2);
  CHECK(rig.node->controller().ticks() == 3);
  CHECK(rig.cmds.back().header.frame == 2);
  CHECK(rig.cmds.back().header.seq == rig.cmds[1].header.seq + 1);
}

TEST_CASE("node: a hierarchy over capacity on the bus is rejected with its reason",
          "[controller]") {
  MemqRig rig(Mode::kLockstep);
  dbhg::ubf_hierarchy_t big = test::ToLcm(*Desc(31));
  big.node_count = core::kMaxNodes + 1;
  big.nodes.resize(static_cast<std::size_t>(big.node_count), big.nodes.back());
  rig.raw_hier_pub->Publish(big);
  rig.Drain();
  rig.Frame(0);
  REQUIRE(rig.statuses.size() == 1);
  CHECK(rig.statuses[0].hierarchy_id == 0);
  CHECK(rig.statuses[0].last_rejected_id == 31);
  CHECK(rig.statuses[0].reject_reason == S::REJECT_CAPACITY);
  CHECK(rig.statuses[0].rejected_messages == 1);
  CHECK(bus::GetName(rig.statuses[0].reject_detail).find("node_count") != std::string_view::npos);
}

TEST_CASE("node: a sensor message that means nothing possible is dropped and counted in UBF_STATUS",
          "[controller]") {
  MemqRig rig(Mode::kLockstep);
  rig.odom_pub->Publish(Odometry(0, 1.5));
  dbhg::odometry_t nan = Odometry(0, std::numeric_limits<double>::quiet_NaN());
  dbhg::odometry_t fast = Odometry(0, 2.0);
  fast.velocity_m_s = 20.0;  // the P2AT tops out at 1.2 m/s
  for (int i = 0; i < 3; ++i) rig.odom_pub->Publish(nan);
  rig.odom_pub->Publish(fast);
  rig.Drain();
  CHECK(rig.node->controller().state().odometry.pose.x_m == 1.5);  // the valid one only

  dbhg::frame_t f{};
  f.header.seq = 0;
  f.period_us = 100'000;
  f.lockstep = true;
  rig.frame_pub->Publish(f);
  rig.Drain();
  REQUIRE(rig.statuses.size() == 1);
  const dbhg::ubf_status_t& s = rig.statuses[0];
  REQUIRE(s.input_reject_count == 2);
  CHECK(s.input_reject_key[0] == "P2AT_ODOMETRY: odometry_t position not finite or beyond 1 km");
  CHECK(s.input_reject_total[0] == 3);
  CHECK(s.input_reject_key[1] == "P2AT_ODOMETRY: odometry_t velocity not finite or beyond 5.4 m/s");
  CHECK(s.input_reject_total[1] == 1);
  CHECK(s.input_reject_other == 0);
  CHECK(s.rejected_messages == 4);
}

TEST_CASE("node: commands stay within the P2AT's maximum velocities", "[controller]") {
  MemqRig rig(Mode::kLockstep);
  core::HierarchyDescription d;
  d.id = 22;
  d.name.Assign("Test/Fast");
  d.data_mask = core::Bit(core::DataSource::kOdometry);
  d.nodes.push(Arbiter("highest_activation", -1));
  d.nodes.push(Leaf(0, 1, {{"vote", 2}, {"v", 5.0}, {"w", -9.0}}, kV | kW));
  rig.hier_pub->Publish({}, d);
  rig.Drain();
  rig.Frame(0);
  REQUIRE(rig.cmds.size() == 1);
  CHECK(rig.cmds[0].hierarchy_id == 22);
  CHECK(rig.cmds[0].velocity_m_s == bus::limits::kMaxVelocityMS);
  CHECK(rig.cmds[0].rotation_velocity_rad_s == -bus::limits::kMaxRotVelocityRadS);
  CHECK(bus::Check(rig.cmds[0]) == nullptr);  // so the simulator's input check keeps it
}

TEST_CASE("node: real time ticks on absolute deadlines, ignoring frames", "[controller]") {
  MemqRig rig(Mode::kRealtime, 10'000);
  rig.Frame(0);  // no tick in real time
  CHECK(rig.node->controller().ticks() == 0);
  std::atomic<bool> stop{false};
  const auto start = std::chrono::steady_clock::now();
  REQUIRE(rig.node->Run(stop, 10) == 0);
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  CHECK(rig.node->controller().ticks() == 10);
  // Never early: 10 periods of 10 ms, the first one full. (How late a loaded machine makes it is
  // a benchmark's figure, not a test's: no upper bound here.)
  CHECK(elapsed_ms >= 95.0);
  rig.Drain();
  CHECK(rig.cmds.size() == 10);
  CHECK(rig.cmds.back().header.frame == 0);  // the last frame seen
}

TEST_CASE(
    "controller: where the robot has been outlives the hierarchy, and the status shows the pose",
    "[controller]") {
  Controller c(&Reg(), ControllerConfig{Mode::kLockstep, 100'000, 500'000, {}});
  Out o;
  c.OnHierarchy({}, *Desc(5));
  std::int64_t t = 100'000;
  double last_x = 0.0;
  for (int i = 0; i <= 30; ++i, t += 100'000) {
    last_x = 0.1 * i;
    c.OnOdometry(Odometry(t, last_x), 0);
    c.Tick(t, t, t / 100'000, &o.cmd, &o.status);
  }
  REQUIRE(c.running_id() == 5);
  CHECK(c.state().visits.Visits(1.0, 0.0) >= 1);
  CHECK(c.state().visits.Visits(0.0, 2.0) == 0);
  const int visited = c.state().visits.VisitedCells();
  CHECK(visited >= 7 * 3);
  // The next OP's hierarchy, then the hierarchy cleared: the grid is the controller's, not the
  // hierarchy's.
  c.OnHierarchy({}, *Desc(6));
  c.Tick(t, t, t / 100'000, &o.cmd, &o.status);
  REQUIRE(c.running_id() == 6);
  CHECK(c.state().visits.VisitedCells() == visited);
  CHECK(c.state().visits.Visits(1.0, 0.0) >= 1);
  // No laser here: the pose the behaviors see is the odometry's, and the status carries it.
  CHECK(o.status.pose_x_m == Approx(last_x));
  CHECK(o.status.scan_matches == 0);
}

// Frame k of a drive through the room of test/core/laser_scene.h: odometry, sonar and a scan.
struct RoomFrames {
  std::vector<laser_scene::Segment> room = laser_scene::Room();
  std::vector<core::Pose2> path = laser_scene::Loop(1);
  std::vector<core::LaserData> scans = laser_scene::Scans(room, path);
  void Feed(Controller* c, int k) const {
    const std::int64_t t = k * 100'000;
    dbhg::odometry_t odometry = Odometry(t, 0.0);
    dbhg::laser_t laser{};
    laser.header.utime = t;
    laser_scene::DriveFrame(path, scans, k, &odometry, &laser);
    c->OnOdometry(odometry, 0);
    dbhg::sonar_t sonar{};
    sonar.header.utime = t;
    sonar.count = 2;
    sonar.max_range_m = 5.0F;
    sonar.pose_yaw_rad[1] = 1.57F;
    sonar.range_m[0] = 1.0F;
    sonar.range_m[1] = 2.0F;
    c->OnSonar(sonar, 0);
    c->OnLaser(laser, 0);
  }
};

TEST_CASE(
    "controller: in lockstep a frame's perception runs after its command and takes effect "
    "at the next frame's tick",
    "[controller]") {
  const RoomFrames frames;
  ControllerConfig after{Mode::kLockstep, 100'000, 500'000, {}};
  after.perceive_after_command = true;  // --perceive-after-command
  ControllerConfig before = after;
  before.perceive_after_command = false;
  auto explicit_calls = std::make_unique<Controller>(&Reg(), after);  // as ControllerNode does
  auto implicit = std::make_unique<Controller>(&Reg(), after);        // never calls Perceive()
  auto old_order = std::make_unique<Controller>(&Reg(), before);
  Out a, b, o;
  constexpr int kFrames = 40;
  for (int k = 0; k < kFrames; ++k) {
    frames.Feed(explicit_calls.get(), k);
    frames.Feed(implicit.get(), k);
    frames.Feed(old_order.get(), k);
    const std::int64_t t = k * 100'000;
    const int grid_before = explicit_calls->state().visits.VisitedCells();
    const std::int64_t matches_before = explicit_calls->laser_odometry().matches();
    explicit_calls->Tick(t, t, k, &a.cmd, &a.status);
    implicit->Tick(t, t, k, &b.cmd, &b.status);
    old_order->Tick(t, t, k, &o.cmd, &o.status);
    // The tick saw the perception of the frames before this one only.
    CHECK(explicit_calls->laser_odometry().matches() == matches_before);
    CHECK(a.status.scan_matches == matches_before);
    CHECK(explicit_calls->state().visits.VisitedCells() == grid_before);
    explicit_calls->Perceive();
    // The pose the tick used is the same in every order: odometry k corrected by scans < k.
    CHECK(a.status.pose_x_m == o.status.pose_x_m);
    CHECK(a.status.pose_theta_rad == o.status.pose_theta_rad);
    // Whether Perceive() is called or left to the next message, the same outputs.
    CHECK(a.status.pose_x_m == b.status.pose_x_m);
    CHECK(a.status.pose_y_m == b.status.pose_y_m);
    CHECK(a.status.pose_theta_rad == b.status.pose_theta_rad);
    CHECK(a.status.scan_matches == b.status.scan_matches);
    // Before the tick, the frame's own scan is already counted.
    CHECK(o.status.scan_matches == explicit_calls->laser_odometry().matches());
  }
  CHECK(explicit_calls->laser_odometry().matches() >= kFrames - 2);  // the room's scans match
  CHECK(explicit_calls->state().visits.VisitedCells() == old_order->state().visits.VisitedCells());
  CHECK(explicit_calls->laser_odometry().correction().x_m ==
        old_order->laser_odometry().correction().x_m);
}

TEST_CASE("node: every lockstep frame's phases are recorded; the status carries none of them",
          "[controller]") {
  MemqRig rig(Mode::kLockstep);
  rig.hier_pub->Publish({}, *Desc(41));
  rig.Drain();
  for (int k = 0; k < 3; ++k) rig.Frame(k);
  rig.Frame(2, 1);  // a republication: no tick, no frame recorded
  const core::PhaseProfile& p = rig.node->controller().phases();
  CHECK(p.frames() == 3);
  CHECK(p.histogram(core::Phase::kTick).max_ns() > 0);
  CHECK(p.histogram(core::Phase::kPublish).max_ns() > 0);
  CHECK(p.histogram(core::Phase::kSense).max_ns() > 0);
  REQUIRE(rig.statuses.size() == 3);
  for (int i = 0; i < S::PHASE_COUNT; ++i) {
    CHECK(rig.statuses.back().phase_us_p50[i] == 0.0F);
    CHECK(rig.statuses.back().phase_us_p99[i] == 0.0F);
  }
}

TEST_CASE("node: in real time the status reports each phase per frame", "[controller]") {
  MemqRig rig(Mode::kRealtime, 2'000);
  std::atomic<bool> stop{false};
  REQUIRE(rig.node->Run(stop, 5) == 0);
  CHECK(rig.node->controller().phases().frames() == 5);
  rig.Drain();
  REQUIRE(rig.statuses.size() == 5);
  // The last status reports the four frames before it: each spent time ticking and publishing.
  CHECK(rig.statuses.back().phase_us_p99[S::PHASE_TICK] > 0.0F);
  CHECK(rig.statuses.back().phase_us_p99[S::PHASE_PUBLISH] > 0.0F);
  CHECK(rig.statuses.back().phase_us_p50[S::PHASE_PERCEPTION] == 0.0F);  // nothing arrived
}

// --- chunked hierarchies (lcmtypes/bus/chunks.h) ---

// Desc() grown to `nodes` nodes: leaves under the root, every one named apart.
std::unique_ptr<core::HierarchyDescription> BigDesc(std::int64_t id, int nodes) {
  auto d = Desc(id);
  for (int i = static_cast<int>(d->nodes.size()); i < nodes; ++i) {
    core::NodeDescription n = Leaf(0, 1, {{"vote", 1}, {"v", 0.1}}, kV | kW);
    n.name.Assign(("leaf-with-a-long-name-" + std::to_string(i)).c_str());
    d->nodes.push(n);
  }
  return d;
}

std::vector<std::uint8_t> Encoded(const core::HierarchyDescription& d, std::int64_t frame) {
  bus::HierarchyEnvelope e;
  e.utime = frame * 100'000;
  e.frame = frame;
  e.seq = frame;
  std::string error;
  return bus::EncodeHierarchy(e, d, &error);
}

// The sequencer's transport side against a lockstep controller over a link that loses each
// chunk with probability `loss`: the chunks sent while acting on frame k reach the controller
// before its frame k+1; every `resend_frames` frames the missing ones go again (all of them,
// freshly encoded, when the status shows nothing of the transfer). @return frames until the
// status echoed the id (-1: not within `max_frames`); the chunk datagrams sent in `*sent`.
int ChunkedDispatch(MemqRig* rig, const core::HierarchyDescription& d, double loss, unsigned seed,
                    int resend_frames, int max_frames, int* sent) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution lost(loss);
  bus::ChunkSender sender;
  std::int64_t transfer = 0;
  std::int64_t chunk_seq = 0;
  *sent = 0;
  const std::int64_t first = rig->node->controller().ticks();
  for (int f = 0; f < max_frames; ++f) {
    const std::int64_t k = first + f;
    if (f % resend_frames == 0) {
      const bus::ChunkAck ack =
          rig->statuses.empty() ? bus::ChunkAck{} : bus::ReadChunkAck(rig->statuses.back());
      std::uint64_t send = sender.hierarchy_id() == d.id ? sender.Missing(ack) : 0;
      if (send == 0) {
        std::vector<std::uint8_t> bytes = Encoded(d, k);
        REQUIRE(sender.Prepare(d.id, ++transfer, bytes.data(), bytes.size(), nullptr) ==
                bus::ChunkSender::Route::kChunks);
        send = sender.all();
      }
      for (int i = 0; i < sender.count(); ++i) {
        if (((send >> i) & 1U) == 0) continue;
        const std::size_t n = sender.Encode(i, k * 100'000, chunk_seq++, k);
        ++*sent;
        if (!lost(rng)) rig->node->Inject(bus::kChannelHierarchyChunk, sender.chunk(), n);
      }
    }
    rig->Frame(k);
    if (!rig->statuses.empty() && rig->statuses.back().hierarchy_id == d.id) return f + 1;
  }
  return -1;
}

TEST_CASE("node: a 256-node hierarchy in chunks runs as the same hierarchy sent whole",
          "[controller][chunks]") {
  auto big = BigDesc(41, core::kMaxNodes);
  const std::vector<std::uint8_t> whole = Encoded(*big, 0);
  INFO("UBF_HIERARCHY " << whole.size() << " bytes");
  REQUIRE(!bus::FitsOneDatagram(whole.size()));
  REQUIRE(bus::ChunkCount(whole.size()) >= 5);

  // Sent whole while acting on frame 0: echoed after `frames_whole` frames.
  MemqRig plain(Mode::kLockstep);
  plain.node->Inject(bus::kChannelHierarchy, whole.data(), whole.size());
  int frames_whole = 0;
  while (frames_whole < 5 &&
         (plain.statuses.empty() || plain.statuses.back().hierarchy_id != big->id)) {
    plain.Frame(frames_whole++);
  }
  MemqRig rig(Mode::kLockstep);
  int sent = 0;
  CHECK(ChunkedDispatch(&rig, *big, 0.0, 1, 3, 5, &sent) == frames_whole);
  CHECK(sent == bus::ChunkCount(whole.size()));
  CHECK(rig.statuses.back().node_vote == plain.statuses.back().node_vote);
  const auto& s = rig.statuses.back();
  CHECK(s.state == S::STATE_RUNNING);
  CHECK(s.node_count == core::kMaxNodes);
  CHECK(s.chunk_hierarchy_id == 0);  // nothing being assembled any more
  CHECK(s.hierarchies_accepted == 1);
  CHECK(s.rejected_messages == 0);
}

TEST_CASE(
    "node: at 10 % loss per chunk a 256-node hierarchy gets through, resending only "
    "what the status names missing",
    "[controller][chunks][link]") {
  auto big = BigDesc(42, core::kMaxNodes);
  const int count = bus::ChunkCount(Encoded(*big, 0).size());
  int total_sent = 0;
  int worst = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    MemqRig rig(Mode::kLockstep);
    int sent = 0;
    const int frames = ChunkedDispatch(&rig, *big, 0.10, seed, 3, 60, &sent);
    INFO("seed " << seed << ": " << sent << " chunks sent");
    REQUIRE(frames > 0);
    CHECK(rig.statuses.back().node_count == core::kMaxNodes);
    worst = std::max(worst, frames);
    total_sent += sent;
  }
  // Whole resends would send `count` chunks per round; the missing ones are about a tenth.
  CHECK(total_sent < 20 * count * 13 / 10);
  CHECK(worst <= 12);
}

TEST_CASE("node: the status names the chunks missing; bad chunks are dropped and counted",
          "[controller][chunks]") {
  auto big = BigDesc(43, core::kMaxNodes);
  std::vector<std::uint8_t> bytes = Encoded(*big, 0);
  bus::ChunkSender sender;
  REQUIRE(sender.Prepare(43, 1, bytes.data(), bytes.size(), nullptr) ==
          bus::ChunkSender::Route::kChunks);
  MemqRig rig(Mode::kLockstep);
  rig.Frame(0);
  for (int i = 0; i < sender.count(); ++i) {
    if (i == 1 || i == 3) continue;  // lost
    const std::size_t n = sender.Encode(i, 0, i, 0);
    rig.node->Inject(bus::kChannelHierarchyChunk, sender.chunk(), n);
  }
  // Chunks that cannot be: an index out of range, a fingerprint of another type.
  bus::ChunkView c;
  std::size_t n = sender.Encode(0, 0, 99, 0);
  REQUIRE(bus::DecodeChunk(sender.chunk(), n, &c));
  std::vector<std::uint8_t> copy(c.data, c.data + c.size);
  c.data = copy.data();
  c.index = 70;
  std::vector<std::uint8_t> bad(bus::kMaxChunkBytes);
  n = bus::EncodeChunk(c, bad.data(), bad.size());
  rig.node->Inject(bus::kChannelHierarchyChunk, bad.data(), n);
  bad[0] ^= 1;
  rig.node->Inject(bus::kChannelHierarchyChunk, bad.data(), n);
  rig.Frame(1);
  const auto& s = rig.statuses.back();
  CHECK(s.hierarchy_id == 0);
  CHECK(s.chunk_hierarchy_id == 43);
  CHECK(s.chunk_transfer == 1);
  CHECK(s.chunk_missing == 0xa);
  CHECK(s.rejected_messages == 1);
  CHECK(s.undecodable_messages == 1);
  bool counted = false;
  for (int i = 0; i < s.input_reject_count; ++i) {
    counted = counted || s.input_reject_key[static_cast<std::size_t>(i)] ==
                             std::string("UBF_CHUNK: ") + bus::kReasonChunkShape;
  }
  CHECK(counted);
  // The two missing ones complete it.
  for (int i : {3, 1}) {
    n = sender.Encode(i, 100'000, 100 + i, 1);
    rig.node->Inject(bus::kChannelHierarchyChunk, sender.chunk(), n);
  }
  rig.Frame(2);
  rig.Frame(3);
  CHECK(rig.statuses.back().hierarchy_id == 43);
  CHECK(rig.statuses.back().chunk_hierarchy_id == 0);
}

TEST_CASE("node: with --key a chunked hierarchy is verified whole; an altered chunk is refused",
          "[controller][chunks][auth]") {
  char dir[] = "/tmp/dbhg_chunk_auth_XXXXXX";
  REQUIRE(mkdtemp(dir) != nullptr);
  const std::string key = std::string(dir) + "/key";
  std::ofstream(key) << "key 7 " << std::string(64, 'c') << "\n";
  chmod(key.c_str(), 0600);
  std::string error;
  auto node_session =
      bus::auth::Session::Open(key, "ubf_controller", bus::auth::CounterMode::kSequence, &error);
  auto seq_session =
      bus::auth::Session::Open(key, "dbhg_sequencer", bus::auth::CounterMode::kSequence, &error);
  REQUIRE((node_session && seq_session));
  bus::auth::Signer* signer = seq_session->MakeSigner();
  MemqRig rig(Mode::kLockstep);
  rig.node->Authenticate(node_session.get());
  auto send = [&](std::int64_t id, std::int64_t frame, bool alter) {
    std::vector<std::uint8_t> bytes = Encoded(*BigDesc(id, 200), frame);
    bus::ChunkSender sender;
    REQUIRE(sender.Prepare(id, frame, bytes.data(), bytes.size(), signer) ==
            bus::ChunkSender::Route::kChunks);
    for (int i = 0; i < sender.count(); ++i) {
      const std::size_t n = sender.Encode(i, frame * 100'000, i, frame);
      std::vector<std::uint8_t> chunk(sender.chunk(), sender.chunk() + n);
      if (alter && i == 1) chunk[n - 5] ^= 0x20;  // a byte of the hierarchy, not the header
      rig.node->Inject(bus::kChannelHierarchyChunk, chunk.data(), chunk.size());
    }
  };
  rig.Frame(0);
  send(50, 0, true);
  rig.Frame(1);
  rig.Frame(2);
  CHECK(rig.statuses.back().hierarchy_id == 0);
  const auto* v = node_session->FindVerifier(bus::kChannelHierarchy);
  REQUIRE(v != nullptr);
  CHECK(v->counters().bad_mac == 1);
  // The genuine transfer of the same id is not taken for one delivered already.
  send(50, 2, false);
  rig.Frame(3);
  rig.Frame(4);
  CHECK(rig.statuses.back().hierarchy_id == 50);
  CHECK(v->counters().accepted == 1);
  (void)std::system((std::string("rm -rf ") + dir).c_str());
}

}  // namespace
}  // namespace dbhg::test
