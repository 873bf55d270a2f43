// A large plan end to end: a generated 2,000-behavior library planned by the sequencer,
// encoded as UBF_HIERARCHY, decoded and accepted by the controller (controller::Controller with
// a registry that knows the generated implementation and every condition the plan monitors).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "core/controller/controller.h"
#include "core/registry.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "lcmtypes/bus/ubf_status.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "test/sequencer/generated_library.h"

namespace {

namespace seq = dbhg::sequencer;
namespace core = dbhg::core;

struct Stats {
  int nodes = 0;
  int conditions = 0;
  int max_gates = 0;
};

Stats StatsOf(const core::HierarchyDescription& h) {
  Stats s;
  s.nodes = static_cast<int>(h.nodes.size());
  s.conditions = static_cast<int>(h.conditions.size());
  for (const auto& n : h.nodes)
    s.max_gates = std::max(s.max_gates, static_cast<int>(n.gates.size()));
  return s;
}

TEST_CASE("large plans: node and gate counts of generated libraries", "[.probe]") {
  for (int goals = 10; goals <= 80; goals += 5) {
    const auto gen = dbhg::test::GenerateLibrary(2000, goals, 20110701U + 2000U);
    const auto r = seq::PlanOp(gen.library, gen.op, seq::OfflineContext(gen.op, {}));
    const Stats s = StatsOf(r.hierarchy);
    const auto t = core::CountWireTotals(r.hierarchy);
    std::printf("goals %d: %s nodes %d conditions %d max_gates %d gates %d\n", goals,
                r.status == seq::PlanStatus::kOk ? "ok" : "failed", s.nodes, s.conditions,
                s.max_gates, t.gates);
    if (r.status != seq::PlanStatus::kOk && !r.explanation.empty()) {
      std::printf("  %s\n", r.explanation.back().substr(0, 200).c_str());
    }
  }
}

std::string List(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i > 0 ? ", " : "") + items[i];
  return out + "]";
}

// Writes the 2,000-behavior library and its OP as DESIGN.md section 11's files, for running
// dbhg_plan on them: DBHG_LARGE_PLAN_DIR=DIR sequencer_tests "[.yaml]".
TEST_CASE("large plans: the generated library as files", "[.yaml]") {
  const char* dir = std::getenv("DBHG_LARGE_PLAN_DIR");
  REQUIRE(dir != nullptr);
  const auto gen = dbhg::test::GenerateLibrary(2000, 50, 20110701U + 2000U);
  std::ofstream lib(std::string(dir) + "/lib2000.yaml");
  lib << "behaviors:\n";
  for (const auto& b : gen.library.behaviors) {
    std::vector<std::string> data, controls;
    for (auto d : b.data) data.emplace_back(core::Name(d));
    for (auto c : b.controls) controls.emplace_back(core::Name(c));
    lib << "  - name: " << b.name << "\n    implementation: " << b.implementation
        << "\n    initial: {active: " << List(b.initial_active)
        << ", passive: " << List(b.initial_passive) << "}\n    post: {add: " << List(b.adds)
        << ", delete: " << List(b.deletes) << "}\n    data: " << List(data)
        << "\n    goals: " << List(b.goals) << "\n    controls: " << List(controls)
        << "\n    vote: {min: " << b.vote_min << ", max: " << b.vote_max << "}\n";
  }
  std::ofstream op(std::string(dir) + "/op2000.yaml");
  op << "ops:\n  - name: " << gen.op.name << "\n    tasks:\n";
  for (const auto& t : gen.op.tasks) {
    op << "      - {goal: " << t.goal << ", seq: " << t.seq << ", rank: " << t.rank << "}\n";
  }
  CHECK(lib.good());
  CHECK(op.good());
}

// The generated library's implementation: votes its maximum and drives.
class Generated final : public core::Behavior {
 protected:
  double DoTick(const core::State& /*s*/, core::Action* a) noexcept override {
    a->SetVelocity(0.1);
    return 1.0;
  }
};

core::ConditionValue Unknown(const core::State& /*s*/, const core::NoArgs& /*a*/) noexcept {
  return core::ConditionValue::kUnknown;
}

