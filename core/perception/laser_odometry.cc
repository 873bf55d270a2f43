#include "core/perception/laser_odometry.h"

#include <algorithm>
#include <cmath>

#include "core/perception/scan_math.h"

namespace dbhg::perception {
namespace {

using detail::kPi;
using detail::Solve3;
using detail::ValidRange;
using detail::Wrap;

// atan2 to within 2e-5 rad (a minimax polynomial for atan on [0, 1], then the octant): the
// projection into the keyframe's beams needs a beam index (0.5 deg apart), not libm's last bit,
// and std::atan2 was most of a match's time.
double FastAtan2(double y, double x) noexcept {
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  const double hi = ax > ay ? ax : ay;
  if (hi == 0.0) return 0.0;
  const double t = (ax > ay ? ay : ax) / hi;
  const double t2 = t * t;
  double a =
      t * (0.9998660 + t2 * (-0.3302995 + t2 * (0.1801410 + t2 * (-0.0851330 + t2 * 0.0208351))));
  if (ay > ax) a = 0.5 * kPi - a;
  if (x < 0.0) a = kPi - a;
  return y < 0.0 ? -a : a;
}

}  // namespace

void LaserOdometry::Reset() noexcept {
  correction_ = core::Pose2{};
  map_.Clear();
  walls_.Reset();
  have_odometry_ = false;
  last_step_ = core::Pose2{};
  have_keyframe_ = false;
  last_scan_us_ = -1;
}

core::Pose2 LaserOdometry::Correct(const core::Pose2& odometry) noexcept {
  if (have_odometry_) {
    core::Pose2 step = Compose(Invert(odometry_), odometry);
    if (config_.max_odometry_step_m > 0.0 &&
        std::hypot(step.x_m, step.y_m) > config_.max_odometry_step_m) {
      // No wheel moves the robot this far between two odometry messages: a glitch (a slip
      // counted wrong, an encoder fault). This message's own motion is unknown, so the
      // estimate goes on by the step before it (the robot keeps its speed for 100 ms): the
      // correction takes up the rest, the jump J, and so does the keyframe's odometry (the next
      // match's guess is then the motion since the keyframe without the jump).
      const core::Pose2 jump = Compose(odometry, Invert(Compose(odometry_, last_step_)));
      correction_ = Compose(correction_, Invert(jump));
      keyframe_odometry_ = Compose(jump, keyframe_odometry_);
      ++odometry_jumps_;
      step = last_step_;
    }
    last_step_ = step;
    // While the laser is quiet the walls' kappa turns the estimate with every step driven,
    // about the estimate's position (so that the position integrates the corrected heading).
    const double turn = walls_.OnOdometry(step.x_m, step.theta_rad);
    if (turn != 0.0) {
      core::Pose2 e = Compose(correction_, odometry);
      e.theta_rad = Wrap(e.theta_rad + turn);
      correction_ = Compose(e, Invert(odometry));
    }
  }
  odometry_ = odometry;
  have_odometry_ = true;
  return Compose(correction_, odometry);
}

core::Pose2 LaserOdometry::estimate() const noexcept { return Compose(correction_, odometry_); }

void LaserOdometry::ToPoints(const core::LaserData& l, int stride, Scan* out) noexcept {
  out->count = 0;
  const int n = std::clamp(l.count, 0, core::LaserData::kCapacity);
  for (int i = 0; i < n; i += stride) {
    if (!ValidRange(l, i)) continue;
    const double r = static_cast<double>(l.range_m[static_cast<std::size_t>(i)]);
    double c = 0.0;
    double s = 0.0;
    l.Direction(i, &c, &s);
    out->x[static_cast<std::size_t>(out->count)] = static_cast<double>(l.mount_x_m) + r * c;
    out->y[static_cast<std::size_t>(out->count)] = static_cast<double>(l.mount_y_m) + r * s;
    ++out->count;
  }
}

void LaserOdometry::SetKeyframe(const core::LaserData& l, std::int64_t stamp_us) noexcept {
  const int n = std::clamp(l.count, 0, core::LaserData::kCapacity);
  key_count_ = n;
  key_angle_min_rad_ = l.angle_min_rad;
  key_increment_rad_ = l.angle_increment_rad;
  key_mount_x_m_ = static_cast<double>(l.mount_x_m);
  key_mount_y_m_ = static_cast<double>(l.mount_y_m);
  key_mount_yaw_rad_ = static_cast<double>(l.mount_yaw_rad);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    key_valid_[k] = false;
    if (!ValidRange(l, i)) continue;
    const double r = static_cast<double>(l.range_m[k]);
    double c = 0.0;
    double s = 0.0;
    l.Direction(i, &c, &s);
    key_x_[k] = key_mount_x_m_ + r * c;
    key_y_[k] = key_mount_y_m_ + r * s;
    key_valid_[k] = true;
  }
  // A normal where both neighbours lie on the same surface (close to the point); else the point
  // is not used as a pair.
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!key_valid_[k]) continue;
    const int a = i - 1;
    const int b = i + 1;
    bool ok = a >= 0 && b < n && key_valid_[static_cast<std::size_t>(a)] &&
              key_valid_[static_cast<std::size_t>(b)];
    if (ok) {
      const double dx = key_x_[static_cast<std::size_t>(b)] - key_x_[static_cast<std::size_t>(a)];
      const double dy = key_y_[static_cast<std::size_t>(b)] - key_y_[static_cast<std::size_t>(a)];
      const double len = std::sqrt(dx * dx + dy * dy);
      const double r = std::hypot(key_x_[k] - key_mount_x_m_, key_y_[k] - key_mount_y_m_);
      // Neighbours further apart than a steep grazing surface would put them: an edge.
      ok = len > 1e-4 && len < 0.05 + 8.0 * r * std::abs(static_cast<double>(key_increment_rad_));
      if (ok) {
        key_nx_[k] = -dy / len;
        key_ny_[k] = dx / len;
      }
    }
    if (!ok) {
      key_nx_[k] = 0.0;
      key_ny_[k] = 0.0;
    }
  }
  keyframe_odometry_ = odometry_;
  keyframe_estimate_ = Compose(correction_, odometry_);
  keyframe_us_ = stamp_us;
  have_keyframe_ = true;
}

