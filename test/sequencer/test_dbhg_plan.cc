// dbhg_plan's command line (DESIGN.md section 5): --json, --dot, --list, --table, exit codes.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using Json = nlohmann::ordered_json;  // keeps the printed key order
using Names = std::vector<std::string>;

const std::string kExe = DBHG_PLAN_EXE;
const std::string kFixtures = DBHG_SEQ_FIXTURES;
const std::string kLib = "--behaviors " + kFixtures + "/paper_lib.yaml";
const std::string kOps = "--op " + kFixtures + "/table5.yaml";

struct Run {
  int status = -1;
  std::string out;
};

// Runs dbhg_plan with `args`; stdout captured, stderr appended when `with_stderr`.
Run Plan(const std::string& args, bool with_stderr = false) {
  const std::string command = kExe + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  Run run;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.out.append(buffer, n);
  const int raw = pclose(pipe);
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return run;
}

// The keys of `object` in their printed order.
Names Keys(const Json& object) {
  Names keys;
  for (const auto& item : object.items()) keys.push_back(item.key());
  return keys;
}

// The one element of `array` whose `key` is `value` (a failed REQUIRE when there is none).
const Json& Find(const Json& array, const std::string& key, const std::string& value) {
  const auto it =
      std::find_if(array.begin(), array.end(), [&](const Json& e) { return e.at(key) == value; });
  REQUIRE(it != array.end());
  return *it;
}

// The --table --json cell of `op` under `sensors`.
const Json& Cell(const Json& table, const std::string& op, const std::string& sensors) {
  const auto it = std::find_if(table.begin(), table.end(), [&](const Json& c) {
    return c.at("op") == op && c.at("sensors") == sensors;
  });
  REQUIRE(it != table.end());
  return *it;
}

}  // namespace

TEST_CASE("dbhg_plan --help and bad input", "[dbhg_plan]") {
  const auto help = Plan("--help");
  CHECK(help.status == 0);
  CHECK_THAT(help.out, Contains("usage: dbhg_plan --behaviors LIB.yaml"));

  const auto unknown = Plan(kLib + " " + kOps + " --frobnicate", true);
  CHECK(unknown.status == 2);
  CHECK_THAT(unknown.out, Contains("unknown argument '--frobnicate'"));

  const auto bad_data = Plan(kLib + " " + kOps + " --without lidar", true);
  CHECK(bad_data.status == 2);
  CHECK_THAT(bad_data.out, Contains("'lidar' is not a data source; valid: position"));

  const auto no_lib = Plan(kOps, true);
  CHECK(no_lib.status == 2);
  CHECK_THAT(no_lib.out, Contains("--behaviors LIB.yaml is required"));

  const auto missing = Plan("--behaviors /nonexistent.yaml " + kOps, true);
  CHECK(missing.status == 2);
  CHECK_THAT(missing.out, Contains("/nonexistent.yaml: (file): cannot open"));

  // A library error stops with its location (the OP file is not a library).
  const auto wrong = Plan("--behaviors " + kFixtures + "/table5.yaml " + kOps, true);
  CHECK(wrong.status == 2);
  CHECK_THAT(wrong.out, Contains("table5.yaml:2:1: (top level).deliberator: unknown key"));
}

TEST_CASE("dbhg_plan --json: every OP planned exits 0, deterministic", "[dbhg_plan]") {
  const auto a = Plan(kLib + " " + kOps + " --json");
  REQUIRE(a.status == 0);
  const Json json = Json::parse(a.out);
  CHECK(Keys(json) == Names{"ops"});
  const Json& ops = json.at("ops");
  REQUIRE(ops.size() == 3);
  // DESIGN.md section 5's fields, in its order.
  CHECK(Keys(ops[0]) == Names{"name", "status", "arbiter", "behaviors", "hierarchy", "ordering",
                              "links", "composite", "left_out", "validation", "explanation"});
  CHECK(ops[0].at("name") == "Find/Get");
  CHECK(ops[0].at("status") == "ok");
  CHECK(ops[0].at("arbiter") == "utility_fusion");
  const Json ordering =
      Json::array({Json::array({"Release", "Grab"}), Json::array({"LaserApproachTarget", "Grab"}),
                   Json::array({"LocateTarget", "LaserApproachTarget"})});
  CHECK(ops[0].at("ordering") == ordering);
  const Json& drop = Find(ops, "name", "Drop");
  CHECK(drop.at("status") == "ok");
  CHECK(drop.at("arbiter") == "highest_activation");
  CHECK(drop.at("behaviors") == Json::array({"Release"}));
  CHECK(Keys(drop.at("composite")) ==
        Names{"initial", "post", "data", "goals", "controls", "vote"});
  // Integral numbers print as integers: Release's vote {min: 0, max: 5} reads back as 0 and 5.
  const Json& release = Find(drop.at("hierarchy").at("nodes"), "name", "Release");
  CHECK(Keys(release) == Names{"kind", "parent", "type", "name", "rank", "seq", "vote", "controls",
                               "params", "enable_when"});
  CHECK(release.at("vote").at("min").is_number_integer());
  CHECK(release.at("vote") == Json{{"min", 0}, {"max", 5}});
  // No timings in the JSON: two runs print the same bytes.
  const auto b = Plan(kLib + " " + kOps + " --json");
  CHECK(a.out == b.out);
  // Timings go to stderr.
  CHECK_THAT(Plan(kLib + " " + kOps + " --json", true).out, Contains("dbhg_plan: planned Drop in"));
}

