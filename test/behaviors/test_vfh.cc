// VFH on constructed laser scans: free space, hallway centring, valley choice, goal.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "behaviors/vfh.h"
#include "test/behaviors/scene.h"
#include "test/behaviors/test_util.h"

namespace dbhg::behaviors::test {
namespace {

// Ticks the same scene n times (n laser scans, HIMM accumulates), at a fixed pose.
TickResult Settle(Vfh* b, const Scene& scene, const core::Pose2& pose, int n = 6) {
  return TickN(b, scene.Render(pose), n);
}

TEST_CASE("VFH in free space steers straight at the goal and votes 6", "[vfh]") {
  Vfh b;
  REQUIRE(b.Configure(P({{"x", 5.0}, {"y", 0.0}})).ok());
  b.Reset();
  const TickResult r = Settle(&b, Scene(), {0.0, 0.0, 0.0});
  CHECK(r.vote == 6.0);
  CHECK(b.steer_rad() == Approx(0.0).margin(1e-9));
  CHECK(r.action.velocity_m_s() > 0.4);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
}

TEST_CASE("VFH picks the hallway's valley and drives down its middle", "[vfh]") {
  Scene hall;
  hall.Hallway(-3.0, 8.0, -0.75, 0.75);  // 1.5 m wide, along +x

  SECTION("centred: straight on") {
    Vfh b;
    REQUIRE(b.Configure(P({{"x", 6.0}, {"y", 0.0}})).ok());
    const TickResult r = Settle(&b, hall, {0.0, 0.0, 0.0});
    CHECK(std::abs(b.steer_rad()) < 0.06);
    CHECK(r.action.velocity_m_s() > 0.1);
  }
  SECTION(
      "near the left wall: steers right, towards the middle, though the goal is straight ahead") {
    Vfh b;
    REQUIRE(b.Configure(P({{"x", 6.0}, {"y", 0.3}})).ok());
    const TickResult r = Settle(&b, hall, {0.0, 0.3, 0.0});
    CHECK(b.steer_rad() < -0.05);
    CHECK(r.action.rotation_velocity_rad_s() < 0.0);
    CHECK(r.action.velocity_m_s() > 0.0);
  }
  SECTION("near the right wall: steers left") {
    Vfh b;
    REQUIRE(b.Configure(P({{"x", 6.0}, {"y", -0.3}})).ok());
    const TickResult r = Settle(&b, hall, {0.0, -0.3, 0.0});
    CHECK(b.steer_rad() > 0.05);
    CHECK(r.action.rotation_velocity_rad_s() > 0.0);
  }
  SECTION("a goal across the left wall does not pull it into the wall") {
    Vfh b;
    REQUIRE(b.Configure(P({{"x", 5.0}, {"y", 4.0}})).ok());
    Settle(&b, hall, {0.0, 0.0, 0.0});
    CHECK(b.steer_rad() < 0.35);  // inside the hallway's valley, not at atan2(4, 5) = 0.67
    CHECK(b.steer_rad() > -0.1);
  }
}

TEST_CASE("VFH takes the free valley round a blocking wall", "[vfh]") {
  // A wall across the path from the right, leaving an opening on the left.
  Scene s;
  s.Wall(1.2, -3.0, 1.2, 0.2);
  Vfh b;
  REQUIRE(b.Configure(P({{"x", 4.0}, {"y", 0.0}})).ok());
  const TickResult r = Settle(&b, s, {0.0, 0.0, 0.0});
  CHECK(b.steer_rad() > 0.3);
  CHECK(r.action.rotation_velocity_rad_s() > 0.0);
  // Mirror: opening on the right.
  Scene m;
  m.Wall(1.2, -0.2, 1.2, 3.0);
  Vfh c;
  REQUIRE(c.Configure(P({{"x", 4.0}, {"y", 0.0}})).ok());
  Settle(&c, m, {0.0, 0.0, 0.0});
  CHECK(c.steer_rad() < -0.3);
}

TEST_CASE("VFH counts a scan once: repeated ticks on one scan do not build certainty", "[vfh]") {
  Scene s;
  s.Wall(1.2, -3.0, 1.2, 0.2);
  Vfh once;
  REQUIRE(once.Configure(P({{"x", 4.0}, {"y", 0.0}})).ok());
  const core::State st = s.Render({0.0, 0.0, 0.0});
  TickOnce(&once, st);
  const double d1 = once.density(0);
  for (int i = 0; i < 5; ++i) TickOnce(&once, st);  // same stamp
  CHECK(once.density(0) == d1);
  Vfh many;
  REQUIRE(many.Configure(P({{"x", 4.0}, {"y", 0.0}})).ok());
  TickN(&many, st, 6);  // new stamps
  CHECK(many.density(0) > d1);
}

TEST_CASE("VFH stops inside the goal tolerance and without laser", "[vfh]") {
  Vfh b;
  REQUIRE(b.Configure(P({{"x", 1.0}, {"y", 0.0}})).ok());
  TickResult r = Settle(&b, Scene(), {0.95, 0.02, 0.0}, 1);
  CHECK(r.vote == 6.0);
  CHECK(r.action.velocity_m_s() == 0.0);
  core::State no_laser = Scene().Render({0.0, 0.0, 0.0});
  no_laser.laser = core::LaserData{};
  r = TickOnce(&b, no_laser);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
}

TEST_CASE("VFH with a task heading turns to theta at the goal, as GoToXYT; without one it stops",
          "[vfh]") {
  Vfh b;
  REQUIRE(b.Configure(P({{"x", 1.0}, {"y", 0.0}, {"theta", 1.5}})).ok());
  // At (x, y), heading 0: turns counterclockwise in place towards 1.5 rad, still voting 6.
  TickResult r = Settle(&b, Scene(), {0.95, 0.02, 0.0}, 1);
  CHECK(r.vote == 6.0);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() > 0.5);
  // The shorter way: from 3.0 rad to 1.5 rad is clockwise.
  r = Settle(&b, Scene(), {0.95, 0.02, 3.0}, 1);
  CHECK(r.action.rotation_velocity_rad_s() < -0.5);
  // Within tolerance_rad (0.1, as desired-theta) of the heading: stopped.
  r = Settle(&b, Scene(), {0.95, 0.02, 1.45}, 1);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  // Away from the goal the heading plays no part: it drives towards (x, y).
  r = Settle(&b, Scene(), {-2.0, 0.0, 0.0}, 3);
  CHECK(r.action.velocity_m_s() > 0.3);
  // No theta (an XY_LOCATION task): stops at the goal whatever the heading.
  Vfh xy;
  REQUIRE(xy.Configure(P({{"x", 1.0}, {"y", 0.0}})).ok());
  r = Settle(&xy, Scene(), {0.95, 0.02, 2.0}, 1);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  CHECK(r.action.velocity_m_s() == 0.0);
  // A theta that is not a number is refused, naming the parameter.
  Vfh bad;
  const core::ConfigureResult refused =
      bad.Configure(P({{"x", 1.0}, {"y", 0.0}}, {{"theta", "north"}}));
  CHECK_FALSE(refused.ok());
  CHECK(std::string(refused.detail).find("theta") != std::string::npos);
}

TEST_CASE("VFH drives a hallway to its goal in closed loop", "[vfh]") {
  // Kinematic closed loop at 10 Hz: the robot starts near the left wall, moves to the middle
  // and ends at the goal without touching a wall.
  Scene hall;
  hall.Hallway(-3.0, 9.0, -0.75, 0.75).Wall(9.0, -0.75, 9.0, 0.75);
  Vfh b;
  REQUIRE(b.Configure(P({{"x", 6.0}, {"y", 0.0}})).ok());
  core::Pose2 pose{0.0, 0.4, 0.0};
  double closest_wall_m = 10.0;
  double off_centre_m = 0.0;
  std::int64_t now = 0;
  for (int k = 0; k < 400; ++k) {
    const core::State s = hall.Render(pose, now);
    const TickResult r = TickOnce(&b, s);
    const double v = r.action.velocity_m_s();
    const double w = r.action.rotation_velocity_rad_s();
    pose.x_m += v * std::cos(pose.theta_rad) * 0.1;
    pose.y_m += v * std::sin(pose.theta_rad) * 0.1;
    pose.theta_rad += w * 0.1;
    closest_wall_m = std::min(closest_wall_m, 0.75 - std::abs(pose.y_m));
    if (pose.x_m > 2.0 && pose.x_m < 5.0) off_centre_m = std::max(off_centre_m, std::abs(pose.y_m));
    now += 100000;
    if (std::hypot(pose.x_m - 6.0, pose.y_m) < 0.1 && v == 0.0) break;
  }
  CHECK(std::hypot(pose.x_m - 6.0, pose.y_m) < 0.12);
  CHECK(closest_wall_m > 0.28);  // the flank (0.25 m) never reaches the wall
  CHECK(off_centre_m < 0.1);     // down the middle once past the start
}

}  // namespace
}  // namespace dbhg::behaviors::test

namespace dbhg::behaviors::test {
namespace {

TEST_CASE("VFH threshold: a wall 1 m ahead blocks its sector within a few scans, one scan does not",
          "[vfh]") {
  Scene s;
  s.Wall(1.0, -3.0, 1.0, 3.0);
  Vfh b;
  REQUIRE(b.Configure(P({{"x", 4.0}, {"y", 0.0}})).ok());
  core::State st = s.Render({0.0, 0.0, 0.0});
  int scans_to_block = 0;
  for (int k = 1; k <= 10 && scans_to_block == 0; ++k) {
    TickOnce(&b, st);
    INFO("scan " << k << " density ahead " << b.density(0));
    if (b.density(0) >= 400.0) scans_to_block = k;
    st.now_us += 100000;
    st.laser.stamp_us = st.now_us;
    st.odometry.stamp_us = st.now_us;
  }
  CHECK(scans_to_block >= 2);
  CHECK(scans_to_block <= 5);
}

}  // namespace
}  // namespace dbhg::behaviors::test
