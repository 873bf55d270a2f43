// Simulator layer, no bus and no clock: world files, drive and contacts, every sensor against
// known geometry, gripper, battery against Table 4, device switching, faults, the firmware
// watchdog, and determinism of a seed.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "dbhg/device_t.hpp"
#include "lcmtypes/bus/validate.h"
#include "sim_ode/battery.h"
#include "sim_ode/gripper.h"
#include "sim_ode/p2at.h"
#include "test/sim/sim_test_util.h"

using dbhg::frame_t;
using namespace dbhg::sim;
using namespace dbhg::sim::test;

namespace {

// A thin wall whose face is at x = 2 m, 6 m long, centred on the robot's line.
constexpr char kWallAt2m[] = R"(
name: wall
walls:
  - {from: [2.05, -3.0], to: [2.05, 3.0], thickness_m: 0.1}
)";

std::string Worlds() { return DBHG_WORLDS_DIR; }

}  // namespace

TEST_CASE("world files: the shipped worlds load", "[sim][world]") {
  const WorldSpec hall = LoadWorld(Worlds() + "/hallway.yaml");
  CHECK(hall.start.x_m == 0.0);
  CHECK(hall.start.y_m == 0.0);
  REQUIRE(hall.goal.has_value());
  CHECK(hall.goal->x == 5.0);
  CHECK(hall.goal->y == 4.0);
  CHECK(hall.walls.size() == 6);

  const WorldSpec power = LoadWorld(Worlds() + "/power.yaml");
  REQUIRE(power.delivery.has_value());
  CHECK(power.delivery->center.x == 5.5);
  CHECK(power.delivery->center.y == -5.5);
  CHECK(power.targets.size() == 2);
  CHECK(power.battery.capacity_wh == Approx(2.7));
  CHECK(power.cylinders.size() >= 5);  // the passage's fence
}

TEST_CASE("world files: errors name file, line, column and field", "[sim][world]") {
  const std::string bad =
      "name: x\nwalls:\n  - {from: [0, 0], to: [1, 0]}\n  - {from: [0, 0], to: [1, 1], "
      "thickness_m: -2}\n";
  try {
    ParseWorld(bad, "bad.yaml");
    FAIL("no error");
  } catch (const WorldError& e) {
    const std::string m = e.what();
    CHECK_THAT(m, Catch::Contains("bad.yaml:4:"));
    CHECK_THAT(m, Catch::Contains("walls[1].thickness_m"));
    CHECK_THAT(m, Catch::Contains("> 0"));
  }
  try {
    ParseWorld("name: x\nbattery: {capacity: 3}\n", "k.yaml");
    FAIL("no error");
  } catch (const WorldError& e) {
    const std::string m = e.what();
    CHECK_THAT(m, Catch::Contains("k.yaml:2:"));
    CHECK_THAT(m, Catch::Contains("battery.capacity"));
    CHECK_THAT(m, Catch::Contains("capacity_wh"));  // lists what is valid
  }
  CHECK_THROWS_WITH(ParseWorld("targets:\n  - {position: [1, 1], color: mauve}\n", "c.yaml"),
                    Catch::Contains("c.yaml:2:") && Catch::Contains("targets[0].color"));
  CHECK_THROWS_WITH(ParseWorld("walls: [ {from: [0, 0], to: [1, 0]\n", "s.yaml"),
                    Catch::Contains("s.yaml:") && Catch::Contains("syntax"));
  CHECK_THROWS_WITH(ParseWorld("laser: {readings: 200}\n", "l.yaml"),
                    Catch::Contains("181") && Catch::Contains("361"));
  CHECK_THROWS_WITH(LoadWorld("/nonexistent/w.yaml"), Catch::Contains("cannot open"));
  CHECK_THROWS_WITH(ParseWorld("walls:\n  - {from: [0, 0]}\n", "m.yaml"),
                    Catch::Contains("m.yaml:2:5:") && Catch::Contains("walls[0].to") &&
                        Catch::Contains("required"));
  CHECK_THROWS_WITH(ParseWorld("faults:\n  - {device: laser, at_s: 5, until_s: 2}\n", "f.yaml"),
                    Catch::Contains("f.yaml:2:") && Catch::Contains("faults[0].until_s"));
  CHECK_THROWS_WITH(ParseFaultOverride("lidar@3"), Catch::Contains("unknown device"));
  const FaultSpec f = ParseFaultOverride("laser@3.5:9");
  CHECK(f.device == Device::kLaser);
  CHECK(f.at_s == 3.5);
  CHECK(f.until_s == 9.0);
  NoiseSpec n;
  ApplyNoiseOverrides("sonar_m=0.05,laser_m=0", &n);
  CHECK(n.sonar_m == 0.05);
  CHECK(n.laser_m == 0.0);
  CHECK_THROWS_WITH(ApplyNoiseOverrides("sonar=1", &n), Catch::Contains("sonar_m"));
}

TEST_CASE("drive: 1 m straight at 0.5 m/s lands within 5 cm, heading within 2 deg",
          "[sim][drive]") {
  // With the default noise: odometry is what the robot believes, truth is where it is.
  Driver d(MakeWorld("name: open\n", true), 3);
  int frames = 0;
  dbhg::cmd_t c{};
  c.velocity_m_s = 0.5;
  // Stop commanding when the firmware's 0.3 m/s^2 deceleration will end the run at 1 m.
  const double braking_m = 0.5 * 0.5 / (2 * p2at::kTransAccelMS2);
  while (d.msgs().odometry.x_m - d.sim().world().start.x_m < 1.0 - braking_m && frames < 100) {
    d.Step(c);
    ++frames;
  }
  c.velocity_m_s = 0.0;
  for (int i = 0; i < 30; ++i) d.Step(c);
  const Pose2 truth = d.sim().truth_pose();
  CHECK(frames > 15);
  CHECK(frames < 30);
  CHECK(truth.x_m == Approx(1.0).margin(0.05));
  CHECK(std::fabs(truth.y_m) < 0.05);
  CHECK(std::fabs(truth.theta_rad) < 2.0 * p2at::kDeg);
  CHECK(std::fabs(d.msgs().truth.velocity_m_s) < 0.01);
  // Odometry is not the truth: slip and noise make a real, small error.
  CHECK(d.msgs().truth.odometry_error_m > 0.0);
  CHECK(d.msgs().truth.odometry_error_m < 0.08);
}

