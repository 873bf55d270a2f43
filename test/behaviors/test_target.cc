// LocateTarget, VisualTrackObject, ApproachTarget (sonar and laser), ScanForTarget, CameraHome.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "behaviors/target.h"
#include "test/behaviors/scene.h"
#include "test/behaviors/test_util.h"

namespace dbhg::behaviors::test {
namespace {

constexpr std::uint32_t kYellow = 0xFFFF00;
constexpr std::uint32_t kBlue = 0x0000FF;
const core::Pose2 kOrigin{0.0, 0.0, 0.0};

TEST_CASE("LocateTarget sweeps the camera until it sees the colour, then points at it",
          "[target]") {
  LocateTarget b;
  REQUIRE(b.Configure(P({}, {{"color", "yellow"}})).ok());
  b.Reset();
  core::State s = Scene().Render(kOrigin);
  NoBlobs(&s);
  const TickResult a = TickN(&b, s, 3);
  CHECK(a.vote == 1.0);
  REQUIRE(a.action.Has(core::Control::kCamera));
  CHECK(a.action.camera().pan_rad > 0.1F);  // sweeping
  // Over 8 s at 0.6 rad/s it reaches the +1.4 rad end and comes back.
  float max_pan = 0.0F;
  float pan = 0.0F;
  for (int k = 0; k < 80; ++k) {
    s.now_us += 100000;
    s.blobs.stamp_us = s.now_us;
    pan = TickOnce(&b, s).action.camera().pan_rad;
    max_pan = std::max(max_pan, pan);
  }
  CHECK(max_pan == Approx(1.4F));
  CHECK(pan < max_pan - 0.5F);
  // A blue blob is not the target; a yellow one at -0.4 rad pulls the camera there.
  AddBlob(&s, kBlue, 0.5, 2.0);
  AddBlob(&s, kYellow, -0.4, 2.0);
  const TickResult locked = TickN(&b, s, 12);
  CHECK(locked.action.camera().pan_rad == Approx(-0.4F).margin(0.02));
}

TEST_CASE("VisualTrackObject turns towards the target and holds when centred", "[target]") {
  VisualTrackObject b;
  REQUIRE(b.Configure(P({}, {{"color", "yellow"}})).ok());
  core::State s = Scene().Render(kOrigin);
  NoBlobs(&s);
  CHECK(TickOnce(&b, s).vote == 0.0);
  AddBlob(&s, kYellow, 0.3, 2.0);
  TickResult r = TickOnce(&b, s);
  CHECK(r.vote == 3.0);
  CHECK(r.action.rotation_velocity_rad_s() > 0.2);
  CHECK(r.action.velocity_m_s() == 0.0);
  s.blobs.blobs[0].bearing_rad = 0.02F;
  r = TickOnce(&b, s);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
}

void CheckApproach(const char* sensor, double vote) {
  INFO("sensor " << sensor);
  ApproachTarget b;
  REQUIRE(b.Configure(P({}, {{"sensor", sensor}, {"color", "yellow"}})).ok());
  b.Reset();
  // Target (a post of radius 0.06) 1.5 m ahead, slightly left.
  Scene s;
  s.AddPost(1.5, 0.2, 0.06);
  core::State st = s.Render(kOrigin);
  SetGripper(&st, core::Paddles::kOpen, core::Lift::kDown, false, false, false);
  NoBlobs(&st);
  CHECK(TickOnce(&b, st).vote == 0.0);  // not visible: not its context
  AddBlob(&st, kYellow, std::atan2(0.2, 1.5), -1.0);
  TickResult r = TickOnce(&b, st);
  CHECK(r.vote == vote);
  const double far_v = r.action.velocity_m_s();
  CHECK(far_v > 0.2);
  CHECK(r.action.rotation_velocity_rad_s() > 0.0);
  // Close (0.2 m ahead of the paddle tips): slower, measured by the range sensor.
  Scene near;
  near.AddPost(kReach + 0.2 + 0.06, 0.0, 0.06);
  core::State ns = near.Render(kOrigin);
  SetGripper(&ns, core::Paddles::kOpen, core::Lift::kDown, false, false, false);
  NoBlobs(&ns);
  AddBlob(&ns, kYellow, 0.0, -1.0);
  r = TickOnce(&b, ns);
  CHECK(r.action.velocity_m_s() < 0.5 * far_v);
  CHECK(r.action.velocity_m_s() > 0.0);
  // Target far off to the side: turn in place first.
  core::State side = st;
  side.blobs.blobs[0].bearing_rad = -1.2F;
  r = TickOnce(&b, side);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() < 0.0);
  // Outer beam (between the paddle tips), camera no longer sees it: creep straight in.
  core::State outer = ns;
  NoBlobs(&outer);
  SetGripper(&outer, core::Paddles::kOpen, core::Lift::kDown, false, true, false);
  r = TickOnce(&b, outer);
  CHECK(r.vote == vote);
  CHECK(r.action.velocity_m_s() > 0.0);
  CHECK(r.action.velocity_m_s() <= 0.1);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  // Inner beam: hold still for Grab.
  SetGripper(&outer, core::Paddles::kMoving, core::Lift::kDown, true, true, false);
  r = TickOnce(&b, outer);
  CHECK(r.vote == vote);
  CHECK(r.action.velocity_m_s() == 0.0);
  // Held: done.
  SetGripper(&outer, core::Paddles::kClosed, core::Lift::kDown, true, true, true);
  CHECK(TickOnce(&b, outer).vote == 0.0);
}

TEST_CASE("SonarApproachTarget approaches, slows, creeps in and holds", "[target]") {
  CheckApproach("sonar", 5.0);
}
TEST_CASE("LaserApproachTarget approaches, slows, creeps in and holds", "[target]") {
  CheckApproach("laser", 6.0);
}

TEST_CASE("ApproachTarget slows for an obstacle before the target and yields when it blocks",
          "[target]") {
  ApproachTarget b;
  REQUIRE(b.Configure(P({}, {{"sensor", "laser"}, {"color", "yellow"}})).ok());
  // The target (below the scan plane, so only the camera sees it) 2.5 m ahead.
  core::State free = Scene().Render(kOrigin);
  SetGripper(&free, core::Paddles::kOpen, core::Lift::kDown, false, false, false);
  NoBlobs(&free);
  AddBlob(&free, kYellow, 0.0, 2.5);
  const double v_free = TickOnce(&b, free).action.velocity_m_s();
  CHECK(v_free == Approx(0.35));
  // A box 0.5 m ahead of the bumper, in front of the target: slower.
  Scene box;
  box.Wall(kReach + 0.5, -0.2, kReach + 0.5, 0.2);
  core::State slowed = box.Render(kOrigin);
  slowed.gripper = free.gripper;
  slowed.blobs = free.blobs;
  TickResult r = TickOnce(&b, slowed);
  CHECK(r.vote == 6.0);
  CHECK(r.action.velocity_m_s() < 0.7 * v_free);
  // 0.2 m ahead: it yields.
  Scene wall;
  wall.Wall(kReach + 0.2, -0.5, kReach + 0.2, 0.5);
  core::State blocked = wall.Render(kOrigin);
  blocked.gripper = free.gripper;
  blocked.blobs = free.blobs;
  CHECK(TickOnce(&b, blocked).vote == 0.0);
  // A wall just behind a target close to the paddles does not stop it: it is not in front.
  Scene behind;
  behind.Wall(kReach + 0.35, -2.0, kReach + 0.35, 2.0);
  core::State at_wall = behind.Render(kOrigin);
  at_wall.gripper = free.gripper;
  NoBlobs(&at_wall);
  AddBlob(&at_wall, kYellow, 0.0, 0.5);  // 0.15 m ahead of the paddle tips
  r = TickOnce(&b, at_wall);
  CHECK(r.vote == 6.0);
  CHECK(r.action.velocity_m_s() > 0.0);
}

TEST_CASE("ApproachTarget ignores an obstacle between the paddles it never saw as the target",
          "[target]") {
  ApproachTarget b;
  REQUIRE(b.Configure(P({}, {{"sensor", "sonar"}, {"color", "yellow"}})).ok());
  core::State s = Scene().Render(kOrigin);
  NoBlobs(&s);
  SetGripper(&s, core::Paddles::kOpen, core::Lift::kDown, false, true, false);
  CHECK(TickOnce(&b, s).vote == 0.0);
}

TEST_CASE("ScanForTarget turns in place until the target is visible", "[target]") {
  ScanForTarget b;
  REQUIRE(b.Configure(P({}, {{"color", "yellow"}})).ok());
  core::State s = Scene().Render(kOrigin);
  NoBlobs(&s);
  TickResult r = TickOnce(&b, s);
  CHECK(r.vote == 2.0);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() > 0.0);
  AddBlob(&s, kYellow, 0.1, 2.0);
  CHECK(TickOnce(&b, s).vote == 0.0);
}

TEST_CASE("CameraHome centres the camera", "[target]") {
  CameraHome b;
  REQUIRE(b.Configure(P({})).ok());
  core::State s;
  NoBlobs(&s, 0.6);
  TickResult r = TickOnce(&b, s);
  CHECK(r.vote == 1.0);
  CHECK(r.action.camera().pan_rad == 0.0F);
  NoBlobs(&s, 0.0);
  CHECK(TickOnce(&b, s).vote == 0.0);
}

TEST_CASE("Target behaviors refuse a colour they cannot match", "[target]") {
  LocateTarget b;
  CHECK(b.Configure(P({}, {{"color", "chartreuse-ish"}})).status ==
        core::ConfigureStatus::kMissingParameter);
  CHECK(b.Configure(P({{"color_rgb", 0x00FF00}})).ok());
  CHECK(b.Configure(P({}, {{"color", "#ffcc00"}})).ok());
}

}  // namespace
}  // namespace dbhg::behaviors::test
