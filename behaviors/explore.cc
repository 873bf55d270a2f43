#include "behaviors/explore.h"

#include <algorithm>
#include <cmath>

namespace dbhg::behaviors {

using core::ConfigureResult;

namespace {
constexpr double kDeg = kPi / 180.0;

struct Point {
  bool valid = false;
  double x = 0.0;
  double y = 0.0;
};

// The return of the laser beam closest to the bearing (robot frame).
Point LaserPoint(const core::LaserData& l, double bearing_rad) noexcept {
  Point p;
  if (l.count <= 0 || !(l.angle_increment_rad > 0.0F)) return p;
  const double first = static_cast<double>(l.BearingRad(0));
  const int i = static_cast<int>(
      std::lround((bearing_rad - first) / static_cast<double>(l.angle_increment_rad)));
  if (i < 0 || i >= l.count || i >= core::LaserData::kCapacity) return p;
  const double r = static_cast<double>(l.range_m[i]);
  if (!(r > 0.0) || r >= static_cast<double>(l.range_max_m) - 1e-3) return p;
  const double b = static_cast<double>(l.BearingRad(i));
  p.valid = true;
  p.x = static_cast<double>(l.mount_x_m) + r * std::cos(b);
  p.y = static_cast<double>(l.mount_y_m) + r * std::sin(b);
  return p;
}

// The return of the sonar looking closest to yaw_rad, in front of (front=true) or behind the
// centre of rotation.
Point SonarPoint(const core::SonarData& s, double yaw_rad, bool front) noexcept {
  Point p;
  double best = 20.0 * kDeg;
  for (int i = 0; i < s.count && i < core::SonarData::kCapacity; ++i) {
    if ((s.x_m[i] >= 0.0F) != front) continue;
    const double d = std::abs(WrapAngle(static_cast<double>(s.yaw_rad[i]) - yaw_rad));
    if (d >= best) continue;
    const double r = static_cast<double>(s.range_m[i]);
    if (!(r >= 0.0) || r >= static_cast<double>(s.max_range_m) - 1e-3) {
      best = d;
      p.valid = false;
      continue;
    }
    best = d;
    const double yaw = static_cast<double>(s.yaw_rad[i]);
    p.valid = true;
    p.x = static_cast<double>(s.x_m[i]) + r * std::cos(yaw);
    p.y = static_cast<double>(s.y_m[i]) + r * std::sin(yaw);
  }
  return p;
}
}  // namespace

core::ConfigureResult WallFollow::DoConfigure(const core::Params& params) noexcept {
  Config c;
  if (!ReadSensor(params, &c.sensor)) return ConfigureResult::Missing("sensor: sonar or laser");
  if (const auto side = params.Text("side")) {
    if (*side == "left") {
      c.side = 1.0;
    } else if (*side == "right") {
      c.side = -1.0;
    } else {
      return ConfigureResult::Bad("side: left or right");
    }
  } else if (params.Find("side") != nullptr) {
    return ConfigureResult::Bad("side: left or right");
  }
  if (!ReadNumber(params, "follow_m", 0.1, 2.0, &c.follow_m))
    return ConfigureResult::Bad("follow_m: a number in [0.1, 2] m");
  if (!ReadNumber(params, "front_m", 0.2, 3.0, &c.front_m))
    return ConfigureResult::Bad("front_m: a number in [0.2, 3] m");
  if (!ReadNumber(params, "lost_m", c.follow_m, 4.0, &c.lost_m))
    return ConfigureResult::Bad("lost_m: a number in [follow_m, 4] m");
  if (!ReadNumber(params, "vote", 0.0, 100.0, &c.vote))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  double round_s = 3.0;
  if (!ReadNumber(params, "round_s", 0.0, 30.0, &round_s))
    return ConfigureResult::Bad("round_s: a number in [0, 30] s");
  c.round_us = static_cast<std::int64_t>(round_s * 1e6);
  if (const char* why = ReadSpeedLimits(params, &c.limits)) return ConfigureResult::Bad(why);
  config_ = c;
  DoReset();
  return ConfigureResult::Ok();
}

WallFollow::Wall WallFollow::FindWall(const core::State& state) const noexcept {
  const double s = config_.side;
  Point rear;
  Point front;
  if (config_.sensor == RangeSensor::kSonar) {
    rear = SonarPoint(state.sonar, s * 90.0 * kDeg, false);
    front = SonarPoint(state.sonar, s * 90.0 * kDeg, true);
    if (!front.valid) front = SonarPoint(state.sonar, s * 50.0 * kDeg, true);
  } else {
    rear = LaserPoint(state.laser, s * 90.0 * kDeg);
    front = LaserPoint(state.laser, s * 60.0 * kDeg);
  }
  Wall w;
  if (rear.valid && front.valid && front.x - rear.x > 0.05) {
    const double dx = front.x - rear.x;
    const double dy = front.y - rear.y;
    const double len = std::hypot(dx, dy);
    w.angle_rad = std::atan2(dy, dx);
    w.gap_m = std::abs(rear.x * dy - rear.y * dx) / len - kHalfWidthM;
    w.found = w.gap_m + kHalfWidthM <= config_.lost_m + kHalfWidthM &&
              std::abs(w.angle_rad) < 70.0 * kDeg;
  } else if (rear.valid || front.valid) {
    const Point& p = rear.valid ? rear : front;
    w.gap_m = std::abs(p.y) - kHalfWidthM;
    w.angle_rad = 0.0;
    w.found = w.gap_m <= config_.lost_m;
  }
  return w;
}

bool WallFollow::SwingBlocked(const core::State& state, double turn_sign) const noexcept {
  if (!state.Has(core::DataSource::kSonar)) return false;
  // Turning counterclockwise swings the rear corners right and the front corners left.
  const double rear_side = -turn_sign;
  constexpr double kSwingClearM = kSwingRadiusM + 0.08;
  const double rear =
      rear_side > 0.0 ? SectorMinRangeM(state, RangeSensor::kSonar, 90.0 * kDeg, 180.0 * kDeg)
                      : SectorMinRangeM(state, RangeSensor::kSonar, -180.0 * kDeg, -90.0 * kDeg);
  return rear < kSwingClearM;
}

double WallFollow::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!HasRange(state, config_.sensor)) return 0.0;
  const double s = config_.side;
  const SpeedLimits& lim = config_.limits;
  const double front_gap = PathGapM(state, config_.sensor, 0.1, config_.front_m);
  if (front_gap < config_.front_m) {
    // Corner or obstacle ahead: turn away from the wall, in place when close.
    const double turn = -s;
    if (front_gap < 0.35 && SwingBlocked(state, turn)) {
      const bool rear_free = !state.Has(core::DataSource::kSonar) ||
                             RearGapM(state, RangeSensor::kSonar, 0.05, 0.5) > 0.2;
      action->SetVelocity(rear_free ? -0.1 : 0.0);
      action->SetRotationVelocity(0.0);
      return config_.vote;
    }
    const double frac = Clamp((front_gap - 0.35) / (config_.front_m - 0.35), 0.0, 1.0);
    action->SetVelocity(lim.max_speed_m_s * 0.5 * frac);
    action->SetRotationVelocity(turn * lim.max_rot_rad_s);
    return config_.vote;
  }
  const Wall wall = FindWall(state);
  if (!wall.found) {
    // Just lost the wall: arc towards the side to round its corner. Lost for longer: drive
    // straight into the open, so that an isolated obstacle is not orbited forever.
    if (wall_seen_us_ >= 0 && state.now_us - wall_seen_us_ <= config_.round_us) {
      action->SetVelocity(lim.max_speed_m_s);
      action->SetRotationVelocity(s * 0.5 * lim.max_rot_rad_s);
    } else {
      action->SetVelocity(lim.max_speed_m_s);
      action->SetRotationVelocity(0.0);
    }
    return config_.vote;
  }
  wall_seen_us_ = state.now_us;
  const double err = Clamp(wall.gap_m - config_.follow_m, -0.5, 0.5);
  const double w = Clamp(s * config_.k_dist * err + config_.k_angle * wall.angle_rad,
                         -lim.max_rot_rad_s, lim.max_rot_rad_s);
  action->SetVelocity(lim.max_speed_m_s * (1.0 - 0.5 * std::abs(w) / lim.max_rot_rad_s));
  action->SetRotationVelocity(w);
  return config_.vote;
}

