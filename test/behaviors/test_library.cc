// lib.yaml (and the vfh.yaml add-on) against the registry: every implementation named exists,
// configures with its library parameters, sets exactly the controls its description declares,
// votes inside its declared range and reaches the maximum in its context, needs no data it
// does not declare, and never allocates in its tick; every condition named has a predicate.

#include <catch2/catch.hpp>

#include <cstddef>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "behaviors/registry.h"
#include "core/hierarchy.h"
#include "core/vocabulary.h"
#include "test/behaviors/new_counter.h"
#include "test/behaviors/scene.h"
#include "test/behaviors/test_util.h"

namespace dbhg::behaviors::test {
namespace {

struct Entry {
  std::string file;
  std::string name;
  std::string implementation;
  YAML::Node params;
  std::vector<std::string> conditions;
  core::DataMask data = 0;
  core::ControlMask controls = 0;
  double vote_min = 0.0;
  double vote_max = 0.0;
};

std::vector<Entry> Load(const std::string& file) {
  const YAML::Node root = YAML::LoadFile(file);
  std::vector<Entry> out;
  for (const YAML::Node& b : root["behaviors"]) {
    Entry e;
    e.file = file;
    e.name = b["name"].as<std::string>();
    e.implementation = b["implementation"].as<std::string>();
    if (b["params"]) e.params = b["params"];
    for (const char* group : {"initial", "post"}) {
      for (const auto& kv : b[group]) {
        for (const YAML::Node& c : kv.second) e.conditions.push_back(c.as<std::string>());
      }
    }
    for (const YAML::Node& d : b["data"]) {
      const auto ds = core::ParseDataSource(d.as<std::string>());
      INFO(e.name << " data " << d.as<std::string>());
      REQUIRE(ds.has_value());
      e.data |= core::Bit(*ds);
    }
    for (const YAML::Node& c : b["controls"]) {
      const auto cc = core::ParseControl(c.as<std::string>());
      INFO(e.name << " control " << c.as<std::string>());
      REQUIRE(cc.has_value());
      e.controls = static_cast<core::ControlMask>(e.controls | core::Bit(*cc));
    }
    e.vote_min = b["vote"]["min"].as<double>();
    e.vote_max = b["vote"]["max"].as<double>();
    REQUIRE(b["goals"].size() > 0);
    out.push_back(e);
  }
  return out;
}

const std::string kLib = std::string(DBHG_BEHAVIORS_DIR) + "/lib.yaml";
const std::string kVfh = std::string(DBHG_BEHAVIORS_DIR) + "/vfh.yaml";

// The parameters an OP task would add (Table 5's colour, a goal pose), under the library's.
core::Params MergedParams(const Entry& e) {
  core::Params p;
  std::set<std::string> seen;
  for (const auto& kv : e.params) {
    const std::string key = kv.first.as<std::string>();
    double number = 0.0;
    if (YAML::convert<double>::decode(kv.second, number)) {
      REQUIRE(p.AddNumber(key, number));
    } else {
      REQUIRE(p.AddText(key, kv.second.as<std::string>()));
    }
    seen.insert(key);
  }
  if (!seen.count("x")) p.AddNumber("x", 2.0);
  if (!seen.count("y")) p.AddNumber("y", 1.0);
  if (!seen.count("theta")) p.AddNumber("theta", 0.5);
  if (!seen.count("color")) p.AddText("color", "yellow");
  return p;
}

core::Params OpParams() {
  return P({{"x", 2.0}, {"y", 1.0}, {"theta", 0.5}}, {{"color", "yellow"}});
}

// Situations that put every behavior of the library in its context at least once.
std::vector<core::State> Battery() {
  std::vector<core::State> out;
  const core::Pose2 origin{0.0, 0.0, 0.0};
  auto finish = [](core::State s) {
    if (s.gripper.stamp_us == core::kNever)
      SetGripper(&s, core::Paddles::kOpen, core::Lift::kDown, false, false, false);
    if (s.bumpers.stamp_us == core::kNever) SetBumpers(&s, {});
    if (s.blobs.stamp_us == core::kNever) NoBlobs(&s);
    return s;
  };
  out.push_back(finish(Scene().Render(origin)));
  Scene hall;
  hall.Hallway(-3.0, 6.0, -0.75, 0.75);
  out.push_back(finish(hall.Render({0.0, 0.3, 0.0})));
  Scene ahead;
  ahead.Wall(kReach + 0.4, -3.0, kReach + 0.4, 3.0).Wall(-3.0, 0.9, 3.0, 0.9);
  out.push_back(finish(ahead.Render(origin)));
  Scene close;
  close.Wall(kReach + 0.15, -3.0, kReach + 0.15, 3.0);
  out.push_back(finish(close.Render(origin)));
  Scene target;
  target.AddPost(1.5, 0.1, 0.06);
  core::State t = target.Render(origin);
  NoBlobs(&t, 0.5);
  AddBlob(&t, 0xFFFF00, 0.066, 1.5);
  out.push_back(finish(t));
  core::State in = t;
  SetGripper(&in, core::Paddles::kOpen, core::Lift::kDown, true, true, false);
  out.push_back(in);
  core::State held = t;
  SetGripper(&held, core::Paddles::kClosed, core::Lift::kDown, true, true, true);
  out.push_back(held);
  core::State lifted = t;
  SetGripper(&lifted, core::Paddles::kClosed, core::Lift::kUp, true, true, true);
  out.push_back(lifted);
  core::State empty_up = Scene().Render(origin);
  SetGripper(&empty_up, core::Paddles::kClosed, core::Lift::kUp, false, false, false);
  out.push_back(finish(empty_up));
  core::State bump = Scene().Render(origin);
  SetBumpers(&bump, {1});
  out.push_back(finish(bump));
  core::State stall = Scene().Render(origin);
  stall.odometry.stalled = true;
  out.push_back(finish(stall));
  return out;
}

// Removes every data source the description does not declare.
core::State Strip(core::State s, core::DataMask declared) {
  auto has = [&](core::DataSource d) { return (declared & core::Bit(d)) != 0; };
  if (!has(core::DataSource::kPosition) && !has(core::DataSource::kOdometry))
    s.odometry = core::OdometryData{};
  if (!has(core::DataSource::kSonar)) s.sonar = core::SonarData{};
  if (!has(core::DataSource::kLaser)) s.laser = core::LaserData{};
  if (!has(core::DataSource::kBlobfinder)) s.blobs = core::BlobData{};
  if (!has(core::DataSource::kGripper)) s.gripper = core::GripperData{};
  if (!has(core::DataSource::kBumpers)) s.bumpers = core::BumperData{};
  return s;
}

TEST_CASE("lib.yaml has about 24 behaviors, VFH only in the add-on, names that fit", "[library]") {
  const auto lib = Load(kLib);
  const auto vfh = Load(kVfh);
  CHECK(lib.size() >= 24);
  REQUIRE(vfh.size() == 1);
  CHECK(vfh[0].name == "VFH");
  std::set<std::string> names;
  for (const auto& e : lib) {
    CHECK(e.name != "VFH");
    CHECK(names.insert(e.name).second);
    CHECK(e.name.size() <= static_cast<std::size_t>(core::kMaxNameLength));
    CHECK(e.vote_min <= e.vote_max);
    for (const auto& c : e.conditions)
      CHECK(c.size() <= static_cast<std::size_t>(core::kMaxNameLength));
  }
}

TEST_CASE("Every library entry runs as its description says", "[library]") {
  core::Registry registry;
  REQUIRE(RegisterAll(&registry));
  auto entries = Load(kLib);
  for (const auto& e : Load(kVfh)) entries.push_back(e);
  const std::vector<core::State> battery = Battery();
  std::set<std::string> used;

  for (const Entry& e : entries) {
    INFO(e.file << ": " << e.name << " (" << e.implementation << ")");
    const core::BehaviorType* type = registry.behaviors.Find(e.implementation);
    REQUIRE(type != nullptr);
    used.insert(e.implementation);
    REQUIRE(type->align <= alignof(std::max_align_t));
    // Behaviors live in the controller's fixed arena (64 KiB per hierarchy, up to 32 nodes):
    // each must leave room for a full hierarchy of others.
    INFO("sizeof " << type->size);
    CHECK(type->size <= core::kArenaBytes / 8);
    std::vector<std::max_align_t> storage(type->size / sizeof(std::max_align_t) + 1);
    core::Behavior* b = type->create(storage.data());
    const core::ConfigureResult cr = b->Configure(MergedParams(e));
    INFO("configure: " << (cr.detail != nullptr ? cr.detail : ""));
    REQUIRE(cr.ok());
    b->Reset();

    core::ControlMask seen = 0;
    double max_vote = -1.0;
    bool outside_controls = false;
    bool outside_votes = false;
    std::size_t news = 0;
    for (const core::State& raw : battery) {
      core::State s = Strip(raw, e.data);
      for (int k = 0; k < 40; ++k) {
        core::Action a;
        const std::size_t before = NewCount();
        const double vote = b->Tick(s, &a);
        news += NewCount() - before;
        if ((a.set() & ~e.controls) != 0) outside_controls = true;
        if (vote < e.vote_min || vote > e.vote_max) outside_votes = true;
        if (vote > 0.0) seen = static_cast<core::ControlMask>(seen | a.set());
        max_vote = std::max(max_vote, vote);
        s.now_us += 100000;
        for (std::int64_t* stamp : {&s.odometry.stamp_us, &s.sonar.stamp_us, &s.laser.stamp_us,
                                    &s.blobs.stamp_us, &s.gripper.stamp_us, &s.bumpers.stamp_us}) {
          if (*stamp != core::kNever) *stamp += 100000;
        }
      }
    }
    CHECK_FALSE(outside_controls);
    CHECK_FALSE(outside_votes);
    CHECK(seen == e.controls);      // it sets every control it declares (when it votes)
    CHECK(max_vote == e.vote_max);  // and reaches its maximum vote in its context
    CHECK(news == 0);               // allocation free
    b->~Behavior();
  }
  // No implementation is compiled in that no description uses.
  for (const core::BehaviorType& t : registry.behaviors.types()) {
    INFO("implementation " << t.name);
    CHECK(used.count(std::string(t.name)) == 1);
  }
}

TEST_CASE("Every condition the library names has a predicate that accepts the OP parameters",
          "[library]") {
  core::Registry registry;
  REQUIRE(RegisterAll(&registry));
  auto entries = Load(kLib);
  for (const auto& e : Load(kVfh)) entries.push_back(e);
  const std::vector<core::State> battery = Battery();
  const core::Params op = OpParams();
  std::set<std::string> named;
  for (const Entry& e : entries) {
    for (const std::string& c : e.conditions) named.insert(c);
  }
  for (const std::string& c : named) {
    INFO("condition " << c);
    const core::PredicateType* p = registry.predicates.Find(c);
    REQUIRE(p != nullptr);
    core::PredicateArgs args{};
    CHECK(p->configure(op, &args) == nullptr);
    // It is decided (true or false) in some situation of the battery.
    bool decided = false;
    for (const core::State& s : battery) {
      decided |= p->evaluate(s, args) != core::ConditionValue::kUnknown;
    }
    CHECK(decided);
  }
  CHECK(named.count("threshold-min") == 1);
  CHECK(named.count("not-carrying") == 1);
  CHECK(named.count("desired-x-location") == 1);
}

}  // namespace
}  // namespace dbhg::behaviors::test
