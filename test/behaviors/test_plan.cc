// The library against the sequencer's planner, through its command line (the sequencer never
// links behaviors/, and this test links neither): dbhg_plan must make of lib.yaml and the
// Table 5 OPs the hierarchies of Table 6, with the differences docs/BEHAVIORS.md gives, for
// each sensor availability; and adding vfh.yaml must add VFH to the hallway and Deliver OPs (the
// laser ones), where it plans, gets its goal from the tasks it serves and validates.

#include <catch2/catch.hpp>

#include <cstdio>
#include <map>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

namespace dbhg::behaviors::test {
namespace {

struct Node {
  int rank = -1;
  std::map<std::string, std::string> params;  // as printed (numbers in their JSON form)
};

struct Planned {
  std::string status;
  std::string arbiter;
  std::set<std::string> behaviors;
  std::map<std::string, Node> nodes;  // behavior nodes by name
  bool validated = false;
};

// Runs dbhg_plan --json and parses its output (JSON is YAML).
std::map<std::string, Planned> Plan(const std::string& extra,
                                    const std::string& op_file = std::string(DBHG_TEST_DIR) +
                                                                 "/table5.yaml") {
  const std::string cmd = std::string(DBHG_PLAN) + " --behaviors " + DBHG_BEHAVIORS_DIR +
                          "/lib.yaml " + extra + " --op " + op_file + " --json 2>/dev/null";
  std::FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int rc = pclose(p);
  INFO(cmd << " exited " << rc);
  REQUIRE(!out.empty());
  std::map<std::string, Planned> result;
  for (const YAML::Node& op : YAML::Load(out)["ops"]) {
    Planned pl;
    pl.status = op["status"].as<std::string>();
    if (op["arbiter"] && !op["arbiter"].IsNull()) pl.arbiter = op["arbiter"].as<std::string>();
    for (const YAML::Node& b : op["behaviors"]) pl.behaviors.insert(b.as<std::string>());
    if (op["hierarchy"] && op["hierarchy"]["nodes"]) {
      for (const YAML::Node& yn : op["hierarchy"]["nodes"]) {
        if (yn["kind"].as<std::string>() != "behavior") continue;
        Node node;
        node.rank = yn["rank"].as<int>();
        for (const auto& kv : yn["params"])
          node.params[kv.first.as<std::string>()] = kv.second.as<std::string>();
        pl.nodes[yn["name"].as<std::string>()] = node;
      }
    }
    pl.validated =
        op["validation"] && op["validation"]["passed"] && op["validation"]["passed"].as<bool>();
    result[op["name"].as<std::string>()] = pl;
  }
  return result;
}

using Names = std::set<std::string>;

TEST_CASE("Table 6 with both sensors", "[plan]") {
  auto r = Plan("");
  CHECK(r["Find/Get"].status == "ok");
  CHECK(r["Find/Get"].arbiter == "utility_fusion");
  CHECK(r["Find/Get"].behaviors == Names{"SonarCoverageExplore", "LaserCoverageExplore",
                                         "LocateTarget", "SonarApproachTarget",
                                         "LaserApproachTarget", "Grab"});
  CHECK(r["Deliver"].status == "ok");
  CHECK(r["Deliver"].arbiter == "highest_activation");
  CHECK(r["Deliver"].behaviors == Names{"GoToXYT", "SonarAroundObstacle", "LaserAroundObstacle"});
  CHECK(r["Drop"].behaviors == Names{"Release"});
  CHECK(r["Drop"].arbiter == "highest_activation");
  // The hallway baseline: GoToXY and the avoiders, no VFH.
  CHECK(r["Hallway"].behaviors == Names{"GoToXY", "SonarAroundObstacle", "LaserAroundObstacle"});
}

TEST_CASE("Table 6 with the laser only", "[plan]") {
  auto r = Plan("--without sonar");
  CHECK(r["Find/Get"].status == "failed");  // exploring needs the sonar ring
  CHECK(r["Deliver"].status == "ok");
  CHECK(r["Deliver"].behaviors == Names{"GoToXYT", "LaserAroundObstacle"});
  CHECK(r["Drop"].behaviors == Names{"Release"});
}

TEST_CASE("Table 6 with neither", "[plan]") {
  auto r = Plan("--without laser,sonar");
  CHECK(r["Find/Get"].status == "failed");
  CHECK(r["Deliver"].status == "failed");  // no avoider: the maintain task fails the OP
  CHECK(r["Drop"].status == "ok");
  CHECK(r["Drop"].behaviors == Names{"Release"});
}

TEST_CASE("Table 6 with the sonar only", "[plan]") {
  auto r = Plan("--without laser");
  CHECK(r["Find/Get"].status == "ok");
  CHECK(r["Find/Get"].arbiter == "utility_fusion");
  CHECK(r["Find/Get"].behaviors ==
        Names{"SonarCoverageExplore", "LocateTarget", "SonarApproachTarget", "Grab"});
  CHECK(r["Deliver"].behaviors == Names{"GoToXYT", "SonarAroundObstacle"});
  CHECK(r["Drop"].behaviors == Names{"Release"});
}

const std::string kVfhYaml = std::string("--behaviors ") + DBHG_BEHAVIORS_DIR + "/vfh.yaml";

TEST_CASE("Adding vfh.yaml adds VFH to the hallway and to Deliver, where it validates", "[plan]") {
  const auto base = Plan("");
  auto r = Plan(kVfhYaml);
  // Hallway: VFH serves XY_LOCATION (rank 1) and AVOID_OBSTACLE_TARGET (rank 2): rank 2.
  CHECK(r["Hallway"].status == "ok");
  CHECK(r["Hallway"].validated);
  CHECK(r["Hallway"].behaviors ==
        Names{"GoToXY", "SonarAroundObstacle", "LaserAroundObstacle", "VFH"});
  CHECK(r["Hallway"].nodes["VFH"].rank == 2);
  CHECK(r["Hallway"].nodes["VFH"].params["x"] == "5");
  CHECK(r["Hallway"].nodes["VFH"].params["y"] == "4");
  CHECK(r["Hallway"].nodes["VFH"].params.count("theta") == 0);  // XY_LOCATION gives no heading
  // Deliver: VFH serves GOTO_XYT and AVOID_OBSTACLE_TARGET; its params are the library's with
  // both tasks' over them, so it gets GOTO_XYT's x, y and theta, and reaches the goal itself.
  CHECK(r["Deliver"].status == "ok");
  CHECK(r["Deliver"].validated);
  CHECK(r["Deliver"].arbiter == "highest_activation");
  CHECK(r["Deliver"].behaviors ==
        Names{"GoToXYT", "SonarAroundObstacle", "LaserAroundObstacle", "VFH"});
  const Node& vfh = r["Deliver"].nodes["VFH"];
  CHECK(vfh.rank == 2);
  CHECK(vfh.params.at("x") == "5.5");
  CHECK(vfh.params.at("y") == "-5.5");
  CHECK(vfh.params.at("theta") == "0");
  CHECK(vfh.params.at("threshold") == "400");  // the library's own params stay
  CHECK(r["Deliver"].nodes["GoToXYT"].rank == 1);
  CHECK(r["Find/Get"].behaviors == base.at("Find/Get").behaviors);
  CHECK(r["Drop"].behaviors == base.at("Drop").behaviors);
}

TEST_CASE("With vfh.yaml, Deliver per sensor availability", "[plan]") {
  auto laser = Plan(kVfhYaml + " --without sonar");
  CHECK(laser["Deliver"].status == "ok");
  CHECK(laser["Deliver"].validated);
  CHECK(laser["Deliver"].behaviors == Names{"GoToXYT", "LaserAroundObstacle", "VFH"});
  auto sonar = Plan(kVfhYaml + " --without laser");  // VFH needs the laser
  CHECK(sonar["Deliver"].behaviors == Names{"GoToXYT", "SonarAroundObstacle"});
  auto neither = Plan(kVfhYaml + " --without laser,sonar");
  CHECK(neither["Deliver"].status == "failed");
}

TEST_CASE("The collection plan plans and validates with vfh.yaml, Both and Laser", "[plan]") {
  const std::string collect = std::string(DBHG_TEST_DIR) + "/../../tools/plans/collect.yaml";
  for (const char* without : {"", " --without sonar"}) {
    INFO("without: '" << without << "'");
    auto r = Plan(kVfhYaml + without, collect);
    CHECK(r["Deliver"].status == "ok");
    CHECK(r["Deliver"].validated);
    CHECK(r["Deliver"].behaviors.count("VFH") == 1);
    CHECK(r["Drop"].status == "ok");
  }
}

}  // namespace
}  // namespace dbhg::behaviors::test
