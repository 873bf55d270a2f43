// WallHeading (core/perception/wall_heading.h): the directions the laser saw, and the side sonars'
// walls that keep the heading while the laser is off. The scans and the sonar echoes are ray cast
// into segments (test/core/laser_scene.h) from the true pose; the estimate the class is given
// carries a heading error, as the wheel odometry's does after metres without the laser.

#include "core/perception/wall_heading.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "core/perception/laser_odometry.h"
#include "test/core/laser_scene.h"

namespace dbhg::test {
namespace {

using laser_scene::Segment;
using perception::WallHeading;

constexpr double kDeg = geometry::kPi / 180.0;

// The P2AT's 16 sonars at their reference poses (p2at_reference.yaml), ray cast along their
// axes from `truth`, with a deterministic centimetre of noise.
core::SonarData Sonar(const std::vector<Segment>& world, const core::Pose2& truth, int k) {
  static const double poses[16][3] = {
      {147, 136, 90},    {193, 119, 50},     {227, 79, 30},     {245, 27, 10},
      {245, -27, -10},   {227, -79, -30},    {193, -119, -50},  {147, -136, -90},
      {-144, -136, -90}, {-189, -119, -130}, {-223, -79, -150}, {-241, -27, -170},
      {-241, 27, 170},   {-223, 79, 150},    {-189, 119, 130},  {-144, 136, 90}};
  core::SonarData s;
  s.count = 16;
  const double c = std::cos(truth.theta_rad);
  const double sn = std::sin(truth.theta_rad);
  for (int i = 0; i < 16; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double x = poses[i][0] / 1000.0;
    const double y = poses[i][1] / 1000.0;
    const double yaw = poses[i][2] * kDeg;
    s.x_m[u] = static_cast<float>(x);
    s.y_m[u] = static_cast<float>(y);
    s.yaw_rad[u] = static_cast<float>(yaw);
    const double r = laser_scene::Cast(world, truth.x_m + c * x - sn * y,
                                       truth.y_m + sn * x + c * y, truth.theta_rad + yaw, 4.335);
    s.range_m[u] = static_cast<float>(std::min(4.335, r + 0.01 * std::sin(7.0 * k + 3.0 * i)));
  }
  return s;
}

// A room of axis-aligned walls and one diagonal wall (45 deg) too short for the laser to make a
// direction of it from where it stands.
std::vector<Segment> World() {
  return {{-6, -4, 6, -4}, {6, -4, 6, 4}, {6, 4, -6, 4}, {-6, 4, -6, -4}, {-1.0, 1.5, 0.0, 2.5}};
}

// Drives `truth` straight ahead at 0.4 m/s for `metres`; the estimate starts at the truth's
// position with a heading error of `error_rad` and dead-reckons the same steps, as the odometry
// does; each correction turns it about its position. Feeds the sonar at 10 Hz from t0_us.
// Returns the heading error left.
double DriveAlong(WallHeading* w, const std::vector<Segment>& world, core::Pose2 truth,
                  double error_rad, double metres, std::int64_t t0_us) {
  const core::Pose2 step{0.04, 0.0, 0.0};
  core::Pose2 estimate{truth.x_m, truth.y_m, truth.theta_rad + error_rad};
  for (int k = 0; k * 0.04 < metres; ++k) {
    estimate.theta_rad += w->OnOdometry(0.04, 0.0);
    estimate.theta_rad += w->OnSonar(Sonar(world, truth, k), estimate, t0_us + k * 100'000);
    truth = perception::Compose(truth, step);
    estimate = perception::Compose(estimate, step);
  }
  return std::remainder(estimate.theta_rad - truth.theta_rad, 2.0 * geometry::kPi);
}

TEST_CASE("WallHeading learns the directions the laser saw, and only those", "[wall_heading]") {
  WallHeading w;
  const core::Pose2 start{0.0, -2.0, 90.0 * kDeg};
  w.LearnFromScan(laser_scene::Scan(World(), start), start, 0);
  double known = 0.0;
  REQUIRE(w.NearestKnown(2.0 * kDeg, 5.0 * kDeg, &known));
  CHECK(std::abs(std::remainder(known, geometry::kPi)) < 0.3 * kDeg);
  REQUIRE(w.NearestKnown(-88.0 * kDeg, 5.0 * kDeg, &known));
  CHECK(std::abs(std::remainder(known - 90.0 * kDeg, geometry::kPi)) < 0.3 * kDeg);
  CHECK_FALSE(w.NearestKnown(45.0 * kDeg, 5.0 * kDeg, &known));      // 1.4 m of wall: not enough
  CHECK_FALSE(w.NearestKnown(10.0 * kDeg, 5.0 * kDeg, &known));      // nothing that way
  CHECK_FALSE(WallHeading{}.NearestKnown(0.0, 5.0 * kDeg, &known));  // before any scan
}

TEST_CASE("WallHeading measures a scan's heading error against the directions it knows",
          "[wall_heading]") {
  WallHeading w;
  const core::Pose2 start{0.0, -2.0, 90.0 * kDeg};
  w.LearnFromScan(laser_scene::Scan(World(), start), start, 0);
  // Elsewhere in the room, facing north-east: the scan is the truth's, the pose it is read at
  // carries the error.
  const core::Pose2 truth{3.0, 1.0, 40.0 * kDeg};
  const core::LaserData scan = laser_scene::Scan(World(), truth);
  for (const double error_deg : {-3.0, -1.0, 0.0, 2.0, 3.0}) {
    core::Pose2 pose = truth;
    pose.theta_rad += error_deg * kDeg;
    double support = 0.0;
    const double e = w.ScanHeadingError(scan, pose, &support);
    INFO("error " << error_deg << " deg: measured " << e / kDeg << " deg over " << support << " m");
    CHECK(support > 2.0);
    CHECK(std::abs(e - error_deg * kDeg) < 0.2 * kDeg);
  }
  // Beyond the bound (scan_max_error_rad, 3.4 deg) nothing is claimed.
  core::Pose2 far = truth;
  far.theta_rad += 8.0 * kDeg;
  double support = 0.0;
  CHECK(w.ScanHeadingError(scan, far, &support) == 0.0);
  CHECK(support == 0.0);
  // Before any scan was learnt there is nothing to measure against.
  CHECK(WallHeading{}.ScanHeadingError(scan, truth, &support) == 0.0);
}

TEST_CASE("WallHeading takes a heading error out along a wall once the laser is quiet",
          "[wall_heading]") {
  WallHeading w;
  const core::Pose2 start{0.0, -2.0, 90.0 * kDeg};
  w.LearnFromScan(laser_scene::Scan(World(), start), start, 0);
  // Along the south wall, 1 m from it, heading east; the estimate 3 deg off.
  const core::Pose2 along{-4.0, -3.0, 0.0};
  SECTION("laser quiet: the error shrinks, wall after wall") {
    const double left = DriveAlong(&w, World(), along, 3.0 * kDeg, 6.0, 2'000'000);
    INFO("left " << left / kDeg << " deg after " << w.corrections() << " walls");
    CHECK(w.corrections() >= 3);
    CHECK(std::abs(left) < 1.0 * kDeg);
  }
  SECTION("the other way round, error of the other sign") {
    const double left =
        DriveAlong(&w, World(), core::Pose2{4.0, -3.0, 180.0 * kDeg}, -3.5 * kDeg, 6.0, 2'000'000);
    CHECK(std::abs(left) < 1.0 * kDeg);
  }
  SECTION("laser still matching: the sonar changes nothing") {
    const double left = DriveAlong(&w, World(), along, 3.0 * kDeg, 0.3, 500'000);
    CHECK(w.corrections() == 0);
    CHECK(left == Approx(3.0 * kDeg));
  }
  SECTION("an error beyond what the odometry can have made, or a wall may correct, is left alone") {
    const double left = DriveAlong(&w, World(), along, 20.0 * kDeg, 6.0, 2'000'000);
    CHECK(w.corrections() == 0);
    CHECK(left == Approx(20.0 * kDeg));
  }
}

TEST_CASE("WallHeading ignores open space and walls of no known direction", "[wall_heading]") {
  WallHeading w;
  const core::Pose2 start{0.0, -2.0, 90.0 * kDeg};
  w.LearnFromScan(laser_scene::Scan(World(), start), start, 0);
  // A long diagonal wall the laser never saw: running along it at 45 deg, after 9 m of open
  // ground since the laser went quiet (too late for the sonar to learn its direction).
  std::vector<Segment> world = World();
  world.push_back({-4.0, -3.0, 1.0, 2.0});
  DriveAlong(&w, {}, core::Pose2{-3.0, 0.0, 0.0}, 0.0, 9.0, 2'000'000);
  const double left =
      DriveAlong(&w, world, core::Pose2{-3.8, -2.2, 45.0 * kDeg}, 2.0 * kDeg, 4.0, 30'000'000);
  CHECK(w.learnt() == 0);
  CHECK(w.corrections() == 0);
  CHECK(left == Approx(2.0 * kDeg));
  CHECK(w.refused() >= 1);
  // Open space: no echo on either side.
  const double open = DriveAlong(&w, {}, core::Pose2{-3.0, 0.0, 0.0}, 2.0 * kDeg, 4.0, 50'000'000);
  CHECK(open == Approx(2.0 * kDeg));
}

TEST_CASE("WallHeading learns a direction from the sonar while the heading is good, with no laser",
          "[wall_heading]") {
  // No scan ever: the start's heading is the reference. Along the south wall, 1 m from it.
  const core::Pose2 along{-4.0, -3.0, 0.0};
  SECTION("a wall in the first metres is learnt, and later walls of it hold the heading") {
    WallHeading w;
    const double first = DriveAlong(&w, World(), along, 0.0, 2.0, 0);
    CHECK(std::abs(first) < 0.2 * kDeg);
    REQUIRE(w.learnt() == 1);
    double known = 0.0;
    REQUIRE(w.NearestKnown(3.0 * kDeg, 5.0 * kDeg, &known));
    CHECK(std::abs(std::remainder(known, geometry::kPi)) < 0.5 * kDeg);
    // Later, the odometry 3 deg off: the learnt direction takes it out, as a laser's would.
    const double left =
        DriveAlong(&w, World(), core::Pose2{-4.0, -3.0, 0.0}, 3.0 * kDeg, 6.0, 6'000'000);
    INFO("left " << left / kDeg << " deg after " << w.corrections() << " walls");
    CHECK(w.corrections() >= 3);
    CHECK(std::abs(left) < 1.0 * kDeg);
  }
  SECTION("after metres of open ground the heading is no longer trusted: nothing is learnt") {
    WallHeading w;
    DriveAlong(&w, {}, core::Pose2{-3.0, 0.0, 0.0}, 0.0, 9.0, 0);
    const double left = DriveAlong(&w, World(), along, 3.0 * kDeg, 6.0, 30'000'000);
    CHECK(w.learnt() == 0);
    CHECK(w.corrections() == 0);
    CHECK(left == Approx(3.0 * kDeg));
  }
  SECTION("a direction the laser saw since wins over a learnt one near it") {
    WallHeading w;
    // Learnt 2 deg off (the odometry already off when it was learnt)...
    DriveAlong(&w, World(), along, 2.0 * kDeg, 2.0, 0);
    REQUIRE(w.learnt() == 1);
    double known = 0.0;
    REQUIRE(w.NearestKnown(0.0, 5.0 * kDeg, &known));
    CHECK(std::abs(std::remainder(known - 2.0 * kDeg, geometry::kPi)) < 0.5 * kDeg);
    // ...then the laser sees the room: its 0 deg is the one known, not a second one beside it.
    const core::Pose2 start{0.0, -2.0, 90.0 * kDeg};
    w.LearnFromScan(laser_scene::Scan(World(), start), start, 30'000'000);
    REQUIRE(w.NearestKnown(0.0, 5.0 * kDeg, &known));
    CHECK(std::abs(std::remainder(known, geometry::kPi)) < 0.3 * kDeg);
  }
}

TEST_CASE("LaserOdometry turns its estimate by the sonar's wall correction, about its position",
          "[wall_heading][laser_odometry]") {
  perception::LaserOdometry lo;
  const core::Pose2 start{0.0, -2.0, 90.0 * kDeg};
  lo.Correct(start);
  lo.OnScan(laser_scene::Scan(World(), start), 0);
  // Driving east along the south wall; the odometry dead-reckons from a heading 3 deg left of
  // the truth.
  core::Pose2 truth{-4.0, -3.0, 0.0};
  core::Pose2 odometry{-4.0, -3.0, 3.0 * kDeg};
  const core::Pose2 step{0.04, 0.0, 0.0};
  int corrected = 0;
  for (int k = 0; k < 150; ++k) {
    const core::Pose2 before = lo.Correct(odometry);
    if (lo.OnSonar(Sonar(World(), truth, k), 2'000'000 + k * 100'000)) {
      ++corrected;
      const core::Pose2 after = lo.estimate();
      CHECK(after.x_m == Approx(before.x_m).margin(1e-9));
      CHECK(after.y_m == Approx(before.y_m).margin(1e-9));
    }
    truth = perception::Compose(truth, step);
    odometry = perception::Compose(odometry, step);
  }
  CHECK(corrected >= 3);
  CHECK(std::abs(lo.estimate().theta_rad) < 1.0 * kDeg);
}

}  // namespace
}  // namespace dbhg::test

namespace dbhg::test {
namespace {

TEST_CASE("LaserOdometry holds the heading between walls with the drift rate the walls measured",
          "[wall_heading][laser_odometry]") {
  // The odometry turns by kappa = 0.012 rad per metre driven (its tyres' radius errors); the
  // laser sees the start, then is off. East 4 m along the south wall, north 3 m and east 5 m
  // through open ground (the sonar sees only the south wall's western part, where the first leg
  // runs): 12 m, 8.2 deg of raw drift.
  constexpr double kKappa = 0.012;
  const std::vector<Segment> kNear = {{-6.0, -4.0, -1.2, -4.0}};
  const core::Pose2 start{-5.0, -3.0, 0.0};
  perception::LaserOdometry lo;
  lo.Correct(start);
  lo.OnScan(laser_scene::Scan(World(), start), 0);
  core::Pose2 truth = start;
  core::Pose2 odometry = start;
  std::int64_t k = 0;
  auto frame = [&](const core::Pose2& step, double kappa) {
    truth = perception::Compose(truth, step);
    odometry = perception::Compose(odometry,
                                   core::Pose2{step.x_m, 0.0, step.theta_rad + kappa * step.x_m});
    lo.Correct(odometry);
    lo.OnSonar(Sonar(kNear, truth, static_cast<int>(k)), 2'000'000 + k * 100'000);
    ++k;
  };
  auto drive = [&](double metres) {
    for (int i = 0; i * 0.04 < metres; ++i) frame(core::Pose2{0.04, 0.0, 0.0}, kKappa);
  };
  auto turn = [&](double rad) {
    for (int i = 0; i < 20; ++i) frame(core::Pose2{0.0, 0.0, rad / 20.0}, 0.0);
  };
  drive(4.0);
  const std::int64_t walls = lo.walls().corrections();
  CHECK(walls >= 2);
  CHECK(lo.walls().kappa() == Approx(kKappa).margin(0.004));
  turn(geometry::kPi / 2);
  drive(3.0);
  turn(-geometry::kPi / 2);
  drive(5.0);
  CHECK(lo.walls().corrections() == walls);  // open ground: no wall after the first leg
  const double raw = std::remainder(odometry.theta_rad - truth.theta_rad, 2.0 * geometry::kPi);
  const double left =
      std::remainder(lo.estimate().theta_rad - truth.theta_rad, 2.0 * geometry::kPi);
  INFO("raw odometry " << raw / kDeg << " deg, estimate " << left / kDeg << " deg, kappa "
                       << lo.walls().kappa());
  CHECK(std::abs(raw) > 7.0 * kDeg);
  CHECK(std::abs(left) < 2.0 * kDeg);
  // The position follows: driven with the corrected heading, the estimate ends within a few
  // decimetres where the raw odometry is more than half a metre off.
  const double raw_m = std::hypot(odometry.x_m - truth.x_m, odometry.y_m - truth.y_m);
  const double est_m = std::hypot(lo.estimate().x_m - truth.x_m, lo.estimate().y_m - truth.y_m);
  INFO("position: raw " << raw_m << " m, estimate " << est_m << " m");
  CHECK(raw_m > 0.5);
  CHECK(est_m < 0.5 * raw_m);
}

}  // namespace
}  // namespace dbhg::test
