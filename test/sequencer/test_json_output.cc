// The sequencer's JSON writers (dbhg_plan --list and --json, the executive's log) on
// nlohmann-json: control characters in any name come out escaped and read back as they were,
// numbers keep their form (integers as integers), bytes that are not UTF-8 do not abort.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sequencer/executive.h"
#include "sequencer/json_writer.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sequencer/script.h"

namespace seq = dbhg::sequencer;
using Json = nlohmann::ordered_json;

namespace {

const std::string kFixtures = DBHG_SEQ_FIXTURES;

// A name with a control character, a line break, a quote and a backslash.
const std::string kNasty = std::string("Grab\x01") + "\n\"x\"\\\t";

// True when `text` is one line of printable text: every control character was escaped.
bool NoRawControl(const std::string& text) {
  for (char c : text) {
    if (static_cast<unsigned char>(c) < 0x20) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("json: control characters are escaped and read back", "[json]") {
  const std::string quoted = seq::json::Quote(kNasty);
  CHECK(quoted == "\"Grab\\u0001\\n\\\"x\\\"\\\\\\t\"");
  CHECK(Json::parse(quoted) == kNasty);
  for (int c = 0; c < 0x20; ++c) {
    const std::string one(1, static_cast<char>(c));
    INFO("byte " << c);
    CHECK(NoRawControl(seq::json::Quote(one)));
    CHECK(Json::parse(seq::json::Quote(one)) == one);
  }
  // A byte that is not UTF-8 becomes U+FFFD instead of throwing.
  const std::string invalid = std::string("a\xff") + "b";
  CHECK(Json::parse(seq::json::Quote(invalid)) == std::string("a\xef\xbf\xbd") + "b");
}

TEST_CASE("json: numbers keep the hand writers' form", "[json]") {
  using seq::json::NumberText;
  CHECK(NumberText(1.0) == "1");
  CHECK(NumberText(-3.0) == "-3");
  CHECK(NumberText(0.0) == "0");
  CHECK(NumberText(0.8) == "0.8");
  CHECK(NumberText(2.5e-7) == "2.5e-07");
  CHECK(NumberText(1e20) == "1e+20");  // integral but beyond 1e15: a double
  CHECK(NumberText(std::nan("")) == "null");
  CHECK(NumberText(std::numeric_limits<double>::infinity()) == "null");
  // Shortest round trip: what is printed reads back to the same double.
  const double third = 1.0 / 3.0;
  CHECK(Json::parse(NumberText(third)).get<double>() == third);
  CHECK(dbhg::json::Dump(dbhg::json::Rounded(12.34567, 3)) == "12.346");
  CHECK(dbhg::json::Dump(dbhg::json::Rounded(12.0, 3)) == "12.0");
}

TEST_CASE("json: a library entry's names with control characters (--list)", "[json]") {
  // The YAML loader admits only printable names; its file label reaches the JSON as `source`.
  auto lib = seq::LoadLibraryFromString(
      "behaviors:\n"
      "  - name: Release\n"
      "    implementation: release\n"
      "    initial: {active: [], passive: []}\n"
      "    post: {add: [released], delete: []}\n"
      "    data: []\n"
      "    goals: [RELEASE]\n"
      "    controls: [gripper]\n"
      "    vote: {min: 0, max: 1}\n",
      "lib\x01\n.yaml");
  REQUIRE(lib.behaviors.size() == 1);
  lib.behaviors[0].name = kNasty;
  lib.behaviors[0].goals.push_back(kNasty);
  lib.warnings.push_back(kNasty);
  const std::string text = seq::LibraryToJson(lib);
  CHECK(NoRawControl(text));
  const Json json = Json::parse(text);
  const Json& b = json.at("behaviors").at(0);
  CHECK(b.at("name") == kNasty);
  CHECK(b.at("goals") == Json::array({"RELEASE", kNasty}));
  CHECK(b.at("source").get<std::string>().rfind("lib\x01\n.yaml:", 0) == 0);
  CHECK(b.at("vote") == Json{{"min", 0}, {"max", 1}});
  CHECK(json.at("warnings") == Json::array({kNasty}));
}

TEST_CASE("json: an OP's names with control characters (--json)", "[json]") {
  const auto lib = seq::LoadLibrary({kFixtures + "/paper_lib.yaml"});
  const auto ops = seq::LoadOps(kFixtures + "/table5.yaml");
  REQUIRE(!ops.empty());
  auto plan = seq::PlanOp(lib, ops[0], seq::OfflineContext(ops[0], {}));
  REQUIRE(plan.status == seq::PlanStatus::kOk);
  REQUIRE(plan.hierarchy.nodes.size() > 1);
  // Names that arrive over the bus (an OP's name in DBHG_OP) are not checked by any loader.
  plan.op_name = kNasty;
  plan.explanation.push_back(kNasty);
  plan.ordering.emplace_back(kNasty, "b\x1f");
  const std::string node_name = "n\x02\x7f";
  plan.hierarchy.nodes[1].name.Assign(node_name);
  const std::string text = seq::PlanResultsToJson({plan});
  CHECK(NoRawControl(text));
  const Json op = Json::parse(text).at("ops").at(0);
  CHECK(op.at("name") == kNasty);
  CHECK(op.at("explanation").back() == kNasty);
  CHECK(op.at("ordering").back() == Json::array({kNasty, "b\x1f"}));
  CHECK(op.at("hierarchy").at("nodes").at(1).at("name") == node_name);
  // The one-OP form is the same object.
  CHECK(Json::parse(seq::PlanResultToJson(plan)) == op);
}

TEST_CASE("json: the executive's log line with control characters", "[json]") {
  seq::LogEntry e;
  e.time_us = 1'500'000;
  e.event = "dispatch";
  e.hierarchy_id = 42;
  e.op_id = 7;
  e.op = kNasty;
  e.behaviors = {"Release", kNasty};
  e.status = "RUNNING";
  e.detail = {"line one\nline two"};
  const std::string line = seq::LogEntryToJson(e);
  CHECK(NoRawControl(line));  // one log line stays one line
  const Json json = Json::parse(line);
  CHECK(json == Json{{"t", 1.5},
                     {"event", "dispatch"},
                     {"hierarchy_id", 42},
                     {"op_id", 7},
                     {"op", kNasty},
                     {"behaviors", Json::array({"Release", kNasty})},
                     {"status", "RUNNING"},
                     {"detail", Json::array({"line one\nline two"})}});
  // Whole and decimal seconds print as such (no 1.2344999999999999).
  e.time_us = 2'000'000;
  CHECK(Json::parse(seq::LogEntryToJson(e)).at("t").is_number_integer());
  e.time_us = 1'234'500;
  CHECK(seq::LogEntryToJson(e).rfind("{\"t\":1.2345,", 0) == 0);
}
