// The plan file: tools/plans/collect.yaml loads as Table 5 plus the deliberator's settings, and
// bad input is refused with file, line, column, field and what is valid.

#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "objectives/plan_file.h"
#include "tools/deliberator/plan.h"
#include "tools/deliberator/strategy.h"

namespace dbhg::deliberator {
namespace {

const objectives::ParamValue* FindParam(const objectives::Task& task, const std::string& name) {
  const auto it = task.params.find(name);
  return it == task.params.end() ? nullptr : &it->second;
}

bool Has(const std::vector<core::DataSource>& data, core::DataSource d) {
  return std::find(data.begin(), data.end(), d) != data.end();
}

constexpr char kHeader[] = R"(ops:
  - name: Drop
    tasks:
      - {goal: RELEASE_OBJECT, seq: 1, rank: 1}
)";

std::string WithDeliberator(const std::string& body) { return std::string(kHeader) + body; }

constexpr char kGoodDeliberator[] = R"(deliberator:
  op_timeout_s: 30
  targets:
    - {name: a, success: {sonar: 1.0, laser: 1.0}, duration_s: 10, failure_s: 20}
)";

TEST_CASE("collect.yaml is Table 5 with the deliberator's settings", "[plan]") {
  const Plan plan = LoadPlan(DBHG_COLLECT_PLAN);
  REQUIRE(plan.ops.size() == 3);
  CHECK(plan.ops[0].name == "Find/Get");
  CHECK(plan.ops[1].name == "Deliver");
  CHECK(plan.ops[2].name == "Drop");
  REQUIRE(plan.ops[0].tasks.size() == 3);
  CHECK(plan.ops[0].tasks[0].goal == "EXPLORE");
  CHECK(plan.ops[0].tasks[0].maintain);
  CHECK(plan.ops[0].tasks[2].goal == "GRAB_OBJECT");
  CHECK(plan.ops[0].tasks[2].seq == 2);
  const objectives::ParamValue* color = FindParam(plan.ops[0].tasks[1], "color");
  REQUIRE(color != nullptr);
  CHECK(color->is_text);
  CHECK(color->text == "yellow");
  CHECK(plan.ops[1].tasks[0].rank == 2);
  const objectives::ParamValue* y = FindParam(plan.ops[1].tasks[1], "y");
  REQUIRE(y != nullptr);
  CHECK_FALSE(y->is_text);
  CHECK(y->number == Approx(-5.5));
  CHECK(plan.ops[0].timeout_s == Approx(200.0));
  CHECK(plan.ops[2].timeout_s == Approx(30.0));

  const auto& d = plan.deliberator;
  REQUIRE(d.targets.size() == 2);
  CHECK(d.targets[1].success.at("laser") == Approx(0.9));
  CHECK(d.targets[1].success.at("sonar") == Approx(0.3));
  CHECK(d.fixed.at(StrategyKind::kStrict).policy == PowerPolicy::kStrict);
  CHECK_FALSE(Has(d.fixed.at(StrategyKind::kStrict).allowed, core::DataSource::kLaser));
  CHECK(Has(d.fixed.at(StrategyKind::kNone).allowed, core::DataSource::kLaser));
  CHECK(d.fixed.at(StrategyKind::kLenient).policy == PowerPolicy::kLenient);
  REQUIRE(d.predictive.size() == 2);
  CHECK(d.predictive[0].name == "sonar");
  CHECK(d.predictive[0].spudd_cost == Approx(4.0));
  CHECK(d.predictive[1].spudd_cost == Approx(1.0));
  CHECK_FALSE(Has(d.predictive[0].allowed, core::DataSource::kLaser));
  // LaserCoverageExplore declares the sonar.
  CHECK(Has(d.predictive[1].allowed, core::DataSource::kSonar));
  CHECK(d.mdp.objective == Objective::kCharge);
  CHECK(d.mdp.max_attempts == 3);
  // The MDP's failed attempt lasts until the deliberator gives up on Find/Get (the OP where a
  // stuck search ends): the model's failure_s is that timeout, not a figure of its own.
  for (const auto& target : d.targets) {
    INFO(target.name);
    CHECK(target.failure_s == Approx(plan.ops[0].timeout_s));
  }
}

TEST_CASE("collect_one.yaml: the cycle as one OP, failure_s its timeout", "[plan]") {
  const Plan plan = LoadPlan(DBHG_COLLECT_ONE_PLAN);
  REQUIRE(plan.ops.size() == 1);
  REQUIRE(plan.ops[0].tasks.size() == 6);
  CHECK(plan.ops[0].tasks[0].seq == 1);
  CHECK(plan.ops[0].tasks[4].seq == 2);
  CHECK(plan.ops[0].tasks[5].goal == "RELEASE_OBJECT");
  CHECK(plan.ops[0].tasks[5].seq == 3);
  CHECK(plan.ops[0].state.count("not-carrying") == 1);
  for (const auto& target : plan.deliberator.targets) {
    CHECK(target.failure_s == Approx(plan.ops[0].timeout_s));
  }
}

