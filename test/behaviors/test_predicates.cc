// Condition predicates flip at their thresholds and read the OP's parameters.

#include <catch2/catch.hpp>

#include "behaviors/predicates.h"
#include "behaviors/registry.h"
#include "test/behaviors/scene.h"
#include "test/behaviors/test_util.h"

namespace dbhg::behaviors::test {
namespace {

using core::ConditionValue;

const core::PredicateType& Pred(std::string_view name) {
  static core::Registry registry = [] {
    core::Registry r;
    RegisterAll(&r);
    return r;
  }();
  const core::PredicateType* p = registry.predicates.Find(name);
  REQUIRE(p != nullptr);
  return *p;
}

// What a hierarchy build does (parse the parameters once), then what a tick does. Parameters the
// predicate refuses leave the condition unknown here (the controller rejects the hierarchy).
ConditionValue Eval(std::string_view name, const core::State& s,
                    const core::Params& p = core::Params{}) {
  core::PredicateArgs args{};
  if (Pred(name).configure(p, &args) != nullptr) return ConditionValue::kUnknown;
  return Pred(name).evaluate(s, args);
}

const char* Check(std::string_view name, const core::Params& p) {
  core::PredicateArgs args{};
  return Pred(name).configure(p, &args);
}

TEST_CASE("not-carrying comes from the break beams and the paddles", "[predicates]") {
  core::State s;
  s.now_us = 1000000;
  CHECK(Eval("not-carrying", s) == ConditionValue::kUnknown);  // no gripper data
  SetGripper(&s, core::Paddles::kOpen, core::Lift::kDown, true, true, false);
  CHECK(Eval("not-carrying", s) == ConditionValue::kTrue);  // between open paddles
  SetGripper(&s, core::Paddles::kClosed, core::Lift::kDown, true, true, false);
  CHECK(Eval("not-carrying", s) == ConditionValue::kFalse);  // closed on it
  CHECK(Eval("carrying", s) == ConditionValue::kTrue);
  SetGripper(&s, core::Paddles::kClosed, core::Lift::kDown, false, false, false);
  CHECK(Eval("not-carrying", s) == ConditionValue::kTrue);  // closed on nothing
  CHECK(Eval("gripper-open", s) == ConditionValue::kFalse);
  CHECK(Eval("gripper-closed", s) == ConditionValue::kTrue);
  CHECK(Eval("target-in-gripper", s) == ConditionValue::kFalse);
  // Stale data is unknown.
  s.now_us += 600000;
  CHECK(Eval("not-carrying", s) == ConditionValue::kUnknown);
}

TEST_CASE("threshold-min flips at the threshold in the projected path", "[predicates]") {
  const core::Pose2 origin{0.0, 0.0, 0.0};
  Scene near;
  near.Wall(kReach + 0.55, -2.0, kReach + 0.55, 2.0);
  Scene far;
  far.Wall(kReach + 0.65, -2.0, kReach + 0.65, 2.0);
  CHECK(Eval("threshold-min", near.Render(origin)) == ConditionValue::kTrue);
  CHECK(Eval("threshold-min", far.Render(origin)) == ConditionValue::kFalse);
  CHECK(Eval("avoid-obstacle-target", far.Render(origin)) == ConditionValue::kTrue);
  // The OP may move the threshold.
  CHECK(Eval("threshold-min", far.Render(origin), P({{"threshold_m", 0.7}})) ==
        ConditionValue::kTrue);
  // Beside the path does not count.
  Scene side;
  side.Wall(-2.0, 0.5, 2.0, 0.5);
  CHECK(Eval("threshold-min", side.Render(origin)) == ConditionValue::kFalse);
  // No range sensor: unknown.
  core::State none;
  CHECK(Eval("threshold-min", none) == ConditionValue::kUnknown);
  CHECK(Check("threshold-min", P({{"threshold_m", -1.0}})) != nullptr);
  // Either sensor alone is enough.
  core::State sonar_only = near.Render(origin);
  sonar_only.laser = core::LaserData{};
  CHECK(Eval("threshold-min", sonar_only) == ConditionValue::kTrue);
}

TEST_CASE("front-blocked and front-clear flip at their distances", "[predicates]") {
  const core::Pose2 origin{0.0, 0.0, 0.0};
  Scene s;
  s.Wall(kReach + 0.2, -2.0, kReach + 0.2, 2.0);
  CHECK(Eval("front-blocked", s.Render(origin)) == ConditionValue::kTrue);
  CHECK(Eval("front-clear", s.Render(origin)) == ConditionValue::kFalse);
  Scene t;
  t.Wall(kReach + 0.55, -2.0, kReach + 0.55, 2.0);
  CHECK(Eval("front-blocked", t.Render(origin)) == ConditionValue::kFalse);
  CHECK(Eval("front-clear", t.Render(origin)) == ConditionValue::kTrue);
}

TEST_CASE("desired-x-location and desired-y-location compare odometry with the OP's goal",
          "[predicates]") {
  core::State s;
  s.now_us = 1000000;
  s.odometry.stamp_us = s.now_us;
  s.odometry.pose = {5.45, -5.2, 0.0};
  const core::Params goal = P({{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}});
  CHECK(Eval("desired-x-location", s, goal) == ConditionValue::kTrue);
  CHECK(Eval("desired-y-location", s, goal) == ConditionValue::kFalse);
  s.odometry.pose.y_m = -5.41;
  CHECK(Eval("desired-y-location", s, goal) == ConditionValue::kTrue);
  s.odometry.pose.x_m = 5.35;
  CHECK(Eval("desired-x-location", s, goal) == ConditionValue::kFalse);
  CHECK(Eval("desired-x-location", s, P({{"x", 5.5}, {"tolerance_m", 0.2}})) ==
        ConditionValue::kTrue);
  CHECK(Eval("desired-theta", s, goal) == ConditionValue::kTrue);
  s.odometry.pose.theta_rad = 0.2;
  CHECK(Eval("desired-theta", s, goal) == ConditionValue::kFalse);
  // Without the parameter the check refuses it and evaluation is unknown.
  CHECK(Check("desired-x-location", P({{"y", 1.0}})) != nullptr);
  CHECK(Check("desired-x-location", goal) == nullptr);
  CHECK(Eval("desired-x-location", s, P({{"y", 1.0}})) == ConditionValue::kUnknown);
  // lead_m: the goal is for the point lead_m ahead at heading theta; the centre's goal is behind
  // it.
  const core::Params lead = P({{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}, {"lead_m", 0.42}});
  s.odometry.pose = {5.08, -5.5, 0.0};
  CHECK(Eval("desired-x-location", s, lead) == ConditionValue::kTrue);
  CHECK(Eval("desired-y-location", s, lead) == ConditionValue::kTrue);
  s.odometry.pose.x_m = 5.5;
  CHECK(Eval("desired-x-location", s, lead) == ConditionValue::kFalse);
  CHECK(Check("desired-x-location", P({{"x", 5.5}, {"lead_m", 0.42}})) != nullptr);  // no theta
}

TEST_CASE("target-visible matches the OP's colour", "[predicates]") {
  core::State s;
  s.now_us = 1000000;
  NoBlobs(&s);
  const core::Params yellow = P({}, {{"color", "yellow"}});
  CHECK(Eval("target-visible", s, yellow) == ConditionValue::kFalse);
  AddBlob(&s, 0x0000FF, 0.0, 1.0);
  CHECK(Eval("target-visible", s, yellow) == ConditionValue::kFalse);
  AddBlob(&s, 0xF0F010, 0.2, 1.0);  // yellow within the colour tolerance
  CHECK(Eval("target-visible", s, yellow) == ConditionValue::kTrue);
  CHECK(Eval("target-visible", s, P({}, {{"color", "blue"}})) == ConditionValue::kTrue);
  CHECK(Eval("target-visible", s, P({}, {{"color", "red"}})) == ConditionValue::kFalse);
  CHECK(Eval("target-centered", s, yellow) == ConditionValue::kFalse);  // at 0.2 rad
  s.blobs.blobs[1].bearing_rad = 0.05F;
  CHECK(Eval("target-centered", s, yellow) == ConditionValue::kTrue);
  // Too small a blob is noise.
  s.blobs.blobs[1].area_px = 5;
  CHECK(Eval("target-visible", s, yellow) == ConditionValue::kFalse);
  CHECK(Check("target-visible", P({}, {{"color", "nope"}})) != nullptr);
  CHECK(Check("target-visible", yellow) == nullptr);
  // Inside the paddles the inner beam stands in for the camera.
  SetGripper(&s, core::Paddles::kOpen, core::Lift::kDown, true, true, false);
  CHECK(Eval("target-visible", s, yellow) == ConditionValue::kTrue);
}

TEST_CASE("all-stop, moving, stalled and bumped read odometry and bumpers", "[predicates]") {
  core::State s;
  s.now_us = 1000000;
  s.odometry.stamp_us = s.now_us;
  CHECK(Eval("all-stop", s) == ConditionValue::kTrue);
  CHECK(Eval("moving", s) == ConditionValue::kFalse);
  s.odometry.velocity_m_s = 0.3;
  CHECK(Eval("all-stop", s) == ConditionValue::kFalse);
  CHECK(Eval("moving", s) == ConditionValue::kTrue);
  s.odometry.velocity_m_s = 0.0;
  s.odometry.rotation_velocity_rad_s = 0.2;
  CHECK(Eval("all-stop", s) == ConditionValue::kFalse);
  CHECK(Eval("not-stalled", s) == ConditionValue::kTrue);
  s.odometry.stalled = true;
  CHECK(Eval("stalled", s) == ConditionValue::kTrue);
  SetBumpers(&s, {});
  CHECK(Eval("bumped", s) == ConditionValue::kFalse);
  CHECK(Eval("bump-clear", s) == ConditionValue::kTrue);
  SetBumpers(&s, {3});
  CHECK(Eval("bumped", s) == ConditionValue::kTrue);
}

}  // namespace
}  // namespace dbhg::behaviors::test