bool LaserOdometry::Match(const core::Pose2& guess, core::Pose2* result) noexcept {
  double x = guess.x_m;
  double y = guess.y_m;
  double th = guess.theta_rad;
  const double w = config_.prior_weight;
  const double max_pair2 = config_.max_pair_m * config_.max_pair_m;
  const double inc = static_cast<double>(key_increment_rad_);
  if (!(std::abs(inc) > 0.0) || scan_.count == 0) return false;
  int pairs = 0;
  double sum_e2 = 0.0;
  constexpr int kIterations = 15;
  constexpr int kWindow = 3;  // keyframe beams either side of the projection
  for (int it = 0; it < kIterations; ++it) {
    const double c = std::cos(th);
    const double s = std::sin(th);
    double h[3][3];
    double g[3];
    detail::BeginNormalEquations(w, x, y, th, guess, h, g);
    pairs = 0;
    sum_e2 = 0.0;
    for (int i = 0; i < scan_.count; ++i) {
      const double qx = scan_.x[static_cast<std::size_t>(i)];
      const double qy = scan_.y[static_cast<std::size_t>(i)];
      const double px = x + c * qx - s * qy;  // in the keyframe's frame
      const double py = y + s * qx + c * qy;
      const double bearing =
          FastAtan2(py - key_mount_y_m_, px - key_mount_x_m_) - key_mount_yaw_rad_;
      const int centre = static_cast<int>(
          std::lround(Wrap(bearing - static_cast<double>(key_angle_min_rad_)) / inc));
      int best = -1;
      double best2 = max_pair2;
      for (int j = std::max(0, centre - kWindow); j <= std::min(key_count_ - 1, centre + kWindow);
           ++j) {
        const auto k = static_cast<std::size_t>(j);
        if (!key_valid_[k] || (key_nx_[k] == 0.0 && key_ny_[k] == 0.0)) continue;
        const double dx = px - key_x_[k];
        const double dy = py - key_y_[k];
        const double d2 = dx * dx + dy * dy;
        if (d2 < best2) {
          best2 = d2;
          best = j;
        }
      }
      if (best < 0) continue;
      const auto k = static_cast<std::size_t>(best);
      const double nx = key_nx_[k];
      const double ny = key_ny_[k];
      const double e = nx * (px - key_x_[k]) + ny * (py - key_y_[k]);
      // d(p)/d(theta) = (-(py - y), px - x).
      const double jt = nx * -(py - y) + ny * (px - x);
      const double jac[3] = {nx, ny, jt};
      detail::AddResidual(jac, e, h, g);
      ++pairs;
      sum_e2 += e * e;
    }
    double rhs[3] = {-g[0], -g[1], -g[2]};
    double step[3] = {0.0, 0.0, 0.0};
    if (!Solve3(h, rhs, step)) return false;
    x += step[0];
    y += step[1];
    th = Wrap(th + step[2]);
    if (std::abs(step[0]) + std::abs(step[1]) < 1e-5 && std::abs(step[2]) < 1e-5) break;
  }
  if (pairs < config_.min_pairs) return false;
  if (static_cast<double>(pairs) < config_.min_pair_fraction * scan_.count) return false;
  if (std::sqrt(sum_e2 / pairs) > config_.max_residual_m) return false;
  if (std::hypot(x - guess.x_m, y - guess.y_m) > config_.max_step_m) return false;
  if (std::abs(Wrap(th - guess.theta_rad)) > config_.max_step_rad) return false;
  *result = core::Pose2{x, y, th};
  return true;
}

