// The VFH add-on end to end, with no code change: the sequencer's own planner (sequencer/, as
// dbhg_sequencer runs it) plans the OPs with behaviors/lib.yaml alone and with
// behaviors/vfh.yaml added; the planned hierarchy goes through UBF_HIERARCHY (the sequencer's
// EncodeDispatch, the controller's DecodeHierarchy) into core::HierarchyBuilder with the behaviors/
// registry, and drives the ODE simulator in closed loop, one tick per 100 ms frame, until the
// composite's completion (its net adds true, its net deletes false) holds, as the executive's
// monitor reads it.
//   - Deliver (tools/plans/collect.yaml) in the power world: VFH serves GOTO_XYT (x, y, theta
//     from that task) and AVOID_OBSTACLE_TARGET, reaches (5.5, -5.5, 0) without contact.
//   - Hallway (section 4.1, XY_LOCATION with AVOID_OBSTACLE_TARGET): the baseline GoToXY and the
//     avoiders, then with VFH, as the hallway experiment runs them.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "behaviors/registry.h"
#include "core/controller/convert.h"
#include "core/hierarchy.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sim_ode/simulator.h"
#include "sim_ode/world.h"

namespace dbhg::behaviors::test {
namespace {

const std::string kBehaviors = DBHG_BEHAVIORS_DIR;
const std::string kWorlds = DBHG_WORLDS_DIR;
const std::string kPlans = DBHG_PLANS_DIR;

struct Planned {
  sequencer::PlanResult result;
  core::HierarchyDescription description;
};

// Plans `op_name` of `op_file` with the libraries, as dbhg_plan and dbhg_sequencer do, and
// converts the hierarchy as it travels: sequencer -> UBF_HIERARCHY -> controller.
Planned PlanAndConvert(const std::vector<std::string>& libraries, const std::string& op_file,
                       const std::string& op_name, const std::vector<core::DataSource>& without = {}) {
  const sequencer::Library library = sequencer::LoadLibrary(libraries);
  const std::vector<sequencer::Op> ops = sequencer::LoadOps(op_file);
  const sequencer::Op* op = nullptr;
  for (const auto& o : ops) {
    if (o.name == op_name) op = &o;
  }
  REQUIRE(op != nullptr);
  Planned p;
  p.result = sequencer::PlanOp(library, *op, sequencer::OfflineContext(*op, without));
  INFO(op_name << ": " << sequencer::PlanResultToJson(p.result));
  REQUIRE(p.result.status == sequencer::PlanStatus::kOk);
  REQUIRE(p.result.validation.passed);
  sequencer::HierarchyDispatch dispatch;
  dispatch.hierarchy_id = 7;
  dispatch.name = op_name;
  dispatch.hierarchy = p.result.hierarchy;
  std::vector<std::uint8_t> bytes;
  std::string error;
  REQUIRE(sequencer::EncodeDispatch(dispatch, 0, 1, &bytes, &error));
  core::BuildError build_error;
  bus::HierarchyEnvelope envelope;
  const bus::DecodeStatus decoded =
      bus::DecodeHierarchy(bytes.data(), bytes.size(), &envelope, &p.description, &build_error);
  INFO(build_error.detail.c_str());
  REQUIRE(decoded == bus::DecodeStatus::kOk);
  return p;
}

struct RunResult {
  double done_s = -1.0;  ///< sim time when the composite's completion first held, or -1
  double error_m = 0.0;  ///< ground truth distance to (x, y) at the end
  double heading_error_rad = 0.0;
  int collisions = 0;
  int switches = 0;      ///< changes of the velocity winner
  double share_of = 0.0;  ///< fraction of ticks `watch` won the velocity
};

// Runs the planned hierarchy in `world` until its completion holds or timeout_s passes.
RunResult Run(const Planned& plan, const std::string& world, double x, double y, double theta,
              const char* watch, double timeout_s) {
  core::Registry registry;
  REQUIRE(RegisterAll(&registry));
  core::HierarchyBuilder builder(&registry);
  auto slot = std::make_unique<core::HierarchySlot<>>();
  core::BuildError error;
  const bool built = builder.Build(plan.description, slot->hierarchy(), &error);
  INFO("the controller rejected the planned hierarchy: " << error.detail.c_str());
  REQUIRE(built);
  core::Hierarchy* h = slot->hierarchy();
  h->Reset();
  // The completion terms as indices into the monitored conditions.
  std::vector<std::pair<int, bool>> completion;
  auto index_of = [h](const std::string& name) {
    for (int i = 0; i < h->conditions().size(); ++i) {
      if (h->conditions()[i].name == name) return i;
    }
    return -1;
  };
  for (const auto& c : plan.result.composite.adds) completion.emplace_back(index_of(c), true);
  for (const auto& c : plan.result.composite.deletes) completion.emplace_back(index_of(c), false);
  REQUIRE(!completion.empty());
  for (const auto& [i, v] : completion) REQUIRE(i >= 0);
  int watch_node = -1;
  for (int i = 0; i < h->node_count(); ++i) {
    if (plan.description.nodes[static_cast<std::size_t>(i)].name == watch) watch_node = i;
  }
  REQUIRE(watch_node >= 0);

  auto sim = std::make_unique<sim::Simulator>(sim::LoadWorld(world), sim::SimOptions{});
  auto state = std::make_unique<core::State>();
  RunResult out;
  int last_winner = -2;
  int ticks = 0;
  int watch_ticks = 0;
  while (sim->now_s() < timeout_s) {
    sim::FrameMessages m;
    sim->BuildFrame(true, &m);
    const std::int64_t t = m.frame.header.utime;
    state->now_us = t;
    ++state->tick;
    if (m.channels & dbhg::frame_t::HAS_ODOMETRY) controller::Fill(m.odometry, t, state.get());
    if (m.channels & dbhg::frame_t::HAS_SONAR) controller::Fill(m.sonar, t, state.get());
    if (m.channels & dbhg::frame_t::HAS_LASER) controller::Fill(m.laser, t, state.get());
    if (m.channels & dbhg::frame_t::HAS_BLOBS) controller::Fill(m.blobs, t, state.get());
    if (m.channels & dbhg::frame_t::HAS_GRIPPER) controller::Fill(m.gripper, t, state.get());
    if (m.channels & dbhg::frame_t::HAS_BUMPERS) controller::Fill(m.bumpers, t, state.get());
    core::Action a;
    h->Tick(*state, &a);
    dbhg::cmd_t cmd{};
    cmd.header = m.frame.header;
    cmd.velocity_m_s = a.Has(core::Control::kVelocity) ? a.velocity_m_s() : 0.0;
    cmd.rotation_velocity_rad_s = a.Has(core::Control::kRotationVelocity) ? a.rotation_velocity_rad_s() : 0.0;
    sim->SetCommand(cmd);
    sim->Step();
    const int w = h->winners()[static_cast<int>(core::Control::kVelocity)];
    if (w != last_winner) {
      ++out.switches;
      last_winner = w;
    }
    ++ticks;
    if (w == watch_node) ++watch_ticks;
    bool complete = true;
    for (const auto& [i, v] : completion) {
      complete &= h->conditions().value(i) == (v ? core::ConditionValue::kTrue : core::ConditionValue::kFalse);
    }
    if (complete) {
      out.done_s = sim->now_s();
      break;
    }
  }
  const sim::Pose2 p = sim->truth_pose();
  out.error_m = std::hypot(p.x_m - x, p.y_m - y);
  out.heading_error_rad = std::abs(std::remainder(p.theta_rad - theta, 2.0 * M_PI));
  out.collisions = sim->collisions();
  out.share_of = ticks > 0 ? static_cast<double>(watch_ticks) / ticks : 0.0;
  return out;
}

const core::NodeDescription& NodeNamed(const sequencer::PlanResult& r, const std::string& name) {
  for (const auto& n : r.hierarchy.nodes) {
    if (n.name == name) return n;
  }
  FAIL("no node " << name);
  return r.hierarchy.nodes[0];
}

TEST_CASE("Deliver with the VFH add-on: planned, accepted by the controller, reaches (5.5, -5.5, 0)", "[sim][vfh]") {
  const Planned base = PlanAndConvert({kBehaviors + "/lib.yaml"}, kPlans + "/collect.yaml", "Deliver");
  const Planned with = PlanAndConvert({kBehaviors + "/lib.yaml", kBehaviors + "/vfh.yaml"},
                                      kPlans + "/collect.yaml", "Deliver");
  // The add-on changes the Deliver hierarchy: VFH joins it, at the avoidance task's rank, with
  // GOTO_XYT's goal as its params; without it there is no VFH.
  CHECK(std::find(base.result.behaviors.begin(), base.result.behaviors.end(), "VFH") == base.result.behaviors.end());
  REQUIRE(std::find(with.result.behaviors.begin(), with.result.behaviors.end(), "VFH") != with.result.behaviors.end());
  CHECK(with.result.behaviors.size() == base.result.behaviors.size() + 1);
  CHECK(NodeNamed(with.result, "VFH").rank == 2);
  const RunResult r = Run(with, kWorlds + "/power.yaml", 5.5, -5.5, 0.0, "VFH", 120.0);
  std::printf("deliver with vfh: done at %.1f s sim, truth error %.3f m, heading error %.3f rad, collisions %d, "
              "velocity switches %d, VFH won %.0f %% of ticks\n",
              r.done_s, r.error_m, r.heading_error_rad, r.collisions, r.switches, 100.0 * r.share_of);
  CHECK(r.done_s > 0.0);
  CHECK(r.error_m < 0.3);             // odometry drift: VFH stops within 0.1 m by odometry
  CHECK(r.heading_error_rad < 0.25);  // the final turn to theta (desired-theta: 0.1 by odometry)
  CHECK(r.collisions == 0);
  CHECK(r.share_of > 0.5);  // VFH, not GoToXYT, drove the delivery
}

TEST_CASE("Deliver with the VFH add-on and the laser only", "[sim][vfh]") {
  const Planned with = PlanAndConvert({kBehaviors + "/lib.yaml", kBehaviors + "/vfh.yaml"},
                                      kPlans + "/collect.yaml", "Deliver", {core::DataSource::kSonar});
  const RunResult r = Run(with, kWorlds + "/power.yaml", 5.5, -5.5, 0.0, "VFH", 120.0);
  std::printf("deliver with vfh, laser only: done at %.1f s sim, truth error %.3f m, collisions %d, switches %d\n",
              r.done_s, r.error_m, r.collisions, r.switches);
  CHECK(r.done_s > 0.0);
  CHECK(r.error_m < 0.3);
  CHECK(r.collisions == 0);
}

TEST_CASE("Hallway to (5, 4) as planned: baseline see-saw, then VFH down the middle", "[sim][vfh]") {
  const std::string op = kBehaviors + "/../test/fixtures/sequencer/hallway_op.yaml";
  const Planned base = PlanAndConvert({kBehaviors + "/lib.yaml"}, op, "Hallway");
  const Planned with = PlanAndConvert({kBehaviors + "/lib.yaml", kBehaviors + "/vfh.yaml"}, op, "Hallway");
  const RunResult rb = Run(base, kWorlds + "/hallway.yaml", 5.0, 4.0, 0.0, "GoToXY", 120.0);
  const RunResult rv = Run(with, kWorlds + "/hallway.yaml", 5.0, 4.0, 0.0, "VFH", 120.0);
  std::printf("hallway planned baseline: %.1f s, truth error %.3f m, collisions %d, switches %d\n", rb.done_s,
              rb.error_m, rb.collisions, rb.switches);
  std::printf("hallway planned vfh:      %.1f s, truth error %.3f m, collisions %d, switches %d, VFH won %.0f %%\n",
              rv.done_s, rv.error_m, rv.collisions, rv.switches, 100.0 * rv.share_of);
  CHECK(rb.done_s > 0.0);
  CHECK(rb.collisions == 0);
  CHECK(rv.done_s > 0.0);
  CHECK(rv.error_m < 0.3);
  CHECK(rv.collisions == 0);
  CHECK(rv.done_s < rb.done_s);
  CHECK(rv.switches < rb.switches);
  CHECK(rv.share_of > 0.9);
}

}  // namespace
}  // namespace dbhg::behaviors::test
