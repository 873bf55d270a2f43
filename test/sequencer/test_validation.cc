// Validation (paper 3.3.2, DESIGN.md section 12): play-forward over free-condition assignments,
// sequence order, and the counterexample, including the paper's deferred case.

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sequencer/validation.h"

namespace seq = dbhg::sequencer;
using Catch::Matchers::Contains;

namespace {

std::string B(const std::string& name, const std::string& active, const std::string& passive,
              const std::string& add, const std::string& goals, const std::string& controls,
              const std::string& vote, const std::string& del = "[]") {
  return "  - name: " + name + "\n    implementation: impl\n    initial: {active: " + active +
         ", passive: " + passive + "}\n    post: {add: " + add + ", delete: " + del +
         "}\n    data: []\n    goals: " + goals + "\n    controls: " + controls +
         "\n    vote: " + vote + "\n";
}

seq::PlanResult PlanText(const std::string& library_text, const std::string& op_text) {
  const auto lib = seq::LoadLibraryFromString("behaviors:\n" + library_text, "lib.yaml");
  const auto ops = seq::LoadOpsFromString(op_text, "op.yaml");
  return seq::PlanOp(lib, ops.at(0), seq::OfflineContext(ops.at(0), {}));
}

std::string AllExplanation(const seq::PlanResult& r) {
  std::string out;
  for (const auto& e : r.explanation) out += e + "\n";
  return out;
}

const std::string kDeferredOp =
    "ops:\n  - name: Deferred\n    tasks:\n"
    "      - {goal: GUARD, seq: 1, rank: 2, maintain: true}\n"
    "      - {goal: OPEN, seq: 1, rank: 1}\n"
    "      - {goal: MOVE, seq: 2, rank: 1}\n";

}  // namespace

TEST_CASE("a passive trigger that is free: some assignment lets the right behavior act",
          "[validation]") {
  const std::string fixtures = DBHG_SEQ_FIXTURES;
  const auto lib = seq::LoadLibrary({fixtures + "/paper_lib.yaml"});
  const auto ops = seq::LoadOps(fixtures + "/hallway_op.yaml");
  const auto r = seq::PlanOp(lib, ops.at(0), seq::OfflineContext(ops.at(0), {}));
  INFO(AllExplanation(r));
  REQUIRE(r.status == seq::PlanStatus::kOk);
  CHECK(r.validation.ran);
  CHECK(r.validation.passed);
  CHECK_FALSE(r.validation.truncated);
  // threshold-min is the environment; with it false the avoiders (rank 2) are silent and GoToXY
  // reaches the goal. not-carrying is in the state and no behavior touches it: also free.
  CHECK(r.validation.free_conditions == std::vector<std::string>{"not-carrying", "threshold-min"});
  const auto& w = r.validation.witness;
  REQUIRE(w.size() == 2);
  CHECK(w[1] == std::make_pair(std::string("threshold-min"), false));
}

TEST_CASE(
    "the paper's deferred case: a passive trigger set by an earlier behavior's output "
    "lets the wrong behavior win",
    "[validation]") {
  // Opener (seq 1) adds door-open. Guard (maintain, rank 2) reacts to door-open, a passive
  // condition: the planner does not look at it. Once the door is open Guard is in context for
  // ever and outranks Mover, which must act for seq 2.
  const std::string lib =
      B("Opener", "[]", "[]", "[door-open]", "[OPEN]", "[camera]", "{min: 0, max: 3}") +
      B("Guard", "[]", "[door-open]", "[guarded]", "[GUARD]", "[velocity]", "{min: 0, max: 5}") +
      B("Mover", "[]", "[]", "[moved]", "[MOVE]", "[velocity]", "{min: 0, max: 3}");
  const auto r = PlanText(lib, kDeferredOp);
  REQUIRE(r.status == seq::PlanStatus::kFailed);
  CHECK(r.validation.ran);
  CHECK_FALSE(r.validation.passed);
  const auto text = AllExplanation(r);
  INFO(text);
  CHECK_THAT(text, Contains("validation failed"));
  CHECK_THAT(text, Contains("door-open=true"));
  CHECK_THAT(text, Contains("goal MOVE (seq 2) is never reached"));
  CHECK_THAT(text, Contains("Guard wins velocity (rank 2, vote 5) where Mover (rank 1, vote 3) "
                            "must act"));
  // The hierarchy is still reported, for inspection.
  CHECK(r.hierarchy.nodes.size() == 5);

  // The same shape with an environment trigger (free) validates: the trigger can be false.
  const std::string free_lib =
      B("Opener", "[]", "[]", "[door-open]", "[OPEN]", "[camera]", "{min: 0, max: 3}") +
      B("Guard", "[]", "[intruder]", "[guarded]", "[GUARD]", "[velocity]", "{min: 0, max: 5}") +
      B("Mover", "[]", "[]", "[moved]", "[MOVE]", "[velocity]", "{min: 0, max: 3}");
  const auto ok = PlanText(free_lib, kDeferredOp);
  INFO(AllExplanation(ok));
  CHECK(ok.status == seq::PlanStatus::kOk);
  CHECK(ok.validation.free_conditions == std::vector<std::string>{"intruder"});
}