TEST_CASE("drive: turning in place turns at the commanded rate without moving", "[sim][drive]") {
  Driver d(MakeWorld("name: open\n", true), 5);
  double truth_turn = 0.0;
  double odo_turn = 0.0;
  Pose2 prev = d.sim().truth_pose();
  Pose2 prev_odo = d.sim().odometry_pose();
  for (int i = 0; i < 40; ++i) {  // 4 s at 1 rad/s, after a 0.57 s ramp
    d.Drive(0.0, 1.0, 1);
    const Pose2 now = d.sim().truth_pose();
    const Pose2 odo = d.sim().odometry_pose();
    truth_turn += Wrap(now.theta_rad - prev.theta_rad);
    odo_turn += Wrap(odo.theta_rad - prev_odo.theta_rad);
    prev = now;
    prev_odo = odo;
  }
  // Steady state: the contact model turns at the commanded rate with the calibrated track.
  CHECK(d.msgs().truth.rotation_velocity_rad_s == Approx(1.0).epsilon(0.03));
  CHECK(truth_turn == Approx(4.0 - 0.5 * 1.0 * 1.0 / p2at::kRotAccelRadS2).epsilon(0.04));
  CHECK(std::hypot(d.sim().truth_pose().x_m, d.sim().truth_pose().y_m) < 0.03);
  CHECK(odo_turn == Approx(truth_turn).epsilon(0.03));
  CHECK(odo_turn != truth_turn);  // slip and encoder noise: the encoders misjudge the turn
  // ARIA's 0.588 m, calibrated on another floor, would turn the robot 2 % too fast here.
  CHECK(p2at::kAriaEffectiveTrackM / p2at::kEffectiveTrackM == Approx(1.023).margin(0.002));

  // Counterclockwise is positive: a positive command turns left.
  CHECK(truth_turn > 0.0);
  // The firmware limits the rate to 300 deg/s.
  Driver fast(MakeWorld("name: open\n"));
  fast.Drive(0.0, 20.0, 60);
  CHECK(std::fabs(fast.msgs().odometry.rotation_velocity_rad_s) <=
        p2at::kMaxRotVelocityRadS * 1.02);
}

TEST_CASE("drive: a wall stops the robot, presses the front bumpers, counts a collision",
          "[sim][drive][bumpers]") {
  Driver d(MakeWorld(kWallAt2m));
  d.Drive(0.5, 0.0, 80);  // 8 s: would reach x = 3.7 without the wall
  const Pose2 truth = d.sim().truth_pose();
  CHECK(truth.x_m < 2.0 - p2at::kLengthM / 2 + 0.01);
  CHECK(truth.x_m > 2.0 - p2at::kLengthM / 2 - 0.05);
  CHECK(d.msgs().truth.collisions >= 1);
  REQUIRE(d.Has(frame_t::HAS_BUMPERS));
  const auto& b = d.msgs().bumpers;
  CHECK(b.count == 10);
  bool front = false;
  bool rear = false;
  for (int i = 0; i < 5; ++i) front = front || b.pressed[i];
  for (int i = 5; i < 10; ++i) rear = rear || b.pressed[i];
  CHECK(front);
  CHECK_FALSE(rear);
  CHECK(b.pressed[2]);  // the middle front segment, square to the wall
  CHECK(b.pose_x_m[2] == Approx(0.313));
  // The wheels keep turning against the wall: P2OS's stall flag, and odometry runs ahead.
  CHECK(d.msgs().odometry.stalled);
  CHECK(d.msgs().odometry.x_m > truth.x_m + 0.1);
  // Commanded motion without progress for the world's window (10 s) is "stuck".
  d.Drive(0.5, 0.0, 100);
  CHECK(d.msgs().truth.stuck);
  d.Drive(-0.3, 0.0, 40);
  CHECK_FALSE(d.msgs().truth.stuck);
  CHECK_FALSE(d.msgs().bumpers.pressed[2]);
}

TEST_CASE("sensors: a wall at 2 m reads 2 m on the right laser beams", "[sim][laser]") {
  for (const bool noisy : {false, true}) {
    Driver d(MakeWorld(kWallAt2m, noisy), 11);
    REQUIRE(d.Has(frame_t::HAS_LASER));
    const auto& l = d.msgs().laser;
    REQUIRE(l.count == 181);
    CHECK(l.angle_min_rad == Approx(-kPi / 2));
    CHECK(l.angle_increment_rad == Approx(kPi / 180));
    CHECK(l.range_max_m == Approx(8.191F));
    CHECK(l.mount_x_m == Approx(0.160F));
    const double tol = noisy ? 5 * 0.01 : 0.002;  // 5 sigma of the 1 cm noise
    for (int i = 0; i < l.count; ++i) {
      const double a =
          static_cast<double>(l.angle_min_rad) + static_cast<double>(l.angle_increment_rad) * i;
      const double dy_end = 3.0 - 0.007 * (a > 0 ? 1 : -1);
      const double expected = (2.0 - 0.160) / std::cos(a);
      const bool hits = std::fabs(a) < kPi / 2 - 1e-6 && std::fabs(expected * std::sin(a)) < dy_end;
      INFO("beam " << i << " angle " << a);
      if (hits && expected < 8.0) {
        CHECK(l.range_m[i] == Approx(expected).margin(tol));
      } else {
        CHECK(l.range_m[i] >= l.range_max_m);  // nothing seen
      }
    }
    // Counterclockwise: beam 0 looks right (-90 deg), the last beam left (+90 deg).
    CHECK(l.range_m[90] == Approx(1.84).margin(tol));
  }
}

