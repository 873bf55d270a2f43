// The collection of one target as ONE OP (tools/plans/collect_one.yaml, issue 13) in closed loop:
// the sequencer's own planner plans it with behaviors/lib.yaml, the hierarchy travels as
// UBF_HIERARCHY into the real controller::Controller (test/behaviors/controller_loop.h), which
// drives the ODE simulator in the power world, one tick per 100 ms frame. The sequence steps are
// watched as the executive's monitor does (each latched when the controller's status shows it, in
// order). Asserted: the steps complete in order, each step's behaviors act only once the steps
// before are done (the gates open in order: the explorers stop when the target is held, GoToXYT
// drives only then, Release acts only at the goal pose), and the first target ends in the bin.

#include <catch2/catch.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "behaviors/registry.h"
#include "dbhg/truth_t.hpp"
#include "sim_ode/simulator.h"
#include "sim_ode/world.h"
#include "test/behaviors/controller_loop.h"
#include "test/common/planned_hierarchy.h"

namespace dbhg::behaviors::test {
namespace {

int NodeIndex(const core::HierarchyDescription& d, const char* name) {
  for (int i = 0; i < static_cast<int>(d.nodes.size()); ++i) {
    if (d.nodes[static_cast<std::size_t>(i)].name == name) return i;
  }
  FAIL("no node " << name);
  return -1;
}

TEST_CASE("Collection as one OP: the steps complete in order and the target is delivered",
          "[sim]") {
  dbhg::test::PlannedHierarchy plan;
  try {
    plan = dbhg::test::PlanHierarchy({dbhg::test::ShippedLibrary()},
                                     dbhg::test::ShippedPlan("collect_one.yaml"), "Collect", 9);
  } catch (const std::exception& e) {
    FAIL(e.what());
  }
  const core::HierarchyDescription& d = plan.description;
  // Each step's terms as (monitored condition index, value).
  std::vector<std::vector<std::pair<int, bool>>> steps;
  for (const auto& step : plan.plan.step_completion) {
    steps.emplace_back();
    for (const auto& [name, value] : step) {
      int index = -1;
      for (int i = 0; i < static_cast<int>(d.conditions.size()); ++i) {
        if (d.conditions[static_cast<std::size_t>(i)].name == name) index = i;
      }
      REQUIRE(index >= 0);
      steps.back().emplace_back(index, value);
    }
  }
  REQUIRE(steps.size() == 3);
  const int go_to = NodeIndex(d, "GoToXYT");
  const int release = NodeIndex(d, "Release");
  const int explorers[] = {NodeIndex(d, "SonarCoverageExplore"),
                           NodeIndex(d, "LaserCoverageExplore")};

  // The real pack: no Resource Manager here, every device stays on (as test_sim_loop.cc).
  sim::WorldSpec world = sim::LoadWorld(std::string(DBHG_WORLDS_DIR) + "/power.yaml");
  world.battery.capacity_wh = 259.2;
  auto sim = std::make_unique<sim::Simulator>(world, sim::SimOptions{});
  auto registry = std::make_unique<core::Registry>();
  REQUIRE(RegisterAll(registry.get()));
  ControllerLoop loop(registry.get());
  loop.Dispatch(d);

  std::size_t done = 0;
  double step_s[3] = {-1.0, -1.0, -1.0};
  int go_to_early = 0;    // GoToXYT winning the velocity before Find/Get is complete
  int release_early = 0;  // Release winning the gripper before Deliver is complete
  int explore_held = 0;   // an explorer winning the velocity while the target is held
  while (done < steps.size() && sim->now_s() < 400.0) {
    loop.Step(sim.get());
    REQUIRE(loop.status().hierarchy_id == d.id);
    // The steps first: a gate opens on the tick whose conditions complete the step before.
    while (done < steps.size()) {
      bool holds = true;
      for (const auto& [i, value] : steps[done]) {
        holds &= loop.condition(i) ==
                 (value ? core::ConditionValue::kTrue : core::ConditionValue::kFalse);
      }
      if (!holds) break;
      step_s[done++] = sim->now_s();
    }
    const int v = loop.winner(core::Control::kVelocity);
    if (done < 1 && v == go_to) ++go_to_early;
    if (done < 2 && loop.winner(core::Control::kGripper) == release) ++release_early;
    if (done >= 1 && done < 2 && (v == explorers[0] || v == explorers[1])) ++explore_held;
  }
  std::printf(
      "one-OP collection: Find/Get done at %.1f s, Deliver at %.1f s, Drop at %.1f s; "
      "target state %d, collisions %d\n",
      step_s[0], step_s[1], step_s[2], sim->target_state(0), sim->collisions());
  CHECK(done == 3);
  CHECK(step_s[0] > 0.0);
  CHECK(step_s[1] > step_s[0]);
  CHECK(step_s[2] > step_s[1]);
  CHECK(go_to_early == 0);
  CHECK(release_early == 0);
  CHECK(explore_held == 0);
  CHECK_FALSE(sim->gripper().holding());
  CHECK(sim->target_state(0) == dbhg::truth_t::TARGET_DELIVERED);
}

}  // namespace
}  // namespace dbhg::behaviors::test