// --- CoverageExplore ------------------------------------------------------------------------

namespace {
constexpr double kStepRad = 2.0 * kPi / CoverageExplore::kDirections;
constexpr double kTurnInPlaceRad = 50.0 * kDeg;

// Robot-frame bearing of candidate k, in (-pi, pi].
double DirectionRad(int k) noexcept { return WrapAngle(static_cast<double>(k) * kStepRad); }

// What a cell visited `visits` times is worth exploring: 1 unvisited, a quarter once visited.
double Novelty(int visits) noexcept { return 1.0 / (1.0 + 3.0 * visits); }

int DirectionIndex(double bearing_rad) noexcept {
  int k = static_cast<int>(std::lround(WrapAngle(bearing_rad) / kStepRad));
  k %= CoverageExplore::kDirections;
  return k < 0 ? k + CoverageExplore::kDirections : k;
}
}  // namespace

core::ConfigureResult CoverageExplore::DoConfigure(const core::Params& params) noexcept {
  Config c;
  if (!ReadSensor(params, &c.sensor)) return ConfigureResult::Missing("sensor: sonar or laser");
  if (!ReadNumber(params, "look_m", 1.0, 8.0, &c.look_m))
    return ConfigureResult::Bad("look_m: a number in [1, 8] m");
  if (!ReadNumber(params, "open_m", 0.3, c.look_m, &c.open_m))
    return ConfigureResult::Bad("open_m: a number in [0.3, look_m] m");
  if (!ReadNumber(params, "margin_m", 0.0, 0.5, &c.margin_m))
    return ConfigureResult::Bad("margin_m: a number in [0, 0.5] m");
  if (!ReadNumber(params, "turn_cost", 0.0, 10.0, &c.turn_cost))
    return ConfigureResult::Bad("turn_cost: a number in [0, 10] per rad");
  if (!ReadNumber(params, "discount", 0.1, 1.0, &c.discount))
    return ConfigureResult::Bad("discount: a number in [0.1, 1]");
  if (!ReadNumber(params, "opening_gain", 0.0, 100.0, &c.opening_gain))
    return ConfigureResult::Bad("opening_gain: a number in [0, 100]");
  if (!ReadNumber(params, "frontier_gain", 0.0, 100.0, &c.frontier_gain))
    return ConfigureResult::Bad("frontier_gain: a number in [0, 100]");
  if (!ReadNumber(params, "vote", 0.0, 100.0, &c.vote))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  double map_clip = 1.0;
  if (!ReadNumber(params, "map_clip", 0.0, 1.0, &map_clip)) {
    return ConfigureResult::Bad("map_clip: 0 or 1");
  }
  c.map_clip = map_clip >= 0.5;
  double decide_s = 1.0;
  double stuck_s = 5.0;
  if (!ReadNumber(params, "decide_s", 0.1, 30.0, &decide_s))
    return ConfigureResult::Bad("decide_s: a number in [0.1, 30] s");
  if (!ReadNumber(params, "stuck_s", 1.0, 60.0, &stuck_s))
    return ConfigureResult::Bad("stuck_s: a number in [1, 60] s");
  c.decide_us = static_cast<std::int64_t>(decide_s * 1e6);
  c.stuck_us = static_cast<std::int64_t>(stuck_s * 1e6);
  c.limits = SpeedLimits{0.5, 0.8};
  if (const char* why = ReadSpeedLimits(params, &c.limits)) return ConfigureResult::Bad(why);
  config_ = c;
  DoReset();
  return ConfigureResult::Ok();
}