TEST_CASE("sensors: sonars see the wall within their cone, miss it beyond the specular limit",
          "[sim][sonar]") {
  for (const bool noisy : {false, true}) {
    Driver d(MakeWorld(kWallAt2m, noisy), 13);
    REQUIRE(d.Has(frame_t::HAS_SONAR));
    const auto& s = d.msgs().sonar;
    REQUIRE(s.count == 16);
    CHECK(s.max_range_m == Approx(4.335F));
    CHECK(s.min_range_m == Approx(0.1F));
    const double tol = noisy ? 5 * 0.02 : 0.002;
    // Poses travel with the data, as the reference file gives them.
    CHECK(s.pose_x_m[3] == Approx(0.245F));
    CHECK(s.pose_y_m[3] == Approx(0.027F));
    CHECK(s.pose_yaw_rad[3] == Approx(10 * p2at::kDeg));
    // Sonars 3 and 4 (+-10 deg): the cone edge nearest the normal is 2.5 deg off it.
    for (int i : {3, 4})
      CHECK(s.range_m[i] == Approx((2.0 - 0.245) / std::cos(2.5 * p2at::kDeg)).margin(tol));
    // Sonars 2 and 5 (+-30 deg): 22.5 deg from normal, still inside the 40 deg specular limit.
    for (int i : {2, 5})
      CHECK(s.range_m[i] == Approx((2.0 - 0.227) / std::cos(22.5 * p2at::kDeg)).margin(tol));
    // Sonars 1 and 6 (+-50 deg): 42.5 deg from normal, the echo leaves: nothing seen.
    for (int i : {1, 6}) CHECK(s.range_m[i] >= s.max_range_m);
    // Side and rear sonars see nothing in an open world.
    for (int i : {0, 7, 8, 9, 10, 11, 12, 13, 14, 15}) CHECK(s.range_m[i] >= s.max_range_m);
  }
  // Beyond 4.335 m a wall is not seen; very close, the reading saturates at the minimum.
  Driver far(MakeWorld("walls:\n  - {from: [5.05, -3], to: [5.05, 3], thickness_m: 0.1}\n"));
  CHECK(far.msgs().sonar.range_m[3] >= 4.335F);
  CHECK(far.msgs().laser.range_m[90] == Approx(5.0 - 0.16).margin(0.002));
  Driver near(MakeWorld("walls:\n  - {from: [0.37, -3], to: [0.37, 3], thickness_m: 0.1}\n"));
  CHECK(near.msgs().sonar.range_m[3] == Approx(0.1F));
}

TEST_CASE("sensors: a thin post between sonar beams is missed by sonar, seen by the laser",
          "[sim][sonar][laser]") {
  // A 6 cm post at 1.5 m, 17 deg to the left: between sonar 3's cone (2.5..17.5 deg of its rays)
  // and sonar 2's, so it falls between the discrete rays of both; the laser's 1 deg beams see it.
  const double a = 20.0 * p2at::kDeg;
  const double x = 0.245 + 1.5 * std::cos(a);
  const double y = 1.5 * std::sin(a);
  char yaml[200];
  std::snprintf(yaml, sizeof(yaml), "cylinders:\n  - {center: [%.4f, %.4f], radius_m: 0.03}\n", x,
                y);
  Driver d(MakeWorld(yaml));
  const auto& l = d.msgs().laser;
  float laser_min = 99.0F;
  for (int i = 0; i < l.count; ++i) laser_min = std::min(laser_min, l.range_m[i]);
  CHECK(laser_min < 1.6F);
  int sonar_hits = 0;
  for (int i = 0; i < 16; ++i) sonar_hits += d.msgs().sonar.range_m[i] < 4.0F ? 1 : 0;
  CHECK(sonar_hits <= 1);
}

TEST_CASE("sensors: blobfinder sees a coloured target, respects field of view and occlusion",
          "[sim][blobfinder]") {
  const double f = 160.0 / std::tan(p2at::kCameraFovHRad / 2);
  SECTION("straight ahead at 2 m") {
    Driver d(MakeWorld("targets:\n  - {position: [2.15, 0.0], color: yellow}\n"));
    REQUIRE(d.Has(frame_t::HAS_BLOBS));
    const auto& b = d.msgs().blobs;
    CHECK(b.image_width_px == 320);
    CHECK(b.fov_h_rad == Approx(p2at::kCameraFovHRad));
    REQUIRE(b.count == 1);
    CHECK(b.blobs[0].color_rgb == 0xFFFF00);
    CHECK(b.blobs[0].x_px == Approx(159.5).margin(1.0));
    const double width = 2 * f * 0.04 / 2.0;  // about 14 px across
    CHECK(b.blobs[0].right_px - b.blobs[0].left_px + 1 == Approx(width).margin(3));
    CHECK(b.blobs[0].range_m == Approx(2.0 - 0.04).margin(0.01));
    CHECK(b.blobs[0].bearing_rad == Approx(0.0).margin(0.01));
    // The camera at 0.30 m looks over a 0.2 m target: it sits below the image centre.
    CHECK(b.blobs[0].y_px > 120.0F);
  }
  SECTION("to the left at 15 deg appears left of centre") {
    const double a = 15.0 * p2at::kDeg;
    char yaml[160];
    std::snprintf(yaml, sizeof(yaml), "targets:\n  - {position: [%.4f, %.4f], color: red}\n",
                  0.15 + 2.0 * std::cos(a), 2.0 * std::sin(a));
    Driver d(MakeWorld(yaml));
    REQUIRE(d.msgs().blobs.count == 1);
    CHECK(d.msgs().blobs.blobs[0].color_rgb == 0xFF0000);
    CHECK(d.msgs().blobs.blobs[0].x_px == Approx(160.0 - f * std::tan(a)).margin(2.0));
    CHECK(d.msgs().blobs.blobs[0].bearing_rad > 0.2F);
  }
  SECTION("outside the field of view, or behind a box, it is not seen") {
    Driver side(MakeWorld("targets:\n  - {position: [0.5, 2.0]}\n"));
    CHECK(side.msgs().blobs.count == 0);
    Driver hidden(
        MakeWorld("targets:\n  - {position: [3.0, 0.0]}\nboxes:\n  - {center: [1.5, 0.0], size: "
                  "[0.3, 0.6]}\n"));
    CHECK(hidden.msgs().blobs.count == 0);
    // Half hidden: the visible part is narrower than the whole target.
    Driver half(
        MakeWorld("targets:\n  - {position: [3.0, 0.0], radius_m: 0.1}\nboxes:\n  - {center: [1.5, "
                  "0.3], size: [0.3, 0.6]}\n"));
    Driver whole(MakeWorld("targets:\n  - {position: [3.0, 0.0], radius_m: 0.1}\n"));
    REQUIRE(half.msgs().blobs.count == 1);
    REQUIRE(whole.msgs().blobs.count == 1);
    CHECK(half.msgs().blobs.blobs[0].area_px < whole.msgs().blobs.blobs[0].area_px);
  }
  SECTION("the camera pans on command") {
    Driver d(MakeWorld("targets:\n  - {position: [0.5, 2.0]}\n"));
    dbhg::cmd_t c{};
    c.camera_set = true;
    c.camera_pan_rad = static_cast<float>(70 * p2at::kDeg);
    for (int i = 0; i < 15; ++i) d.Step(c);
    CHECK(d.msgs().blobs.camera_pan_rad == Approx(70 * p2at::kDeg));
    CHECK(d.msgs().blobs.count == 1);
  }
}

