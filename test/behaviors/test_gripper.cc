// Grab, Release, GripperLift, GripperPaddles on constructed gripper states.

#include <catch2/catch.hpp>

#include "behaviors/gripper.h"
#include "test/behaviors/scene.h"
#include "test/behaviors/test_util.h"

namespace dbhg::behaviors::test {
namespace {

using core::GripperCommand;
using core::Lift;
using core::Paddles;

core::State Gripper(Paddles paddles, Lift lift, bool inner, bool outer, bool holding) {
  core::State s;
  s.now_us = 1000000;
  SetGripper(&s, paddles, lift, inner, outer, holding);
  return s;
}

TEST_CASE("Grab closes when the target is between the paddles, then lifts", "[gripper]") {
  Grab b;
  REQUIRE(b.Configure(P({})).ok());
  // Ready and empty: nothing to do.
  TickResult r = TickOnce(&b, Gripper(Paddles::kOpen, Lift::kDown, false, false, false));
  CHECK(r.vote == 0.0);
  CHECK(r.action.empty());
  // Only the outer beam: the target is entering, let it come in.
  CHECK(TickOnce(&b, Gripper(Paddles::kOpen, Lift::kDown, false, true, false)).vote == 0.0);
  // Inner beam broken: close.
  r = TickOnce(&b, Gripper(Paddles::kOpen, Lift::kDown, true, true, false));
  CHECK(r.vote == 5.0);
  CHECK(r.action.gripper() == GripperCommand::kClose);
  // Held, lift down: lift.
  r = TickOnce(&b, Gripper(Paddles::kClosed, Lift::kDown, true, true, true));
  CHECK(r.action.gripper() == GripperCommand::kLiftUp);
  // Held and up: carrying, done.
  CHECK(TickOnce(&b, Gripper(Paddles::kClosed, Lift::kUp, true, true, true)).vote == 0.0);
}

TEST_CASE("Grab readies a closed or raised empty gripper", "[gripper]") {
  Grab b;
  REQUIRE(b.Configure(P({})).ok());
  TickResult r = TickOnce(&b, Gripper(Paddles::kClosed, Lift::kUp, false, false, false));
  CHECK(r.vote == 1.0);  // outside its context (nothing between the paddles): below its maximum
  CHECK(r.action.gripper() == GripperCommand::kLiftDown);
  r = TickOnce(&b, Gripper(Paddles::kClosed, Lift::kDown, false, false, false));
  CHECK(r.action.gripper() == GripperCommand::kOpen);
  core::State none;
  CHECK(TickOnce(&b, none).vote == 0.0);
}

TEST_CASE("Release sets the object down, then opens", "[gripper]") {
  Release b;
  REQUIRE(b.Configure(P({})).ok());
  TickResult r = TickOnce(&b, Gripper(Paddles::kClosed, Lift::kUp, true, true, true));
  CHECK(r.vote == 5.0);
  CHECK(r.action.gripper() == GripperCommand::kLiftDown);
  r = TickOnce(&b, Gripper(Paddles::kClosed, Lift::kDown, true, true, true));
  CHECK(r.action.gripper() == GripperCommand::kOpen);
  r = TickOnce(&b, Gripper(Paddles::kMoving, Lift::kDown, true, true, false));
  CHECK(r.action.gripper() == GripperCommand::kOpen);
  CHECK(TickOnce(&b, Gripper(Paddles::kOpen, Lift::kDown, true, false, false)).vote == 0.0);
}

TEST_CASE("GripperLift and GripperPaddles move to their position and stop voting there",
          "[gripper]") {
  GripperLift up;
  REQUIRE(up.Configure(P({}, {{"direction", "up"}})).ok());
  CHECK(TickOnce(&up, Gripper(Paddles::kOpen, Lift::kDown, false, false, false)).action.gripper() ==
        GripperCommand::kLiftUp);
  CHECK(TickOnce(&up, Gripper(Paddles::kOpen, Lift::kUp, false, false, false)).vote == 0.0);
  GripperLift bad;
  CHECK(bad.Configure(P({}, {{"direction", "sideways"}})).status ==
        core::ConfigureStatus::kMissingParameter);
  GripperPaddles close;
  REQUIRE(close.Configure(P({}, {{"command", "close"}})).ok());
  CHECK(TickOnce(&close, Gripper(Paddles::kOpen, Lift::kDown, false, false, false))
            .action.gripper() == GripperCommand::kClose);
  CHECK(TickOnce(&close, Gripper(Paddles::kClosed, Lift::kDown, false, false, false)).vote == 0.0);
}

}  // namespace
}  // namespace dbhg::behaviors::test
