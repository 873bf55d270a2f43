// Behavior Library loader: the paper's library, add-ons, and every error with its location.

#include <catch2/catch.hpp>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sequencer/library_loader.h"

namespace seq = dbhg::sequencer;
using Catch::Matchers::Contains;

namespace {

const std::string kFixtures = DBHG_SEQ_FIXTURES;

// A valid one-behavior library whose entry lines can be replaced to make errors.
std::string Entry(const std::string& name = "A", const std::string& extra = "",
                  const std::string& data = "[sonar]", const std::string& controls = "[velocity]",
                  const std::string& goals = "[GOAL_A]") {
  return "  - name: " + name +
         "\n"
         "    implementation: impl_a\n"
         "    initial: {active: [], passive: []}\n"
         "    post: {add: [done-a], delete: []}\n"
         "    data: " +
         data + "\n" + "    goals: " + goals + "\n" + "    controls: " + controls + "\n" +
         "    vote: {min: 0, max: 3}\n" + extra;
}

// Loads `text` and returns the error message (empty when it loaded).
std::string ErrorOf(const std::string& text) {
  try {
    seq::LoadLibraryFromString(text, "lib.yaml");
  } catch (const seq::LoadError& e) {
    return e.what();
  }
  return "";
}

std::string OpErrorOf(const std::string& text) {
  try {
    seq::LoadOpsFromString(text, "ops.yaml");
  } catch (const seq::LoadError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the paper's library loads into typed descriptions", "[library]") {
  const auto lib = seq::LoadLibrary({kFixtures + "/paper_lib.yaml"});
  REQUIRE(lib.behaviors.size() == 12);
  const auto* lao = lib.Find("LaserAroundObstacle");
  REQUIRE(lao != nullptr);
  CHECK(lao->implementation == "around_obstacle");
  CHECK(lao->initial_active == std::vector<std::string>{"not-carrying"});
  CHECK(lao->initial_passive == std::vector<std::string>{"threshold-min"});
  CHECK(lao->adds == std::vector<std::string>{"avoid-obstacle-target"});
  CHECK(lao->data == std::vector<dbhg::core::DataSource>{dbhg::core::DataSource::kLaser});
  CHECK(lao->controls == std::vector<dbhg::core::Control>{dbhg::core::Control::kVelocity,
                                                          dbhg::core::Control::kRotationVelocity});
  CHECK(lao->vote_min == 0.0);
  CHECK(lao->vote_max == 7.0);
  REQUIRE(lao->params.count("sensor") == 1);
  CHECK(lao->params.at("sensor").is_text);
  CHECK(lao->params.at("sensor").text == "laser");
  CHECK(lao->params.at("threshold_m").number == Approx(0.6));
  CHECK(lao->mark.line > 1);
  CHECK(lao->mark.file == kFixtures + "/paper_lib.yaml");
}

TEST_CASE("an add-on library merges after the base library", "[library]") {
  const auto lib = seq::LoadLibrary({kFixtures + "/paper_lib.yaml", kFixtures + "/vfh.yaml"});
  REQUIRE(lib.behaviors.size() == 13);
  REQUIRE(lib.Find("VFH") != nullptr);
  CHECK(lib.Find("VFH")->goals == std::vector<std::string>{"XY_LOCATION", "AVOID_OBSTACLE_TARGET"});
  const auto behaviors = nlohmann::json::parse(seq::LibraryToJson(lib)).at("behaviors");
  REQUIRE(behaviors.size() == 13);
  const auto& vfh = behaviors.at(12);  // the add-on's, after the base library's 12
  CHECK(vfh.at("name") == "VFH");
  CHECK(vfh.at("implementation") == "vfh");
  CHECK(vfh.at("data") == nlohmann::json::array({"position", "laser", "odometry"}));
}

TEST_CASE("a name defined twice across files names both places", "[library]") {
  try {
    seq::LoadLibrary({kFixtures + "/vfh.yaml", kFixtures + "/vfh.yaml"});
    FAIL("duplicate accepted");
  } catch (const seq::LoadError& e) {
    CHECK_THAT(e.what(), Contains("vfh.yaml:3:"));
    CHECK_THAT(e.what(), Contains("behaviors[0].name"));
    CHECK_THAT(e.what(), Contains("duplicate behavior name 'VFH'"));
    CHECK_THAT(e.what(), Contains("first defined at"));
  }
}

TEST_CASE("library errors name file, line, column, field and what is valid", "[library]") {
  const std::string head = "behaviors:\n";
  SECTION("a valid entry loads") { CHECK(ErrorOf(head + Entry()).empty()); }
  SECTION("unknown key") {
    const auto e = ErrorOf(head + Entry("A", "    colour: red\n"));
    CHECK_THAT(e, Contains("lib.yaml:10:5: behaviors[0].colour: unknown key 'colour'"));
    CHECK_THAT(e, Contains("valid: name, implementation, params, initial, post"));
  }
  SECTION("unknown key inside initial") {
    const std::string text =
        "behaviors:\n  - name: A\n    implementation: x\n"
        "    initial: {active: [], pasive: [b]}\n"
        "    post: {add: [a]}\n    data: []\n    goals: [G]\n"
        "    controls: [velocity]\n    vote: {min: 0, max: 1}\n";
    const auto e = ErrorOf(text);
    CHECK_THAT(e, Contains("lib.yaml:4:27: behaviors[0].initial.pasive: unknown key"));
    CHECK_THAT(e, Contains("valid: active, passive"));
  }
  SECTION("duplicate names in one file") {
    const auto e = ErrorOf(head + Entry("A") + Entry("A"));
    CHECK_THAT(e, Contains("lib.yaml:10:11: behaviors[1].name: duplicate behavior name 'A'"));
    CHECK_THAT(e, Contains("first defined at lib.yaml:2:5"));
  }
  SECTION("data outside the vocabulary") {
    const auto e = ErrorOf(head + Entry("A", "", "[sonar, lidar]"));
    CHECK_THAT(e, Contains("lib.yaml:6:19: behaviors[0].data[1]: 'lidar' is not a data source"));
    CHECK_THAT(e, Contains("valid: position, odometry, sonar, laser, blobfinder, gripper, bumpers, "
                           "pose-estimate, map"));
  }
  SECTION("control outside the vocabulary") {
    const auto e = ErrorOf(head + Entry("A", "", "[sonar]", "[velocity, arm]"));
    CHECK_THAT(e, Contains("lib.yaml:8:26: behaviors[0].controls[1]: 'arm' is not a control"));
    CHECK_THAT(e, Contains("valid: velocity, rotation_velocity, gripper, camera"));
  }
  SECTION("empty goals") {
    const auto e = ErrorOf(head + Entry("A", "", "[sonar]", "[velocity]", "[]"));
    CHECK_THAT(e, Contains("lib.yaml:7:12: behaviors[0].goals: a behavior must achieve at least"));
    CHECK_THAT(e, Contains("valid: a non-empty list"));
  }
  SECTION("missing required key") {
    const std::string text =
        "behaviors:\n  - name: A\n    implementation: x\n"
        "    initial: {}\n    post: {add: [a]}\n    data: []\n"
        "    controls: [velocity]\n    vote: {min: 0, max: 1}\n";
    const auto e = ErrorOf(text);
    CHECK_THAT(e, Contains("lib.yaml:2:5: behaviors[0].goals: missing required key 'goals'"));
  }
  SECTION("a name that does not fit a 32-byte field") {
    const auto e = ErrorOf(head + Entry(std::string(32, 'N')));
    CHECK_THAT(e, Contains("lib.yaml:2:11: behaviors[0].name:"));
    CHECK_THAT(e, Contains("at most 31 bytes are valid"));
    CHECK(ErrorOf(head + Entry(std::string(31, 'N'))).empty());
  }
  SECTION("a vote range upside down") {
    std::string text = head + Entry();
    text.replace(text.find("{min: 0, max: 3}"), 16, "{min: 4, max: 3}");
    const auto e = ErrorOf(text);
    CHECK_THAT(e, Contains("lib.yaml:9:11: behaviors[0].vote: min 4, max 3 is not a vote range"));
    CHECK_THAT(e, Contains("valid: 0 <= min <= max"));
  }
  SECTION("a vote that is not a number") {
    std::string text = head + Entry();
    text.replace(text.find("max: 3"), 6, "max: high");
    CHECK_THAT(ErrorOf(text), Contains("behaviors[0].vote.max: 'high' is not a number"));
  }
  SECTION("a condition both active and passive") {
    std::string text = head + Entry();
    text.replace(text.find("{active: [], passive: []}"), 25, "{active: [x], passive: [x]}");
    CHECK_THAT(ErrorOf(text), Contains("behaviors[0].initial.passive[0]: 'x' is both active and "
                                       "passive"));
  }
  SECTION("a condition both added and deleted") {
    std::string text = head + Entry();
    text.replace(text.find("delete: []"), 10, "delete: [done-a]");
    CHECK_THAT(ErrorOf(text), Contains("behaviors[0].post.delete[0]: 'done-a' is both added"));
  }
  SECTION("a data source listed twice") {
    CHECK_THAT(ErrorOf(head + Entry("A", "", "[sonar, sonar]")),
               Contains("lib.yaml:6:19: behaviors[0].data[1]: 'sonar' is listed twice"));
  }
  SECTION("a key given twice") {
    CHECK_THAT(ErrorOf(head + Entry("A", "    data: [laser]\n")),
               Contains("lib.yaml:10:5: behaviors[0].data: key 'data' given twice"));
  }
  SECTION("wrong shape") {
    CHECK_THAT(ErrorOf("behaviors: {A: 1}\n"),
               Contains("lib.yaml:1:12: behaviors: expected a list of behaviors"));
    CHECK_THAT(ErrorOf("behavior: []\n"),
               Contains("lib.yaml:1:1: (top level).behavior: unknown key 'behavior'; valid: "
                        "behaviors"));
    CHECK_THAT(ErrorOf(""), Contains("lib.yaml:1:1: behaviors: the file is empty"));
  }
  SECTION("YAML syntax error") {
    CHECK_THAT(ErrorOf("behaviors: [\n  - name: A\n"), Contains("lib.yaml:"));
    CHECK_THAT(ErrorOf("behaviors: [\n  - name: A\n"), Contains("YAML syntax error"));
  }
}

TEST_CASE("a missing file is an error naming it", "[library]") {
  try {
    seq::LoadLibrary({"/nonexistent/lib.yaml"});
    FAIL("loaded a missing file");
  } catch (const seq::LoadError& e) {
    CHECK_THAT(e.what(), Contains("/nonexistent/lib.yaml: (file): cannot open"));
  }
}

TEST_CASE("warnings: an active condition nothing adds, achievers sharing no add", "[library]") {
  const std::string text =
      "behaviors:\n" + Entry("A") +
      "  - name: B\n    implementation: impl_b\n"
      "    initial: {active: [door-open], passive: []}\n"
      "    post: {add: [other], delete: []}\n    data: []\n    goals: [GOAL_A]\n"
      "    controls: [velocity]\n    vote: {min: 0, max: 3}\n";
  const auto lib = seq::LoadLibraryFromString(text, "lib.yaml");
  REQUIRE(lib.warnings.size() == 2);
  CHECK_THAT(lib.warnings[0], Contains("lib.yaml:10:5: behaviors 'B': active initial condition "
                                       "'door-open' is added by no behavior"));
  CHECK_THAT(lib.warnings[1], Contains("goal 'GOAL_A': its achievers (A, B) share no add"));
  // The paper's library: every active condition can be added by something.
  const auto paper = seq::LoadLibrary({kFixtures + "/paper_lib.yaml"});
  for (const auto& w : paper.warnings) CHECK_THAT(w, !Contains("active initial condition"));
}

TEST_CASE("objectives plans load with defaults, and their errors are located", "[library]") {
  const auto ops = seq::LoadOps(kFixtures + "/table5.yaml");
  REQUIRE(ops.size() == 3);
  CHECK(ops[0].name == "Find/Get");
  REQUIRE(ops[0].tasks.size() == 3);
  CHECK(ops[0].tasks[0].maintain);
  CHECK(ops[0].tasks[1].params.at("color").text == "yellow");
  CHECK(ops[0].tasks[2].seq == 2);
  CHECK(ops[1].tasks[0].rank == 2);
  CHECK(ops[1].tasks[1].params.at("y").number == Approx(-5.5));
  CHECK(ops[2].state.empty());

  CHECK_THAT(OpErrorOf("ops:\n  - name: X\n    tasks:\n      - {goal: G, sq: 1}\n"),
             Contains("ops.yaml:4:19: ops[0].tasks[0].sq: unknown key 'sq'; valid: goal, seq, "
                      "rank, maintain, params"));
  CHECK_THAT(OpErrorOf("ops:\n  - name: X\n    tasks:\n      - {goal: G, seq: one}\n"),
             Contains("ops.yaml:4:24: ops[0].tasks[0].seq: 'one' is not an integer"));
  CHECK_THAT(OpErrorOf("ops:\n  - name: X\n    tasks:\n      - {goal: G, seq: 0}\n"),
             Contains("ops[0].tasks[0].seq: 0 is out of range; valid: integers >= 1"));
  CHECK_THAT(OpErrorOf("ops:\n  - name: X\n    tasks: []\n"),
             Contains("ops.yaml:3:12: ops[0].tasks: expected a non-empty list of tasks"));
  CHECK_THAT(OpErrorOf("plans: []\n"), Contains("ops.yaml:1:1: ops: missing key 'ops'"));
  CHECK_THAT(OpErrorOf("ops:\n  - name: X\n    policy: eco\n    tasks: [{goal: G}]\n"),
             Contains("ops[0].policy: 'eco' is not a policy; valid: none, strict, lenient"));
  CHECK_THAT(OpErrorOf("ops:\n  - name: X\n    tasks: [{goal: G}, {goal: G}]\n"),
             Contains("ops[0].tasks[1].goal: goal 'G' appears twice"));
}

TEST_CASE("LoadLibrary with no file is an error", "[library]") {
  try {
    seq::LoadLibrary({});
    FAIL("accepted no file");
  } catch (const seq::LoadError& e) {
    CHECK_THAT(e.what(), Contains("--behaviors: no library file given"));
  }
}