TEST_CASE("gripper: the mechanism grabs what is between the paddles and releases it",
          "[sim][gripper]") {
  Gripper g;
  CHECK(g.paddles() == Gripper::Paddles::kOpen);
  const GripperCandidate can{3, 0.39, 0.02, 0.04};
  Gripper::Events ev;
  g.Update(0.1, &can, 1, &ev);
  CHECK(g.inner_beam_broken());  // 0.40 +- 0.04 spans the inner beam at 0.36
  CHECK_FALSE(g.outer_beam_broken());
  g.Apply(Gripper::Command::kClose);
  int grabbed = -1;
  for (int i = 0; i < 20 && grabbed < 0; ++i) {
    g.Update(0.1, &can, 1, &ev);
    grabbed = ev.grabbed;
  }
  CHECK(grabbed == 3);
  CHECK(g.holding());
  CHECK(g.gap_m() == Approx(0.08));
  CHECK(g.paddles() == Gripper::Paddles::kClosed);
  g.Apply(Gripper::Command::kLiftUp);
  for (int i = 0; i < 20; ++i) g.Update(0.1, nullptr, 0, &ev);
  CHECK(g.lift() == Gripper::Lift::kUp);
  CHECK(g.lift_m() == Approx(p2at::kLiftMaxM));
  g.Apply(Gripper::Command::kOpen);
  int released = -1;
  for (int i = 0; i < 20 && released < 0; ++i) {
    g.Update(0.1, nullptr, 0, &ev);
    released = ev.released;
  }
  CHECK(released == 3);
  CHECK_FALSE(g.holding());
  // Closing on nothing closes fully.
  g.Apply(Gripper::Command::kClose);
  for (int i = 0; i < 30; ++i) g.Update(0.1, nullptr, 0, &ev);
  CHECK(g.gap_m() == 0.0);
  CHECK(g.paddles() == Gripper::Paddles::kClosed);
  CHECK_FALSE(g.holding());
}

TEST_CASE("gripper: a grab holds the target, it travels with the robot, a release drops it",
          "[sim][gripper]") {
  Driver d(MakeWorld(
      "targets:\n  - {position: [0.9, 0.0]}\ndelivery: {center: [3.0, 0.0], size: [1.0, 1.0]}\n"));
  dbhg::cmd_t c{};
  c.velocity_m_s = 0.1;
  int frames = 0;
  bool outer_first = false;
  while (!d.msgs().gripper.inner_beam_broken && frames < 100) {
    d.Step(c);
    outer_first = outer_first || d.msgs().gripper.outer_beam_broken;
    ++frames;
  }
  REQUIRE(d.msgs().gripper.inner_beam_broken);
  CHECK(outer_first);  // it crossed the tip beam on the way in
  c = dbhg::cmd_t{};
  c.gripper_set = true;
  c.gripper = dbhg::cmd_t::GRIPPER_CLOSE;
  d.Step(c);
  c.gripper_set = false;
  for (int i = 0; i < 20; ++i) d.Step(c);
  REQUIRE(d.msgs().gripper.holding);
  CHECK(d.msgs().gripper.paddles == dbhg::gripper_t::PADDLES_CLOSED);
  CHECK(d.msgs().truth.target_state[0] == dbhg::truth_t::TARGET_HELD);
  // Carry it 1.5 m: it moves with the robot.
  const double x0 = static_cast<double>(d.msgs().truth.target_x_m[0]);
  d.Drive(0.5, 0.0, 50);
  d.Drive(0.0, 0.0, 20);
  CHECK(static_cast<double>(d.msgs().truth.target_x_m[0]) > x0 + 1.0);
  CHECK(static_cast<double>(d.msgs().truth.target_x_m[0]) - d.sim().truth_pose().x_m ==
        Approx(0.40).margin(0.06));
  // Release inside the delivery area: delivered, and gone from the camera.
  const double before = static_cast<double>(d.msgs().truth.target_x_m[0]);
  REQUIRE(before > 2.5);
  REQUIRE(before < 3.5);
  c = dbhg::cmd_t{};
  c.gripper_set = true;
  c.gripper = dbhg::cmd_t::GRIPPER_OPEN;
  d.Step(c);
  c.gripper_set = false;
  for (int i = 0; i < 20; ++i) d.Step(c);
  CHECK_FALSE(d.msgs().gripper.holding);
  CHECK(d.msgs().truth.target_state[0] == dbhg::truth_t::TARGET_DELIVERED);
  CHECK(d.msgs().truth.delivered == 1);
  CHECK(d.msgs().blobs.count == 0);
}