void CoverageExplore::DoReset() noexcept {
  dead_ends_.fill(0);
  free_m_.fill(0.0);
  goal_set_ = false;
  goal_rad_ = 0.0;
  decided_us_ = 0;
  steer_sign_ = 0.0;
  turn_sign_ = 0.0;
  turn_reversed_ = false;
  turn_until_us_ = -1;
  watch_us_ = -1;
  long_watch_us_ = -1;
  backoff_until_us_ = -1;
}

int CoverageExplore::Visits(const core::VisitGrid& grid, double x_m, double y_m) const noexcept {
  int ix = 0;
  int iy = 0;
  if (!grid.CellOf(x_m, y_m, &ix, &iy)) return core::VisitGrid::kOutside;
  const std::size_t i = core::VisitGrid::Index(ix, iy);
  return std::min(core::VisitGrid::kOutside, grid.CellVisits(ix, iy) + dead_ends_[i]);
}

// Unit vectors of the candidate headings, so that the tick needs no trigonometry per heading.
struct DirectionTable {
  std::array<double, CoverageExplore::kDirections> c{};
  std::array<double, CoverageExplore::kDirections> s{};
  DirectionTable() noexcept {
    for (int k = 0; k < CoverageExplore::kDirections; ++k) {
      c[static_cast<std::size_t>(k)] = std::cos(DirectionRad(k));
      s[static_cast<std::size_t>(k)] = std::sin(DirectionRad(k));
    }
  }
};
const DirectionTable kDirectionTable;

// One return (robot frame, from the centre of rotation) shortens every candidate corridor it
// lies in: within the half width w of the heading's line, ahead of the centre. bearing_rad is the
// return's bearing as seen from near the centre (the laser's beam bearing will do: the window
// of headings tried is widened by the mount offset); only headings in that window are tested,
// each by two dot products. It also keeps the nearest return per sector (Around).
void CoverageExplore::AddReturn(double x_m, double y_m, double bearing_rad) noexcept {
  const double w = kHalfWidthM + config_.margin_m;
  const double r2 = x_m * x_m + y_m * y_m;
  // Sectors: sides for centring (45 to 135 deg), front swing sectors (0 to 100 deg), rear.
  const double ax = std::abs(x_m);
  if (y_m > ax && r2 < around_.left2) around_.left2 = r2;
  if (-y_m > ax && r2 < around_.right2) around_.right2 = r2;
  if (y_m >= 0.0 && x_m >= -0.1763 * y_m && r2 < around_.front_left2) around_.front_left2 = r2;
  if (y_m <= 0.0 && x_m >= 0.1763 * y_m && r2 < around_.front_right2) around_.front_right2 = r2;
  if (x_m < 0.0 && y_m > 0.0 && r2 < around_.rear_left2) around_.rear_left2 = r2;
  if (x_m < 0.0 && y_m < 0.0 && r2 < around_.rear_right2) around_.rear_right2 = r2;
  const double r = std::sqrt(r2);
  // Half window of headings: asin(w / r) plus the error of the bearing (0.2 m off the centre).
  int n = kDirections / 4;
  if (r > w + 0.2) n = std::min(n, static_cast<int>((w + 0.17) / (r - 0.2) * 1.1 / kStepRad) + 1);
  const int centre = DirectionIndex(bearing_rad);
  for (int i = -n; i <= n; ++i) {
    int k = centre + i;
    if (k < 0) k += kDirections;
    if (k >= kDirections) k -= kDirections;
    const double c = kDirectionTable.c[static_cast<std::size_t>(k)];
    const double sn = kDirectionTable.s[static_cast<std::size_t>(k)];
    const double along = x_m * c + y_m * sn;
    const double lateral = y_m * c - x_m * sn;
    if (along <= 0.0 || std::abs(lateral) > w) continue;
    // Distance the paddle tips can travel along heading k before the return.
    const double g = along > kFrontReachM ? along - kFrontReachM : 0.0;
    double& f = free_m_[static_cast<std::size_t>(k)];
    if (g < f) f = g;
  }
}