bool LaserOdometry::LevelHeading(const core::LaserData& laser, const core::Pose2& relative,
                                 double gain) noexcept {
  if (!config_.walls.scan_heading || !walls_.config().enabled || !(gain > 0.0)) return false;
  // The scan's walls against the directions the laser saw: the heading does not drift while
  // scans match only each other or ground mapped from a pose already off.
  const core::Pose2 e = Compose(correction_, odometry_);
  double support = 0.0;
  const double err = walls_.ScanHeadingError(laser, e, &support);
  if (support < config_.walls.scan_min_support_m) return false;
  core::Pose2 fixed = e;
  fixed.theta_rad = Wrap(e.theta_rad - gain * err);
  correction_ = Compose(fixed, Invert(odometry_));
  keyframe_estimate_ = Compose(fixed, Invert(relative));
  ++scan_heading_corrections_;
  return true;
}

bool LaserOdometry::OnSonar(const core::SonarData& sonar, std::int64_t stamp_us) noexcept {
  if (!have_odometry_) return false;
  core::Pose2 e = estimate();
  const double turn = walls_.OnSonar(sonar, e, stamp_us);
  if (turn == 0.0) return false;
  // The estimate turns about its own position: correction' = estimate' * odometry^-1.
  e.theta_rad = Wrap(e.theta_rad + turn);
  correction_ = Compose(e, Invert(odometry_));
  return true;
}

bool LaserOdometry::OnScan(const core::LaserData& laser, std::int64_t stamp_us) noexcept {
  if (!config_.enabled || !have_odometry_) return false;
  const bool same_geometry = have_keyframe_ && laser.count == key_count_ &&
                             laser.angle_min_rad == key_angle_min_rad_ &&
                             laser.angle_increment_rad == key_increment_rad_;
  const bool fresh = last_scan_us_ >= 0 && stamp_us - last_scan_us_ <= config_.max_gap_us;
  last_scan_us_ = stamp_us;
  if (!same_geometry || !fresh) {
    // The first scan starts the map; after a gap (the laser off a while) the map is tried from
    // the odometry's estimate, and the keyframe starts again from wherever that leaves it.
    if (config_.scan_to_map) {
      const core::Pose2 estimate = Compose(correction_, odometry_);
      ScanMatch m;
      if (!map_.anchored()) {
        map_.Insert(laser, estimate);
        walls_.LearnFromScan(laser, estimate, stamp_us);
      } else if (map_.Match(laser, estimate, &m)) {
        ++map_matches_;
        correction_ = Compose(m.pose, Invert(odometry_));
        map_.Insert(laser, m.pose);
        walls_.LearnFromScan(laser, m.pose, stamp_us);
      }
    }
    SetKeyframe(laser, stamp_us);
    return false;
  }
  const core::Pose2 guess = Compose(Invert(keyframe_odometry_), odometry_);
  ToPoints(laser, std::max(1, config_.stride), &scan_);
  core::Pose2 relative;
  const bool ok = Match(guess, &relative);
  if (ok) {
    ++matches_;
    const core::Pose2 estimate = Compose(keyframe_estimate_, relative);
    correction_ = Compose(estimate, Invert(odometry_));
  } else {
    ++rejects_;
    relative = guess;
  }
  if (config_.scan_to_map) {
    // Against the map, from the estimate as the keyframe match (or the odometry) left it. The
    // keyframe's estimate moves with the result, so that the next keyframe match continues
    // from the map's pose rather than pulling back to its own.
    const core::Pose2 estimate = Compose(correction_, odometry_);
    ScanMatch m;
    if (map_.Match(laser, estimate, &m)) {
      ++map_matches_;
      correction_ = Compose(m.pose, Invert(odometry_));
      keyframe_estimate_ = Compose(m.pose, Invert(relative));
      map_.Insert(laser, m.pose);
      walls_.LearnFromScan(laser, m.pose, stamp_us);
    } else {
      ++map_rejects_;
      // Ground the map has not seen yet (too few points on it): the scan extends the map from
      // the keyframe match's pose, its heading first levelled by the walls (what is mapped
      // once stays as it was mapped). A scan that neither match accepted is not inserted.
      if (ok && m.points < config_.map.min_points) {
        LevelHeading(laser, relative, config_.walls.scan_gain);
        map_.Insert(laser, Compose(correction_, odometry_));
      }
    }
  }
  if (!ok || std::hypot(relative.x_m, relative.y_m) >= config_.keyframe_distance_m ||
      std::abs(relative.theta_rad) >= config_.keyframe_angle_rad) {
    SetKeyframe(laser, stamp_us);
  }
  return ok;
}

}  // namespace dbhg::perception