TEST_CASE("gripper: released outside the delivery area the target stays where it fell",
          "[sim][gripper]") {
  Driver d(MakeWorld("targets:\n  - {position: [0.45, 0.05]}\n"));
  dbhg::cmd_t c{};
  c.gripper_set = true;
  c.gripper = dbhg::cmd_t::GRIPPER_CLOSE;
  d.Step(c);
  for (int i = 0; i < 20; ++i) d.Drive(0.0, 0.0, 1);
  REQUIRE(d.msgs().gripper.holding);
  d.Drive(0.0, 1.0, 20);  // turn with it
  c.gripper = dbhg::cmd_t::GRIPPER_OPEN;
  d.Step(c);
  for (int i = 0; i < 20; ++i) d.Drive(0.0, 0.0, 1);
  CHECK(d.msgs().truth.target_state[0] == dbhg::truth_t::TARGET_FREE);
  const Pose2 p = d.sim().truth_pose();
  const double tx = static_cast<double>(d.msgs().truth.target_x_m[0]);
  const double ty = static_cast<double>(d.msgs().truth.target_y_m[0]);
  CHECK(std::hypot(tx - p.x_m, ty - p.y_m) == Approx(0.4).margin(0.08));
  CHECK(std::fabs(ty) > 0.2);  // it turned with the robot before the drop
  CHECK(d.msgs().truth.delivered == 0);
}

TEST_CASE("power: Table 4 figures", "[sim][battery]") {
  CHECK(PowerModel::NominalW(Device::kLaser, 0) == 20.0);
  CHECK(PowerModel::NominalW(Device::kCamera, 0) == 12.0);
  CHECK(PowerModel::NominalW(Device::kGripper, 0) == 10.0);
  CHECK(PowerModel::NominalW(Device::kSonar, 0) == 0.7);
  CHECK(PowerModel::NominalW(Device::kBumpers, 0) == 0.25);
  CHECK(PowerModel::NominalW(Device::kMotors, 0) == Approx(0.19));
  CHECK(PowerModel::NominalW(Device::kMotors, 1) == Approx(13.29));
  CHECK(PowerModel::NominalW(Device::kControllerPc, 0) == Approx(12.6));
  CHECK(PowerModel::NominalW(Device::kControllerPc, 1) == Approx(19.6));
  CHECK(PowerModel::ErrorBand(Device::kLaser) == 0.2);
  CHECK(PowerModel::ErrorBand(Device::kSonar) == 0.1);
  // Table 4's units: 20 W is 0.1667 units/ms, so one unit is 0.12 J.
  CHECK(20.0 / 120.0 == Approx(0.1667).margin(1e-4));
  Battery b(10.0, 50.0);
  CHECK(b.energy_wh() == 5.0);
  b.Drain(36.0, 100.0);  // 1 Wh
  CHECK(b.energy_wh() == Approx(4.0));
  CHECK(b.charge_pct() == Approx(40.0));
  b.Drain(1000.0, 1000.0);
  CHECK(b.empty());
  CHECK(b.energy_wh() == 0.0);
}

TEST_CASE("power: battery drain matches a hand computation from Table 4", "[sim][battery]") {
  // Robot still, all devices on: laser 20 + camera 12 + gripper 10 + sonar 0.7 + bumpers 0.25
  // + controller PC 19.6 (laser and camera streaming) + motors 0.19 (enabled, still) = 62.94 W.
  const double all_w = 20 + 12 + 10 + 0.7 + 0.25 + 19.6 + 0.19;
  // Laser, camera and gripper off: sonar 0.7 + bumpers 0.25 + PC 12.6 + motors 0.19 = 13.74 W.
  const double sonar_only_w = 0.7 + 0.25 + 12.6 + 0.19;
  for (const bool noisy : {false, true}) {
    WorldSpec w = MakeWorld("battery: {capacity_wh: 10.0, initial_pct: 100}\n");
    if (noisy) w.noise.power_scale = 1.0;
    Driver d(w, 17);
    d.Drive(0.0, 0.0, 600);  // 60 s
    const double used_wh = 10.0 - d.sim().battery().energy_wh();
    const double hand_wh = all_w * 60.0 / 3600.0;  // 1.049 Wh
    INFO("noisy " << noisy << " used " << used_wh << " Wh, hand " << hand_wh << " Wh");
    // The error band is uniform noise around the nominal draw: over 600 periods its mean is
    // within 1 % (laser: +-20 % / sqrt(3 * 600) = 0.5 % standard deviation).
    CHECK(used_wh == Approx(hand_wh).epsilon(noisy ? 0.015 : 0.001));
    CHECK(d.msgs().power.charge_pct ==
          Approx(100.0 * (10.0 - used_wh) / 10.0).margin(noisy ? 0.3 : 1e-6));
    const auto& p = d.msgs().power;
    REQUIRE(p.count == 8);
    CHECK(p.device_draw_w[dbhg::device_t::LASER] == Approx(20.0).epsilon(noisy ? 0.2 : 1e-6));
    CHECK(p.device_draw_w[dbhg::device_t::SONAR] == Approx(0.7).epsilon(noisy ? 0.1 : 1e-6));
    CHECK(p.device_draw_w[dbhg::device_t::CONTROLLER_PC] == Approx(19.6));
    CHECK(p.capacity_wh == 10.0);

    dbhg::device_cmd_t off{};
    off.request_id = 7;
    off.count = 3;
    off.device[0] = dbhg::device_t::LASER;
    off.device[1] = dbhg::device_t::CAMERA;
    off.device[2] = dbhg::device_t::GRIPPER;
    d.sim().ApplyDeviceCommand(off);
    const double e0 = d.sim().battery().energy_wh();
    d.Drive(0.0, 0.0, 600);
    const double used2 = e0 - d.sim().battery().energy_wh();
    CHECK(used2 == Approx(sonar_only_w * 60.0 / 3600.0).epsilon(noisy ? 0.01 : 0.001));
    CHECK(d.msgs().power.device_draw_w[dbhg::device_t::LASER] == 0.0F);  // off draws nothing
    CHECK(d.msgs().power.draw_w == Approx(sonar_only_w).epsilon(noisy ? 0.02 : 1e-3));
  }
  // Driving costs more: motors at 0.5 m/s draw 0.19 + 13.1 * 0.5 / 1.2 = 5.65 W.
  Driver d(MakeWorld("battery: {capacity_wh: 10.0}\n"));
  d.Drive(0.5, 0.0, 40);
  CHECK(d.msgs().power.device_draw_w[dbhg::device_t::MOTORS] ==
        Approx(0.19 + 13.1 * 0.5 / 1.2).epsilon(0.03));
}