void CoverageExplore::MeasureFree(const core::State& state) noexcept {
  const bool sonar = state.Has(core::DataSource::kSonar);
  const bool laser = config_.sensor == RangeSensor::kLaser && state.Has(core::DataSource::kLaser);
  const double cap = config_.look_m;
  for (int k = 0; k < kDirections; ++k) {
    // Headings no sensor covers count as closed: the laser sees only the front half-plane.
    const bool covered = sonar || std::abs(DirectionRad(k)) <= 0.5 * kPi + 1e-9;
    free_m_[static_cast<std::size_t>(k)] = covered ? cap : 0.0;
  }
  const double far = cap + kFrontReachM + kHalfWidthM + config_.margin_m;
  around_ = Around{};
  if (laser) {
    const core::LaserData& l = state.laser;
    const double max_m = static_cast<double>(l.range_max_m) - 1e-3;
    // About 1 deg between the beams used (the 361-beam scan every other beam): free space at
    // 5 deg headings needs no finer sampling, and a thin post comes into view as it nears.
    const double inc = static_cast<double>(l.angle_increment_rad);
    const int stride = inc > 0.0 ? std::max(1, static_cast<int>(std::lround(0.9 * kDeg / inc))) : 1;
    for (int i = 0; i < l.count && i < core::LaserData::kCapacity; i += stride) {
      const double r = static_cast<double>(l.range_m[i]);
      if (!(r > 0.0) || r >= max_m || r > far) continue;
      double c = 0.0;
      double s = 0.0;
      l.Direction(i, &c, &s);
      AddReturn(static_cast<double>(l.mount_x_m) + r * c, static_cast<double>(l.mount_y_m) + r * s,
                static_cast<double>(l.BearingRad(i)));
    }
    FindDoorways(state);
  }
  if (sonar) {
    const core::SonarData& so = state.sonar;
    const double max_m = static_cast<double>(so.max_range_m) - 1e-3;
    for (int i = 0; i < so.count && i < core::SonarData::kCapacity; ++i) {
      const double r = static_cast<double>(so.range_m[static_cast<std::size_t>(i)]);
      if (!(r >= 0.0) || r >= max_m || r > far) continue;
      const double yaw = static_cast<double>(so.yaw_rad[static_cast<std::size_t>(i)]);
      const double x = static_cast<double>(so.x_m[static_cast<std::size_t>(i)]) + r * std::cos(yaw);
      const double y = static_cast<double>(so.y_m[static_cast<std::size_t>(i)]) + r * std::sin(yaw);
      AddReturn(x, y, std::atan2(y, x));
    }
  }
}