TEST_CASE("Table 5's hierarchies are small datagrams", "[planner][codec]") {
  const auto library = seq::LoadLibrary({DBHG_SHIPPED_LIBRARY});
  const auto ops = seq::LoadOps(std::string(DBHG_SEQ_FIXTURES) + "/table5.yaml");
  REQUIRE(ops.size() == 3);
  for (const auto& op : ops) {
    const auto plan = seq::PlanOp(library, op, seq::OfflineContext(op, {}));
    REQUIRE(plan.status == seq::PlanStatus::kOk);
    seq::HierarchyDispatch dispatch;
    dispatch.hierarchy_id = 7;
    dispatch.name = op.name;
    dispatch.hierarchy = plan.hierarchy;
    std::vector<std::uint8_t> bytes;
    std::string error;
    REQUIRE(seq::EncodeDispatch(dispatch, 0, 1, &bytes, &error));
    const auto totals = core::CountWireTotals(plan.hierarchy);
    std::printf(
        "Table 5 %s: %zu nodes, %zu conditions, %d distinct params, UBF_HIERARCHY %zu "
        "bytes\n",
        op.name.c_str(), plan.hierarchy.nodes.size(), plan.hierarchy.conditions.size(),
        totals.distinct_params, bytes.size());
    // The fixed-array message was 41,720 bytes whatever it carried.
    CHECK(bytes.size() < 2000);
  }
}

TEST_CASE("a 2,000-behavior library's plan is planned, sent and accepted by the controller",
          "[planner][codec]") {
  const auto gen = dbhg::test::GenerateLibrary(2000, 50, 20110701U + 2000U);
  REQUIRE(gen.library.behaviors.size() == 2000);
  const auto plan = seq::PlanOp(gen.library, gen.op, seq::OfflineContext(gen.op, {}));
  INFO((plan.explanation.empty() ? std::string() : plan.explanation.back()));
  REQUIRE(plan.status == seq::PlanStatus::kOk);
  const Stats stats = StatsOf(plan.hierarchy);
  // Far beyond the 32 nodes, 32 conditions and 8 gates a node the message used to hold.
  CHECK(stats.nodes == 159);
  CHECK(stats.conditions == 117);
  // Gates from the step before only, none on a behavior's own adds or deletes (docs/SEQUENCER.md;
  // 43 and 3,170 when every earlier step gated).
  CHECK(stats.max_gates == 11);
  CHECK(core::CountWireTotals(plan.hierarchy).gates == 1326);

  seq::HierarchyDispatch dispatch;
  dispatch.hierarchy_id = 4242;
  dispatch.name = "Generated";
  dispatch.hierarchy = plan.hierarchy;
  std::vector<std::uint8_t> bytes;
  std::string error;
  REQUIRE(seq::EncodeDispatch(dispatch, 0, 1, &bytes, &error));
  std::printf(
      "2,000-behavior plan: %d nodes, %d conditions, %d gates at most on a node, "
      "UBF_HIERARCHY %zu bytes\n",
      stats.nodes, stats.conditions, stats.max_gates, bytes.size());
  CHECK(bytes.size() <= dbhg::bus::kMaxHierarchyBytes);

  // The controller: the generated implementation and a predicate for every monitored condition.
  auto registry = std::make_unique<core::Registry>();
  REQUIRE(registry->behaviors.Add<Generated>("generated"));
  std::vector<std::string> names;
  names.reserve(plan.hierarchy.conditions.size());
  for (const auto& c : plan.hierarchy.conditions) {
    names.emplace_back(c.name.view());
    REQUIRE(registry->predicates.Add<Unknown>(names.back()));
  }
  auto controller = std::make_unique<dbhg::controller::Controller>(
      registry.get(),
      dbhg::controller::ControllerConfig{dbhg::controller::Mode::kLockstep, 100'000, 500'000, {}});
  auto desc = std::make_unique<core::HierarchyDescription>();
  dbhg::bus::HierarchyEnvelope envelope;
  core::BuildError build_error;
  REQUIRE(dbhg::bus::DecodeHierarchy(bytes.data(), bytes.size(), &envelope, desc.get(),
                                     &build_error) == dbhg::bus::DecodeStatus::kOk);
  controller->OnHierarchy(envelope, *desc);
  auto cmd = std::make_unique<dbhg::cmd_t>();
  auto status = dbhg::bus::MakeUbfStatus();
  controller->Tick(0, 0, 0, cmd.get(), status.get());
  INFO(dbhg::bus::GetName(status->reject_detail));
  CHECK(status->last_rejected_id == 0);
  CHECK(status->hierarchy_id == 4242);
  CHECK(status->node_count == stats.nodes);
  CHECK(status->condition_count == stats.conditions);
}

}  // namespace