TEST_CASE("power: an empty battery stops the robot and its devices", "[sim][battery]") {
  // 62.94 W from 0.05 Wh lasts 2.9 s.
  Driver d(MakeWorld("battery: {capacity_wh: 0.05}\n"));
  d.Drive(0.5, 0.0, 25);
  CHECK(d.msgs().truth.velocity_m_s > 0.3);
  d.Drive(0.5, 0.0, 30);
  CHECK(d.sim().battery().empty());
  CHECK(d.msgs().power.charge_pct == 0.0);
  CHECK(std::fabs(d.msgs().truth.velocity_m_s) < 0.05);
  CHECK_FALSE(d.Has(frame_t::HAS_LASER));
  CHECK(d.msgs().power.state[dbhg::device_t::LASER] == dbhg::device_t::STATE_FAILED);
  CHECK_FALSE(d.msgs().odometry.motors_enabled);
}

TEST_CASE("devices: switched off publishes nothing, switched on warms up then publishes",
          "[sim][devices]") {
  Driver d(MakeWorld("name: x\n"));
  const auto state = [&](int dev) { return d.msgs().power.state[dev]; };
  CHECK(d.Has(frame_t::HAS_LASER));
  CHECK(state(dbhg::device_t::LASER) == dbhg::device_t::STATE_PUBLISHING);
  CHECK(state(dbhg::device_t::ENCODERS) == dbhg::device_t::STATE_PUBLISHING);
  CHECK(state(dbhg::device_t::MOTORS) == dbhg::device_t::STATE_ON);
  dbhg::device_cmd_t cmd{};
  cmd.request_id = 42;
  cmd.count = 2;
  cmd.device[0] = dbhg::device_t::LASER;
  cmd.device[1] = dbhg::device_t::SONAR;
  d.sim().ApplyDeviceCommand(cmd);
  d.Drive(0, 0, 1);
  CHECK_FALSE(d.Has(frame_t::HAS_LASER));
  CHECK_FALSE(d.Has(frame_t::HAS_SONAR));
  CHECK((d.msgs().frame.channels & frame_t::HAS_LASER) == 0);
  CHECK(state(dbhg::device_t::LASER) == dbhg::device_t::STATE_OFF);
  CHECK(state(dbhg::device_t::SONAR) == dbhg::device_t::STATE_OFF);
  CHECK(d.msgs().power.last_request_id == 42);
  CHECK(d.msgs().power.device_draw_w[dbhg::device_t::LASER] == 0.0F);

  cmd.request_id = 43;
  cmd.count = 1;
  cmd.on[0] = true;
  d.sim().ApplyDeviceCommand(cmd);
  int frames_to_data = 0;
  while (!d.Has(frame_t::HAS_LASER) && frames_to_data < 30) {
    d.Drive(0, 0, 1);
    ++frames_to_data;
    if (!d.Has(frame_t::HAS_LASER)) CHECK(state(dbhg::device_t::LASER) == dbhg::device_t::STATE_ON);
  }
  CHECK(frames_to_data == 10);  // the LMS200's 1 s warm-up
  CHECK(state(dbhg::device_t::LASER) == dbhg::device_t::STATE_PUBLISHING);
  CHECK(d.msgs().power.last_request_id == 43);
  // The motors can be switched off too: the robot does not move.
  cmd.device[0] = dbhg::device_t::MOTORS;
  cmd.on[0] = false;
  d.sim().ApplyDeviceCommand(cmd);
  d.Drive(0.5, 0, 20);
  CHECK(state(dbhg::device_t::MOTORS) == dbhg::device_t::STATE_OFF);
  CHECK_FALSE(d.msgs().odometry.motors_enabled);
  CHECK(std::fabs(d.sim().truth_pose().x_m) < 0.01);
  // Encoders and the controller PC cannot be switched off.
  cmd.device[0] = dbhg::device_t::ENCODERS;
  d.sim().ApplyDeviceCommand(cmd);
  d.Drive(0, 0, 1);
  CHECK(d.Has(frame_t::HAS_ODOMETRY));
  // Devices initially off in the world file start off.
  Driver off(MakeWorld("devices: {laser: off, camera: off}\n"));
  CHECK_FALSE(off.Has(frame_t::HAS_LASER));
  CHECK_FALSE(off.Has(frame_t::HAS_BLOBS));
  CHECK(off.msgs().power.state[dbhg::device_t::CAMERA] == dbhg::device_t::STATE_OFF);
}

TEST_CASE("faults: a device fails at t, is reported failed, ignores commands, may recover",
          "[sim][faults]") {
  Driver d(MakeWorld(
      "faults:\n  - {device: laser, at_s: 1.0, until_s: 3.0}\n  - {device: sonar, at_s: 2.0}\n"));
  d.Drive(0, 0, 9);
  CHECK(d.sim().now_s() == Approx(0.9));
  CHECK(d.Has(frame_t::HAS_LASER));
  d.Drive(0, 0, 1);
  CHECK_FALSE(d.Has(frame_t::HAS_LASER));
  CHECK(d.msgs().power.state[dbhg::device_t::LASER] == dbhg::device_t::STATE_FAILED);
  CHECK(d.msgs().power.device_draw_w[dbhg::device_t::LASER] == 0.0F);
  dbhg::device_cmd_t on{};
  on.count = 1;
  on.device[0] = dbhg::device_t::LASER;
  on.on[0] = true;
  d.sim().ApplyDeviceCommand(on);
  d.Drive(0, 0, 10);
  CHECK(d.msgs().power.state[dbhg::device_t::LASER] == dbhg::device_t::STATE_FAILED);
  CHECK(d.msgs().power.state[dbhg::device_t::SONAR] == dbhg::device_t::STATE_FAILED);
  CHECK_FALSE(d.Has(frame_t::HAS_SONAR));
  d.Drive(0, 0, 10);  // t = 3 s: the laser recovers, switched off
  CHECK(d.msgs().power.state[dbhg::device_t::LASER] == dbhg::device_t::STATE_OFF);
  d.sim().ApplyDeviceCommand(on);
  d.Drive(0, 0, 11);
  CHECK(d.Has(frame_t::HAS_LASER));
  CHECK(d.msgs().power.state[dbhg::device_t::SONAR] == dbhg::device_t::STATE_FAILED);
  // Failed motors: commands do nothing.
  WorldSpec w = MakeWorld("name: m\n");
  w.faults.push_back(ParseFaultOverride("motors@0"));
  Driver m(w);
  m.Drive(0.5, 0, 20);
  CHECK(std::fabs(m.sim().truth_pose().x_m) < 0.01);
  CHECK(m.msgs().power.state[dbhg::device_t::MOTORS] == dbhg::device_t::STATE_FAILED);
}