// A doorway in the laser scan: a run of beams reaching at least door_depth_m beyond both its
// edges, whose edge returns are door_min_m to door_max_m apart (a gap in a wall).
void CoverageExplore::FindDoorways(const core::State& state) noexcept {
  door_count_ = 0;
  const core::LaserData& l = state.laser;
  const int n = l.count < core::LaserData::kCapacity ? l.count : core::LaserData::kCapacity;
  const double max_m = static_cast<double>(l.range_max_m);
  auto point = [&](int i, double* x, double* y) {
    const double r = static_cast<double>(l.range_m[static_cast<std::size_t>(i)]);
    const double b = static_cast<double>(l.BearingRad(i));
    *x = static_cast<double>(l.mount_x_m) + r * std::cos(b);
    *y = static_cast<double>(l.mount_y_m) + r * std::sin(b);
  };
  constexpr double kDepthM = 1.0;
  for (int i = 1; i < n && door_count_ < kMaxDoorways; ++i) {
    const double near = static_cast<double>(l.range_m[static_cast<std::size_t>(i - 1)]);
    if (!(near > 0.0) || near >= max_m - 1e-3) continue;
    if (static_cast<double>(l.range_m[static_cast<std::size_t>(i)]) < near + kDepthM) continue;
    // A rising edge at i: find where the scan comes back near.
    for (int j = i + 1; j < n && j < i + 90; ++j) {
      const double back = static_cast<double>(l.range_m[static_cast<std::size_t>(j)]);
      if (back >= static_cast<double>(l.range_m[static_cast<std::size_t>(j - 1)]) - kDepthM)
        continue;
      if (!(back > 0.0) || back >= max_m - 1e-3 || std::abs(back - near) > 1.5) break;
      double x0 = 0.0;
      double y0 = 0.0;
      double x1 = 0.0;
      double y1 = 0.0;
      point(i - 1, &x0, &y0);
      point(j, &x1, &y1);
      const double width = std::hypot(x1 - x0, y1 - y0);
      if (width >= 0.8 && width <= 2.0) {
        Doorway& d = doors_[static_cast<std::size_t>(door_count_++)];
        d.x_m = 0.5 * (x0 + x1);
        d.y_m = 0.5 * (y0 + y1);
      }
      i = j;
      break;
    }
  }
}

double CoverageExplore::MapFreeM(const core::VisitGrid& grid, const core::Pose2& pose,
                                 int k) const noexcept {
  // Half-cell steps out to what Decide looks at; the first cell the laser saw as a wall ends the
  // ray, a half cell before the sample that found it (its near edge is at most that much nearer).
  const double heading = pose.theta_rad + DirectionRad(k);
  const double ux = std::cos(heading);
  const double uy = std::sin(heading);
  const double step = 0.5 * core::VisitGrid::kCellM;
  const double far = config_.look_m + kFrontReachM;
  for (double d = step; d <= far + 1e-9; d += step) {
    int ix = 0;
    int iy = 0;
    if (!grid.CellOf(pose.x_m + d * ux, pose.y_m + d * uy, &ix, &iy)) break;
    if (grid.Walled(ix, iy)) return std::max(0.0, d - step - kFrontReachM);
  }
  return kInf;
}

void CoverageExplore::Decide(const core::State& state, const core::Pose2& pose) noexcept {
  const core::VisitGrid& grid = state.visits;
  const double step = core::VisitGrid::kCellM;
  const core::Frontier& frontier = grid.frontier();
  const bool pull = config_.frontier_gain > 0.0 && frontier.valid;
  const double frontier_rad =
      pull ? std::atan2(frontier.waypoint_y_m - pose.y_m, frontier.waypoint_x_m - pose.x_m) : 0.0;
  double best = -kInf;
  int best_k = -1;
  double widest = -1.0;
  int widest_k = 0;
  for (int k = 0; k < kDirections; ++k) {
    double f = free_m_[static_cast<std::size_t>(k)];
    // Behind the laser's half-plane only the sonar ring judges (sparse, blind to oblique faces):
    // the laser explorer trusts it for a short way, enough to turn round, not to plan on.
    if (config_.sensor == RangeSensor::kLaser && std::abs(DirectionRad(k)) > 0.5 * kPi + 1e-9)
      f = std::min(f, 1.0);
    // The sonar explorer also plans by what the grid remembers (map_clip).
    if (config_.map_clip && config_.sensor == RangeSensor::kSonar) {
      f = std::min(f, MapFreeM(grid, pose, k));
    }
    if (f > widest) {
      widest = f;
      widest_k = k;
    }
    if (f < config_.open_m) continue;
    const double phi = DirectionRad(k);
    const double heading = pose.theta_rad + phi;
    const double ux = std::cos(heading);
    const double uy = std::sin(heading);
    // Unvisited cells along the free ray; the ray starts one cell out (the robot's own cell is
    // visited by definition).
    double gain = 0.0;
    const double reach = f < config_.look_m ? f : config_.look_m;
    // Nearer cells count more (discount per cell): unvisited space close ahead beats a long ray
    // back through visited cells to more of the same far away.
    double weight = 1.0;
    for (double d = step; d <= reach + kFrontReachM + 1e-9; d += step) {
      gain += weight * Novelty(Visits(grid, pose.x_m + d * ux, pose.y_m + d * uy));
      weight *= config_.discount;
    }
    // An opening (a doorway, a gap between obstacles): the ray is free well beyond what lies
    // 15 to 30 deg to either side of it. Worth more the less visited the cells beyond it are.
    double left_m = kInf;
    double right_m = kInf;
    for (int j = 3; j <= 6; ++j) {
      left_m = std::min(left_m, free_m_[static_cast<std::size_t>((k + j) % kDirections)]);
      right_m =
          std::min(right_m, free_m_[static_cast<std::size_t>((k - j + kDirections) % kDirections)]);
    }
    const double flank_m = std::max(left_m, right_m);
    if (f >= config_.open_m + 0.5 && flank_m < 2.0 && flank_m + 1.0 < f) {
      const double beyond = reach + kFrontReachM;
      gain += config_.opening_gain *
              Novelty(Visits(grid, pose.x_m + beyond * ux, pose.y_m + beyond * uy));
    }
    // A doorway the laser sees in this direction, leading into unvisited cells.
    for (int i = 0; i < door_count_; ++i) {
      const Doorway& d = doors_[static_cast<std::size_t>(i)];
      if (DirectionIndex(std::atan2(d.y_m, d.x_m)) != k) continue;
      const double range = std::hypot(d.x_m, d.y_m) + 1.0;  // just beyond it
      gain += config_.opening_gain *
              Novelty(Visits(grid, pose.x_m + range * ux, pose.y_m + range * uy));
    }
    if (pull) gain += config_.frontier_gain * std::max(0.0, std::cos(heading - frontier_rad));
    double score = gain - config_.turn_cost * std::abs(phi);
    // Hysteresis: keep the present choice unless another is clearly better.
    if (goal_set_ && std::abs(WrapAngle(heading - goal_rad_)) < 2.5 * kStepRad) score += 1.0;
    if (score > best) {
      best = score;
      best_k = k;
    }
  }
  const int k = best_k >= 0 ? best_k : widest_k;
  goal_rad_ = WrapAngle(pose.theta_rad + DirectionRad(k));
  goal_set_ = true;
}

