// ScanMap (core/perception/scan_map.h): a scan matched against the map of earlier scans finds
// its pose from a guess centimetres off; and in closed loop, laps of a room with an odometry that
// drifts and a laser that is noisy scan by scan, the estimate's error over every frame stays
// small and does not grow with the laps, where matching against the keyframe alone lets it grow.

#include "core/perception/scan_map.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/perception/laser_odometry.h"
#include "test/core/laser_scene.h"

namespace dbhg::test {
namespace {

using laser_scene::kPi;
using laser_scene::Room;
using laser_scene::Scan;
using perception::Compose;
using perception::Invert;

// A deterministic value in [-1, 1] from two integers (a hash, not a generator: no state).
double Noise(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = (a * 0x9e3779b97f4a7c15ULL) ^ (b + 0x632be59bd9b4e019ULL);
  h ^= h >> 31;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 29;
  return static_cast<double>(h % 2000001) / 1000000.0 - 1.0;
}

// The scene's scan with range noise that differs scan by scan (uniform +-2 cm).
core::LaserData NoisyScan(const std::vector<laser_scene::Segment>& world, const core::Pose2& truth,
                          std::uint64_t k) {
  core::LaserData l = Scan(world, truth);
  for (int i = 0; i < l.count; ++i) {
    l.range_m[static_cast<std::size_t>(i)] +=
        static_cast<float>(0.02 * Noise(k, static_cast<std::uint64_t>(i)));
  }
  return l;
}

TEST_CASE("ScanMap finds a scan's pose from a guess centimetres off", "[scan_map]") {
  const auto world = Room();
  auto map = std::make_unique<perception::ScanMap>();
  CHECK_FALSE(map->anchored());
  const core::Pose2 a{-2.5, -2.0, 0.0};
  map->Insert(NoisyScan(world, a, 1), a);
  map->Insert(NoisyScan(world, Compose(a, core::Pose2{0.0, 0.0, kPi}), 2),
              Compose(a, core::Pose2{0.0, 0.0, kPi}));
  REQUIRE(map->anchored());
  // The walls are where the scans put them: high likelihood on a wall, none in the open.
  CHECK(map->Likelihood(-5.0, -2.0) > 0.8);
  CHECK(map->Likelihood(-3.5, -2.0) == 0.0);

  const core::Pose2 truth{-2.1, -1.8, 0.12};
  const core::Pose2 guess = Compose(truth, core::Pose2{0.08, -0.06, 0.04});
  perception::ScanMatch m;
  REQUIRE(map->Match(NoisyScan(world, truth, 3), guess, &m));
  INFO("matched " << m.pose.x_m << ", " << m.pose.y_m << ", " << m.pose.theta_rad << " fit "
                  << m.fit);
  CHECK(std::hypot(m.pose.x_m - truth.x_m, m.pose.y_m - truth.y_m) < 0.025);
  CHECK(std::abs(m.pose.theta_rad - truth.theta_rad) < 0.012);
  CHECK(m.points > 100);

  // A scan of other walls (a room 20 m away) has too few points on the map: refused.
  const std::vector<laser_scene::Segment> elsewhere = {{-30, -30, -20, -30}, {-30, -30, -30, -20}};
  CHECK_FALSE(map->Match(NoisyScan(elsewhere, core::Pose2{-28.0, -28.0, 0.8}, 4), truth, &m));
  CHECK(m.points < map->config().min_points);
  map->Clear();
  CHECK_FALSE(map->anchored());
  CHECK_FALSE(map->Match(NoisyScan(world, truth, 5), truth, &m));
}

struct Errors {
  double max_m = 0.0;
  double first_lap_max_m = 0.0;
  double last_lap_max_m = 0.0;
  double p99_m = 0.0;
  std::int64_t map_matches = 0;
};

// `laps` of the room loop. The odometry reads 1 % long, turns 0.5 deg too far per metre and has
// per-step noise; the laser has +-2 cm noise per beam and scan. Errors over every frame.
Errors Laps(int laps, bool scan_to_map) {
  const auto world = Room();
  const std::vector<core::Pose2> lap = laser_scene::Loop(1);
  perception::LaserOdometryConfig config;
  config.scan_to_map = scan_to_map;
  auto lo = std::make_unique<perception::LaserOdometry>(config);
  core::Pose2 truth = lap.front();
  core::Pose2 odometry = truth;
  lo->Correct(odometry);
  std::vector<double> all;
  Errors e;
  std::uint64_t k = 0;
  for (int l = 0; l < laps; ++l) {
    for (std::size_t i = 1; i < lap.size(); ++i, ++k) {
      const core::Pose2 step = Compose(Invert(lap[i - 1]), lap[i]);
      truth = Compose(truth, step);
      core::Pose2 measured = step;
      const double d = std::hypot(step.x_m, step.y_m);
      measured.x_m *= 1.01 + 0.02 * Noise(k, 7);
      measured.theta_rad += 0.5 * kPi / 180 * d + 0.002 * Noise(k, 8);
      odometry = Compose(odometry, measured);
      lo->Correct(odometry);
      lo->OnScan(NoisyScan(world, truth, k), static_cast<std::int64_t>(k) * 100'000);
      const core::Pose2 est = lo->estimate();
      const double err = std::hypot(est.x_m - truth.x_m, est.y_m - truth.y_m);
      all.push_back(err);
      e.max_m = std::max(e.max_m, err);
      if (l == 0) e.first_lap_max_m = std::max(e.first_lap_max_m, err);
      if (l == laps - 1) e.last_lap_max_m = std::max(e.last_lap_max_m, err);
    }
  }
  std::sort(all.begin(), all.end());
  e.p99_m = all[static_cast<std::size_t>(0.99 * static_cast<double>(all.size()))];
  e.map_matches = lo->map_matches();
  return e;
}

TEST_CASE("Scan-to-map localization does not drift over laps of a room",
          "[scan_map][laser_odometry]") {
  const Errors map = Laps(6, true);
  const Errors key = Laps(6, false);
  INFO("scan to map: max " << map.max_m << " m (first lap " << map.first_lap_max_m << ", last "
                           << map.last_lap_max_m << "), p99 " << map.p99_m << ", map matches "
                           << map.map_matches << "; keyframe only: max " << key.max_m
                           << " (first lap " << key.first_lap_max_m << ", last "
                           << key.last_lap_max_m << "), p99 " << key.p99_m);
  // Six laps, about 100 m: against the map the estimate stays within a few centimetres at every
  // frame, and the last lap is no worse than the first one.
  CHECK(map.map_matches > 2000);
  CHECK(map.max_m < 0.08);
  CHECK(map.p99_m < 0.07);
  CHECK(map.last_lap_max_m < map.first_lap_max_m + 0.02);
  // The keyframe chain alone adds up its errors lap by lap.
  CHECK(key.last_lap_max_m > key.first_lap_max_m);
  CHECK(map.max_m < key.max_m);
}

}  // namespace
}  // namespace dbhg::test
