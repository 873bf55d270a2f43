// The VFH add-on end to end, with no code change: the sequencer's own planner (sequencer/, as
// dbhg_sequencer runs it) plans the OPs with behaviors/lib.yaml alone and with
// behaviors/vfh.yaml added; the planned hierarchy goes through UBF_HIERARCHY (the sequencer's
// EncodeDispatch, the controller's DecodeHierarchy) into the real controller::Controller with
// the behaviors/ registry (test/behaviors/controller_loop.h), and drives the ODE simulator in
// closed loop, one tick per 100 ms frame, until the composite's completion (its net adds true,
// its net deletes false) holds in the controller's UBF_STATUS, as the executive's monitor reads
// it.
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
#include "sim_ode/simulator.h"
#include "sim_ode/world.h"
#include "test/behaviors/controller_loop.h"
#include "test/common/planned_hierarchy.h"

namespace dbhg::behaviors::test {
namespace {

using dbhg::test::PlanHierarchy;
using dbhg::test::PlannedHierarchy;

const std::string kBehaviors = DBHG_BEHAVIORS_DIR;
const std::string kWorlds = DBHG_WORLDS_DIR;
const std::string kPlans = DBHG_PLANS_DIR;

// Plans `op_name` of `op_file` with the libraries, as dbhg_plan and dbhg_sequencer do, and
// converts the hierarchy as it travels: sequencer -> UBF_HIERARCHY -> controller.
PlannedHierarchy PlanAndConvert(const std::vector<std::string>& libraries,
                                const std::string& op_file, const std::string& op_name,
                                const std::vector<core::DataSource>& without = {}) {
  try {
    return PlanHierarchy(libraries, op_file, op_name, 7, without);
  } catch (const std::exception& e) {
    FAIL(e.what());
  }
  return {};
}

struct RunResult {
  double done_s = -1.0;  ///< sim time when the composite's completion first held, or -1
  double error_m = 0.0;  ///< ground truth distance to (x, y) at the end
  double heading_error_rad = 0.0;
  int collisions = 0;
  int switches = 0;       ///< changes of the velocity winner
  double share_of = 0.0;  ///< fraction of ticks `watch` won the velocity
};

// Runs the planned hierarchy in `world` until its completion holds or timeout_s passes.
RunResult Run(const PlannedHierarchy& plan, const std::string& world, double x, double y,
              double theta, const char* watch, double timeout_s) {
  auto registry = std::make_unique<core::Registry>();
  REQUIRE(RegisterAll(registry.get()));
  ControllerLoop loop(registry.get());
  loop.Dispatch(plan.description);
  const core::HierarchyDescription& d = plan.description;
  // The completion terms as indices into the monitored conditions.
  std::vector<std::pair<int, bool>> completion;
  auto index_of = [&d](const std::string& name) {
    for (int i = 0; i < static_cast<int>(d.conditions.size()); ++i) {
      if (d.conditions[static_cast<std::size_t>(i)].name == name) return i;
    }
    return -1;
  };
  for (const auto& c : plan.plan.composite.adds) completion.emplace_back(index_of(c), true);
  for (const auto& c : plan.plan.composite.deletes) completion.emplace_back(index_of(c), false);
  REQUIRE(!completion.empty());
  for (const auto& [i, v] : completion) REQUIRE(i >= 0);
  int watch_node = -1;
  for (int i = 0; i < static_cast<int>(d.nodes.size()); ++i) {
    if (d.nodes[static_cast<std::size_t>(i)].name == watch) watch_node = i;
  }
  REQUIRE(watch_node >= 0);

  auto sim = std::make_unique<sim::Simulator>(sim::LoadWorld(world), sim::SimOptions{});
  RunResult out;
  int last_winner = -2;
  int ticks = 0;
  int watch_ticks = 0;
  while (sim->now_s() < timeout_s) {
    loop.Step(sim.get());
    REQUIRE(loop.status().hierarchy_id == plan.description.id);
    const int w = loop.winner(core::Control::kVelocity);
    if (w != last_winner) {
      ++out.switches;
      last_winner = w;
    }
    ++ticks;
    if (w == watch_node) ++watch_ticks;
    bool complete = true;
    for (const auto& [i, v] : completion) {
      complete &=
          loop.condition(i) == (v ? core::ConditionValue::kTrue : core::ConditionValue::kFalse);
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

// collect.yaml's Deliver places the held target (lead_m 0.42, docs/BEHAVIORS.md "Placing what it
// carries") at (5.5, -5.5) facing 0: the robot's centre ends 0.42 m west of it.
constexpr double kDeliverCentreX = 5.5 - 0.42;

TEST_CASE(
    "Deliver with the VFH add-on: planned, accepted by the controller, reaches (5.5, -5.5, 0)",
    "[sim][vfh]") {
  const PlannedHierarchy base =
      PlanAndConvert({kBehaviors + "/lib.yaml"}, kPlans + "/collect.yaml", "Deliver");
  const PlannedHierarchy with = PlanAndConvert({kBehaviors + "/lib.yaml", kBehaviors + "/vfh.yaml"},
                                               kPlans + "/collect.yaml", "Deliver");
  // The add-on changes the Deliver hierarchy: VFH joins it, at the avoidance task's rank, with
  // GOTO_XYT's goal as its params; without it there is no VFH.
  CHECK(std::find(base.plan.behaviors.begin(), base.plan.behaviors.end(), "VFH") ==
        base.plan.behaviors.end());
  REQUIRE(std::find(with.plan.behaviors.begin(), with.plan.behaviors.end(), "VFH") !=
          with.plan.behaviors.end());
  CHECK(with.plan.behaviors.size() == base.plan.behaviors.size() + 1);
  CHECK(NodeNamed(with.plan, "VFH").rank == 2);
  const RunResult r = Run(with, kWorlds + "/power.yaml", kDeliverCentreX, -5.5, 0.0, "VFH", 120.0);
  std::printf(
      "deliver with vfh: done at %.1f s sim, truth error %.3f m, heading error %.3f rad, "
      "collisions %d, "
      "velocity switches %d, VFH won %.0f %% of ticks\n",
      r.done_s, r.error_m, r.heading_error_rad, r.collisions, r.switches, 100.0 * r.share_of);
  CHECK(r.done_s > 0.0);
  CHECK(r.error_m < 0.3);             // odometry drift: VFH stops within 0.1 m by odometry
  CHECK(r.heading_error_rad < 0.25);  // the final turn to theta (desired-theta: 0.1 by odometry)
  CHECK(r.collisions == 0);
  CHECK(r.share_of > 0.5);  // VFH, not GoToXYT, drove the delivery
}

TEST_CASE("Deliver with the VFH add-on and the laser only", "[sim][vfh]") {
  const PlannedHierarchy with =
      PlanAndConvert({kBehaviors + "/lib.yaml", kBehaviors + "/vfh.yaml"}, kPlans + "/collect.yaml",
                     "Deliver", {core::DataSource::kSonar});
  const RunResult r = Run(with, kWorlds + "/power.yaml", kDeliverCentreX, -5.5, 0.0, "VFH", 120.0);
  std::printf(
      "deliver with vfh, laser only: done at %.1f s sim, truth error %.3f m, collisions %d, "
      "switches %d\n",
      r.done_s, r.error_m, r.collisions, r.switches);
  CHECK(r.done_s > 0.0);
  CHECK(r.error_m < 0.3);
  CHECK(r.collisions == 0);
}

TEST_CASE("Hallway to (5, 4) as planned: baseline see-saw, then VFH down the middle",
          "[sim][vfh]") {
  const std::string op = kBehaviors + "/../test/fixtures/sequencer/hallway_op.yaml";
  const PlannedHierarchy base = PlanAndConvert({kBehaviors + "/lib.yaml"}, op, "Hallway");
  const PlannedHierarchy with =
      PlanAndConvert({kBehaviors + "/lib.yaml", kBehaviors + "/vfh.yaml"}, op, "Hallway");
  const RunResult rb = Run(base, kWorlds + "/hallway.yaml", 5.0, 4.0, 0.0, "GoToXY", 120.0);
  const RunResult rv = Run(with, kWorlds + "/hallway.yaml", 5.0, 4.0, 0.0, "VFH", 120.0);
  std::printf("hallway planned baseline: %.1f s, truth error %.3f m, collisions %d, switches %d\n",
              rb.done_s, rb.error_m, rb.collisions, rb.switches);
  std::printf(
      "hallway planned vfh:      %.1f s, truth error %.3f m, collisions %d, switches %d, VFH won "
      "%.0f %%\n",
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