TEST_CASE("dbhg_plan --without: a failed OP exits 1 and still prints JSON", "[dbhg_plan]") {
  const auto r = Plan(kLib + " " + kOps + " --without laser,sonar --json");
  CHECK(r.status == 1);
  const Json ops = Json::parse(r.out).at("ops");
  const Json& find_get = Find(ops, "name", "Find/Get");
  CHECK(find_get.at("status") == "failed");
  CHECK(find_get.at("arbiter").is_null());
  const auto explanation = find_get.at("explanation").get<Names>();
  CHECK(std::any_of(explanation.begin(), explanation.end(), [](const std::string& e) {
    return e.find("LaserWallFollow lacks laser; SonarWallFollow lacks sonar") != std::string::npos;
  }));
  CHECK(Find(ops, "name", "Drop").at("status") == "ok");
}

TEST_CASE("dbhg_plan --list prints the merged library", "[dbhg_plan]") {
  const auto r = Plan(kLib + " --behaviors " + kFixtures + "/vfh.yaml --list");
  REQUIRE(r.status == 0);
  const Json library = Json::parse(r.out);
  CHECK(Keys(library) == Names{"behaviors", "warnings"});
  const Json& behaviors = library.at("behaviors");
  REQUIRE(!behaviors.empty());
  CHECK(Keys(behaviors[0]) == Names{"name", "implementation", "params", "initial", "post", "data",
                                    "goals", "controls", "vote", "source"});
  CHECK(behaviors[0].at("name") == "LaserAroundObstacle");
  CHECK(behaviors[0].at("implementation") == "around_obstacle");
  const Json& vfh = Find(behaviors, "name", "VFH");
  CHECK(vfh.at("implementation") == "vfh");
  CHECK(vfh.at("goals") == Json::array({"XY_LOCATION", "AVOID_OBSTACLE_TARGET"}));
}

TEST_CASE("dbhg_plan --table answers Table 6's layout", "[dbhg_plan]") {
  const auto r = Plan(kLib + " " + kOps + " --table");
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("Find/Get\n  Sensors   Arbiter              Behaviors\n"));
  CHECK_THAT(r.out, Contains("  Neither   N/A                  Failed\n"));
  CHECK_THAT(r.out, Contains("  Neither   highest_activation   Release\n"));
  const auto j = Plan(kLib + " " + kOps + " --table --json");
  REQUIRE(j.status == 0);
  const Json table = Json::parse(j.out).at("table");
  const Json& cell = Cell(table, "Deliver", "Neither");
  CHECK(Keys(cell) == Names{"op", "sensors", "status", "arbiter", "behaviors", "explanation"});
  CHECK(cell.at("status") == "failed");
  CHECK(cell.at("arbiter").is_null());
}