TEST_CASE("noise levels: zero noise gives exact readings, set noise gives that spread",
          "[sim][faults]") {
  WorldSpec w = MakeWorld(kWallAt2m);
  ApplyNoiseOverrides("laser_m=0.05", &w.noise);
  Driver d(w, 23);
  std::vector<double> errors;
  for (int k = 0; k < 20; ++k) {
    for (int i = 60; i <= 120; ++i) {
      const double a = -kPi / 2 + i * kPi / 180;
      errors.push_back(static_cast<double>(d.msgs().laser.range_m[i]) - (2.0 - 0.16) / std::cos(a));
    }
    d.Drive(0, 0, 1);
  }
  double sum = 0, sum2 = 0;
  for (double e : errors) {
    sum += e;
    sum2 += e * e;
  }
  const double n = static_cast<double>(errors.size());
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  CHECK(std::fabs(mean) < 0.01);
  CHECK(sd == Approx(0.05).epsilon(0.1));
}

TEST_CASE("laser: the 361-beam mode publishes every other frame", "[sim][laser]") {
  Driver d(MakeWorld("laser: {readings: 361}\n"));
  int published = 0;
  for (int k = 0; k < 10; ++k) {
    if (d.Has(frame_t::HAS_LASER)) {
      ++published;
      CHECK(d.msgs().laser.count == 361);
      CHECK(d.msgs().laser.angle_increment_rad == Approx(kPi / 360));
      CHECK(d.msgs().laser.header.frame % 2 == 0);
    }
    d.Drive(0, 0, 1);
  }
  CHECK(published == 5);
}

TEST_CASE("firmware: the motors stop 2 s after the last command", "[sim][watchdog]") {
  Driver d(MakeWorld("name: open\n"));
  d.Drive(0.5, 0.0, 30);  // up to speed
  for (int i = 0; i < 19; ++i) d.StepNoCommand();
  CHECK(d.msgs().truth.velocity_m_s > 0.45);  // 1.9 s without a command: still driving
  for (int i = 0; i < 21; ++i) d.StepNoCommand();
  CHECK(std::fabs(d.msgs().truth.velocity_m_s) < 0.02);  // stopped (0.3 m/s^2 deceleration)
  CHECK(std::fabs(d.msgs().odometry.velocity_m_s) < 0.02);
}

TEST_CASE("frames: stamps, sequence numbers and the channels bitmask", "[sim][frames]") {
  Driver d(MakeWorld("targets:\n  - {position: [2, 0]}\n"));
  for (int k = 0; k < 5; ++k) d.Drive(0.1, 0, 1);
  const FrameMessages& m = d.msgs();
  CHECK(m.frame.header.frame == 5);
  CHECK(m.frame.header.utime == 500000);
  CHECK(m.frame.period_us == 100000);
  CHECK(m.frame.lockstep);
  CHECK(m.frame.republished == 0);
  CHECK(m.frame.channels == 255);  // every channel present
  CHECK(m.sonar.header.utime == 500000);
  CHECK(m.sonar.header.frame == 5);
  CHECK(m.sonar.header.seq == 5);
  CHECK(m.laser.header.seq == 5);
  CHECK(m.truth.header.frame == 5);
  // Odometry starts at the world's start pose (the odometry frame is the world frame).
  Driver s(MakeWorld("start: {x_m: 1.5, y_m: -2.0, theta_deg: 90}\n"));
  CHECK(s.msgs().odometry.x_m == 1.5);
  CHECK(s.msgs().odometry.y_m == -2.0);
  CHECK(s.msgs().odometry.theta_rad == Approx(kPi / 2));
  CHECK(s.msgs().truth.theta_rad == Approx(kPi / 2));
}

namespace {

// Encodes every message of a frame, in channel order.
std::vector<std::uint8_t> Encode(const FrameMessages& m) {
  std::vector<std::uint8_t> out;
  auto add = [&](bool present, const auto& msg) {
    if (!present) return;
    const int n = msg.getEncodedSize();
    const std::size_t at = out.size();
    out.resize(at + static_cast<std::size_t>(n));
    msg.encode(out.data() + at, 0, n);
  };
  add(m.channels & frame_t::HAS_ODOMETRY, m.odometry);
  add(m.channels & frame_t::HAS_SONAR, m.sonar);
  add(m.channels & frame_t::HAS_LASER, m.laser);
  add(m.channels & frame_t::HAS_BLOBS, m.blobs);
  add(m.channels & frame_t::HAS_GRIPPER, m.gripper);
  add(m.channels & frame_t::HAS_BUMPERS, m.bumpers);
  add(m.channels & frame_t::HAS_POWER, m.power);
  add(m.channels & frame_t::HAS_TRUTH, m.truth);
  add(true, m.frame);
  return out;
}

std::vector<std::vector<std::uint8_t>> Run(const WorldSpec& w, std::uint64_t seed, int frames) {
  Driver d(w, seed);
  std::vector<std::vector<std::uint8_t>> log;
  for (int k = 0; k < frames; ++k) {
    log.push_back(Encode(d.msgs()));
    // A reactive policy: the commands depend on the data, so any divergence would grow.
    float front = 10.0F;
    for (int i = 2; i <= 5; ++i) front = std::min(front, d.msgs().sonar.range_m[i]);
    d.Drive(front < 0.8F ? 0.0 : 0.4, front < 0.8F ? 0.8 : 0.1, 1);
  }
  return log;
}

}  // namespace