TEST_CASE("the deliberator reads the OPs as dbhg_plan and the sequencer do", "[plan]") {
  // One plan format (objectives/): the same file gives the same OPs to every reader.
  const Plan plan = LoadPlan(DBHG_COLLECT_PLAN);
  const std::vector<objectives::Op> ops = objectives::LoadOps(DBHG_COLLECT_PLAN);
  REQUIRE(plan.ops.size() == ops.size());
  for (std::size_t i = 0; i < ops.size(); ++i) {
    const objectives::Op& a = plan.ops[i];
    CHECK(a.name == ops[i].name);
    CHECK(a.state == ops[i].state);
    REQUIRE(a.tasks.size() == ops[i].tasks.size());
    for (std::size_t j = 0; j < a.tasks.size(); ++j) {
      CHECK(a.tasks[j].goal == ops[i].tasks[j].goal);
      CHECK(a.tasks[j].seq == ops[i].tasks[j].seq);
      CHECK(a.tasks[j].rank == ops[i].tasks[j].rank);
      CHECK(a.tasks[j].maintain == ops[i].tasks[j].maintain);
      CHECK(a.tasks[j].params.size() == ops[i].tasks[j].params.size());
    }
  }
  // An OP error is the shared loader's, in its format.
  const std::string bad = R"(ops:
  - name: Drop
    tasks:
      - {goal: RELEASE_OBJECT, sequence: 1}
)" + std::string(kGoodDeliberator);
  CHECK_THROWS_WITH(
      ParsePlan(bad, "bad.yaml"),
      Catch::StartsWith("bad.yaml:4:") && Catch::Contains("ops[0].tasks[0].sequence: unknown key"));
}

TEST_CASE("a minimal plan gets the documented defaults", "[plan]") {
  const Plan plan = ParsePlan(WithDeliberator(kGoodDeliberator), "mini.yaml");
  CHECK(plan.deliberator.fixed.at(StrategyKind::kNone).allowed.size() ==
        static_cast<std::size_t>(dbhg::core::kDataSourceCount));  // every data source;
  CHECK(plan.deliberator.predictive.size() == 2);
  CHECK(plan.deliberator.mdp.base_draw_w == Approx(45.09));
  CHECK(plan.ops[0].timeout_s == Approx(30.0));
}

TEST_CASE("errors name file, line, column, field and what is valid", "[plan]") {
  SECTION("unknown data source") {
    const std::string text = WithDeliberator(R"(deliberator:
  op_timeout_s: 30
  strategies:
    strict: {policy: strict, allowed: [sonar, lidar]}
  targets:
    - {name: a, success: {sonar: 1.0, laser: 1.0}, duration_s: 10, failure_s: 20}
)");
    CHECK_THROWS_WITH(ParsePlan(text, "bad.yaml"),
                      Catch::Contains("bad.yaml:8:") &&
                          Catch::Contains("deliberator.strategies.strict.allowed[1]") &&
                          Catch::Contains("'lidar'") && Catch::Contains("valid: position"));
  }
  SECTION("probability out of range") {
    const std::string text = WithDeliberator(R"(deliberator:
  op_timeout_s: 30
  targets:
    - {name: a, success: {sonar: 1.5, laser: 1.0}, duration_s: 10, failure_s: 20}
)");
    CHECK_THROWS_WITH(ParsePlan(text, "p.yaml"),
                      Catch::Contains("p.yaml:8:") &&
                          Catch::Contains("deliberator.targets[0].success.sonar") &&
                          Catch::Contains("in [0, 1]"));
  }
  SECTION("a typo in a key") {
    const std::string text = WithDeliberator(std::string(kGoodDeliberator) + "  ack_timeout: 1\n");
    CHECK_THROWS_WITH(ParsePlan(text, "k.yaml"), Catch::Contains("deliberator.ack_timeout") &&
                                                     Catch::Contains("unknown key") &&
                                                     Catch::Contains("ack_timeout_s"));
  }
  SECTION("an OP without a timeout") {
    const std::string text = WithDeliberator(R"(deliberator:
  op_timeout_s: {Find/Get: 30}
  targets:
    - {name: a, success: {sonar: 1.0, laser: 1.0}, duration_s: 10, failure_s: 20}
)");
    CHECK_THROWS_WITH(ParsePlan(text, "t.yaml"), Catch::Contains("names no OP"));
  }
  SECTION("a target without a figure for an option") {
    const std::string text = WithDeliberator(R"(deliberator:
  op_timeout_s: 30
  targets:
    - {name: a, success: {sonar: 1.0}, duration_s: 10, failure_s: 20}
)");
    CHECK_THROWS_WITH(ParsePlan(text, "o.yaml"),
                      Catch::Contains("success.laser") && Catch::Contains("missing"));
  }
  SECTION("no deliberator section") {
    CHECK_THROWS_WITH(ParsePlan(kHeader, "n.yaml"),
                      Catch::Contains("n.yaml:1:1: deliberator: missing"));
  }
  SECTION("broken YAML") {
    CHECK_THROWS_WITH(ParsePlan("ops: [", "y.yaml"), Catch::StartsWith("y.yaml:"));
  }
  SECTION("unknown strategy") {
    CHECK_THROWS_WITH(
        ParseStrategy("greedy"),
        Catch::Contains("greedy") && Catch::Contains("none, strict, lenient, predictive"));
  }
}

TEST_CASE("a target's overrides replace the task's params for that target only", "[plan]") {
  const std::string text = R"(ops:
  - name: Find/Get
    tasks:
      - {goal: VISUAL_TRACK_OBJECT, seq: 1, rank: 1, params: {color: yellow}}
deliberator:
  op_timeout_s: 30
  targets:
    - {name: a, success: {sonar: 1.0, laser: 1.0}, duration_s: 10, failure_s: 20}
    - name: b
      success: {sonar: 1.0, laser: 1.0}
      duration_s: 10
      failure_s: 20
      overrides: {Find/Get: {VISUAL_TRACK_OBJECT: {color: red}}}
)";
  const Plan plan = ParsePlan(text, "o.yaml");
  const OpSpec a = OpForTarget(plan.ops[0], plan.deliberator.targets[0]);
  const OpSpec b = OpForTarget(plan.ops[0], plan.deliberator.targets[1]);
  CHECK(FindParam(a.tasks[0], "color")->text == "yellow");
  CHECK(FindParam(b.tasks[0], "color")->text == "red");
}

}  // namespace
}  // namespace dbhg::deliberator
