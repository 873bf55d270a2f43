// Behavior Planner: causal links, backtracking, threats, passive conditions, failure reasons,
// determinism and independence of the library's file order.

#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "sequencer/library_loader.h"
#include "sequencer/planner.h"

namespace seq = dbhg::sequencer;
using Catch::Matchers::Contains;
using dbhg::core::DataSource;

namespace {

const std::string kFixtures = DBHG_SEQ_FIXTURES;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One library entry in DESIGN.md section 11 form.
std::string B(const std::string& name, const std::string& active, const std::string& passive,
              const std::string& add, const std::string& del, const std::string& data,
              const std::string& goals, const std::string& controls = "[velocity]",
              const std::string& vote = "{min: 0, max: 3}") {
  return "  - name: " + name + "\n    implementation: impl\n    initial: {active: " + active +
         ", passive: " + passive + "}\n    post: {add: " + add + ", delete: " + del +
         "}\n    data: " + data + "\n    goals: " + goals + "\n    controls: " + controls +
         "\n    vote: " + vote + "\n";
}

seq::PlanResult PlanText(const std::string& library_text, const std::string& op_text,
                         const std::vector<DataSource>& without = {}) {
  const auto lib = seq::LoadLibraryFromString("behaviors:\n" + library_text, "lib.yaml");
  const auto ops = seq::LoadOpsFromString(op_text, "op.yaml");
  return seq::PlanOp(lib, ops.at(0), seq::OfflineContext(ops.at(0), without));
}

seq::PlanResult PlanPaper(const std::string& op_name, const std::vector<DataSource>& without,
                          const std::vector<std::string>& extra_libraries = {}) {
  std::vector<std::string> paths{kFixtures + "/paper_lib.yaml"};
  for (const auto& e : extra_libraries) paths.push_back(kFixtures + "/" + e);
  const auto lib = seq::LoadLibrary(paths);
  for (const auto& op : seq::LoadOps(kFixtures + "/table5.yaml")) {
    if (op.name == op_name) return seq::PlanOp(lib, op, seq::OfflineContext(op, without));
  }
  FAIL("no OP " << op_name);
  return {};
}

bool HasLink(const seq::PlanResult& r, const std::string& producer, const std::string& condition,
             const std::string& consumer) {
  for (const auto& k : r.links) {
    if (k.producer == producer && k.condition == condition && k.consumer == consumer) return true;
  }
  return false;
}

bool HasOrdering(const seq::PlanResult& r, const std::string& a, const std::string& b) {
  return std::find(r.ordering.begin(), r.ordering.end(), std::make_pair(a, b)) != r.ordering.end();
}

bool Has(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

std::string AllExplanation(const seq::PlanResult& r) {
  std::string out;
  for (const auto& e : r.explanation) out += e + "\n";
  return out;
}

const dbhg::core::NodeDescription& Node(const seq::PlanResult& r, const std::string& name) {
  for (const auto& n : r.hierarchy.nodes) {
    if (n.name == name) return n;
  }
  FAIL("no node " << name);
  return r.hierarchy.nodes[0];
}

bool HasGate(const seq::PlanResult& r, const std::string& node, const std::string& condition,
             bool value) {
  for (const auto& [index, v] : Node(r, node).gates) {
    if (r.hierarchy.conditions[static_cast<std::size_t>(index)].name == condition && v == value) {
      return true;
    }
  }
  return false;
}

}  // namespace

TEST_CASE("Find/Get: causal links from the active conditions, one achiever each", "[planner]") {
  const auto r = PlanPaper("Find/Get", {});
  INFO(AllExplanation(r));
  REQUIRE(r.status == seq::PlanStatus::kOk);
  CHECK(HasLink(r, "LaserApproachTarget", "at-target", "Grab"));
  CHECK(HasLink(r, "Release", "gripper-open", "Grab"));
  CHECK(HasLink(r, "LocateTarget", "target-located", "LaserApproachTarget"));
  CHECK(r.links.size() == 3);
  CHECK(HasOrdering(r, "LaserApproachTarget", "Grab"));
  CHECK(HasOrdering(r, "Release", "Grab"));
  // Both WallFollows serve EXPLORE (redundancy); only one ApproachTarget is linked.
  CHECK(Has(r.behaviors, "LaserWallFollow"));
  CHECK(Has(r.behaviors, "SonarWallFollow"));
  CHECK_FALSE(Has(r.behaviors, "SonarApproachTarget"));
  // A linked behavior takes its consumer's rank and sequence step.
  CHECK(Node(r, "Release").seq == 2);
  CHECK(Node(r, "LaserApproachTarget").seq == 2);
  CHECK(Node(r, "LocateTarget").seq == 1);
  // Gates: active conditions, predecessors' adds, the step before's completion; never a
  // condition the behavior itself changes (Grab closes the paddles: gated on `gripper-open` or
  // on Release's `not-carrying` it would stop half-way).
  CHECK(HasGate(r, "Grab", "at-target", true));
  CHECK_FALSE(HasGate(r, "Grab", "gripper-open", true));  // its own active condition, deleted
  CHECK_FALSE(HasGate(r, "Grab", "not-carrying", true));  // Release's add, which Grab deletes
  CHECK(HasGate(r, "Grab", "target-located", true));      // seq 1 completion
  CHECK(HasGate(r, "Release", "target-located", true));
  CHECK(Node(r, "LocateTarget").gates.empty());
  // The composite's completion: seq 1 and 2 tasks' common adds and deletes (maintain excluded).
  CHECK(r.composite.adds == std::vector<std::string>{"carrying", "target-located"});
  CHECK(r.composite.deletes == std::vector<std::string>{"gripper-open", "not-carrying"});
  CHECK(r.composite.goals ==
        std::vector<std::string>{"EXPLORE", "VISUAL_TRACK_OBJECT", "GRAB_OBJECT"});
  // Parameters of the task reach the node and the monitored conditions.
  CHECK(Node(r, "LocateTarget").params.Text("color") == std::optional<std::string_view>("yellow"));
}

TEST_CASE("resources choose the achiever: sonar only links SonarApproachTarget", "[planner]") {
  const auto r = PlanPaper("Find/Get", {DataSource::kLaser});
  REQUIRE(r.status == seq::PlanStatus::kOk);
  CHECK(HasLink(r, "SonarApproachTarget", "at-target", "Grab"));
  CHECK_FALSE(Has(r.behaviors, "LaserWallFollow"));
  CHECK_THAT(AllExplanation(r), Contains("LaserWallFollow lacks laser (left out)"));
  bool recorded = false;
  for (const auto& l : r.left_out) {
    recorded |= l.name == "LaserWallFollow" &&
                l.missing_data == std::vector<DataSource>{DataSource::kLaser};
  }
  CHECK(recorded);
}

TEST_CASE("backtracking: a dead-end achiever is undone and the next one linked", "[planner]") {
  // Q needs c and e (e from the initial state). P1 is preferred by description (no active
  // condition) but deletes e, so it would have to come both before Q (it produces c) and after
  // it (it threatens e): the planner backtracks to P2.
  const std::string lib = B("Q", "[c, e]", "[]", "[q-done]", "[]", "[]", "[GOAL_Q]") +
                          B("P1", "[]", "[]", "[c]", "[e]", "[]", "[HELP]") +
                          B("P2", "[f]", "[]", "[c]", "[]", "[sonar]", "[HELP]");
  const std::string op = "ops:\n  - name: T\n    state: [e, f]\n    tasks: [{goal: GOAL_Q}]\n";
  const auto r = PlanText(lib, op);
  INFO(AllExplanation(r));
  REQUIRE(r.status == seq::PlanStatus::kOk);
  CHECK(HasLink(r, "P2", "c", "Q"));
  CHECK(HasLink(r, "", "e", "Q"));
  CHECK(HasLink(r, "", "f", "P2"));
  CHECK_FALSE(Has(r.behaviors, "P1"));

  // Without sonar, P2 is gone and the threat cannot be resolved: the OP fails naming both
  // behaviors and the condition.
  const auto f = PlanText(lib, op, {DataSource::kSonar});
  REQUIRE(f.status == seq::PlanStatus::kFailed);
  const auto text = AllExplanation(f);
  CHECK_THAT(text, Contains("goal GOAL_Q (seq 1, rank 1) has no viable achiever"));
  CHECK_THAT(text, Contains("Q left out"));
  CHECK_THAT(text, Contains("unresolvable threat: P1 deletes 'e', which (initial state) "
                            "establishes for Q"));
}

TEST_CASE("threats are resolved by ordering constraints", "[planner]") {
  SECTION("a tie goes after the consumer") {
    const std::string lib = B("S", "[c]", "[]", "[s-done]", "[]", "[]", "[GOAL_S]") +
                            B("W", "[]", "[]", "[c]", "[]", "[]", "[HELP]") +
                            B("X", "[]", "[]", "[x-done]", "[c]", "[]", "[GOAL_X]");
    const auto r =
        PlanText(lib, "ops:\n  - name: T\n    tasks: [{goal: GOAL_S}, {goal: GOAL_X}]\n");
    INFO(AllExplanation(r));
    REQUIRE(r.status == seq::PlanStatus::kOk);
    CHECK(HasOrdering(r, "W", "S"));
    CHECK(HasOrdering(r, "S", "X"));
    CHECK_FALSE(HasOrdering(r, "X", "W"));
    CHECK(HasGate(r, "X", "s-done", true));  // X waits for S's adds
  }
  SECTION("a goal condition is kept true at the end: the threat goes before the producer") {
    // W achieves GOAL_W by adding c; S consumes c; X deletes c. X before W leaves c true.
    const std::string lib = B("S", "[c]", "[]", "[s-done]", "[]", "[]", "[GOAL_S]") +
                            B("W", "[]", "[]", "[c]", "[]", "[]", "[GOAL_W]") +
                            B("X", "[]", "[]", "[x-done]", "[c]", "[]", "[GOAL_X]");
    const auto r = PlanText(lib,
                            "ops:\n  - name: T\n    tasks: [{goal: GOAL_X}, {goal: GOAL_W}, "
                            "{goal: GOAL_S}]\n");
    INFO(AllExplanation(r));
    REQUIRE(r.status == seq::PlanStatus::kOk);
    CHECK(HasOrdering(r, "X", "W"));
    CHECK_FALSE(HasOrdering(r, "S", "X"));
  }
  SECTION("a condition of the initial state: its deleter comes after its consumer") {
    const std::string lib = B("S", "[c]", "[]", "[s-done]", "[]", "[]", "[GOAL_S]") +
                            B("X", "[]", "[]", "[x-done]", "[c]", "[]", "[GOAL_X]");
    const auto r = PlanText(lib,
                            "ops:\n  - name: T\n    state: [c]\n    tasks: [{goal: GOAL_X}, "
                            "{goal: GOAL_S}]\n");
    REQUIRE(r.status == seq::PlanStatus::kOk);
    CHECK(HasLink(r, "", "c", "S"));
    CHECK(HasOrdering(r, "S", "X"));
  }
}

TEST_CASE("passive conditions are never planned for", "[planner]") {
  // `threshold-min` is added by nothing, yet the avoiders plan: passive conditions are assumed.
  const auto r = PlanPaper("Deliver", {});
  REQUIRE(r.status == seq::PlanStatus::kOk);
  for (const auto& k : r.links) CHECK(k.condition != "threshold-min");
  CHECK(Has(r.composite.initial_passive, "threshold-min"));
  // An active condition nothing adds leaves its behavior out instead.
  const std::string lib = B("A", "[nope]", "[]", "[a-done]", "[]", "[]", "[GOAL]") +
                          B("B", "[]", "[wish]", "[a-done]", "[]", "[]", "[GOAL]");
  const auto s = PlanText(lib, "ops:\n  - name: T\n    tasks: [{goal: GOAL}]\n");
  REQUIRE(s.status == seq::PlanStatus::kOk);
  CHECK(s.behaviors == std::vector<std::string>{"B"});
  CHECK_THAT(AllExplanation(s), Contains("A left out: its active condition 'nope' cannot be "
                                         "established: no behavior in the library adds it"));
}

TEST_CASE("failure names the goal, and each behavior left out with the data it lacked",
          "[planner]") {
  SECTION("no sensors: Find/Get fails on EXPLORE and GRAB_OBJECT") {
    const auto r = PlanPaper("Find/Get", {DataSource::kLaser, DataSource::kSonar});
    REQUIRE(r.status == seq::PlanStatus::kFailed);
    const auto text = AllExplanation(r);
    CHECK_THAT(text, Contains("goal EXPLORE (seq 1, rank 1, maintain) has no viable achiever: "
                              "LaserWallFollow lacks laser; SonarWallFollow lacks sonar"));
    CHECK_THAT(text, Contains("goal GRAB_OBJECT (seq 2, rank 1) has no viable achiever: Grab left "
                              "out: its active condition 'at-target' cannot be established: "
                              "LaserApproachTarget lacks laser; SonarApproachTarget lacks sonar"));
    CHECK(r.behaviors.empty());
    CHECK(r.hierarchy.nodes.empty());
  }
  SECTION("a maintain task with no achiever still fails the OP") {
    const auto r = PlanPaper("Deliver", {DataSource::kLaser, DataSource::kSonar});
    REQUIRE(r.status == seq::PlanStatus::kFailed);
    CHECK_THAT(AllExplanation(r), Contains("goal AVOID_OBSTACLE_TARGET (seq 1, rank 2, maintain) "
                                           "has no viable achiever"));
  }
  SECTION("a goal no behavior has") {
    const auto r = PlanText(B("A", "[]", "[]", "[a]", "[]", "[]", "[GOAL]"),
                            "ops:\n  - name: T\n    tasks: [{goal: FLY}]\n");
    REQUIRE(r.status == seq::PlanStatus::kFailed);
    CHECK_THAT(AllExplanation(r), Contains("goal FLY (seq 1, rank 1) has no viable achiever: no "
                                           "behavior in the library has this goal"));
  }
  SECTION("Drop needs only the gripper: it plans with neither range sensor") {
    const auto r = PlanPaper("Drop", {DataSource::kLaser, DataSource::kSonar});
    REQUIRE(r.status == seq::PlanStatus::kOk);
    CHECK(r.behaviors == std::vector<std::string>{"Release"});
    CHECK(r.arbiter == "highest_activation");
  }
}

TEST_CASE("planning is deterministic and independent of the library's file order", "[planner]") {
  const std::string text = ReadText(kFixtures + "/paper_lib.yaml");
  // Split into entries and reverse them.
  std::vector<std::string> entries;
  std::size_t pos = text.find("  - name:");
  while (pos != std::string::npos) {
    const std::size_t next = text.find("  - name:", pos + 1);
    entries.push_back(text.substr(pos, next == std::string::npos ? std::string::npos : next - pos));
    pos = next;
  }
  REQUIRE(entries.size() == 12);
  std::string reversed = "behaviors:\n";
  for (auto it = entries.rbegin(); it != entries.rend(); ++it) reversed += *it;
  const auto forward_lib = seq::LoadLibrary({kFixtures + "/paper_lib.yaml"});
  const auto reversed_lib = seq::LoadLibraryFromString(reversed, "reversed.yaml");
  REQUIRE(reversed_lib.behaviors.front().name == forward_lib.behaviors.back().name);
  const auto ops = seq::LoadOps(kFixtures + "/table5.yaml");
  const std::vector<std::vector<DataSource>> columns = {
      {}, {DataSource::kSonar}, {DataSource::kLaser, DataSource::kSonar}, {DataSource::kLaser}};
  for (const auto& op : ops) {
    for (const auto& without : columns) {
      const auto a =
          seq::PlanResultToJson(seq::PlanOp(forward_lib, op, seq::OfflineContext(op, without)));
      const auto b =
          seq::PlanResultToJson(seq::PlanOp(reversed_lib, op, seq::OfflineContext(op, without)));
      const auto c =
          seq::PlanResultToJson(seq::PlanOp(forward_lib, op, seq::OfflineContext(op, without)));
      CHECK(a == b);
      CHECK(a == c);
    }
  }
}

TEST_CASE("the achiever rule looks at descriptions before names", "[planner]") {
  // Z_Lean needs one sensor, A_Heavy three: the lean one is linked although its name sorts last.
  const std::string lib = B("Q", "[c]", "[]", "[q]", "[]", "[]", "[GOAL_Q]") +
                          B("A_Heavy", "[]", "[]", "[c]", "[]", "[sonar, laser, bumpers]", "[H]") +
                          B("Z_Lean", "[]", "[]", "[c]", "[]", "[sonar]", "[H]");
  const auto r = PlanText(lib, "ops:\n  - name: T\n    tasks: [{goal: GOAL_Q}]\n");
  REQUIRE(r.status == seq::PlanStatus::kOk);
  CHECK(HasLink(r, "Z_Lean", "c", "Q"));
  CHECK_FALSE(Has(r.behaviors, "A_Heavy"));
}

TEST_CASE("an add-on behavior enters with no sequencer change (VFH)", "[planner]") {
  const auto lib = seq::LoadLibrary({kFixtures + "/paper_lib.yaml", kFixtures + "/vfh.yaml"});
  const auto ops = seq::LoadOps(kFixtures + "/hallway_op.yaml");
  const auto r = seq::PlanOp(lib, ops.at(0), seq::OfflineContext(ops.at(0), {}));
  INFO(AllExplanation(r));
  REQUIRE(r.status == seq::PlanStatus::kOk);
  CHECK(Has(r.behaviors, "VFH"));
  CHECK(Has(r.behaviors, "GoToXY"));
  // VFH serves XY_LOCATION (rank 1) and AVOID_OBSTACLE_TARGET (rank 2): it takes the larger.
  CHECK(Node(r, "VFH").rank == 2);
  CHECK(Node(r, "GoToXY").rank == 1);
  CHECK(r.arbiter == "highest_activation");
  // Without the laser, VFH is left out for lacking it and the sonar avoider serves.
  const auto s = seq::PlanOp(lib, ops.at(0), seq::OfflineContext(ops.at(0), {DataSource::kLaser}));
  REQUIRE(s.status == seq::PlanStatus::kOk);
  CHECK_FALSE(Has(s.behaviors, "VFH"));
  CHECK(Has(s.behaviors, "SonarAroundObstacle"));
}

TEST_CASE("a behavior serving several tasks gets all their params over its library params",
          "[planner]") {
  // VFH-like: serves a goal task (x, y, theta) and a maintain task (its own threshold), at the
  // larger rank; a library param is kept unless a task gives it.
  const std::string lib =
      "  - name: Both\n    implementation: impl\n    params: {speed: 0.5, x: 0}\n"
      "    initial: {active: [], passive: []}\n    post: {add: [at], delete: []}\n"
      "    data: []\n    goals: [GOTO, AVOID]\n    controls: [velocity]\n    vote: {min: 6, max: "
      "6}\n" +
      B("Driver", "[]", "[]", "[at]", "[]", "[]", "[GOTO]");
  const auto r = PlanText(
      lib,
      "ops:\n  - name: T\n    tasks:\n"
      "      - {goal: AVOID, seq: 1, rank: 2, maintain: true, params: {threshold_m: 0.6}}\n"
      "      - {goal: GOTO, seq: 1, rank: 1, params: {x: 5.5, y: -5.5, theta: 0}}\n");
  INFO(AllExplanation(r));
  REQUIRE(r.status == seq::PlanStatus::kOk);
  const auto& both = Node(r, "Both");
  CHECK(both.rank == 2);
  CHECK(both.params.Number("x") == 5.5);  // the task's x over the library's
  CHECK(both.params.Number("y") == -5.5);
  CHECK(both.params.Number("theta") == 0.0);
  CHECK(both.params.Number("threshold_m") == 0.6);
  CHECK(both.params.Number("speed") == 0.5);
  // A behavior gets only the params of the tasks it serves.
  CHECK(Node(r, "Driver").params.Number("x") == 5.5);
  CHECK(Node(r, "Driver").params.Find("threshold_m") == nullptr);
}

TEST_CASE("two tasks giving one parameter different values fail the OP, naming both", "[planner]") {
  const std::string lib = B("Goer", "[]", "[]", "[at]", "[]", "[]", "[GOTO, XY]");
  const auto r = PlanText(lib,
                          "ops:\n  - name: T\n    tasks:\n"
                          "      - {goal: XY, seq: 1, rank: 1, params: {x: 1.0, y: 1.0}}\n"
                          "      - {goal: GOTO, seq: 2, rank: 1, params: {x: 5.0, y: 1.0}}\n");
  CHECK(r.status == seq::PlanStatus::kFailed);
  CHECK_THAT(AllExplanation(r), Contains("tasks XY and GOTO give parameter 'x' different values"));
  // The same value twice is no conflict.
  const auto ok = PlanText(lib,
                           "ops:\n  - name: T\n    tasks:\n"
                           "      - {goal: XY, seq: 1, rank: 1, params: {x: 1.0, y: 1.0}}\n"
                           "      - {goal: GOTO, seq: 1, rank: 1, params: {x: 1, y: 1.0}}\n");
  INFO(AllExplanation(ok));
  CHECK(ok.status == seq::PlanStatus::kOk);
}

TEST_CASE("a hierarchy beyond UBF_HIERARCHY's capacity fails with the figures", "[planner]") {
  std::string lib;
  // 256 achievers and the root: one node more than the controller holds.
  for (int i = 0; i < dbhg::core::kMaxNodes; ++i) {
    lib += B("B" + std::to_string(i), "[]", "[]", "[g]", "[]", "[]", "[GOAL]");
  }
  const auto r = PlanText(lib, "ops:\n  - name: T\n    tasks: [{goal: GOAL}]\n");
  REQUIRE(r.status == seq::PlanStatus::kFailed);
  CHECK_THAT(AllExplanation(r), Contains("exceeds UBF_HIERARCHY's capacity: more than 256 nodes"));
}

TEST_CASE("backtracking is exhaustive but bounded by the search budget", "[planner]") {
  // Q needs c1..c4 (two achievers each), e from the initial state, and d, whose only achiever D
  // deletes e: D must come before Q and after it. The dead end shows only at d, after every
  // choice for c1..c4, so the search backtracks through 2^4 combinations before it gives up.
  std::string lib = B("Q", "[c1, c2, c3, c4, e, d]", "[]", "[q]", "[]", "[]", "[GOAL_Q]") +
                    B("D", "[]", "[]", "[d]", "[e]", "[]", "[HELP]");
  for (int i = 1; i <= 4; ++i) {
    const std::string c = "c" + std::to_string(i);
    lib += B("A" + std::to_string(i), "[]", "[]", "[" + c + "]", "[]", "[]", "[HELP]") +
           B("B" + std::to_string(i), "[]", "[]", "[" + c + "]", "[]", "[sonar]", "[HELP]");
  }
  const std::string op = "ops:\n  - name: T\n    state: [e]\n    tasks: [{goal: GOAL_Q}]\n";
  const auto full = PlanText(lib, op);
  REQUIRE(full.status == seq::PlanStatus::kFailed);
  CHECK_THAT(AllExplanation(full), Contains("unresolvable threat: D deletes 'e', which (initial "
                                            "state) establishes for Q"));

  const auto library = seq::LoadLibraryFromString("behaviors:\n" + lib, "lib.yaml");
  const auto ops = seq::LoadOpsFromString(op, "op.yaml");
  seq::PlanOptions tight;
  tight.max_search_nodes = 10;
  const auto cut = seq::PlanOp(library, ops.at(0), seq::OfflineContext(ops.at(0), {}), tight);
  REQUIRE(cut.status == seq::PlanStatus::kFailed);
  CHECK_THAT(AllExplanation(cut), Contains("Q left out: the search budget of 10 nodes ran out"));
}

TEST_CASE("PlanOp never throws: an OP with no tasks fails with a reason", "[planner]") {
  const auto lib = seq::LoadLibrary({kFixtures + "/paper_lib.yaml"});
  seq::Op empty;
  empty.name = "Empty";
  const auto r = seq::PlanOp(lib, empty, seq::OfflineContext(empty, {}));
  CHECK(r.status == seq::PlanStatus::kFailed);
  CHECK(r.explanation == std::vector<std::string>{"the OP has no tasks"});
  // An empty library: the goal has no achiever.
  const auto ops = seq::LoadOps(kFixtures + "/table5.yaml");
  const auto none = seq::PlanOp(seq::Library{}, ops.at(2), seq::OfflineContext(ops.at(2), {}));
  CHECK(none.status == seq::PlanStatus::kFailed);
  CHECK_THAT(AllExplanation(none), Contains("goal RELEASE_OBJECT (seq 1, rank 1) has no viable "
                                            "achiever: no behavior in the library has this goal"));
}

// The collection of one target as one OP (tools/plans/collect_one.yaml, issue 13): Table 5's
// Find/Get, Deliver and Drop as sequence steps 1, 2 and 3, planned with the shipped library. The
// parts are linked by conditions and ordered by gates; each assertion fails if that linking does.
TEST_CASE("one OP for a collection: Grab's carrying links to Release, the threat is ordered",
          "[planner]") {
  const auto lib = seq::LoadLibrary({DBHG_SHIPPED_LIBRARY});
  const auto ops = seq::LoadOps(std::string(DBHG_PLANS_DIR) + "/collect_one.yaml");
  REQUIRE(ops.size() == 1);
  const auto r = seq::PlanOp(lib, ops[0], seq::OfflineContext(ops[0], {}));
  INFO(AllExplanation(r));
  REQUIRE(r.status == seq::PlanStatus::kOk);
  CHECK(r.validation.passed);
  // The causal link: Grab (step 1) produces `carrying`, Release (step 3) needs it.
  CHECK(HasLink(r, "Grab", "carrying", "Release"));
  CHECK(HasOrdering(r, "Grab", "Release"));
  // The threat: Grab deletes `not-carrying`, which the initial state gives the explorers and the
  // approachers; a condition of the initial state has no producer, so Grab comes after them.
  for (const char* b : {"SonarCoverageExplore", "LaserCoverageExplore", "SonarApproachTarget",
                        "LaserApproachTarget"}) {
    INFO(b);
    CHECK(HasLink(r, "", "not-carrying", b));
    CHECK(HasOrdering(r, b, "Grab"));
    CHECK(HasGate(r, b, "not-carrying", true));
  }
  CHECK(r.links.size() == 5);
  // Gates. Grab: the approachers' adds (target in the gripper), not the explorers' `moving`
  // (a maintain predecessor has no completion).
  CHECK(HasGate(r, "Grab", "target-in-gripper", true));
  CHECK(HasGate(r, "Grab", "target-visible", true));
  CHECK_FALSE(HasGate(r, "Grab", "moving", true));
  // Deliver's behaviors (step 2) open on Find/Get's completion: the target held, lift up.
  for (const char* b : {"GoToXYT", "LaserAroundObstacle", "SonarAroundObstacle"}) {
    INFO(b);
    CHECK(Node(r, b).seq == 2);
    CHECK(HasGate(r, b, "carrying", true));
    CHECK(HasGate(r, b, "lift-up", true));
    CHECK(HasGate(r, b, "not-carrying", false));
  }
  // Release (step 3) opens on Deliver's completion (the goal pose, stopped) and on nothing it
  // changes itself (`carrying`, its linked condition, and Grab's adds), nor on Find/Get's
  // `target-visible`, gone once the target is in the bin.
  CHECK(Node(r, "Release").seq == 3);
  for (const char* c : {"desired-x-location", "desired-y-location", "desired-theta", "all-stop"}) {
    CHECK(HasGate(r, "Release", c, true));
  }
  CHECK(Node(r, "Release").gates.size() == 4);
  // Release, the later step, comes before Grab on the shared gripper: it wins their ties.
  std::vector<std::string> gripper;
  for (const auto& b : r.behaviors) {
    if (b == "Grab" || b == "Release") gripper.push_back(b);
  }
  CHECK(gripper == std::vector<std::string>{"Release", "Grab"});
  // The monitor's steps, and the composite's net effect: the target dropped, at the goal pose.
  REQUIRE(r.step_completion.size() == 3);
  auto first = r.step_completion[0];
  std::sort(first.begin(), first.end());
  CHECK(first == std::vector<std::pair<std::string, bool>>{{"carrying", true},
                                                           {"gripper-open", false},
                                                           {"lift-down", false},
                                                           {"lift-up", true},
                                                           {"not-carrying", false},
                                                           {"target-visible", true}});
  auto last = r.step_completion[2];
  std::sort(last.begin(), last.end());
  CHECK(last == std::vector<std::pair<std::string, bool>>{{"carrying", false},
                                                          {"gripper-open", true},
                                                          {"lift-down", true},
                                                          {"lift-up", false},
                                                          {"not-carrying", true}});
  CHECK(Has(r.composite.adds, "not-carrying"));
  CHECK(Has(r.composite.deletes, "carrying"));
  CHECK_FALSE(Has(r.composite.adds, "carrying"));
  CHECK(Has(r.composite.adds, "desired-x-location"));
}

TEST_CASE("later steps: gated on the step before, a later delete overrides an earlier add",
          "[planner]") {
  // A makes p (step 1), B needs p (step 2), C (step 3) deletes p on its way to q: a threat to
  // the link A -p-> B, and p is no goal at the end (C's delete is the net effect).
  const std::string lib = B("A", "[]", "[]", "[p]", "[]", "[]", "[GA]") +
                          B("B", "[p]", "[]", "[r]", "[]", "[]", "[GB]", "[gripper]") +
                          B("C", "[]", "[]", "[q]", "[p]", "[]", "[GC]", "[camera]");
  const auto r = PlanText(lib,
                          "ops:\n  - name: O\n    tasks:\n      - {goal: GA, seq: 1}\n"
                          "      - {goal: GB, seq: 2}\n      - {goal: GC, seq: 3}\n");
  INFO(AllExplanation(r));
  REQUIRE(r.status == seq::PlanStatus::kOk);
  CHECK(HasLink(r, "A", "p", "B"));
  CHECK(HasOrdering(r, "B", "C"));  // the threat, after the consumer
  CHECK_FALSE(HasOrdering(r, "C", "A"));
  CHECK(HasGate(r, "B", "p", true));        // its active condition, step 1's completion
  CHECK(HasGate(r, "C", "r", true));        // step 2's completion, B's add
  CHECK_FALSE(HasGate(r, "C", "p", true));  // step 1's (not the step before), its delete
  CHECK(r.composite.deletes == std::vector<std::string>{"p"});  // C's delete over A's add
  CHECK(r.composite.adds == std::vector<std::string>{"q", "r"});
  REQUIRE(r.step_completion.size() == 3);
  CHECK(r.step_completion[0] == std::vector<std::pair<std::string, bool>>{{"p", true}});
}

TEST_CASE("the derived data go with the odometry offline: --without odometry takes them too",
          "[planner]") {
  seq::Op op;
  const auto all = seq::OfflineContext(op, {});
  CHECK(all.available.count(DataSource::kPoseEstimate) == 1);
  CHECK(all.available.count(DataSource::kMap) == 1);
  const auto no_odometry = seq::OfflineContext(op, {DataSource::kOdometry});
  CHECK(no_odometry.available.count(DataSource::kOdometry) == 0);
  CHECK(no_odometry.available.count(DataSource::kPoseEstimate) == 0);
  CHECK(no_odometry.available.count(DataSource::kMap) == 0);
  const auto no_map = seq::OfflineContext(op, {DataSource::kMap});
  CHECK(no_map.available.count(DataSource::kOdometry) == 1);
  CHECK(no_map.available.count(DataSource::kMap) == 0);
}