TEST_CASE("determinism: the same seed gives the identical frames, another seed does not",
          "[sim][determinism]") {
  const WorldSpec w = LoadWorld(Worlds() + "/power.yaml");
  const auto a = Run(w, 7, 300);
  const auto b = Run(w, 7, 300);
  const auto c = Run(w, 8, 300);
  REQUIRE(a.size() == 300);
  int same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO("frame " << k);
    const bool identical = a[k] == b[k];
    REQUIRE(identical);
    same += a[k] == c[k] ? 1 : 0;
  }
  CHECK(same < 5);
}

namespace {

struct PassageResult {
  int reached = 0;
  int stuck = 0;
  int collisions = 0;
};

// A right-hand wall follower, the same for both sensors, from inside the door of the power
// world's north-west room to its target: what the world's clutter does to each sensor.
PassageResult FollowPassage(bool use_laser, int runs) {
  PassageResult result;
  for (int seed = 1; seed <= runs; ++seed) {
    WorldSpec w = LoadWorld(Worlds() + "/power.yaml");
    // Inside the doorway, facing up the passage (it runs at 139.8 deg from (-2.2, 1.0)).
    const double axis = 139.8 * kPi / 180.0;
    w.start =
        Pose2{-2.2 + 0.4 * std::cos(axis), 1.0 + 0.4 * std::sin(axis), axis + 0.1 * (seed % 3 - 1)};
    const double target_x = w.targets[1].position.x;
    const double target_y = w.targets[1].position.y;
    Driver d(w, static_cast<std::uint64_t>(seed));
    for (int k = 0; k < 1500; ++k) {
      double front = 99.0;
      double right = 99.0;
      auto sample = [&](double x, double y) {
        const double a = std::atan2(y, x);
        const double r = std::hypot(x, y);
        if (std::fabs(a) < 0.45) front = std::min(front, r);
        if (a < -1.0 && a > -1.9) right = std::min(right, r);
      };
      const FrameMessages& m = d.msgs();
      if (use_laser) {
        for (int i = 0; i < m.laser.count; ++i) {
          const double a = static_cast<double>(m.laser.angle_min_rad) +
                           static_cast<double>(m.laser.angle_increment_rad) * i;
          const double r = static_cast<double>(m.laser.range_m[i]);
          sample(0.16 + r * std::cos(a), r * std::sin(a));
        }
      } else {
        for (int i = 0; i < 16; ++i) {
          const double a = static_cast<double>(m.sonar.pose_yaw_rad[i]);
          const double r = static_cast<double>(m.sonar.range_m[i]);
          sample(static_cast<double>(m.sonar.pose_x_m[i]) + r * std::cos(a),
                 static_cast<double>(m.sonar.pose_y_m[i]) + r * std::sin(a));
        }
      }
      const Pose2 p = d.sim().truth_pose();
      if (std::hypot(target_x - p.x_m, target_y - p.y_m) < 0.8) {
        ++result.reached;
        break;
      }
      if (m.truth.stuck) {
        ++result.stuck;
        break;
      }
      if (front < 0.75) {
        d.Drive(0.0, 0.6, 1);
      } else {
        d.Drive(0.3, std::clamp(-1.2 * (std::min(right, 1.5) - 0.6), -0.6, 0.6), 1);
      }
    }
    result.collisions += d.sim().collisions();
  }
  return result;
}

}  // namespace

TEST_CASE("power world: the second target's passage defeats sonar-only navigation, not laser",
          "[sim][world]") {
  const PassageResult laser = FollowPassage(true, 10);
  const PassageResult sonar = FollowPassage(false, 10);
  INFO("laser: reached " << laser.reached << "/10, stuck " << laser.stuck << ", collisions "
                         << laser.collisions);
  INFO("sonar: reached " << sonar.reached << "/10, stuck " << sonar.stuck << ", collisions "
                         << sonar.collisions);
  CHECK(laser.reached >= 9);
  CHECK(laser.stuck == 0);
  CHECK(sonar.stuck >= 2);                         // measured: 6 of 10
  CHECK(sonar.collisions > 3 * laser.collisions);  // measured: 40 against 0
  CHECK(sonar.reached < laser.reached);
}

TEST_CASE("frames: every message passes the bus's validation (what the controller accepts)",
          "[sim][frames]") {
  WorldSpec w = LoadWorld(Worlds() + "/power.yaml");
  w.faults.push_back(ParseFaultOverride("camera@5:8"));
  Driver d(w, 29);
  int checked = 0;
  for (int k = 0; k < 200; ++k) {
    const FrameMessages& m = d.msgs();
    INFO("frame " << k);
    if (d.Has(frame_t::HAS_ODOMETRY)) CHECK(dbhg::bus::Check(m.odometry) == nullptr);
    if (d.Has(frame_t::HAS_SONAR)) CHECK(dbhg::bus::Check(m.sonar) == nullptr);
    if (d.Has(frame_t::HAS_LASER)) CHECK(dbhg::bus::Check(m.laser) == nullptr);
    if (d.Has(frame_t::HAS_BLOBS)) CHECK(dbhg::bus::Check(m.blobs) == nullptr);
    if (d.Has(frame_t::HAS_GRIPPER)) CHECK(dbhg::bus::Check(m.gripper) == nullptr);
    if (d.Has(frame_t::HAS_BUMPERS)) CHECK(dbhg::bus::Check(m.bumpers) == nullptr);
    CHECK(dbhg::bus::Check(m.power) == nullptr);
    CHECK(dbhg::bus::Check(m.truth) == nullptr);
    CHECK(dbhg::bus::Check(m.frame) == nullptr);
    ++checked;
    d.Drive(0.6, k % 40 < 20 ? 0.4 : -0.6, 1);
  }
  CHECK(checked == 200);
}
