// WallFollow (sonar and laser), the coverage explorer and Wander.

#include <catch2/catch.hpp>

#include <cmath>

#include "behaviors/explore.h"
#include "test/behaviors/scene.h"
#include "test/behaviors/test_util.h"

namespace dbhg::behaviors::test {
namespace {

const core::Pose2 kOrigin{0.0, 0.0, 0.0};

void CheckFollowsLeftWall(const char* sensor) {
  INFO("sensor " << sensor);
  WallFollow b;
  REQUIRE(b.Configure(P({{"follow_m", 0.5}}, {{"sensor", sensor}, {"side", "left"}})).ok());
  // Too far from the wall (flank gap 0.75): turns towards it.
  Scene far;
  far.Wall(-3.0, 1.0, 5.0, 1.0);
  TickResult r = TickOnce(&b, far.Render(kOrigin));
  CHECK(r.vote == 2.0);
  CHECK(r.action.velocity_m_s() > 0.1);
  CHECK(r.action.rotation_velocity_rad_s() > 0.05);
  // Too close (flank gap 0.3): turns away.
  Scene near;
  near.Wall(-3.0, 0.55, 5.0, 0.55);
  r = TickOnce(&b, near.Render(kOrigin));
  CHECK(r.action.rotation_velocity_rad_s() < -0.05);
  // At the distance and parallel: nearly straight.
  Scene right;
  right.Wall(-3.0, 0.7525, 5.0, 0.7525);
  r = TickOnce(&b, right.Render(kOrigin));
  CHECK(std::abs(r.action.rotation_velocity_rad_s()) < 0.05);
  CHECK(r.action.velocity_m_s() > 0.3);
  // At the distance but converging on the wall (heading 0.3 rad towards it): turns away.
  r = TickOnce(&b, right.Render({0.0, 0.0, 0.3}));
  CHECK(r.action.rotation_velocity_rad_s() < -0.1);
  // A corner ahead: turns right, away from the left wall.
  Scene corner;
  corner.Wall(-3.0, 0.75, 0.9, 0.75).Wall(0.9, 0.75, 0.9, -3.0);
  r = TickOnce(&b, corner.Render(kOrigin));
  CHECK(r.action.rotation_velocity_rad_s() < -0.3);
}

TEST_CASE("WallFollow on sonar follows the left wall", "[explore]") {
  CheckFollowsLeftWall("sonar");
}
TEST_CASE("WallFollow on laser follows the left wall", "[explore]") {
  CheckFollowsLeftWall("laser");
}

TEST_CASE("WallFollow without a wall rounds the wall's end, then explores straight on",
          "[explore]") {
  WallFollow b;
  REQUIRE(b.Configure(P({{"round_s", 3.0}}, {{"sensor", "sonar"}, {"side", "right"}})).ok());
  b.Reset();
  // Never saw a wall: straight into the open.
  core::State open = Scene().Render(kOrigin, 1000000);
  TickResult r = TickOnce(&b, open);
  CHECK(r.vote == 2.0);
  CHECK(r.action.velocity_m_s() > 0.3);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  // A wall on the right, then it ends: arc right for round_s ...
  Scene wall;
  wall.Wall(-3.0, -0.8, 3.0, -0.8);
  TickOnce(&b, wall.Render(kOrigin, 2000000));
  r = TickOnce(&b, Scene().Render(kOrigin, 3000000));
  CHECK(r.action.rotation_velocity_rad_s() < -0.1);
  CHECK(r.action.velocity_m_s() > 0.3);
  // ... then straight again, so that it does not orbit an isolated obstacle.
  r = TickOnce(&b, Scene().Render(kOrigin, 5500000));
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  core::State none;
  CHECK(TickOnce(&b, none).vote == 0.0);
}

TEST_CASE("WallFollow does not swing its rear into a wall when turning in place", "[explore]") {
  WallFollow b;
  REQUIRE(b.Configure(P({}, {{"sensor", "laser"}, {"side", "left"}})).ok());
  // Wall very close ahead and a post at the rear-left corner: turning clockwise in place
  // swings the rear-left corner into the post, so it reverses straight instead.
  Scene s;
  s.Wall(kReach + 0.2, -3.0, kReach + 0.2, 3.0).AddPost(-0.382, 0.349, 0.05);  // on sonar 14's axis
  const TickResult r = TickOnce(&b, s.Render(kOrigin));
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  CHECK(r.action.velocity_m_s() < 0.0);
}

core::Params ExploreParams(const char* sensor) {
  return P({{"look_m", 4.0}, {"open_m", 0.7}, {"max_speed_m_s", 0.6}}, {{"sensor", sensor}});
}

TEST_CASE("CoverageExplore drives down a corridor and keeps to its middle", "[explore]") {
  for (const char* sensor : {"sonar", "laser"}) {
    INFO("sensor " << sensor);
    CoverageExplore b;
    REQUIRE(b.Configure(ExploreParams(sensor)).ok());
    b.Reset();
    Scene corridor;
    corridor.Wall(-3.0, 0.7, 6.0, 0.7).Wall(-3.0, -0.7, 6.0, -0.7);
    TickResult r = TickOnce(&b, corridor.Render(kOrigin));
    CHECK(r.vote == 2.0);
    CHECK(r.action.velocity_m_s() > 0.3);
    CHECK(std::abs(r.action.rotation_velocity_rad_s()) < 0.2);
    // Off the middle, nearer the right wall: steers left, away from it.
    CoverageExplore c;
    REQUIRE(c.Configure(ExploreParams(sensor)).ok());
    c.Reset();
    r = TickOnce(&c, corridor.Render({0.0, -0.3, 0.0}));
    CHECK(r.action.rotation_velocity_rad_s() > 0.05);
    // Without its range sensor it does not vote.
    core::State none;
    CHECK(TickOnce(&b, none).vote == 0.0);
  }
}

TEST_CASE("CoverageExplore turns towards the side it has not visited", "[explore]") {
  // A long wall 1.3 m ahead; the robot came down from the left (+y) side.
  Scene t;
  t.Wall(1.3, -8.0, 1.3, 8.0);
  for (const double came_from : {1.0, -1.0}) {
    INFO("came from y " << came_from);
    t.ClearVisits();
    CoverageExplore b;
    REQUIRE(b.Configure(ExploreParams("laser")).ok());
    b.Reset();
    std::int64_t now = 1000000;
    for (double y = 4.0 * came_from; std::abs(y) > 0.05; y -= 0.1 * came_from) {
      TickOnce(&b, t.Render({0.0, y, -came_from * kPi / 2.0}, now));
      now += 100000;
    }
    // At the wall, facing it: it turns away from where it came from (in place: 90 deg).
    TickResult r;
    for (int i = 0; i < 3; ++i, now += 100000) r = TickOnce(&b, t.Render(kOrigin, now));
    CHECK(r.action.rotation_velocity_rad_s() * came_from < -0.3);
  }
}

TEST_CASE("CoverageExplore in a new hierarchy knows where the robot has been", "[explore]") {
  // The approach of the test above, driven by one explorer; then a fresh explorer (the next
  // Find/Get hierarchy) arrives facing the wall. The visits come from the state (the controller's
  // grid), so it too turns away from the side already covered. The scene is symmetric: an
  // explorer without that memory turns the same way from both sides, and fails one of the two.
  Scene t;
  t.Wall(1.3, -8.0, 1.3, 8.0);
  for (const double came_from : {1.0, -1.0}) {
    INFO("came from y " << came_from);
    t.ClearVisits();
    {
      CoverageExplore first;
      REQUIRE(first.Configure(ExploreParams("laser")).ok());
      first.Reset();
      std::int64_t now = 1000000;
      for (double y = 4.0 * came_from; std::abs(y) > 0.05; y -= 0.1 * came_from, now += 100000) {
        TickOnce(&first, t.Render({0.0, y, -came_from * kPi / 2.0}, now));
      }
    }
    CoverageExplore next;
    REQUIRE(next.Configure(ExploreParams("laser")).ok());
    next.Reset();
    TickResult r;
    std::int64_t now = 60000000;
    for (int i = 0; i < 3; ++i, now += 100000) r = TickOnce(&next, t.Render(kOrigin, now));
    CHECK(r.action.rotation_velocity_rad_s() * came_from < -0.3);
  }
}

TEST_CASE("CoverageExplore heads for the frontier the controller found", "[explore]") {
  // Open ground all round: without a frontier it drives straight on; with the way to a frontier
  // 2 m to its left (right) it turns left (right).
  for (const double side : {0.0, 1.0, -1.0}) {
    INFO("frontier side " << side);
    Scene open;
    CoverageExplore b;
    REQUIRE(b.Configure(ExploreParams("laser")).ok());
    b.Reset();
    core::State st = open.Render(kOrigin);
    if (side != 0.0) {
      core::Frontier f;
      f.valid = true;
      f.x_m = 0.0;
      f.y_m = 5.0 * side;
      f.waypoint_x_m = 0.0;
      f.waypoint_y_m = 2.0 * side;
      st.visits.SetFrontier(f);
    }
    const TickResult r = TickOnce(&b, st);
    if (side == 0.0) {
      CHECK(std::abs(r.action.rotation_velocity_rad_s()) < 0.1);
    } else {
      CHECK(r.action.rotation_velocity_rad_s() * side > 0.3);
    }
  }
}

TEST_CASE("CoverageExplore takes a doorway the laser sees into unvisited space", "[explore]") {
  // A wall 2.5 m ahead with a 1.2 m doorway at y in [1.4, 2.6]; open to the right as well.
  Scene s;
  s.Wall(2.5, -8.0, 2.5, 1.4).Wall(2.5, 2.6, 2.5, 8.0).Wall(-3.0, 3.5, 2.5, 3.5);
  CoverageExplore b;
  REQUIRE(b.Configure(ExploreParams("laser")).ok());
  b.Reset();
  // Facing the wall from 1 m in front of the doorway's right jamb: it steers left, into it.
  const core::Pose2 pose{1.0, 0.8, 0.0};
  TickResult r;
  std::int64_t now = 1000000;
  for (int i = 0; i < 3; ++i, now += 100000) r = TickOnce(&b, s.Render(pose, now));
  CHECK(r.action.rotation_velocity_rad_s() > 0.3);
}

// Beside a doorway's jamb, with the open ground behind it visited: the explorer wants the
// doorway, almost behind it, and turns in place towards it. The power world's geometry there
// (none's seed 13 at real capacity, 17 Dec): the jamb and the room's wall 0.5 m to the north,
// the baffle to the south-east. Turning one way brought the jamb into the swing, the other way
// the wall, and the explorer reversed its turn each time: 60 s rocking in place until Find/Get's
// timeout. A kinematic loop: the pose integrates each tick's command.
TEST_CASE("CoverageExplore does not rock in place when both swings close in turn", "[explore]") {
  Scene t;
  t.Wall(-7.0, 1.0, -3.285, 1.0).Wall(-1.115, 1.0, -1.0, 1.0).Wall(-1.0, 1.0, -1.0, 7.0);
  t.Wall(-0.091, 0.398, -1.252, -0.978);  // the baffle
  t.Wall(-1.27, 1.08, -1.07, 1.80);       // the first board of the passage's louvre (80 deg)
  // The open part, south and east of the baffle, visited.
  std::int64_t now = 1000000;
  for (double x = -6.0; x <= 6.0; x += 0.25) {
    for (double y = -6.5; y <= -1.0; y += 0.25) t.Render({x, y, 0.0}, now);
  }
  for (double x = 0.5; x <= 6.0; x += 0.25) {
    for (double y = -1.0; y <= 6.0; y += 0.25) t.Render({x, y, 0.0}, now);
  }
  CoverageExplore b;
  REQUIRE(b.Configure(ExploreParams("laser")).ok());
  b.Reset();
  core::Pose2 pose{-1.15, 0.51, -0.25};
  int reversals = 0;
  double last_turn = 0.0;
  double path_m = 0.0;
  for (int i = 0; i < 300; ++i, now += 100000) {
    const TickResult r = TickOnce(&b, t.Render(pose, now));
    const double v = r.action.velocity_m_s();
    const double w = r.action.rotation_velocity_rad_s();
    if (std::abs(v) < 0.02 && std::abs(w) > 0.1) {
      const double sign = w > 0.0 ? 1.0 : -1.0;
      if (last_turn != 0.0 && sign != last_turn) ++reversals;
      last_turn = sign;
    }
    pose.theta_rad += 0.1 * w;
    pose.x_m += 0.1 * v * std::cos(pose.theta_rad);
    pose.y_m += 0.1 * v * std::sin(pose.theta_rad);
    path_m += 0.1 * std::abs(v);
  }
  INFO("30 s: " << reversals << " reversed turns in place, " << path_m << " m driven, at ("
                << pose.x_m << ", " << pose.y_m << ")");
  CHECK(reversals <= 4);
  CHECK(path_m > 1.0);
}

TEST_CASE("CoverageExplore backs off when it makes no progress", "[explore]") {
  // Stalled: the odometry never moves although it keeps commanding forward motion.
  Scene open;
  CoverageExplore b;
  REQUIRE(b.Configure(P({{"stuck_s", 2.0}}, {{"sensor", "sonar"}})).ok());
  b.Reset();
  std::int64_t now = 1000000;
  bool backed = false;
  for (int i = 0; i < 40; ++i, now += 100000) {
    const TickResult r = TickOnce(&b, open.Render(kOrigin, now));
    if (i < 15) CHECK(r.action.velocity_m_s() > 0.0);
    backed |= r.action.velocity_m_s() < 0.0;
  }
  CHECK(backed);
}

TEST_CASE("Wander drives on and turns away from what the sonar sees", "[explore]") {
  Wander b;
  REQUIRE(b.Configure(P({{"seed", 7}})).ok());
  b.Reset();
  TickResult r = TickOnce(&b, Scene().Render(kOrigin));
  CHECK(r.vote == 1.0);
  CHECK(r.action.velocity_m_s() > 0.2);
  Scene s;
  s.Wall(kReach + 0.5, -3.0, kReach + 0.5, 3.0).Wall(-3.0, -0.5, 3.0, -0.5);
  r = TickOnce(&b, s.Render(kOrigin));
  CHECK(r.action.rotation_velocity_rad_s() > 0.2);  // away from the right wall
  CHECK(r.action.velocity_m_s() < 0.2);
  // Deterministic for a seed.
  Wander c;
  REQUIRE(c.Configure(P({{"seed", 7}})).ok());
  Wander d;
  REQUIRE(d.Configure(P({{"seed", 7}})).ok());
  const core::State free = Scene().Render(kOrigin);
  for (int i = 0; i < 100; ++i) {
    core::State t = free;
    t.now_us += i * 100000;
    CHECK(TickOnce(&c, t).action.rotation_velocity_rad_s() ==
          TickOnce(&d, t).action.rotation_velocity_rad_s());
  }
}

}  // namespace
}  // namespace dbhg::behaviors::test
