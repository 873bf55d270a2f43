#pragma once

// A 2-D world of segments ray cast into a SICK LMS200 at the P2AT's mount, and a room with a
// driven loop: for the laser odometry's test and its benchmark.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/perception/laser_odometry.h"
#include "core/state.h"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"

namespace dbhg::test::laser_scene {

using perception::Compose;

using geometry::kPi;

struct Segment {
  double x0, y0, x1, y1;
};

// Distance along the ray from (x, y) at angle a to the first segment, or max_m.
inline double Cast(const std::vector<Segment>& world, double x, double y, double a, double max_m) {
  const double dx = std::cos(a);
  const double dy = std::sin(a);
  double best = max_m;
  for (const Segment& w : world) {
    const double ex = w.x1 - w.x0;
    const double ey = w.y1 - w.y0;
    const double den = dx * ey - dy * ex;
    if (std::abs(den) < 1e-12) continue;
    const double t = ((w.x0 - x) * ey - (w.y0 - y) * ex) / den;
    const double u = ((w.x0 - x) * dy - (w.y0 - y) * dx) / den;
    if (t > 0.0 && u >= 0.0 && u <= 1.0 && t < best) best = t;
  }
  return best;
}

// A SICK LMS200 at the P2AT's mount (0.16 m ahead of the centre), 361 beams over 180 deg,
// ray cast into segments from the true pose.
inline core::LaserData Scan(const std::vector<Segment>& world, const core::Pose2& truth) {
  core::LaserData l;
  l.count = 361;
  l.angle_min_rad = static_cast<float>(-kPi / 2);
  l.angle_increment_rad = static_cast<float>(kPi / 360);
  l.range_max_m = 8.19F;
  l.mount_x_m = 0.16F;
  l.UpdateBearings();
  const double c = std::cos(truth.theta_rad);
  const double s = std::sin(truth.theta_rad);
  const double ox = truth.x_m + c * 0.16;
  const double oy = truth.y_m + s * 0.16;
  for (int i = 0; i < l.count; ++i) {
    const double a = truth.theta_rad + static_cast<double>(l.BearingRad(i));
    const double best = Cast(world, ox, oy, a, 8.19);
    // A centimetre of deterministic "noise", as a real scanner has.
    l.range_m[static_cast<std::size_t>(i)] =
        static_cast<float>(best + 0.01 * std::sin(17.0 * i + a));
  }
  return l;
}

// A 10 m x 8 m room with two boxes; the path: two laps of a 5 m x 3 m loop at 0.4 m/s with
// turns, about 33 m.
inline std::vector<Segment> Room() {
  std::vector<Segment> w = {{-5, -4, 5, -4}, {5, -4, 5, 4}, {5, 4, -5, 4}, {-5, 4, -5, -4}};
  for (const auto& b :
       {std::array<double, 4>{1.0, 0.0, 0.8, 0.6}, std::array<double, 4>{-2.5, 2.5, 1.0, 0.5}}) {
    const double x0 = b[0] - b[2] / 2, x1 = b[0] + b[2] / 2, y0 = b[1] - b[3] / 2,
                 y1 = b[1] + b[3] / 2;
    w.push_back({x0, y0, x1, y0});
    w.push_back({x1, y0, x1, y1});
    w.push_back({x1, y1, x0, y1});
    w.push_back({x0, y1, x0, y0});
  }
  return w;
}

inline std::vector<core::Pose2> Loop(int laps) {
  std::vector<core::Pose2> path;
  core::Pose2 p{-2.5, -2.0, 0.0};
  const double legs[4] = {5.0, 3.0, 5.0, 3.0};
  for (int lap = 0; lap < laps; ++lap) {
    for (const double leg : legs) {
      for (double d = 0.0; d < leg; d += 0.04) {
        path.push_back(p);
        p = Compose(p, core::Pose2{0.04, 0.0, 0.0});
      }
      for (int i = 0; i < 20; ++i) {  // 90 deg in place, 2 s
        path.push_back(p);
        p = Compose(p, core::Pose2{0.0, 0.0, kPi / 40});
      }
    }
  }
  path.push_back(p);
  return path;
}

// Frame k of a drive along `path` (k wraps around), with `scans[i]` cast from `path[i]`: the
// pose into the odometry message, the scan into the laser message (headers left alone).
inline void DriveFrame(const std::vector<core::Pose2>& path,
                       const std::vector<core::LaserData>& scans, std::int64_t k,
                       dbhg::odometry_t* odometry, dbhg::laser_t* laser) {
  const std::size_t at = static_cast<std::size_t>(k) % path.size();
  odometry->x_m = path[at].x_m;
  odometry->y_m = path[at].y_m;
  odometry->theta_rad = path[at].theta_rad;
  const core::LaserData& scan = scans[at];
  laser->count = static_cast<std::int16_t>(scan.count);
  laser->angle_min_rad = scan.angle_min_rad;
  laser->angle_increment_rad = scan.angle_increment_rad;
  laser->range_max_m = scan.range_max_m;
  laser->mount_x_m = scan.mount_x_m;
  // Within the scanner's range (the centimetre of noise would put a beam without return beyond
  // it, and the controller's input check would drop the whole scan).
  for (int i = 0; i < scan.count; ++i) {
    laser->range_m[i] = std::min(scan.range_m[static_cast<std::size_t>(i)], scan.range_max_m);
  }
}

// Every pose's scan.
inline std::vector<core::LaserData> Scans(const std::vector<Segment>& world,
                                          const std::vector<core::Pose2>& path) {
  std::vector<core::LaserData> scans;
  scans.reserve(path.size());
  for (const auto& pose : path) scans.push_back(Scan(world, pose));
  return scans;
}

}  // namespace dbhg::test::laser_scene
