// GoToXY, GoToXYT, TurnToHeading on constructed odometry.

#include <catch2/catch.hpp>

#include <cmath>

#include "behaviors/motion.h"
#include "test/behaviors/scene.h"
#include "test/behaviors/test_util.h"

namespace dbhg::behaviors::test {
namespace {

core::State At(double x, double y, double theta) {
  core::State s;
  s.now_us = 1000000;
  s.odometry.stamp_us = s.now_us;
  s.odometry.pose = {x, y, theta};
  return s;
}

TEST_CASE("GoToXY turns first, then drives, and stops at the goal", "[motion]") {
  GoToXY b;
  REQUIRE(b.Configure(P({{"x", 2.0}, {"y", 0.0}})).ok());
  b.Reset();

  // Goal behind: rotate in place, no forward speed.
  TickResult r = TickOnce(&b, At(0.0, 0.0, M_PI * 0.9));
  CHECK(r.vote == 3.0);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(std::abs(r.action.rotation_velocity_rad_s()) > 0.3);
  // Turning the shorter way: goal at bearing -0.9 pi + pi = +0.1 pi relative... heading 0.9 pi,
  // goal direction 0: error -0.9 pi, so it turns clockwise.
  CHECK(r.action.rotation_velocity_rad_s() < 0.0);

  // Facing the goal: drive.
  r = TickOnce(&b, At(0.0, 0.0, 0.05));
  CHECK(r.vote == 3.0);
  CHECK(r.action.velocity_m_s() > 0.3);
  CHECK(r.action.velocity_m_s() <= 0.5);
  CHECK(r.action.rotation_velocity_rad_s() < 0.0);  // small correction towards the goal

  // Close to the goal it slows down, inside the tolerance it stops (still voting 3).
  const double near = TickOnce(&b, At(1.7, 0.0, 0.0)).action.velocity_m_s();
  CHECK(near < 0.3);
  CHECK(near > 0.0);
  r = TickOnce(&b, At(1.95, 0.02, 0.0));
  CHECK(r.vote == 3.0);
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
}

TEST_CASE("GoToXY refuses a missing or non-numeric goal", "[motion]") {
  GoToXY b;
  CHECK(b.Configure(P({{"y", 1.0}})).status == core::ConfigureStatus::kMissingParameter);
  CHECK(b.Configure(P({{"y", 1.0}}, {{"x", "far"}})).status ==
        core::ConfigureStatus::kMissingParameter);
  CHECK(b.Configure(P({{"x", 1.0}, {"y", 1.0}, {"max_speed_m_s", 5.0}})).status ==
        core::ConfigureStatus::kBadParameter);
}

TEST_CASE("GoToXY without odometry commands a stop", "[motion]") {
  GoToXY b;
  REQUIRE(b.Configure(P({{"x", 2.0}, {"y", 0.0}})).ok());
  core::State s;
  const TickResult r = TickOnce(&b, s);
  CHECK(r.action.Has(core::Control::kVelocity));
  CHECK(r.action.velocity_m_s() == 0.0);
}

TEST_CASE("GoToXYT reaches x, y and then turns to theta", "[motion]") {
  GoToXYT b;
  REQUIRE(b.Configure(P({{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}})).ok());
  // Far away: like GoToXY (goal at -45 deg, heading -45 deg: drive).
  TickResult r = TickOnce(&b, At(0.0, 0.0, -M_PI / 4));
  CHECK(r.action.velocity_m_s() > 0.3);
  // At the position with heading 1 rad: turn in place clockwise towards 0.
  r = TickOnce(&b, At(5.5, -5.45, 1.0));
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() < -0.3);
  // At the pose: stop.
  r = TickOnce(&b, At(5.5, -5.45, 0.05));
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  CHECK(r.vote == 3.0);
}

// The last decimetres in closed loop (docs/BEHAVIORS.md): a kinematic robot whose pose estimate
// is not its centre of rotation, as on the stack, where a turn in place moves the estimate by a
// few centimetres (the scan matches of a turning scan; predictive, seed 8). Here the estimate is
// the point `lead_m` ahead of the centre. GoToXYT starts 0.1 to 0.3 m from its goal, every 30 deg
// of bearing, and must end at the pose (x and y within 0.1 m, heading within 0.1 rad, as Deliver's
// conditions test) and stay stopped there. Before final_m, GoToXYT turned to face a goal that
// close, arrived, turned to theta, which carried the estimate out of the tolerance again, and
// turned back: with the old rule most starts of this test circle for
// the whole minute (27 of the 72 starts with a lead finished).
int FinishedStarts(double final_m, double lead_m) {
  int finished = 0;
  for (const double offset : {0.1, 0.2, 0.3}) {
    for (int k = 0; k < 12; ++k) {
      GoToXYT b;
      REQUIRE(b.Configure(P({{"x", 0.0}, {"y", 0.0}, {"theta", 0.0}, {"final_m", final_m}})).ok());
      b.Reset();
      const double bearing = k * M_PI / 6.0;
      double x = -offset * std::cos(bearing);  // the centre
      double y = -offset * std::sin(bearing);
      double th = 1.0 + 0.4 * k;
      int done_ticks = 0;
      for (int tick = 0; tick < 600 && done_ticks < 20; ++tick) {
        const double ex = x + lead_m * std::cos(th);
        const double ey = y + lead_m * std::sin(th);
        core::State s = At(ex, ey, th);
        const TickResult r = TickOnce(&b, s);
        const double v = r.action.velocity_m_s();
        const double w = r.action.rotation_velocity_rad_s();
        const bool at_pose = std::abs(ex) <= 0.1 && std::abs(ey) <= 0.1 &&
                             std::abs(std::remainder(th, 2 * M_PI)) <= 0.1;
        done_ticks = at_pose && v == 0.0 && w == 0.0 ? done_ticks + 1 : 0;
        x += v * 0.1 * std::cos(th + w * 0.05);
        y += v * 0.1 * std::sin(th + w * 0.05);
        th += w * 0.1;
      }
      if (done_ticks >= 20) ++finished;
    }
  }
  return finished;
}

TEST_CASE("GoToXYT ends at its pose when turning in place moves the estimate", "[motion]") {
  // Before the rule (no final approach, no arrival hysteresis) 36, 11 and 9 of the 36 finished.
  CHECK(FinishedStarts(0.35, 0.0) == 36);
  CHECK(FinishedStarts(0.35, 0.03) == 36);
  CHECK(FinishedStarts(0.35, 0.06) == 36);
}

TEST_CASE("GoToXYT with lead_m brings the point ahead to the goal; lead_m needs theta",
          "[motion]") {
  GoToXYT b;
  REQUIRE(b.Configure(P({{"x", 5.5}, {"y", -5.5}, {"theta", M_PI / 2}, {"lead_m", 0.4}})).ok());
  // The centre's goal is 0.4 m before (5.5, -5.5) along theta: (5.5, -5.9). There it stops.
  TickResult r = TickOnce(&b, At(5.5, -5.9, M_PI / 2));
  CHECK(r.action.velocity_m_s() == 0.0);
  CHECK(r.action.rotation_velocity_rad_s() == 0.0);
  // At (5.5, -5.5) itself the centre is 0.4 m past its goal: it drives (backwards, facing it).
  r = TickOnce(&b, At(5.5, -5.5, M_PI / 2));
  CHECK(!(r.action.velocity_m_s() == 0.0 && r.action.rotation_velocity_rad_s() == 0.0));
  GoToXYT bad;
  CHECK(bad.Configure(P({{"x", 1.0}, {"y", 1.0}, {"theta", 0.0}, {"lead_m", 2.0}})).status ==
        core::ConfigureStatus::kBadParameter);
}

TEST_CASE("TurnToHeading turns the shorter way and leaves its context at the heading", "[motion]") {
  TurnToHeading b;
  REQUIRE(b.Configure(P({{"theta", 3.0}})).ok());
  TickResult r = TickOnce(&b, At(0.0, 0.0, -3.0));  // shorter way is clockwise across pi
  CHECK(r.vote == 3.0);
  CHECK(r.action.rotation_velocity_rad_s() < 0.0);
  r = TickOnce(&b, At(0.0, 0.0, 2.95));
  CHECK(r.vote == 0.0);
  CHECK(r.action.empty());
}

}  // namespace
}  // namespace dbhg::behaviors::test