bool CoverageExplore::SwingBlocked(const core::State& state, double turn_sign) const noexcept {
  // Turning counterclockwise, the paddles and the front-left corner sweep into what lies ahead
  // on the left (the paddle tips turn on a 0.51 m circle) and the rear-right corner into what
  // lies behind on the right (0.40 m); clockwise, the mirror image. From MeasureFree's sectors.
  constexpr double kFrontClearM = 0.51 + 0.05;
  constexpr double kRearClearM = kSwingRadiusM + 0.08;
  const double front2 = turn_sign > 0.0 ? around_.front_left2 : around_.front_right2;
  if (!state.Has(core::DataSource::kSonar)) return front2 < kFrontClearM * kFrontClearM;
  const double rear2 = turn_sign > 0.0 ? around_.rear_right2 : around_.rear_left2;
  return front2 < kFrontClearM * kFrontClearM || rear2 < kRearClearM * kRearClearM;
}

double CoverageExplore::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!HasRange(state, config_.sensor)) return 0.0;
  const SpeedLimits& lim = config_.limits;
  const bool odometry = state.Has(core::DataSource::kOdometry);
  const core::Pose2 pose = odometry ? state.odometry.pose : core::Pose2{};
  MeasureFree(state);

  // Backing off after a stall of progress.
  if (backoff_until_us_ >= 0 && state.now_us < backoff_until_us_) {
    const bool rear_free = !state.Has(core::DataSource::kSonar) ||
                           RearGapM(state, RangeSensor::kSonar, 0.05, 0.4) > 0.15;
    action->SetVelocity(rear_free ? -0.15 : (free_m_[0] > 0.3 ? 0.15 : 0.0));
    action->SetRotationVelocity(0.0);
    return config_.vote;
  }
  // Progress watch: commanded motion without getting anywhere: less than 0.25 m in stuck_s, or
  // less than 1 m in three times that (creeping to and fro).
  if (odometry) {
    if (long_watch_us_ < 0 ||
        std::hypot(pose.x_m - long_watch_pose_.x_m, pose.y_m - long_watch_pose_.y_m) > 1.0) {
      long_watch_us_ = state.now_us;
      long_watch_pose_ = pose;
    }
    if (watch_us_ < 0 ||
        std::hypot(pose.x_m - watch_pose_.x_m, pose.y_m - watch_pose_.y_m) > 0.25) {
      watch_us_ = state.now_us;
      watch_pose_ = pose;
    } else if (state.now_us - watch_us_ >= config_.stuck_us ||
               (long_watch_us_ >= 0 && state.now_us - long_watch_us_ >= 3 * config_.stuck_us)) {
      // Remember the way ahead as a dead end, back off and choose again.
      for (double d = core::VisitGrid::kCellM; d <= 1.0 + 1e-9; d += core::VisitGrid::kCellM) {
        int ix = 0;
        int iy = 0;
        if (state.visits.CellOf(pose.x_m + d * std::cos(goal_rad_),
                                pose.y_m + d * std::sin(goal_rad_), &ix, &iy)) {
          std::uint8_t& v = dead_ends_[core::VisitGrid::Index(ix, iy)];
          v = static_cast<std::uint8_t>(v > 250 ? 255 : v + 4);
        }
      }
      watch_us_ = state.now_us;
      watch_pose_ = pose;
      long_watch_us_ = state.now_us;
      long_watch_pose_ = pose;
      backoff_until_us_ = state.now_us + 1500000;
      goal_set_ = false;
      turn_sign_ = 0.0;
      action->SetVelocity(0.0);
      action->SetRotationVelocity(0.0);
      return config_.vote;
    }
  }

  // Choose a heading: on schedule, or when the chosen one has closed up.
  const double goal_rel = goal_set_ ? WrapAngle(goal_rad_ - pose.theta_rad) : 0.0;
  // Only a heading in front is judged closed (the laser sees the front half-plane only), and
  // a turn in place towards the chosen heading is finished before choosing again: otherwise
  // the choice flips as the turn brings returns into view.
  const bool closed =
      goal_set_ && std::abs(goal_rel) < kTurnInPlaceRad &&
      free_m_[static_cast<std::size_t>(DirectionIndex(goal_rel))] < 0.5 * config_.open_m;
  const bool turning = turn_sign_ != 0.0 && state.now_us < turn_until_us_;
  if (!goal_set_ || closed || (!turning && state.now_us - decided_us_ >= config_.decide_us)) {
    if (odometry) {
      Decide(state, pose);
    } else {
      goal_rad_ = 0.0;  // without odometry: straight on, steering round what is ahead
      goal_set_ = true;
    }
    decided_us_ = state.now_us;
  }
  const double target = odometry ? WrapAngle(goal_rad_ - pose.theta_rad) : 0.0;

  // Steer along the free heading nearest the chosen one (enough room to move: 0.3 m).
  constexpr double kPassM = 0.3;
  const int goal_k = DirectionIndex(target);
  int steer_k = -1;
  for (int i = 0; i <= kDirections / 2 && steer_k < 0; ++i) {
    // On a tie, keep turning the way it turned last.
    const int first = steer_sign_ < 0.0 ? -i : i;
    for (const int j : {first, -first}) {
      const int k = ((goal_k + j) % kDirections + kDirections) % kDirections;
      if (free_m_[static_cast<std::size_t>(k)] >= kPassM) {
        steer_k = k;
        break;
      }
    }
  }
  // The way to the chosen heading is closed nearby but the heading is not behind: drive on along
  // the free heading within the forward cone nearest to it, so that a side opening (a
  // corridor's branch) comes into view, rather than turning in place at the closed side.
  if (turn_sign_ == 0.0 && steer_k >= 0 && std::abs(DirectionRad(steer_k)) > kTurnInPlaceRad &&
      std::abs(target) < 120.0 * kDeg && free_m_[static_cast<std::size_t>(goal_k)] < kPassM) {
    const int cone = static_cast<int>(kTurnInPlaceRad / kStepRad);
    int best_k = -1;
    double best_d = kInf;
    for (int j = -cone; j <= cone; ++j) {
      const int k = (j + kDirections) % kDirections;
      const double d = std::abs(WrapAngle(DirectionRad(k) - target));
      if (free_m_[static_cast<std::size_t>(k)] >= kPassM && d < best_d) {
        best_d = d;
        best_k = k;
      }
    }
    if (best_k >= 0) steer_k = best_k;
  }
  const double ahead = free_m_[0];
  if (steer_k < 0) {
    // Boxed in: turn in place towards the side with more room, or reverse.
    const double left = SectorMinRangeM(state, config_.sensor, 0.0, 100.0 * kDeg);
    const double right = SectorMinRangeM(state, config_.sensor, -100.0 * kDeg, 0.0);
    const double turn = left >= right ? 1.0 : -1.0;
    const bool blocked = SwingBlocked(state, turn);
    action->SetVelocity(blocked ? -0.1 : 0.0);
    action->SetRotationVelocity(blocked ? 0.0 : turn * lim.max_rot_rad_s);
    return config_.vote;
  }
  const double steer = DirectionRad(steer_k);
  if (std::abs(steer) > 1e-6) steer_sign_ = steer > 0.0 ? 1.0 : -1.0;
  if (turn_sign_ != 0.0 &&
      (std::abs(steer) < 0.5 * kTurnInPlaceRad || state.now_us >= turn_until_us_)) {
    turn_sign_ = 0.0;  // facing the free heading (or turned for too long): drive on
  }
  if (turn_sign_ != 0.0 || std::abs(steer) > kTurnInPlaceRad || ahead < 0.1) {
    if (turn_sign_ == 0.0) {
      // A turn in place keeps its direction until it faces the heading (a full turn at most).
      turn_sign_ = steer >= 0.0 ? 1.0 : -1.0;
      turn_reversed_ = false;
      turn_until_us_ =
          state.now_us + static_cast<std::int64_t>((2.0 * kPi / lim.max_rot_rad_s + 1.0) * 1e6);
    }
    // The long way round, once a turn: turning brings other returns into the swing's sectors,
    // and a turn reversed each time its side closed would rock in place between two obstacles
    // (the power world's doorway jamb and the wall beside it, 17 Dec: 60 s until the timeout).
    // Reversed once and blocked again, it gets out of the spot below instead.
    if (!turn_reversed_ && SwingBlocked(state, turn_sign_) && !SwingBlocked(state, -turn_sign_)) {
      turn_sign_ = -turn_sign_;
      turn_reversed_ = true;
    }
    if (SwingBlocked(state, turn_sign_)) {
      // No room to swing either way (a flank against a wall): arc forward away from the nearer
      // side when there is room ahead, else reverse straight out, else wait for the progress
      // watch.
      const double left = std::sqrt(around_.left2);
      const double right = std::sqrt(around_.right2);
      const bool rear_free = !state.Has(core::DataSource::kSonar) ||
                             RearGapM(state, RangeSensor::kSonar, 0.05, 0.5) > 0.2;
      if (ahead > 0.3) {
        action->SetVelocity(0.2);
        action->SetRotationVelocity(left < right ? -0.3 : 0.3);
      } else {
        action->SetVelocity(rear_free ? -0.15 : 0.0);
        action->SetRotationVelocity(0.0);
      }
      return config_.vote;
    }
    action->SetVelocity(0.0);
    action->SetRotationVelocity(turn_sign_ * lim.max_rot_rad_s);
    return config_.vote;
  }
  // Keep to the middle between close side returns (narrow passages).
  const double left = std::sqrt(around_.left2);
  const double right = std::sqrt(around_.right2);
  double centre = 0.0;
  if (left < 1.0 && right < 1.0) {
    centre = 1.5 * (left - right);
  } else if (left < 0.45) {
    centre = -1.5 * (0.45 - left);
  } else if (right < 0.45) {
    centre = 1.5 * (0.45 - right);
  }
  const double w =
      Clamp(1.5 * steer + Clamp(centre, -0.4, 0.4), -lim.max_rot_rad_s, lim.max_rot_rad_s);
  const double slow = Clamp(ahead / 1.2, 0.15, 1.0);
  action->SetVelocity(lim.max_speed_m_s * slow * (1.0 - 0.6 * std::abs(w) / lim.max_rot_rad_s));
  action->SetRotationVelocity(w);
  return config_.vote;
}

