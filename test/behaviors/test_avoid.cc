// AroundObstacle (sonar and laser), BackAway, BumperBackOff, StallRecovery.

#include <catch2/catch.hpp>

#include <cmath>
#include <utility>

#include "behaviors/avoid.h"
#include "test/behaviors/scene.h"
#include "test/behaviors/test_util.h"

namespace dbhg::behaviors::test {
namespace {

const core::Pose2 kOrigin{0.0, 0.0, 0.0};

// The robot driving forward at 0.3 m/s (the odometry's measured velocity): the avoider judges
// the projected path. Standing or turning in place, only the swing circle (see the test below).
core::State Driving(core::State s) {
  s.odometry.velocity_m_s = 0.3;
  return s;
}

TEST_CASE("LaserAroundObstacle votes 0 in free space and 7 with an obstacle in the projected path",
          "[avoid]") {
  AroundObstacle b;
  REQUIRE(b.Configure(P({{"threshold_m", 0.6}, {"vote_close", 7}}, {{"sensor", "laser"}})).ok());
  b.Reset();

  const Scene free;
  TickResult r = TickOnce(&b, Driving(free.Render(kOrigin)));
  CHECK(r.vote == 0.0);
  CHECK(r.action.empty());

  // A post 0.4 m ahead of the bumper, a little left of the centre line.
  Scene post;
  post.AddPost(kReach + 0.4 + 0.1, 0.08, 0.1);
  r = TickOnce(&b, Driving(post.Render(kOrigin)));
  CHECK(r.vote == 7.0);
  CHECK(r.action.rotation_velocity_rad_s() < -0.3);  // steers right, away from it
  CHECK(r.action.velocity_m_s() < 0.3);
  CHECK(r.action.velocity_m_s() >= 0.0);

  // An obstacle beside the path (not in it) does not trigger it.
  AroundObstacle fresh;
  REQUIRE(fresh.Configure(P({}, {{"sensor", "laser"}})).ok());
  Scene side;
  side.AddPost(0.6, 0.7, 0.1);
  CHECK(TickOnce(&fresh, Driving(side.Render(kOrigin))).vote == 0.0);
}

TEST_CASE("AroundObstacle keeps its vote until the path is clear for clear_m (hysteresis)",
          "[avoid]") {
  AroundObstacle b;
  REQUIRE(b.Configure(P({{"threshold_m", 0.6}, {"clear_m", 0.9}}, {{"sensor", "laser"}})).ok());
  Scene close;
  close.AddPost(kReach + 0.5 + 0.1, -0.05, 0.1);
  CHECK(TickOnce(&b, Driving(close.Render(kOrigin))).vote == 7.0);
  Scene mid;  // gap 0.75: beyond the threshold, inside clear_m
  mid.AddPost(kReach + 0.75 + 0.1, -0.05, 0.1);
  const TickResult r = TickOnce(&b, Driving(mid.Render(kOrigin)));
  CHECK(r.vote == 7.0);
  CHECK(r.action.rotation_velocity_rad_s() > 0.0);  // same direction as it chose: left
  // Path clear: it moves on at least escape_min_m (0.25 m) before leaving its context.
  TickResult on = TickOnce(&b, Driving(Scene().Render(kOrigin)));
  CHECK(on.vote == 7.0);
  CHECK(on.action.velocity_m_s() > 0.2);
  CHECK(TickOnce(&b, Driving(Scene().Render({0.15, 0.0, 0.0}))).vote == 7.0);
  CHECK(TickOnce(&b, Driving(Scene().Render({0.3, 0.0, 0.0}))).vote == 0.0);
  // Fresh, the same mid distance is not close.
  AroundObstacle fresh;
  REQUIRE(fresh.Configure(P({{"threshold_m", 0.6}, {"clear_m", 0.9}}, {{"sensor", "laser"}})).ok());
  CHECK(TickOnce(&fresh, Driving(mid.Render(kOrigin))).vote == 0.0);
}

TEST_CASE(
    "AroundObstacle in a place with no open side yields to the goal's behaviors after episode_s",
    "[avoid]") {
  AroundObstacle b;
  REQUIRE(b.Configure(P({{"episode_s", 4.0}, {"yield_s", 2.0}}, {{"sensor", "laser"}})).ok());
  // A post 0.4 m ahead of the paddles, which the robot (held in place: the odometry never moves)
  // can neither turn from nor leave: the episode never ends by itself.
  Scene confined;
  confined.AddPost(kReach + 0.4 + 0.1, 0.0, 0.1);
  std::int64_t now = 1000000;
  int voting = 0;
  for (; now < 1000000 + 4000000; now += 100000) {
    voting += TickOnce(&b, Driving(confined.Render(kOrigin, now))).vote > 0.0 ? 1 : 0;
  }
  CHECK(voting == 40);                                                      // the whole episode
  CHECK(TickOnce(&b, Driving(confined.Render(kOrigin, now))).vote == 0.0);  // episode_s over
  for (now += 100000; now < 1000000 + 5900000; now += 100000) {
    CHECK(TickOnce(&b, Driving(confined.Render(kOrigin, now))).vote == 0.0);  // yielding
  }
  now = 1000000 + 6100000;
  // yield_s over: a new episode.
  CHECK(TickOnce(&b, Driving(confined.Render(kOrigin, now))).vote == 7.0);
  // While yielding, something about to be hit (inside stop_m, 0.2 m) starts a new episode.
  for (now += 100000; now < 1000000 + 10200000; now += 100000) {
    TickOnce(&b, Driving(confined.Render(kOrigin, now)));
  }
  REQUIRE(TickOnce(&b, Driving(confined.Render(kOrigin, now))).vote == 0.0);
  Scene touching;
  touching.AddPost(kReach + 0.1 + 0.1, 0.0, 0.1);
  CHECK(TickOnce(&b, Driving(touching.Render(kOrigin, now + 100000))).vote == 7.0);
}

TEST_CASE("SonarAroundObstacle votes 0 or 4 from the sonar ring and turns to the open side",
          "[avoid]") {
  AroundObstacle b;
  REQUIRE(b.Configure(P({{"vote_close", 4}}, {{"sensor", "sonar"}})).ok());
  // Wall ahead at 0.45 m, and a wall on the right: the open side is left.
  Scene s;
  s.Wall(kReach + 0.45, -3.0, kReach + 0.45, 3.0).Wall(-3.0, -0.6, 3.0, -0.6);
  TickResult r = TickOnce(&b, Driving(s.Render(kOrigin)));
  CHECK(r.vote == 4.0);
  CHECK(r.action.rotation_velocity_rad_s() > 0.3);
  // Only sonar counts: a laser-only obstacle is invisible to it.
  AroundObstacle fresh;
  REQUIRE(fresh.Configure(P({}, {{"sensor", "sonar"}})).ok());
  core::State only_laser = s.Render(kOrigin);
  only_laser.sonar = core::SonarData{};
  CHECK(TickOnce(&fresh, only_laser).vote == 0.0);
}

TEST_CASE("AroundObstacle, turning in place, takes over only for what its corners would sweep",
          "[avoid]") {
  // Standing (measured velocity 0): a wall 0.4 m ahead of the bumper is not hit by a turn in
  // place, so the goal behavior's turn stands; driving towards it, the same wall is avoided.
  Scene wall;
  wall.Wall(kReach + 0.4, -3.0, kReach + 0.4, 3.0);
  for (const char* sensor : {"laser", "sonar"}) {
    INFO(sensor);
    AroundObstacle standing;
    REQUIRE(standing.Configure(P({}, {{"sensor", sensor}})).ok());
    CHECK(TickOnce(&standing, wall.Render(kOrigin)).vote == 0.0);
    AroundObstacle driving;
    REQUIRE(driving.Configure(P({}, {{"sensor", sensor}})).ok());
    CHECK(TickOnce(&driving, Driving(wall.Render(kOrigin))).vote > 0.0);
  }
  // A post inside the swing circle (0.40 m from the centre, at the front-left corner's bearing)
  // is taken over for even standing; one 0.1 m ahead of the paddle tips, outside the circle plus
  // side_margin_m, is not (a turn in place does not reach it), but is as soon as the robot
  // creeps towards it (docs/BEHAVIORS.md, "Near a wall").
  AroundObstacle corner;
  REQUIRE(corner.Configure(P({}, {{"sensor", "laser"}})).ok());
  Scene post;
  post.AddPost(0.32, 0.30, 0.03);
  CHECK(TickOnce(&corner, post.Render(kOrigin)).vote == 7.0);
  Scene close;
  close.AddPost(kReach + 0.1 + 0.1, 0.0, 0.1);
  AroundObstacle ahead;
  REQUIRE(ahead.Configure(P({}, {{"sensor", "laser"}})).ok());
  CHECK(TickOnce(&ahead, close.Render(kOrigin)).vote == 0.0);
  core::State creeping = close.Render(kOrigin);
  creeping.odometry.velocity_m_s = 0.08;
  AroundObstacle creeps;
  REQUIRE(creeps.Configure(P({}, {{"sensor", "laser"}})).ok());
  CHECK(TickOnce(&creeps, creeping).vote == 7.0);
}

TEST_CASE("AroundObstacle takes over at the distance the robot's speed reaches", "[avoid]") {
  // A wall across the path 0.3 m beyond the paddle tips: creeping at 0.08 m/s the robot reaches
  // 0.08 + 0.08 x 1.5 = 0.2 m, so the wall is not in its way; at 0.3 m/s it reaches 0.53 m, and
  // the wall is avoided. Past threshold_m (0.6) nothing counts at any speed.
  Scene wall;
  wall.Wall(kReach + 0.3, -3.0, kReach + 0.3, 3.0);
  Scene far;
  far.Wall(kReach + 0.7, -3.0, kReach + 0.7, 3.0);
  for (const char* sensor : {"laser", "sonar"}) {
    INFO(sensor);
    for (const auto& [speed, expect] :
         {std::pair<double, bool>{0.08, false}, {0.3, true}, {1.0, true}}) {
      INFO("speed " << speed);
      AroundObstacle b;
      REQUIRE(b.Configure(P({}, {{"sensor", sensor}})).ok());
      core::State s = wall.Render(kOrigin);
      s.odometry.velocity_m_s = speed;
      CHECK((TickOnce(&b, s).vote > 0.0) == expect);
      AroundObstacle c;
      REQUIRE(c.Configure(P({}, {{"sensor", sensor}})).ok());
      core::State f = far.Render(kOrigin);
      f.odometry.velocity_m_s = speed;
      CHECK(TickOnce(&c, f).vote == 0.0);
    }
  }
}

TEST_CASE("AroundObstacle needs a valid sensor", "[avoid]") {
  AroundObstacle b;
  CHECK(b.Configure(P({})).status == core::ConfigureStatus::kMissingParameter);
  CHECK(b.Configure(P({}, {{"sensor", "radar"}})).status ==
        core::ConfigureStatus::kMissingParameter);
  CHECK(b.Configure(P({{"threshold_m", -1.0}}, {{"sensor", "laser"}})).status ==
        core::ConfigureStatus::kBadParameter);
}

TEST_CASE("BearingInterval agrees with atan2 comparisons, limits included", "[avoid][common]") {
  // Directions round the circle (signed zeros and the +-pi seam included) against intervals
  // inside (-pi, pi], reaching past it, and empty ones.
  const double intervals[][2] = {{0.0, 1.75}, {-1.75, 0.0}, {-kPi, -kPi / 2.0}, {kPi / 2.0, kPi},
                                 {-kPi, kPi}, {-0.3, 0.3},  {2.9, 3.5},         {-3.6, -2.8},
                                 {0.5, 0.4},  {-kPi, 0.0},  {0.0, kPi},         {3.3, 3.4}};
  int checked = 0;
  for (const auto& iv : intervals) {
    const BearingInterval sector(iv[0], iv[1]);
    for (int k = 0; k < 720; ++k) {
      const double a = -kPi + (k + 0.37) * (2.0 * kPi / 720.0);
      for (const double r : {0.3, 2.0, 7.5}) {
        const double x = r * std::cos(a);
        const double y = r * std::sin(a);
        const double b = std::atan2(y, x);
        const bool expected = b >= iv[0] && b <= iv[1];
        INFO("interval [" << iv[0] << ", " << iv[1] << "], bearing " << b);
        CHECK(sector.Contains(x, y) == expected);
        ++checked;
      }
    }
    // The seam: atan2(+0, -1) = pi, atan2(-0, -1) = -pi.
    CHECK(sector.Contains(-1.0, 0.0) == (kPi >= iv[0] && kPi <= iv[1]));
    CHECK(sector.Contains(-1.0, -0.0) == (-kPi >= iv[0] && -kPi <= iv[1]));
  }
  CHECK(checked == 12 * 720 * 3);
  CHECK(PseudoAngle(0.0, 0.0) == 0.0);  // atan2(0, 0) = 0
}

// The controller keeps cos/sin tables with the scan (core/state.h); a scan filled by hand has
// none, and the helpers compute per beam. Both paths must give the same answers.
TEST_CASE("Range helpers and behaviors agree with and without the scan's bearing tables",
          "[avoid][common]") {
  Scene s;
  s.Hallway(-2.0, 6.0, -0.9, 1.1)
      .AddPost(1.1, 0.1, 0.1)
      .AddPost(0.4, -0.7, 0.08)
      .Wall(2.5, -0.9, 2.5, 0.2);
  for (const core::Pose2 pose :
       {core::Pose2{0.0, 0.0, 0.0}, core::Pose2{0.3, 0.2, 0.4}, core::Pose2{1.0, -0.3, -2.5}}) {
    const core::State plain = s.Render(pose);
    REQUIRE_FALSE(plain.laser.BearingsCurrent());
    core::State tabled = plain;
    tabled.laser.UpdateBearings();
    REQUIRE(tabled.laser.BearingsCurrent());
    for (const RangeSensor sensor : {RangeSensor::kLaser, RangeSensor::kSonar}) {
      CHECK(PathGapM(tabled, sensor, 0.1, 1.5) ==
            Approx(PathGapM(plain, sensor, 0.1, 1.5)).margin(1e-5));
      CHECK(RearGapM(tabled, sensor, 0.05, 1.0) ==
            Approx(RearGapM(plain, sensor, 0.05, 1.0)).margin(1e-5));
      CHECK(ClosestRangeM(tabled, sensor) == Approx(ClosestRangeM(plain, sensor)).margin(1e-5));
      for (const auto& [lo, hi] :
           {std::pair{0.0, 1.75}, std::pair{-1.75, 0.0}, std::pair{-0.2, 0.2}}) {
        CHECK(SectorMinRangeM(tabled, sensor, lo, hi) ==
              Approx(SectorMinRangeM(plain, sensor, lo, hi)).margin(1e-5));
      }
    }
    AroundObstacle a;
    AroundObstacle b;
    REQUIRE(a.Configure(P({}, {{"sensor", "laser"}})).ok());
    REQUIRE(b.Configure(P({}, {{"sensor", "laser"}})).ok());
    const TickResult ra = TickN(&a, plain, 3);
    const TickResult rb = TickN(&b, tabled, 3);
    CHECK(ra.vote == rb.vote);
    CHECK(ra.action.velocity_m_s() == Approx(rb.action.velocity_m_s()).margin(1e-6));
    CHECK(ra.action.rotation_velocity_rad_s() ==
          Approx(rb.action.rotation_velocity_rad_s()).margin(1e-6));
  }
  // The scene puts the post 1.1 m ahead in the path at the origin: the gap is finite there.
  core::State at_origin = s.Render(kOrigin);
  at_origin.laser.UpdateBearings();
  CHECK(PathGapM(at_origin, RangeSensor::kLaser, 0.1, 1.5) ==
        Approx(1.1 - 0.1 - kReach).margin(0.03));
}

TEST_CASE("BackAway reverses when too close and stops reversing when the rear is blocked",
          "[avoid]") {
  BackAway b;
  REQUIRE(b.Configure(P({})).ok());
  Scene s;
  s.Wall(kReach + 0.15, -2.0, kReach + 0.15, 2.0);
  TickResult r = TickOnce(&b, s.Render(kOrigin));
  CHECK(r.vote == 5.0);
  CHECK(r.action.velocity_m_s() < 0.0);
  s.Wall(-0.313 - 0.1, -2.0, -0.313 - 0.1, 2.0);
  r = TickOnce(&b, s.Render(kOrigin));
  CHECK(r.vote == 5.0);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(TickOnce(&b, Scene().Render(kOrigin)).vote == 0.0);
}

TEST_CASE("BumperBackOff backs off a front-left hit, then turns right", "[avoid]") {
  BumperBackOff b;
  REQUIRE(b.Configure(P({{"back_m", 0.25}, {"turn_rad", 0.6}})).ok());
  core::State s = Scene().Render(kOrigin);
  SetBumpers(&s, {});
  CHECK(TickOnce(&b, s).vote == 0.0);
  SetBumpers(&s, {0});  // front, left end
  TickResult r = TickOnce(&b, s);
  CHECK(r.vote == 9.0);
  CHECK(r.action.velocity_m_s() < 0.0);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  // Released and moved back 0.3 m: now it turns clockwise.
  SetBumpers(&s, {});
  s.now_us += 2000000;
  s.odometry.pose.x_m = -0.3;
  r = TickOnce(&b, s);
  CHECK(r.vote == 9.0);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() < 0.0);
  // Turned 0.6 rad: done.
  s.odometry.pose.theta_rad = -0.65;
  CHECK(TickOnce(&b, s).vote == 0.0);
}

TEST_CASE("BumperBackOff drives forward off a rear hit", "[avoid]") {
  BumperBackOff b;
  REQUIRE(b.Configure(P({})).ok());
  core::State s = Scene().Render(kOrigin);
  SetBumpers(&s, {7});
  const TickResult r = TickOnce(&b, s);
  CHECK(r.vote == 9.0);
  CHECK(r.action.velocity_m_s() > 0.0);
}

TEST_CASE("StallRecovery reverses out of a stall, or goes forward when the rear is blocked",
          "[avoid]") {
  StallRecovery b;
  REQUIRE(b.Configure(P({})).ok());
  core::State s = Scene().Render(kOrigin);
  CHECK(TickOnce(&b, s).vote == 0.0);
  s.odometry.stalled = true;
  TickResult r = TickOnce(&b, s);
  CHECK(r.vote == 8.0);
  CHECK(r.action.velocity_m_s() < 0.0);

  StallRecovery c;
  REQUIRE(c.Configure(P({})).ok());
  Scene behind;
  behind.Wall(-0.313 - 0.05, -2.0, -0.313 - 0.05, 2.0);
  core::State t = behind.Render(kOrigin);
  t.odometry.stalled = true;
  r = TickOnce(&c, t);
  CHECK(r.vote == 8.0);
  CHECK(r.action.velocity_m_s() > 0.0);
}

}  // namespace
}  // namespace dbhg::behaviors::test
