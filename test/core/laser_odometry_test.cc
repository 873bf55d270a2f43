// LaserOdometry: scan matching takes the heading drift out of a biased odometry, keeps to the
// odometry along a featureless corridor, passes the odometry through without scans; and the
// controller's visit grid, marked at the corrected pose, outlives a hierarchy.

#include "core/perception/laser_odometry.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include "core/controller/pose_state.h"
#include "core/perception/frontier.h"
#include "core/visit_grid.h"
#include "test/core/laser_scene.h"

namespace dbhg::test {
namespace {

using laser_scene::kPi;
using laser_scene::Loop;
using laser_scene::Room;
using laser_scene::Scan;
using laser_scene::Segment;
using perception::Compose;
using perception::Invert;
using perception::LaserOdometry;

struct Run {
  double odometry_position_error_m = 0.0;
  double odometry_heading_error_rad = 0.0;
  double estimate_position_error_m = 0.0;
  double estimate_heading_error_rad = 0.0;
  std::int64_t matches = 0;
};

// Drives `path` (true poses 0.1 s apart). The odometry turns `bias_rad_per_m` too far per metre
// driven (a tyre smaller than its partner) and reads 1 % long.
Run Drive(const std::vector<Segment>& world, const std::vector<core::Pose2>& path,
          double bias_rad_per_m, bool scans, bool scan_to_map = true) {
  perception::LaserOdometryConfig config;
  config.scan_to_map = scan_to_map;
  LaserOdometry lo(config);
  core::Pose2 odometry = path.front();
  core::Pose2 estimate = lo.Correct(odometry);
  std::int64_t now = 0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (k > 0) {
      core::Pose2 step = Compose(Invert(path[k - 1]), path[k]);
      const double d = std::hypot(step.x_m, step.y_m);
      step.x_m *= 1.01;
      step.y_m *= 1.01;
      step.theta_rad += bias_rad_per_m * d;
      odometry = Compose(odometry, step);
    }
    estimate = lo.Correct(odometry);
    if (scans) lo.OnScan(Scan(world, path[k]), now);
    now += 100000;
  }
  estimate = lo.Correct(odometry);
  const core::Pose2& truth = path.back();
  Run r;
  r.odometry_position_error_m = std::hypot(odometry.x_m - truth.x_m, odometry.y_m - truth.y_m);
  r.odometry_heading_error_rad =
      std::abs(std::remainder(odometry.theta_rad - truth.theta_rad, 2 * kPi));
  r.estimate_position_error_m = std::hypot(estimate.x_m - truth.x_m, estimate.y_m - truth.y_m);
  r.estimate_heading_error_rad =
      std::abs(std::remainder(estimate.theta_rad - truth.theta_rad, 2 * kPi));
  r.matches = lo.matches();
  return r;
}

TEST_CASE("LaserOdometry takes the heading drift out of a biased odometry", "[laser_odometry]") {
  // 0.5 deg per metre: a P2AT whose tyres differ by 0.5 %; about 16 deg over the two laps.
  const Run r = Drive(Room(), Loop(2), 0.5 * kPi / 180, true);
  INFO("odometry " << r.odometry_position_error_m << " m, "
                   << r.odometry_heading_error_rad * 180 / kPi << " deg; estimate "
                   << r.estimate_position_error_m << " m, "
                   << r.estimate_heading_error_rad * 180 / kPi << " deg; matches " << r.matches);
  CHECK(r.odometry_heading_error_rad > 10.0 * kPi / 180);
  CHECK(r.odometry_position_error_m > 0.5);
  CHECK(r.matches > 500);
  CHECK(r.estimate_heading_error_rad < 1.0 * kPi / 180);
  CHECK(r.estimate_position_error_m < 0.15);
}

TEST_CASE("LaserOdometry keeps to the odometry along a featureless corridor", "[laser_odometry]") {
  // Two parallel walls, 2 m apart, far longer than the laser's reach: the motion along them is
  // not observable, so it comes from the odometry (1 % long); the heading is, and is held.
  const std::vector<Segment> corridor = {{-100, 1, 100, 1}, {-100, -1, 100, -1}};
  std::vector<core::Pose2> path;
  for (double x = 0.0; x <= 10.0; x += 0.04) path.push_back(core::Pose2{x, 0.0, 0.0});
  // The keyframe matcher alone: matched against its map, this scene's scans (whose "noise" is
  // the same pattern at every pose) hold the estimate where the first one was, a known limit of
  // the scan-to-map matcher (docs/RUNTIME.md, "Scan to map").
  const Run r = Drive(corridor, path, 1.0 * kPi / 180, true, false);
  INFO("odometry " << r.odometry_position_error_m << " m; estimate " << r.estimate_position_error_m
                   << " m, " << r.estimate_heading_error_rad * 180 / kPi << " deg");
  CHECK(r.odometry_heading_error_rad > 8.0 * kPi / 180);
  CHECK(r.estimate_heading_error_rad < 1.0 * kPi / 180);
  // Along the corridor it is as good as the odometry's 1 % (0.1 m), not worse.
  CHECK(r.estimate_position_error_m < 0.2);
}

TEST_CASE("LaserOdometry without scans passes the odometry through", "[laser_odometry]") {
  const Run r = Drive(Room(), Loop(1), 0.5 * kPi / 180, false);
  CHECK(r.matches == 0);
  CHECK(r.estimate_position_error_m == Approx(r.odometry_position_error_m).margin(1e-9));
  CHECK(r.estimate_heading_error_rad == Approx(r.odometry_heading_error_rad).margin(1e-9));
}

TEST_CASE("LaserOdometry rejects a scan that does not fit and carries on with the odometry",
          "[laser_odometry]") {
  LaserOdometry lo;
  const std::vector<Segment> room = Room();
  const core::Pose2 at{0.0, -2.0, 0.0};
  lo.Correct(at);
  REQUIRE_FALSE(lo.OnScan(Scan(room, at), 0));  // the first scan is the keyframe
  lo.Correct(at);
  CHECK(lo.OnScan(Scan(room, at), 100000));  // the same view matches
  // A view from 1.5 m and 40 deg away, with the odometry claiming no motion: beyond the bound
  // of a correction per scan, so it is refused and the correction is left as it was.
  const core::Pose2 before = lo.correction();
  lo.Correct(at);
  CHECK_FALSE(lo.OnScan(Scan(room, core::Pose2{1.5, -1.0, 0.7}), 200000));
  CHECK(lo.rejects() == 1);
  CHECK(lo.correction().x_m == before.x_m);
  CHECK(lo.correction().theta_rad == before.theta_rad);
}

// Two rooms 9 m apart, their walls along the same two directions. The laser sees room A, goes
// quiet while the robot drives east on a biased odometry (its heading drifts 3 mrad per metre),
// and comes back in room B, which no scan has seen: ground the map takes from the pose the
// estimate then has.
double HeadingAfterNewGround(bool scan_heading) {
  const std::vector<Segment> world = {
      {-3, -2, 3, -2},  {3, -2, 3, 2},   {3, 2, -3, 2},  {-3, 2, -3, -2},   // room A
      {12, -2, 18, -2}, {18, -2, 18, 2}, {18, 2, 12, 2}, {12, 2, 12, -2}};  // room B
  perception::LaserOdometryConfig config;
  config.walls.scan_heading = scan_heading;
  LaserOdometry lo(config);
  core::Pose2 truth{0.0, 0.0, 0.0};
  core::Pose2 odometry = truth;
  std::int64_t now = 0;
  lo.Correct(odometry);
  auto drive = [&](const core::Pose2& step, bool scan) {
    truth = Compose(truth, step);
    core::Pose2 o = step;
    o.theta_rad += 0.003 * std::hypot(step.x_m, step.y_m);
    odometry = Compose(odometry, o);
    lo.Correct(odometry);
    if (scan) lo.OnScan(Scan(world, truth), now);
    now += 100000;
  };
  for (int k = 0; k < 5; ++k) drive(core::Pose2{}, true);                   // room A, standing
  for (int k = 0; k < 350; ++k) drive(core::Pose2{0.04, 0.0, 0.0}, false);  // 14 m, laser off
  // Room B: on east, then a turn to the north and across.
  for (int k = 0; k < 25; ++k) drive(core::Pose2{0.04, 0.0, 0.0}, true);
  for (int k = 0; k < 16; ++k) drive(core::Pose2{0.0, 0.0, 0.1}, true);
  for (int k = 0; k < 25; ++k) drive(core::Pose2{0.04, 0.0, 0.0}, true);
  CHECK(lo.map_matches() > 20);  // room B, once mapped, is matched
  const core::Pose2 e = lo.estimate();
  return std::abs(std::remainder(e.theta_rad - truth.theta_rad, 2 * kPi));
}

TEST_CASE("LaserOdometry maps new ground at the heading the walls give, not the drifted one",
          "[laser_odometry][wall_heading]") {
  const double levelled = HeadingAfterNewGround(true);
  const double drifted = HeadingAfterNewGround(false);
  INFO("heading error in room B: " << levelled << " rad levelled by the walls, " << drifted
                                   << " rad without");
  // 14 m at 3 mrad/m: 0.042 rad when the laser comes back, more by the end. Room B mapped at that
  // heading keeps it (scan to map matches the map, which is off); levelled first, the map and the
  // estimate agree with the walls the laser saw in room A.
  // (Measured: 0.014 rad levelled, 0.098 without; the levelling leaves what one scan's chords
  // can tell, and room B keeps the heading it was mapped at.)
  CHECK(drifted > 0.06);
  CHECK(levelled < 0.02);
}

TEST_CASE("VisitGrid counts entries and dwell, marks the cells around, and knows its bounds",
          "[visit_grid]") {
  core::VisitGrid g;
  CHECK(g.Visits(0.0, 0.0) == core::VisitGrid::kOutside);  // not anchored yet
  g.Mark(0.1, 0.1, 0);
  CHECK(g.Visits(0.1, 0.1) == 1);
  CHECK(g.Visits(0.6, 0.1) == 1);  // the cell beside: seen
  CHECK(g.Visits(1.6, 0.1) == 0);
  g.Mark(0.2, 0.1, core::VisitGrid::kDwellUs);  // the same cell, a dwell later
  CHECK(g.Visits(0.1, 0.1) == 2);
  g.Mark(0.7, 0.1, core::VisitGrid::kDwellUs + 1);  // next cell: entered
  CHECK(g.Visits(0.7, 0.1) == 2);
  CHECK(g.Visits(20.0, 0.0) == core::VisitGrid::kOutside);  // 30 m grid centred on the start
  CHECK(g.VisitedCells() == 12);
  g.Clear();
  CHECK_FALSE(g.anchored());
}

TEST_CASE("VisitGrid holds a cell as walled only by exact (laser) returns", "[visit_grid]") {
  core::VisitGrid g;
  g.Mark(0.1, 0.1, 0);
  int ix = 0;
  int iy = 0;
  REQUIRE(g.CellOf(3.2, 0.1, &ix, &iy));
  g.SeeRay(0.1, 0.1, 3.2, 0.1, true);  // a sonar's return: occupied, not walled
  CHECK(g.Occupied(ix, iy));
  CHECK_FALSE(g.Walled(ix, iy));
  g.SeeRay(0.1, 0.1, 3.2, 0.1, true, /*exact=*/true);  // the laser's
  CHECK(g.Walled(ix, iy));
  for (int i = 0; i < 8; ++i) g.SeeRay(0.1, 0.1, 4.5, 0.1, false);  // beams through it since
  CHECK_FALSE(g.Walled(ix, iy));
}

// The grid as the controller fills it from scans taken at the centre of a 4 m x 4 m room whose
// east wall has a doorway (y in [-0.5, 0.5]) or none: 720 beams all round, ray cast, hits at the
// walls, nothing returned through the doorway (seen free to 6 m).
core::VisitGrid SeenRoom(bool doorway) {
  std::vector<Segment> walls = {{-2, -2, 2, -2}, {-2, 2, 2, 2}, {-2, -2, -2, 2}};
  if (doorway) {
    walls.push_back({2, -2, 2, -0.5});
    walls.push_back({2, 0.5, 2, 2});
  } else {
    walls.push_back({2, -2, 2, 2});
  }
  core::VisitGrid g;
  g.Mark(0.1, 0.1, 0);
  for (int i = 0; i < 720; ++i) {
    const double a = i * kPi / 360;
    const double best = laser_scene::Cast(walls, 0.1, 0.1, a, 6.0);
    g.SeeRay(0.1, 0.1, 0.1 + best * std::cos(a), 0.1 + best * std::sin(a), best < 6.0);
  }
  return g;
}

TEST_CASE("FindFrontier leads out through the doorway, and finds none in a closed room",
          "[visit_grid]") {
  perception::FrontierScratch scratch;
  const core::Pose2 centre{0.1, 0.1, 0.0};
  const core::Frontier open = perception::FindFrontier(SeenRoom(true), centre, 5, &scratch);
  REQUIRE(open.valid);
  CHECK(open.stamp_us == 5);
  CHECK(open.x_m > 2.0);  // beyond the east wall
  CHECK(std::abs(open.y_m) < 1.5);
  // The way there: 2 m along the path, east through the doorway.
  CHECK(open.waypoint_x_m > 1.0);
  CHECK(std::abs(open.waypoint_y_m) < 1.0);
  // The walls' cells are occupied, so the search does not leak through them.
  const core::VisitGrid closed = SeenRoom(false);
  CHECK(closed.HasSightings());
  CHECK_FALSE(perception::FindFrontier(closed, centre, 5, &scratch).valid);
  // No sightings at all (a sonar-only run): no frontier.
  core::VisitGrid blind;
  blind.Mark(0.0, 0.0, 0);
  CHECK_FALSE(perception::FindFrontier(blind, centre, 5, &scratch).valid);
}

TEST_CASE("LaserOdometry does not follow an odometry jump no wheel could make",
          "[laser_odometry]") {
  perception::LaserOdometryConfig config;
  config.max_odometry_step_m = 0.5;
  LaserOdometry lo(config);
  core::Pose2 odometry{0.0, 0.0, 0.3};
  core::Pose2 estimate = lo.Correct(odometry);
  for (int i = 0; i < 40; ++i) {
    // 5 cm forward per message; at message 20 the odometry jumps 1 m along its heading.
    const double jump = i == 20 ? 1.0 : 0.0;
    odometry = Compose(odometry, core::Pose2{0.05 + jump, 0.0, 0.0});
    const core::Pose2 next = lo.Correct(odometry);
    // Every message, the jump's included, moves the estimate 5 cm: the jump's message by the
    // step before it (its own motion is unknown), never by the jump.
    CHECK(std::hypot(next.x_m - estimate.x_m, next.y_m - estimate.y_m) ==
          Approx(0.05).margin(1e-9));
    estimate = next;
  }
  CHECK(lo.odometry_jumps() == 1);
  // 40 steps of 5 cm along heading 0.3: the robot's path, without the jump.
  CHECK(estimate.x_m == Approx(40 * 0.05 * std::cos(0.3)).margin(1e-9));
  CHECK(estimate.y_m == Approx(40 * 0.05 * std::sin(0.3)).margin(1e-9));
  CHECK(estimate.theta_rad == Approx(0.3).margin(1e-9));

  // A jump while turning: the jump's message goes on by the step before it (5 cm and 0.02 rad),
  // and the later messages turn on from there.
  LaserOdometry turning(config);
  core::Pose2 odo{0.0, 0.0, 0.0};
  core::Pose2 truth = odo;
  turning.Correct(odo);
  const core::Pose2 step{0.05, 0.0, 0.02};
  for (int i = 0; i < 30; ++i) {
    truth = Compose(truth, step);
    odo = Compose(odo, step);
    if (i == 10) odo = Compose(odo, core::Pose2{-1.0, 0.3, 0.0});
    const core::Pose2 e = turning.Correct(odo);
    CHECK(e.x_m == Approx(truth.x_m).margin(1e-9));
    CHECK(e.y_m == Approx(truth.y_m).margin(1e-9));
    CHECK(e.theta_rad == Approx(truth.theta_rad).margin(1e-9));
  }
  CHECK(turning.odometry_jumps() == 1);

  perception::LaserOdometryConfig follow;
  follow.max_odometry_step_m = 0.0;
  LaserOdometry plain(follow);
  plain.Correct(core::Pose2{0.0, 0.0, 0.0});
  CHECK(plain.Correct(core::Pose2{1.0, 0.0, 0.0}).x_m == 1.0);
  CHECK(plain.odometry_jumps() == 0);
}

TEST_CASE(
    "PoseStateFile keeps the correction and the visit grid across processes, a torn "
    "record is not taken",
    "[laser_odometry]") {
  char dir[] = "/tmp/pose_state_XXXXXX";
  REQUIRE(mkdtemp(dir) != nullptr);
  const std::string path = std::string(dir) + "/controller.state";
  std::string error;
  std::optional<core::Pose2> saved;
  {
    controller::PoseStateFile file;
    REQUIRE(file.Open(path, &saved, &error));
    CHECK_FALSE(saved.has_value());  // new
    CHECK(file.Save(core::Pose2{0.25, -1.5, 0.125}));
    CHECK(file.Save(core::Pose2{0.5, -1.0, 0.0625}));
  }
  {
    controller::PoseStateFile file;
    REQUIRE(file.Open(path, &saved, &error));
    REQUIRE(saved.has_value());
    CHECK(saved->x_m == 0.5);
    CHECK(saved->y_m == -1.0);
    CHECK(saved->theta_rad == 0.0625);
  }
  {
    std::FILE* f = std::fopen(path.c_str(), "r+b");
    REQUIRE(f != nullptr);
    std::fseek(f, 12, SEEK_SET);
    std::fputc(0x55, f);  // one byte of x changed: the check no longer holds
    std::fclose(f);
    controller::PoseStateFile file;
    REQUIRE(file.Open(path, &saved, &error));
    CHECK_FALSE(saved.has_value());
  }
  {
    // The visit grid: none in a file that has only the correction; then saved and taken up
    // whole; a changed byte of it, and it is not taken (the correction still is).
    auto grid = std::make_unique<core::VisitGrid>();
    auto loaded = std::make_unique<core::VisitGrid>();
    controller::PoseStateFile file;
    REQUIRE(file.Open(path, &saved, &error));
    CHECK_FALSE(file.LoadVisits(loaded.get()));
    grid->Mark(0.0, 0.0, 0);
    grid->Mark(2.0, 0.0, 1'000'000);
    grid->Mark(2.0, 0.0, 1'000'000 + core::VisitGrid::kDwellUs);
    grid->SeeRay(2.0, 0.0, 5.0, 0.0, true);
    REQUIRE(file.Save(core::Pose2{0.5, -1.0, 0.0625}, grid.get()));
    controller::PoseStateFile again;
    REQUIRE(again.Open(path, &saved, &error));
    REQUIRE(again.LoadVisits(loaded.get()));
    CHECK(loaded->Visits(2.0, 0.0) == 2);
    CHECK(loaded->Visits(0.0, 0.0) == 1);
    CHECK(loaded->Visits(-5.0, 5.0) == 0);
    int ix = 0;
    int iy = 0;
    REQUIRE(loaded->CellOf(5.0, 0.0, &ix, &iy));
    CHECK(loaded->Seen(ix, iy));
    // The file restores the grid's bytes, so the bytes are what must be equal.
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
    CHECK(std::memcmp(static_cast<const void*>(loaded.get()), grid.get(),
                      sizeof(core::VisitGrid)) == 0);
    std::FILE* f = std::fopen(path.c_str(), "r+b");
    REQUIRE(f != nullptr);
    std::fseek(f, 64 + 8 + 100, SEEK_SET);
    std::fputc(0x7f, f);
    std::fclose(f);
    controller::PoseStateFile torn;
    REQUIRE(torn.Open(path, &saved, &error));
    CHECK(saved.has_value());
    auto untouched = std::make_unique<core::VisitGrid>();
    CHECK_FALSE(torn.LoadVisits(untouched.get()));
    CHECK(untouched->Visits(2.0, 0.0) == core::VisitGrid::kOutside);  // not anchored: left alone
  }
  controller::PoseStateFile bad;
  CHECK_FALSE(bad.Open(std::string(dir) + "/no/such/dir", &saved, &error));
  CHECK_FALSE(error.empty());
  std::remove(path.c_str());
  rmdir(dir);
}

}  // namespace
}  // namespace dbhg::test