core::ConfigureResult Wander::DoConfigure(const core::Params& params) noexcept {
  double seed = 1.0;
  avoid_m_ = 1.0;
  stop_m_ = 0.3;
  vote_ = 1.0;
  limits_ = SpeedLimits{0.3, 0.6};
  if (!ReadNumber(params, "seed", 0.0, 4294967295.0, &seed))
    return ConfigureResult::Bad("seed: a number in [0, 2^32)");
  if (!ReadNumber(params, "avoid_m", 0.2, 4.0, &avoid_m_))
    return ConfigureResult::Bad("avoid_m: a number in [0.2, 4] m");
  if (!ReadNumber(params, "stop_m", 0.05, avoid_m_, &stop_m_))
    return ConfigureResult::Bad("stop_m: a number in [0.05, avoid_m] m");
  if (!ReadNumber(params, "vote", 0.0, 100.0, &vote_))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  if (const char* why = ReadSpeedLimits(params, &limits_)) return ConfigureResult::Bad(why);
  seed_ = 0x9E3779B97F4A7C15ULL ^ static_cast<std::uint64_t>(seed);
  DoReset();
  return ConfigureResult::Ok();
}

void Wander::DoReset() noexcept {
  rng_ = seed_ == 0 ? 1 : seed_;
  wander_rate_ = 0.0;
  next_change_us_ = 0;
  escape_sign_ = 0.0;
}

