#include "behaviors/vfh.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "behaviors/motion.h"
#include "behaviors/predicates.h"

namespace dbhg::behaviors {

using core::ConfigureResult;

namespace {
constexpr double kSectorRad = 2.0 * kPi / Vfh::kSectors;
constexpr int kHimmHit = 3;
constexpr int kHimmMax = 15;
constexpr int kRecentreSlack = 8;  // cells the robot may wander from the grid centre
constexpr double kDirectGoalM =
    1.0;  // within this of the goal, a free goal sector is steered exactly

int Wrap(int k) noexcept {
  k %= Vfh::kSectors;
  return k < 0 ? k + Vfh::kSectors : k;
}
int SectorOf(double angle_rad) noexcept {
  double a = std::fmod(angle_rad, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return Wrap(static_cast<int>(a / kSectorRad));
}
double SectorCentre(double k) noexcept { return WrapAngle((k + 0.5) * kSectorRad); }
// Shortest signed sector distance from a to b.
int SectorDelta(int a, int b) noexcept {
  int d = Wrap(b - a);
  return d > Vfh::kSectors / 2 ? d - Vfh::kSectors : d;
}
}  // namespace

core::ConfigureResult Vfh::DoConfigure(const core::Params& params) noexcept {
  Config c;
  if (!ReadRequired(params, "x", -1e6, 1e6, &c.x_m))
    return ConfigureResult::Missing("x: goal x [m], a number");
  if (!ReadRequired(params, "y", -1e6, 1e6, &c.y_m))
    return ConfigureResult::Missing("y: goal y [m], a number");
  c.tolerance_m = kDefaultXyToleranceM;
  if (params.Find("theta") != nullptr) {
    if (!ReadRequired(params, "theta", -100.0, 100.0, &c.theta_rad)) {
      return ConfigureResult::Bad("theta: goal heading [rad], a number in [-100, 100] (optional)");
    }
    c.has_theta = true;
  }
  c.tolerance_rad = kDefaultThetaToleranceRad;
  if (!ReadNumber(params, "tolerance_rad", 0.005, 3.14, &c.tolerance_rad)) {
    return ConfigureResult::Bad("tolerance_rad: a number in [0.005, 3.14] rad");
  }
  double window = c.window_cells;
  double l = c.smoothing_l;
  double s_max = c.s_max;
  if (!ReadNumber(params, "tolerance_m", 0.01, 5.0, &c.tolerance_m))
    return ConfigureResult::Bad("tolerance_m: a number in [0.01, 5] m");
  if (!ReadNumber(params, "cell_m", 0.02, 0.5, &c.cell_m))
    return ConfigureResult::Bad("cell_m: a number in [0.02, 0.5] m");
  if (!ReadNumber(params, "window_cells", 5.0, kGridCells - 2.0 * kRecentreSlack - 1.0, &window)) {
    return ConfigureResult::Bad("window_cells: an odd number in [5, 47]");
  }
  if (!ReadNumber(params, "smoothing_l", 0.0, 10.0, &l))
    return ConfigureResult::Bad("smoothing_l: a number in [0, 10]");
  if (!ReadNumber(params, "s_max", 2.0, 36.0, &s_max))
    return ConfigureResult::Bad("s_max: a number in [2, 36] sectors");
  if (!ReadNumber(params, "threshold", 1.0, 1e6, &c.threshold))
    return ConfigureResult::Bad("threshold: a number in [1, 1e6]");
  if (!ReadNumber(params, "h_m", c.threshold, 1e7, &c.h_m))
    return ConfigureResult::Bad("h_m: a number in [threshold, 1e7]");
  if (!ReadNumber(params, "safety_m", 0.0, 1.0, &c.safety_m))
    return ConfigureResult::Bad("safety_m: a number in [0, 1] m");
  if (!ReadNumber(params, "turn_first_rad", 0.1, 3.14, &c.turn_first_rad)) {
    return ConfigureResult::Bad("turn_first_rad: a number in [0.1, 3.14] rad");
  }
  if (!ReadNumber(params, "vote", 0.0, 100.0, &c.vote))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  if (const char* why = ReadSpeedLimits(params, &c.limits)) return ConfigureResult::Bad(why);
  if (const char* why = ApplyLead(params, &c.x_m, &c.y_m)) return ConfigureResult::Bad(why);
  c.window_cells = static_cast<int>(window) | 1;
  c.smoothing_l = static_cast<int>(l);
  c.s_max = static_cast<int>(s_max);
  config_ = c;
  DoReset();
  return ConfigureResult::Ok();
}

void Vfh::DoReset() noexcept {
  grid_.fill(0);
  origin_set_ = false;
  last_scan_us_ = core::kNever;
  polar_.fill(0.0);
  smoothed_.fill(0.0);
  steer_rad_ = 0.0;
}

void Vfh::Recentre(double x_m, double y_m) noexcept {
  const double half = 0.5 * kGridCells * config_.cell_m;
  if (!origin_set_) {
    origin_x_m_ = x_m - half;
    origin_y_m_ = y_m - half;
    origin_set_ = true;
    return;
  }
  const int ri = static_cast<int>(std::floor((x_m - origin_x_m_) / config_.cell_m));
  const int rj = static_cast<int>(std::floor((y_m - origin_y_m_) / config_.cell_m));
  const int sx = std::abs(ri - kGridCells / 2) > kRecentreSlack ? ri - kGridCells / 2 : 0;
  const int sy = std::abs(rj - kGridCells / 2) > kRecentreSlack ? rj - kGridCells / 2 : 0;
  if (sx == 0 && sy == 0) return;
  // In place: new(i, j) = old(i + sx, j + sy), iterating away from the cells still to be read.
  for (int jj = 0; jj < kGridCells; ++jj) {
    const int j = sy >= 0 ? jj : kGridCells - 1 - jj;
    for (int ii = 0; ii < kGridCells; ++ii) {
      const int i = sx >= 0 ? ii : kGridCells - 1 - ii;
      const int oi = i + sx;
      const int oj = j + sy;
      const bool inside = oi >= 0 && oi < kGridCells && oj >= 0 && oj < kGridCells;
      grid_[CellIndex(i, j)] = inside ? grid_[CellIndex(oi, oj)] : std::uint8_t{0};
    }
  }
  origin_x_m_ += sx * config_.cell_m;
  origin_y_m_ += sy * config_.cell_m;
}

void Vfh::UpdateGrid(const core::State& state) noexcept {
  const core::LaserData& l = state.laser;
  if (l.stamp_us == last_scan_us_) return;  // HIMM counts each scan once
  last_scan_us_ = l.stamp_us;
  const core::Pose2& pose = state.odometry.pose;
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  const double mx =
      pose.x_m + c * static_cast<double>(l.mount_x_m) - s * static_cast<double>(l.mount_y_m);
  const double my =
      pose.y_m + s * static_cast<double>(l.mount_x_m) + c * static_cast<double>(l.mount_y_m);
  const int ray_limit_cells = config_.window_cells / 2 + 2;  // whole cells: the window's half
  const double ray_limit_m = ray_limit_cells * config_.cell_m;
  const double max_m = static_cast<double>(l.range_max_m) - 1e-3;
  const int beams = std::min(l.count, core::LaserData::kCapacity);
  auto cell_of = [&](double x, double y) {
    const int i = static_cast<int>(std::floor((x - origin_x_m_) / config_.cell_m));
    const int j = static_cast<int>(std::floor((y - origin_y_m_) / config_.cell_m));
    return (i < 0 || i >= kGridCells || j < 0 || j >= kGridCells) ? -1 : CellIndex(i, j);
  };
  // HIMM is built for one reading per cell and scan; a 0.5 deg laser puts several returns in
  // one 10 cm cell, so each cell is incremented (or decremented) at most once per scan.
  hit_.reset();
  touched_.reset();
  // World-frame direction of beam b: the scan's cos/sin tables (kept by the controller) rotated
  // by the robot's heading, so no trigonometry per beam; computed when the tables are stale.
  auto direction = [&](int b, double* ca, double* sa) {
    double cb = 0.0;
    double sb = 0.0;
    l.Direction(b, &cb, &sb);
    *ca = c * cb - s * sb;
    *sa = s * cb + c * sb;
  };
  for (int b = 0; b < beams; ++b) {
    const double r = static_cast<double>(l.range_m[b]);
    if (!(r > 0.0) || r >= max_m) continue;
    double ca = 0.0;
    double sa = 0.0;
    direction(b, &ca, &sa);
    const int cell = cell_of(mx + r * ca, my + r * sa);
    if (cell >= 0) hit_.set(static_cast<std::size_t>(cell));
  }
  for (int b = 0; b < beams; ++b) {
    const double r = static_cast<double>(l.range_m[b]);
    if (!(r > 0.0)) continue;
    double ca = 0.0;
    double sa = 0.0;
    direction(b, &ca, &sa);
    const int steps = static_cast<int>(std::min(std::min(r, max_m), ray_limit_m) / config_.cell_m);
    for (int k = 0; k < steps; ++k) {
      const double d = k * config_.cell_m;
      const int cell = cell_of(mx + d * ca, my + d * sa);
      if (cell < 0) continue;
      const auto bit = static_cast<std::size_t>(cell);
      if (hit_.test(bit) || touched_.test(bit)) continue;
      touched_.set(bit);
      if (grid_[bit] > 0) --grid_[bit];
    }
  }
  for (std::size_t cell = 0; cell < grid_.size(); ++cell) {
    if (hit_.test(cell))
      grid_[cell] = static_cast<std::uint8_t>(std::min(kHimmMax, grid_[cell] + kHimmHit));
  }
}

void Vfh::BuildHistogram(double x_m, double y_m) noexcept {
  polar_.fill(0.0);
  const int half = config_.window_cells / 2;
  const double radius_m = (half + 0.5) * config_.cell_m;
  const double a = radius_m;  // b = 1, a - b d_max = 0
  const double enlarge_m = kHalfWidthM + config_.safety_m;
  const int ri = static_cast<int>(std::floor((x_m - origin_x_m_) / config_.cell_m));
  const int rj = static_cast<int>(std::floor((y_m - origin_y_m_) / config_.cell_m));
  for (int j = rj - half; j <= rj + half; ++j) {
    if (j < 0 || j >= kGridCells) continue;
    for (int i = ri - half; i <= ri + half; ++i) {
      if (i < 0 || i >= kGridCells) continue;
      const double cv = grid_[CellIndex(i, j)];
      if (cv <= 0.0) continue;
      const double dx = origin_x_m_ + (i + 0.5) * config_.cell_m - x_m;
      const double dy = origin_y_m_ + (j + 0.5) * config_.cell_m - y_m;
      const double d = std::hypot(dx, dy);
      if (d > radius_m || d < 1e-6) continue;
      const double m = cv * cv * (a - d);
      const double beta = std::atan2(dy, dx);
      const double gamma = enlarge_m >= d ? kPi / 2.0 : std::asin(enlarge_m / d);
      const int k_lo = static_cast<int>(std::floor((beta - gamma) / kSectorRad));
      const int k_hi = static_cast<int>(std::floor((beta + gamma) / kSectorRad));
      for (int k = k_lo; k <= k_hi; ++k) polar_[Wrap(k)] += m;
    }
  }
  const int l = config_.smoothing_l;
  for (int k = 0; k < kSectors; ++k) {
    double sum = 0.0;
    for (int i = -l; i <= l; ++i) sum += (l + 1 - std::abs(i)) * polar_[Wrap(k + i)];
    smoothed_[k] = sum / (2 * l + 1);
  }
}

bool Vfh::SelectDirection(double target_rad, double* steer_rad) const noexcept {
  const int k_t = SectorOf(target_rad);
  int first_blocked = -1;
  for (int k = 0; k < kSectors; ++k) {
    if (smoothed_[k] >= config_.threshold) {
      first_blocked = k;
      break;
    }
  }
  if (first_blocked < 0) {
    *steer_rad = target_rad;  // no obstacle in the window
    return true;
  }
  bool found = false;
  double best_dir = 0.0;
  int best_cost = kSectors + 1;
  // Walk once round the circle from a blocked sector, collecting valleys [start, start+len).
  int k = 1;
  while (k <= kSectors) {
    const int s = Wrap(first_blocked + k);
    if (smoothed_[s] >= config_.threshold) {
      ++k;
      continue;
    }
    int len = 0;
    while (k + len <= kSectors && smoothed_[Wrap(first_blocked + k + len)] < config_.threshold)
      ++len;
    const int start = s;
    const int end = start + len - 1;  // unwrapped
    const int s_max = config_.s_max;
    const int into = Wrap(k_t - start);  // position of the target inside the valley if < len
    double dir = 0.0;
    if (len <= s_max) {
      dir = 0.5 * (start + end);  // narrow valley: its middle
    } else if (into < len) {
      const int margin = std::min(into, len - 1 - into);
      dir = margin >= s_max / 2 ? start + into
                                : (into < len - 1 - into ? start + s_max / 2 : end - s_max / 2);
    } else {
      dir = std::abs(SectorDelta(k_t, start)) <= std::abs(SectorDelta(k_t, Wrap(end)))
                ? start + s_max / 2
                : end - s_max / 2;
    }
    const int cost = std::abs(SectorDelta(k_t, Wrap(static_cast<int>(std::floor(dir)))));
    if (cost < best_cost) {
      best_cost = cost;
      // An unobstructed target direction inside a wide valley is steered exactly.
      best_dir =
          (len > s_max && into < len && dir == start + into) ? target_rad : SectorCentre(dir);
      found = true;
    }
    k += len;
  }
  *steer_rad = best_dir;
  return found;
}

double Vfh::DoTick(const core::State& state, core::Action* action) noexcept {
  action->SetVelocity(0.0);
  action->SetRotationVelocity(0.0);
  if (!state.Has(core::DataSource::kOdometry) || !state.Has(core::DataSource::kLaser))
    return config_.vote;
  const core::Pose2& pose = state.odometry.pose;
  const double dx = config_.x_m - pose.x_m;
  const double dy = config_.y_m - pose.y_m;
  Recentre(pose.x_m, pose.y_m);
  UpdateGrid(state);
  BuildHistogram(pose.x_m, pose.y_m);
  const SpeedLimits& lim = config_.limits;
  if (std::hypot(dx, dy) <= config_.tolerance_m) {
    // At the goal: turn in place to the task's heading when it gives one (as GoToXYT), else stop.
    if (config_.has_theta) {
      const double err = WrapAngle(config_.theta_rad - pose.theta_rad);
      if (std::abs(err) > config_.tolerance_rad)
        action->SetRotationVelocity(TurnRate(err, 1.5, lim.max_rot_rad_s));
    }
    return config_.vote;
  }
  const double target = std::atan2(dy, dx);
  // Close to the goal with its own sector free, steer straight at it: the valley's middle can lie
  // beside a goal this near, and steering there makes the robot circle it (seen in the hallway).
  const bool goal_in_reach =
      std::hypot(dx, dy) < kDirectGoalM && smoothed_[SectorOf(target)] < config_.threshold;
  if (goal_in_reach) {
    steer_rad_ = target;
  } else if (!SelectDirection(target, &steer_rad_)) {
    // Trapped: every sector blocked. Turn in place towards the target to look for a valley.
    action->SetRotationVelocity(
        std::copysign(0.5 * lim.max_rot_rad_s, WrapAngle(target - pose.theta_rad)));
    return config_.vote;
  }
  const double err = WrapAngle(steer_rad_ - pose.theta_rad);
  const double w = TurnRate(err, 1.5, lim.max_rot_rad_s);
  if (std::abs(err) > config_.turn_first_rad) {
    action->SetRotationVelocity(w);
    return config_.vote;
  }
  const double h_c = std::min(smoothed_[SectorOf(pose.theta_rad)], config_.h_m);
  const double dist = std::hypot(dx, dy);
  double v =
      lim.max_speed_m_s * (1.0 - h_c / config_.h_m) * (1.0 - 0.6 * std::abs(w) / lim.max_rot_rad_s);
  v = std::min(v, lim.max_speed_m_s * std::min(1.0, dist / 0.8));
  action->SetVelocity(std::max(v, 0.05));
  action->SetRotationVelocity(std::abs(err) < 0.02 ? 0.0 : w);
  return config_.vote;
}

}  // namespace dbhg::behaviors