TEST_CASE("a maintain behavior voting above 0 out of context starves a lower rank",
          "[validation]") {
  // Patrol's minimum vote is 2 and its rank is higher: it always wins the group.
  const std::string lib =
      B("Patrol", "[]", "[alarm]", "[patrolled]", "[PATROL]", "[velocity]", "{min: 2, max: 4}") +
      B("Mover", "[]", "[]", "[moved]", "[MOVE]", "[velocity]", "{min: 0, max: 9}");
  const auto r = PlanText(lib,
                          "ops:\n  - name: T\n    tasks:\n"
                          "      - {goal: PATROL, rank: 3, maintain: true}\n"
                          "      - {goal: MOVE, rank: 1}\n");
  REQUIRE(r.status == seq::PlanStatus::kFailed);
  const auto text = AllExplanation(r);
  CHECK_THAT(text, Contains("Patrol wins velocity (rank 3, vote 2, out of context) where Mover"));
  CHECK(r.validation.assignments_tried == 2);
}

TEST_CASE("enumeration is bounded at 2^16 and the truncation is stated", "[validation]") {
  std::string lib = B("Worker", "[]", "[]", "[worked]", "[WORK]", "[velocity]", "{min: 0, max: 3}");
  std::string op = "ops:\n  - name: Many\n    tasks:\n      - {goal: WORK, rank: 1}\n";
  for (int i = 0; i < 18; ++i) {
    const std::string n = std::to_string(i);
    lib += B("Watch" + n, "[]", "[cue-" + n + "]", "[seen-" + n + "]", "[WATCH_" + n + "]",
             "[camera]", "{min: 0, max: 1}");
    op += "      - {goal: WATCH_" + n + ", rank: 1, maintain: true}\n";
  }
  const auto r = PlanText(lib, op);
  INFO(AllExplanation(r));
  CHECK(r.validation.truncated);
  CHECK(r.validation.free_conditions.size() == 18);
  CHECK_THAT(AllExplanation(r), Contains("validation: 18 free conditions; enumerated 2^16 "
                                         "assignments of the first 16 (by name)"));
  // A passing play is found at once (all cues false), so not every assignment is tried.
  CHECK(r.validation.passed);
  CHECK(r.validation.assignments_tried >= 1);
  // 21 nodes and 1 condition: within UBF_HIERARCHY's capacity.
  CHECK(r.status == seq::PlanStatus::kOk);
}

TEST_CASE("Validate on a hand-built problem: sequence order is required", "[validation]") {
  // Two behaviors in separate groups; Late's step (seq 2) is reached before Early's (seq 1)
  // because nothing gates Late.
  dbhg::core::HierarchyDescription h;
  dbhg::core::NodeDescription root;
  root.kind = dbhg::core::NodeKind::kArbiter;
  root.type.Assign("utility_fusion");
  root.name.Assign("root");
  h.nodes.push(root);
  dbhg::core::NodeDescription early;
  early.parent = 0;
  early.name.Assign("Early");
  early.vote_max = 1;
  early.rank = 1;
  early.controls = dbhg::core::Bit(dbhg::core::Control::kCamera);
  dbhg::core::ConditionDescription* cond_ready = h.conditions.emplace();
  REQUIRE(cond_ready != nullptr);
  cond_ready->name.Assign("ready");
  early.gates.push({0, true});  // waits for `ready`, which Late adds
  h.nodes.push(early);
  dbhg::core::NodeDescription late = early;
  late.name.Assign("Late");
  late.gates.clear();
  late.controls = dbhg::core::Bit(dbhg::core::Control::kVelocity);
  h.nodes.push(late);
  seq::ValidationProblem p;
  p.hierarchy = &h;
  p.behaviors = {{1, {}, {"early-done"}, {}, false}, {2, {}, {"late-done", "ready"}, {}, false}};
  p.steps = {{1, {"EARLY"}, {{"early-done", true}}, {1}},
             {2, {"LATE"}, {{"late-done", true}}, {2}}};
  p.completion = {{"early-done", true}, {"late-done", true}};
  std::vector<std::string> explanation;
  const auto report = seq::Validate(p, &explanation);
  CHECK_FALSE(report.passed);
  REQUIRE(explanation.size() == 1);
  CHECK_THAT(explanation[0], Contains("goal LATE (seq 2) is reached at round 1, before an earlier "
                                      "sequence step"));
  // Gating Late on Early's completion fixes it.
  dbhg::core::ConditionDescription* cond_early_done = h.conditions.emplace();
  REQUIRE(cond_early_done != nullptr);
  cond_early_done->name.Assign("early-done");
  h.nodes[2].gates.clear();
  h.nodes[2].gates.push({1, true});
  p.behaviors[1].adds = {"late-done"};
  p.behaviors[0].adds = {"early-done", "ready"};
  h.nodes[1].gates.clear();
  explanation.clear();
  CHECK(seq::Validate(p, &explanation).passed);
  CHECK(explanation.empty());
}

TEST_CASE("a later step already complete in the initial state is not out of order",
          "[validation]") {
  // Replanning live: the robot already carries (Grab's step holds), the target still has to be
  // located. The play completes seq 1 afterwards; that is not a sequence violation.
  const std::string fixtures = DBHG_SEQ_FIXTURES;
  const auto lib = seq::LoadLibrary({fixtures + "/paper_lib.yaml"});
  auto op = seq::LoadOps(fixtures + "/table5.yaml").at(0);
  op.state = {"carrying", "at-target"};
  const auto r = seq::PlanOp(lib, op, seq::OfflineContext(op, {}));
  INFO(AllExplanation(r));
  CHECK(r.status == seq::PlanStatus::kOk);
  CHECK(r.validation.passed);
}