double Wander::NextUniform() noexcept {
  rng_ ^= rng_ << 13U;
  rng_ ^= rng_ >> 7U;
  rng_ ^= rng_ << 17U;
  return static_cast<double>(rng_ >> 11U) * (1.0 / 9007199254740992.0);
}

double Wander::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kSonar)) return 0.0;
  if (state.now_us >= next_change_us_) {
    wander_rate_ = (NextUniform() * 2.0 - 1.0) * 0.5 * limits_.max_rot_rad_s;
    next_change_us_ = state.now_us + static_cast<std::int64_t>((2.0 + 3.0 * NextUniform()) * 1e6);
  }
  const double gap = PathGapM(state, RangeSensor::kSonar, 0.15, avoid_m_);
  if (gap < avoid_m_) {
    if (escape_sign_ == 0.0) {
      const double left = SectorMinRangeM(state, RangeSensor::kSonar, 0.0, 1.75);
      const double right = SectorMinRangeM(state, RangeSensor::kSonar, -1.75, 0.0);
      escape_sign_ = right > left ? -1.0 : 1.0;
    }
    const double frac = Clamp((gap - stop_m_) / (avoid_m_ - stop_m_), 0.0, 1.0);
    action->SetVelocity(limits_.max_speed_m_s * frac);
    action->SetRotationVelocity(escape_sign_ * limits_.max_rot_rad_s * (1.0 - 0.5 * frac));
    return vote_;
  }
  escape_sign_ = 0.0;
  action->SetVelocity(limits_.max_speed_m_s);
  action->SetRotationVelocity(wander_rate_);
  return vote_;
}

}  // namespace dbhg::behaviors