TEST_CASE("dbhg_plan --dot renders with Graphviz", "[dbhg_plan]") {
  const auto r = Plan(kLib + " " + kOps + " --dot");
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, StartsWith("digraph dbhg {"));
  CHECK_THAT(r.out, Contains("label=\"Find/Get\""));
  CHECK_THAT(r.out, Contains("label=\"Grab\\n(grab, rank 1, seq 2)\\nwhen at-target\\n"));
  // Orderings: the causal link's labelled with its condition, a threat's "before".
  CHECK_THAT(r.out, Contains("color=blue, fontcolor=blue, label=\"at-target\"]"));
  // graphviz is one of the packages tools/test installs.
  REQUIRE(std::system("command -v dot >/dev/null 2>&1") == 0);
  const auto dir = std::filesystem::temp_directory_path();
  const std::string stem = "dbhg_plan_test_" + std::to_string(::getpid());
  const std::string dot_path = (dir / (stem + ".dot")).string();
  const std::string png_path = (dir / (stem + ".png")).string();
  std::ofstream(dot_path) << r.out;
  REQUIRE(std::system(("dot -Tpng " + dot_path + " -o " + png_path).c_str()) == 0);
  std::ifstream png(png_path, std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  CHECK(std::string(magic + 1, 3) == "PNG");
  std::filesystem::remove(dot_path);
  std::filesystem::remove(png_path);
}

TEST_CASE("the shipped library answers Table 6 (robust cells only)", "[dbhg_plan]") {
  const std::string shipped = DBHG_SHIPPED_LIBRARY;
  REQUIRE(std::ifstream(shipped).good());
  // Loads with no error (exit 0 on --list), and the cells every library must agree on: Drop
  // needs only the gripper; with neither range sensor nothing explores or avoids.
  REQUIRE(Plan("--behaviors " + shipped + " --list").status == 0);
  // The shipped plan file: its Find/Get starts `not-carrying` (the explorers' active condition)
  // and its Drop `carrying` (Release's), which the paper's Table 5 fixture does not state.
  const auto t =
      Plan("--behaviors " + shipped + " --op " + DBHG_PLANS_DIR + "/collect.yaml --table --json");
  REQUIRE(t.status == 0);
  const Json table = Json::parse(t.out).at("table");
  for (const char* sensors : {"Both", "Laser", "Neither", "Sonar"}) {
    INFO("Drop under " << sensors);
    const Json& drop = Cell(table, "Drop", sensors);
    CHECK(drop.at("status") == "ok");
    CHECK(drop.at("arbiter") == "highest_activation");
    CHECK(drop.at("behaviors") == Json::array({"Release"}));
  }
  CHECK(Cell(table, "Find/Get", "Neither").at("status") == "failed");
  CHECK(Cell(table, "Deliver", "Neither").at("status") == "failed");
  CHECK(Cell(table, "Deliver", "Both").at("status") == "ok");
}

TEST_CASE("the paper fixture's Table 6, every cell (docs/TABLE6.md)", "[dbhg_plan]") {
  const auto t = Plan(kLib + " " + kOps + " --table --json");
  REQUIRE(t.status == 0);
  const auto table = Json::parse(t.out).at("table");
  auto cell = [&](const std::string& op, const std::string& sensors, const std::string& status,
                  const std::string& arbiter = "", const Names& behaviors = {}) {
    INFO(op << " under " << sensors);
    int found = 0;
    for (const auto& c : table) {
      if (c.at("op") != op || c.at("sensors") != sensors) continue;
      ++found;
      CHECK(c.at("status") == status);
      if (status != "ok") continue;
      CHECK(c.at("arbiter") == arbiter);
      CHECK(c.at("behaviors").get<Names>() == behaviors);
    }
    CHECK(found == 1);
  };
  cell("Find/Get", "Both", "ok", "utility_fusion",
       {"Release", "Grab", "LaserApproachTarget", "LaserWallFollow", "SonarWallFollow",
        "LocateTarget"});
  cell("Find/Get", "Laser", "ok", "utility_fusion",
       {"Release", "Grab", "LaserApproachTarget", "LaserWallFollow", "LocateTarget"});
  cell("Find/Get", "Neither", "failed");
  cell("Find/Get", "Sonar", "ok", "utility_fusion",
       {"Release", "Grab", "SonarApproachTarget", "SonarWallFollow", "LocateTarget"});
  cell("Deliver", "Both", "ok", "utility_fusion",
       {"LaserAroundObstacle", "SonarAroundObstacle", "GoToXYT", "Release"});
  cell("Deliver", "Laser", "ok", "utility_fusion", {"LaserAroundObstacle", "GoToXYT", "Release"});
  cell("Deliver", "Neither", "failed");
  cell("Deliver", "Sonar", "ok", "utility_fusion", {"Release", "SonarAroundObstacle", "GoToXYT"});
  for (const char* sensors : {"Both", "Laser", "Neither", "Sonar"}) {
    cell("Drop", sensors, "ok", "highest_activation", {"Release"});
  }
  CHECK(table.size() == 12);
}
