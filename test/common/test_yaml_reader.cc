// The one YAML error format (common/yaml_reader.h) as each of the project's loaders reports it:
// "FILE:LINE:COLUMN: FIELD: message", with the place of the offending node.

#include <catch2/catch.hpp>

#include <functional>
#include <string>

#include "common/yaml_reader.h"
#include "objectives/plan_file.h"
#include "sequencer/library_loader.h"
#include "sequencer/script.h"
#include "sim_ode/world.h"
#include "tools/deliberator/plan.h"

namespace dbhg {
namespace {

std::string ErrorOf(const std::function<void()>& load) {
  try {
    load();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// "FILE:LINE:COLUMN: FIELD: unknown key 'bogus'; valid: ..." (no <regex>: GCC 12 warns inside
// it under ASan).
bool HasTheFormat(const std::string& what) {
  std::size_t at = what.find(':');
  if (at == std::string::npos || at == 0) return false;
  for (int number = 0; number < 2; ++number) {
    const std::size_t start = at + 1;
    at = what.find(':', start);
    if (at == std::string::npos || at == start) return false;
    for (std::size_t i = start; i < at; ++i) {
      if (what[i] < '0' || what[i] > '9') return false;
    }
  }
  const std::size_t field_end = what.find(": ", at + 2);
  if (what.compare(at, 2, ": ") != 0 || field_end == std::string::npos) return false;
  if (what.find(' ', at + 2) < field_end) return false;  // the field is one word
  return what.compare(field_end, 26, ": unknown key 'bogus'; val") == 0;
}

TEST_CASE("every loader reports an unknown key as FILE:LINE:COLUMN: FIELD: message", "[yaml]") {
  struct Case {
    const char* loader;
    std::function<void()> load;
    std::string expected_prefix;
  };
  const Case cases[] = {
      {"library",
       [] {
         sequencer::LoadLibraryFromString("behaviors:\n  - name: A\n    bogus: 1\n", "l.yaml");
       },
       "l.yaml:3:5: behaviors[0].bogus: "},
      {"plan", [] { objectives::LoadOpsFromString("ops:\n  - name: X\n    bogus: 1\n", "p.yaml"); },
       "p.yaml:3:5: ops[0].bogus: "},
      {"world", [] { sim::ParseWorld("name: w\nbogus: 1\n", "w.yaml"); }, "w.yaml:2:1: bogus: "},
      {"script", [] { sequencer::LoadScriptFromString("bogus: 1\n", "s.yaml"); }, "s.yaml:1:1: "},
      {"deliberator",
       [] {
         deliberator::ParsePlan(
             "ops:\n  - name: X\n    tasks: [{goal: G, seq: 1}]\ndeliberator:\n  bogus: 1\n",
             "d.yaml");
       },
       "d.yaml:5:3: deliberator.bogus: "},
  };
  for (const Case& c : cases) {
    INFO(c.loader);
    const std::string what = ErrorOf(c.load);
    INFO(what);
    CHECK(HasTheFormat(what));
    CHECK(what.rfind(c.expected_prefix, 0) == 0);
  }
}

TEST_CASE("yaml::Reader: values are checked, and every failure names its place", "[yaml]") {
  const yaml::Reader r("f.yaml");
  const YAML::Node root = yaml::Parse("a: 1.5\nb: x\nc: 7\nd: true\ne: [1, 2]\n", "f.yaml");
  CHECK(r.Number(root["a"], "a") == 1.5);
  CHECK(r.Integer(root["c"], "c", 0, 10) == 7);
  CHECK(r.Bool(root["d"], "d"));
  CHECK(r.String(root["b"], "b") == "x");
  CHECK(r.OptionalNumber(root, "missing", "", 4.0, 0.0, 5.0) == 4.0);
  CHECK(ErrorOf([&] { r.Number(root["b"], "b"); }) == "f.yaml:2:4: b: 'x' is not a number");
  CHECK(ErrorOf([&] { r.Number(root["a"], "a", 2.0, 3.0); }) ==
        "f.yaml:1:4: a: '1.5' is out of range; valid: a number in [2, 3]");
  CHECK(ErrorOf([&] { r.Integer(root["a"], "a", 0, 10); }) ==
        "f.yaml:1:4: a: '1.5' is not an integer");
  CHECK(ErrorOf([&] { r.Bool(root["c"], "c"); }) == "f.yaml:3:4: c: expected true or false");
  CHECK(ErrorOf([&] { r.String(root["zz"], "zz"); }) ==
        "f.yaml: zz: missing (a string is required)");
  CHECK(ErrorOf([&] {
          r.CheckMap(root, "", {"a", "b"});
        }) == "f.yaml:3:1: c: unknown key 'c'; valid: a, b");
  CHECK(ErrorOf([&] { r.CheckMap(root["e"], "e", {"x"}); }) ==
        "f.yaml:5:4: e: expected a map with keys x");
  CHECK(ErrorOf([&] { yaml::Parse("a: [", "g.yaml"); }).rfind("g.yaml:1:", 0) == 0);
  CHECK(ErrorOf([&] { yaml::ReadFile("/nonexistent/h.yaml"); }) ==
        "/nonexistent/h.yaml: (file): cannot open file for reading");
}

}  // namespace
}  // namespace dbhg
