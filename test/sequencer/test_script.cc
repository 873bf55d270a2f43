// --script files: every error names file, line, column and field; the process exits 2 on bad
// input and prints the dispatch log as JSON lines.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "sequencer/library_loader.h"
#include "sequencer/script.h"

namespace dbhg::sequencer {
namespace {

const std::string kScripts = std::string(DBHG_SEQ_FIXTURES) + "/scripts/";

std::string ErrorOf(const std::string& text) {
  try {
    LoadScriptFromString(text, "s.yaml");
  } catch (const LoadError& e) {
    return e.what();
  }
  return "";
}

TEST_CASE("script errors name file, line, column, field and what is valid", "[script]") {
  std::string e = ErrorOf("events:\n  - {at: 0, opp: {}}\n");
  CHECK(e.find("s.yaml:2:") != std::string::npos);
  CHECK(e.find("opp") != std::string::npos);
  CHECK(e.find("valid:") != std::string::npos);

  e = ErrorOf("events:\n  - {at: 2, charge_pct: 50}\n  - {at: 1, charge_pct: 40}\n");
  CHECK(e.find("s.yaml:3:") != std::string::npos);
  CHECK(e.find("events[1].at") != std::string::npos);
  CHECK(e.find("time order") != std::string::npos);

  e = ErrorOf("events:\n  - {at: 0, fail: [lidar]}\n");
  CHECK(e.find("events[0].fail[0]") != std::string::npos);
  CHECK(e.find("sonar, laser, camera, gripper, bumpers") != std::string::npos);

  e = ErrorOf("events:\n  - {at: 0, status: {hierarchy: newest}}\n");
  CHECK(e.find("current, previous, allstop") != std::string::npos);

  e = ErrorOf("events:\n  - {at: 0, op: {id: 1, name: X, tasks: [], policy: none}}\n");
  CHECK(e.find("at least one task") != std::string::npos);

  e = ErrorOf(
      "events:\n  - {at: 0, op: {id: 1, name: X, policy: predictive, tasks: [{goal: G}]}}\n");
  CHECK(e.find("none, strict, lenient") != std::string::npos);

  e = ErrorOf("events:\n  - {at: 0, world: {a: true}, fail: [laser]}\n");
  CHECK(e.find("exactly one of") != std::string::npos);

  e = ErrorOf("robot: {devices: {laser: warm}}\nevents: []\n");
  CHECK(e.find("robot.devices.laser") != std::string::npos);
  CHECK(e.find("off, on, publishing, failed") != std::string::npos);

  e = ErrorOf("settings: {tick_s: -1}\nevents: []\n");
  CHECK(e.find("settings.tick_s") != std::string::npos);

  e = ErrorOf("events: [{at: 0, op: {from: nowhere.yaml}}]\n");
  CHECK(e.find("events[0].op.name") != std::string::npos);

  e = ErrorOf("events:\n  - {at: 0, op: {id: 1, name: X, tasks: [{goal: G, sequence: 2}]}}\n");
  CHECK(e.find("tasks[0].sequence") != std::string::npos);

  CHECK(ErrorOf("events:\n  - {at: 0, op: {id: 1, name: X, tasks: [{goal: G}]}}\n").empty());
}

TEST_CASE("an OP may come from an objectives-plan file", "[script]") {
  const Script s = LoadScript(kScripts + "progress.yaml");
  REQUIRE(s.events.size() >= 3);
  CHECK(s.events[0].kind == ScriptEvent::Kind::kOp);
  CHECK(s.events[0].op.name == "Find/Get");
  CHECK(s.events[0].op.op_id == 1);
  REQUIRE(s.events[0].op.tasks.size() == 3);
  CHECK(s.events[0].op.tasks[2].goal == "GRAB_OBJECT");
  CHECK(s.events[0].op.tasks[2].seq == 2);
  CHECK(s.executive.first_hierarchy_id == 1000);
}

// Regression: the task params of an inline OP were read through a reference into yaml-cpp's
// iterator proxy, a temporary (found by the Release -Werror build: -Wdangling-pointer; ASan's
// use-after-scope check sees it at run time).
TEST_CASE("an inline OP's task params are read, numbers and symbols", "[script]") {
  const Script s = LoadScriptFromString(
      "events:\n  - {at: 0, op: {id: 1, name: Deliver, tasks: [{goal: GOTO_XYT, params: "
      "{x: 4.5, y: -1.25, color: yellow}}]}}\n",
      "s.yaml");
  REQUIRE(s.events.size() == 1);
  REQUIRE(s.events[0].op.tasks.size() == 1);
  const ParamMap& p = s.events[0].op.tasks[0].params;
  REQUIRE(p.size() == 3);
  CHECK_FALSE(p.at("x").is_text);
  CHECK(p.at("x").number == 4.5);
  CHECK(p.at("y").number == -1.25);
  CHECK(p.at("color").is_text);
  CHECK(p.at("color").text == "yellow");
}

int Exit(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_CASE("dbhg_sequencer: --help, bad input exits 2, --script prints JSON lines", "[script]") {
  const std::string exe = DBHG_SEQUENCER_EXE;
  const std::string lib = " --behaviors " + kScripts + "lib.yaml";
  CHECK(Exit(exe + " --help") == 0);
  CHECK(Exit(exe) == 2);
  CHECK(Exit(exe + " --bogus") == 2);
  CHECK(Exit(exe + lib + " --resend-ms x") == 2);
  CHECK(Exit(exe + " --behaviors /nonexistent.yaml --script " + kScripts + "stale.yaml") == 2);
  CHECK(Exit(exe + lib + " --script /nonexistent.yaml") == 2);
  CHECK(Exit(exe + lib + " --keep-on lidar") == 2);
  CHECK(Exit(exe + lib + " --lcm-url nonsense://x --quiet") == 2);

  FILE* pipe = popen((exe + lib + " --script " + kScripts + "stale.yaml 2>/dev/null").c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) out += buffer;
  CHECK(WEXITSTATUS(pclose(pipe)) == 0);
  // One JSON object a line: the stale status at t = 1 s, the completion, the end.
  std::vector<nlohmann::json> entries;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) entries.push_back(nlohmann::json::parse(line));
  const auto event = [&](const std::string& name) {
    const auto it = std::find_if(entries.begin(), entries.end(),
                                 [&](const nlohmann::json& e) { return e.at("event") == name; });
    REQUIRE(it != entries.end());
    return *it;
  };
  const auto stale = event("stale_status");
  CHECK(stale.at("t") == 1);
  CHECK(stale.at("t").is_number_integer());  // whole seconds print without a fraction
  CHECK(stale.at("hierarchy_id") == 500);
  CHECK(stale.at("op_id") == 7);
  const auto complete = event("complete");
  CHECK(complete.at("hierarchy_id") == 500);
  CHECK(complete.at("op_id") == 7);
  CHECK(complete.at("op") == "Drop");
  CHECK(complete.at("behaviors") == nlohmann::json::array({"Release"}));
  CHECK(complete.at("status") == "COMPLETE");
  CHECK(entries.back().at("event") == "end");
}

}  // namespace
}  // namespace dbhg::sequencer
