#include "core/perception/wall_heading.h"

#include <algorithm>
#include <cmath>

#include "core/perception/scan_math.h"

namespace dbhg::perception {
namespace {

using detail::kPi;
using detail::ValidRange;

constexpr double kBinRad = kPi / WallHeading::kBins;

/// An angle folded to [0, pi): a line's direction.
double Fold(double a) noexcept {
  double f = std::fmod(a, kPi);
  if (f < 0.0) f += kPi;
  return f;
}
/// The difference of two line directions, in (-pi/2, pi/2].
double LineDifference(double a, double b) noexcept { return std::remainder(a - b, kPi); }

int BinOf(double folded) noexcept {
  const int b = static_cast<int>(folded / kBinRad);
  return std::clamp(b, 0, WallHeading::kBins - 1);
}
int Ring(int b) noexcept {
  return (b % WallHeading::kBins + WallHeading::kBins) % WallHeading::kBins;
}

}  // namespace

void WallHeading::Reset() noexcept {
  support_m_.fill(0.0F);
  weight_.fill(0.0);
  weighted_rad_.fill(0.0);
  last_scan_us_ = -1;
  quiet_ = false;
  segment_m_ = 0.0;
  segment_rad_ = 0.0;
  driven_m_ = 0.0;
  turned_rad_ = 0.0;
  sum_ss_ = 0.0;
  sum_es_ = 0.0;
  kappa_ = 0.0;
  learnt_count_ = 0;
  base_bound_rad_ = 0.0;
  ++segment_id_;
  ClearSides();
}

void WallHeading::AddToKappa(double distance_m, double error_rad) noexcept {
  sum_ss_ += distance_m * distance_m;
  sum_es_ += error_rad * distance_m;
  kappa_ = std::clamp(sum_es_ / (sum_ss_ + config_.kappa_prior_m2), -config_.max_kappa_rad_m,
                      config_.max_kappa_rad_m);
}

double WallHeading::HeadingBound() const noexcept {
  return base_bound_rad_ + config_.learn_rad_m * driven_m_ + config_.learn_rad_rad * turned_rad_;
}

double WallHeading::OnOdometry(double forward_m, double turn_rad) noexcept {
  if (!config_.enabled || !quiet_ || !std::isfinite(forward_m) || !std::isfinite(turn_rad))
    return 0.0;
  segment_m_ += forward_m;
  driven_m_ += std::abs(forward_m);
  turned_rad_ += std::abs(turn_rad);
  const double turn = -kappa_ * forward_m;
  segment_rad_ += turn;
  return turn;
}

void WallHeading::ClearSides() noexcept {
  for (Side& s : sides_) {
    s.count = 0;
    s.last_us = -1;
  }
}

int WallHeading::Stretches(const core::LaserData& l) noexcept {
  // Straight stretches: for each return i, the chord to the first return j at least kChordM
  // away, when the return half-way lies within kStraightM of it. Each chord weighs its length per
  // beam, so that a stretch adds about its own length.
  constexpr double kChordM = 0.4;
  constexpr double kMaxChordM = 1.0;
  constexpr double kStraightM = 0.03;
  constexpr int kMaxBeams = 40;
  const int n = std::clamp(l.count, 0, core::LaserData::kCapacity);
  auto point = [&l](int i, double* x, double* y) {
    const double r = static_cast<double>(l.range_m[static_cast<std::size_t>(i)]);
    double c = 0.0;
    double s = 0.0;
    l.Direction(i, &c, &s);
    *x = static_cast<double>(l.mount_x_m) + r * c;
    *y = static_cast<double>(l.mount_y_m) + r * s;
  };
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (!ValidRange(l, i)) continue;
    double xi = 0.0;
    double yi = 0.0;
    point(i, &xi, &yi);
    int j = i + 2;
    double xj = 0.0;
    double yj = 0.0;
    bool found = false;
    for (; j < n && j - i <= kMaxBeams; ++j) {
      if (!ValidRange(l, j)) break;  // a gap ends the stretch
      point(j, &xj, &yj);
      if (std::hypot(xj - xi, yj - yi) >= kChordM) {
        found = true;
        break;
      }
    }
    if (!found) continue;
    const double dx = xj - xi;
    const double dy = yj - yi;
    const double len = std::hypot(dx, dy);
    if (len > kMaxChordM) continue;  // an edge between two surfaces
    const int m = (i + j) / 2;
    if (!ValidRange(l, m)) continue;
    double xm = 0.0;
    double ym = 0.0;
    point(m, &xm, &ym);
    if (std::abs(dx * (ym - yi) - dy * (xm - xi)) / len > kStraightM) continue;
    stretch_rad_[static_cast<std::size_t>(count)] = std::atan2(dy, dx);
    stretch_w_[static_cast<std::size_t>(count)] = len / static_cast<double>(j - i);
    ++count;
  }
  return count;
}

void WallHeading::LearnFromScan(const core::LaserData& l, const core::Pose2& pose,
                                std::int64_t stamp_us) noexcept {
  if (!config_.enabled) return;
  last_scan_us_ = stamp_us;
  scan_m_.fill(0.0F);
  const int count = Stretches(l);
  for (int k = 0; k < count; ++k) {
    const double dir = Fold(stretch_rad_[static_cast<std::size_t>(k)] + pose.theta_rad);
    const int b = BinOf(dir);
    const double w = stretch_w_[static_cast<std::size_t>(k)];
    scan_m_[static_cast<std::size_t>(b)] += static_cast<float>(w);
    weight_[static_cast<std::size_t>(b)] += w;
    weighted_rad_[static_cast<std::size_t>(b)] += w * (dir - (b + 0.5) * kBinRad);
  }
  for (int b = 0; b < kBins; ++b) {
    float s = 0.0F;
    for (int k = -2; k <= 2; ++k) s += scan_m_[static_cast<std::size_t>(Ring(b + k))];
    support_m_[static_cast<std::size_t>(b)] = std::max(support_m_[static_cast<std::size_t>(b)], s);
  }
}

double WallHeading::ScanHeadingError(const core::LaserData& l, const core::Pose2& pose,
                                     double* support_m) noexcept {
  *support_m = 0.0;
  if (!config_.enabled) return 0.0;
  const int count = Stretches(l);
  // Each stretch near one known direction (and no second within twice the bound) says the
  // heading is off by its difference from it. Chords that cut a corner or run along a box's
  // short face say something else a few degrees away, so the error is the weighted median of
  // the differences, refined as the weighted mean of those within scan_inlier_rad of it; the
  // support is the length of those inliers. A chord 0.4 m long is good to a degree or two (the
  // ranges' noise): chords are taken up to the inlier window beyond the bound, so that those of
  // an error near the bound are not cut off on one side only.
  const double bound = config_.scan_max_error_rad + config_.scan_inlier_rad;
  const int peaks = KnownPeaks(&peaks_);
  int m = 0;
  double total = 0.0;
  for (int k = 0; k < count; ++k) {
    const double dir = Fold(stretch_rad_[static_cast<std::size_t>(k)] + pose.theta_rad);
    double known = 0.0;
    double diff = 0.0;
    if (NearestPeak(peaks_, peaks, dir, 2.0 * bound, &known, &diff) != 1 || diff > bound) continue;
    const auto j = static_cast<std::size_t>(m++);
    error_rad_[j] = LineDifference(dir, known);
    error_w_[j] = stretch_w_[static_cast<std::size_t>(k)];
    total += error_w_[j];
  }
  if (m == 0 || !(total > 0.0)) return 0.0;
  // Weighted median: the stretches' indexes sorted by error (in place, at most a few hundred).
  for (int i = 0; i < m; ++i) order_[static_cast<std::size_t>(i)] = i;
  std::sort(order_.begin(), order_.begin() + m, [this](int x, int y) {
    return error_rad_[static_cast<std::size_t>(x)] < error_rad_[static_cast<std::size_t>(y)];
  });
  double acc = 0.0;
  double median = 0.0;
  for (int i = 0; i < m; ++i) {
    const auto j = static_cast<std::size_t>(order_[static_cast<std::size_t>(i)]);
    acc += error_w_[j];
    if (acc >= 0.5 * total) {
      median = error_rad_[j];
      break;
    }
  }
  double sw = 0.0;
  double swe = 0.0;
  for (int i = 0; i < m; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (std::abs(error_rad_[j] - median) > config_.scan_inlier_rad) continue;
    sw += error_w_[j];
    swe += error_w_[j] * error_rad_[j];
  }
  if (!(sw > 0.0) || std::abs(median) > config_.scan_max_error_rad) return 0.0;
  *support_m = sw;
  return swe / sw;
}

int WallHeading::KnownPeaks(std::array<double, kBins>* out) const noexcept {
  int count = 0;
  for (int b = 0; b < kBins; ++b) {
    const float s = support_m_[static_cast<std::size_t>(b)];
    if (static_cast<double>(s) < config_.min_support_m) continue;
    bool peak = true;
    for (int k = -2; k <= 2 && peak; ++k) {
      if (k == 0) continue;
      const float o = support_m_[static_cast<std::size_t>(Ring(b + k))];
      peak = k < 0 ? o < s : o <= s;
    }
    if (!peak) continue;
    // The mean direction over the peak's five bins.
    double sw = 0.0;
    double swa = 0.0;
    const double centre = (b + 0.5) * kBinRad;
    for (int k = -2; k <= 2; ++k) {
      const auto r = static_cast<std::size_t>(Ring(b + k));
      sw += weight_[r];
      swa += weighted_rad_[r] + weight_[r] * (centre + k * kBinRad);
    }
    if (!(sw > 0.0)) continue;
    (*out)[static_cast<std::size_t>(count++)] = Fold(swa / sw);
  }
  return count;
}

int WallHeading::NearestPeak(const std::array<double, kBins>& peaks, int count,
                             double direction_rad, double max_rad, double* nearest_rad,
                             double* nearest_diff) noexcept {
  const double d = Fold(direction_rad);
  *nearest_diff = kPi;
  *nearest_rad = 0.0;
  int within = 0;
  for (int i = 0; i < count; ++i) {
    const double dir = peaks[static_cast<std::size_t>(i)];
    const double diff = std::abs(LineDifference(d, dir));
    if (diff < max_rad) ++within;
    if (diff < *nearest_diff) {
      *nearest_diff = diff;
      *nearest_rad = dir;
    }
  }
  return within;
}

int WallHeading::LaserKnown(double direction_rad, double max_rad, double* nearest_rad,
                            double* nearest_diff) const noexcept {
  std::array<double, kBins> peaks{};
  const int count = KnownPeaks(&peaks);
  return NearestPeak(peaks, count, direction_rad, max_rad, nearest_rad, nearest_diff);
}

bool WallHeading::NearestKnown(double direction_rad, double max_rad, double* known_rad,
                               int* learnt) const noexcept {
  double best_dir = 0.0;
  double best = kPi;
  int best_learnt = -1;
  int within = LaserKnown(direction_rad, 2.0 * max_rad, &best_dir, &best);  // within 2 max_rad
  for (int i = 0; i < learnt_count_; ++i) {
    const double l = learnt_[static_cast<std::size_t>(i)].rad;
    double laser_dir = 0.0;
    double laser_diff = 0.0;
    // A direction learnt from the sonar gives way to one the laser saw near it (since).
    if (LaserKnown(l, 2.0 * max_rad, &laser_dir, &laser_diff) > 0) continue;
    const double diff = std::abs(LineDifference(direction_rad, l));
    if (diff < 2.0 * max_rad) ++within;
    if (diff < best) {
      best = diff;
      best_dir = l;
      best_learnt = i;
    }
  }
  if (within != 1 || best > max_rad) return false;
  *known_rad = Fold(best_dir);
  if (learnt != nullptr) *learnt = best_learnt;
  return true;
}

bool WallHeading::Learn(double direction_rad) noexcept {
  // Only while the laser never ran: with its directions, a sonar line of another one is a box
  // row or a board more often than a wall.
  if (!config_.learn_from_sonar || last_scan_us_ >= 0 || learnt_count_ >= kMaxLearnt) return false;
  const double bound = HeadingBound();
  if (bound > config_.learn_max_rad) return false;
  // Only a new direction: none known (the laser's or learnt) where it could be confused with it.
  const double apart = 2.0 * config_.max_error_rad;
  double nearest = 0.0;
  double diff = 0.0;
  if (LaserKnown(direction_rad, apart, &nearest, &diff) > 0) return false;
  for (int i = 0; i < learnt_count_; ++i) {
    const double d = LineDifference(direction_rad, learnt_[static_cast<std::size_t>(i)].rad);
    if (std::abs(d) < apart) return false;
  }
  Learnt& l = learnt_[static_cast<std::size_t>(learnt_count_++)];
  l.rad = Fold(direction_rad);
  l.bound_rad = bound;
  l.segment_m = segment_m_;
  l.segment_rad = segment_rad_;
  l.segment = segment_id_;
  return true;
}

void WallHeading::DropOldest(Side* s, int n) noexcept {
  n = std::clamp(n, 0, s->count);
  for (int i = n; i < s->count; ++i) {
    const auto to = static_cast<std::size_t>(i - n);
    const auto from = static_cast<std::size_t>(i);
    s->x[to] = s->x[from];
    s->y[to] = s->y[from];
    s->heading[to] = s->heading[from];
  }
  s->count -= n;
}

bool WallHeading::FitWall(const Side& s, double* direction_rad, bool* too_rough) const noexcept {
  *too_rough = false;
  if (s.count < 8) return false;
  const auto last = static_cast<std::size_t>(s.count - 1);
  if (std::hypot(s.x[last] - s.x[0], s.y[last] - s.y[0]) < config_.min_span_m) return false;
  double mx = 0.0;
  double my = 0.0;
  for (int i = 0; i < s.count; ++i) {
    mx += s.x[static_cast<std::size_t>(i)];
    my += s.y[static_cast<std::size_t>(i)];
  }
  mx /= s.count;
  my /= s.count;
  double sxx = 0.0;
  double syy = 0.0;
  double sxy = 0.0;
  for (int i = 0; i < s.count; ++i) {
    const double dx = s.x[static_cast<std::size_t>(i)] - mx;
    const double dy = s.y[static_cast<std::size_t>(i)] - my;
    sxx += dx * dx;
    syy += dy * dy;
    sxy += dx * dy;
  }
  sxx /= s.count;
  syy /= s.count;
  sxy /= s.count;
  const double half = 0.5 * (sxx - syy);
  const double least = 0.5 * (sxx + syy) - std::sqrt(half * half + sxy * sxy);
  if (std::sqrt(std::max(0.0, least)) > config_.max_rms_m) {
    *too_rough = true;
    return false;
  }
  *direction_rad = Fold(0.5 * std::atan2(2.0 * sxy, sxx - syy));
  return true;
}

double WallHeading::OnSonar(const core::SonarData& sonar, const core::Pose2& estimate,
                            std::int64_t stamp_us) noexcept {
  if (!config_.enabled) return 0.0;
  if (last_scan_us_ >= 0 && stamp_us - last_scan_us_ < config_.laser_quiet_us) {
    ClearSides();  // the laser keeps the heading; walls start when it is quiet
    quiet_ = false;
    return 0.0;
  }
  if (!quiet_) {
    // The laser has just gone quiet (or no scan came yet: the start): the estimate is as the
    // last scan (or the odometry's origin) left it, the reference the first wall's error is
    // measured from.
    quiet_ = true;
    segment_m_ = 0.0;
    segment_rad_ = 0.0;
    driven_m_ = 0.0;
    turned_rad_ = 0.0;
    base_bound_rad_ = 0.0;
    ++segment_id_;
  }
  const double c = std::cos(estimate.theta_rad);
  const double sn = std::sin(estimate.theta_rad);
  const int n = std::clamp(sonar.count, 0, core::SonarData::kCapacity);
  int slot = 0;
  for (int i = 0; i < n && slot < kMaxSides; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double yaw = static_cast<double>(sonar.yaw_rad[k]);
    if (std::abs(std::abs(yaw) - 0.5 * kPi) > 10.0 * kPi / 180.0) continue;
    Side& s = sides_[static_cast<std::size_t>(slot++)];
    if (s.sonar != i) {
      s.sonar = i;
      s.count = 0;
    }
    const double r = static_cast<double>(sonar.range_m[k]);
    const bool echo = std::isfinite(r) && r >= config_.min_range_m && r <= config_.max_range_m &&
                      r < static_cast<double>(sonar.max_range_m) - 1e-3;
    if (!echo || (s.last_us >= 0 && stamp_us - s.last_us > config_.max_gap_us)) s.count = 0;
    s.last_us = stamp_us;
    if (!echo) continue;
    const double lx = static_cast<double>(sonar.x_m[k]) + r * std::cos(yaw);
    const double ly = static_cast<double>(sonar.y_m[k]) + r * std::sin(yaw);
    if (s.count == kMaxPoints) DropOldest(&s, 1);
    const auto at = static_cast<std::size_t>(s.count++);
    s.x[at] = estimate.x_m + c * lx - sn * ly;
    s.y[at] = estimate.y_m + sn * lx + c * ly;
    s.heading[at] = estimate.theta_rad;
    // One wall is collected along a straight drive: older echoes from before a turn go.
    int turned = 0;
    while (turned < s.count - 1 &&
           std::abs(detail::Wrap(s.heading[at] - s.heading[static_cast<std::size_t>(turned)])) >
               config_.max_turn_rad) {
      ++turned;
    }
    DropOldest(&s, turned);
    double dir = 0.0;
    bool rough = false;
    if (!FitWall(s, &dir, &rough)) {
      if (rough) DropOldest(&s, s.count / 2);  // a corner or clutter: slide past it
      continue;
    }
    s.count = 0;
    if (std::abs(LineDifference(dir, estimate.theta_rad)) > config_.max_wall_angle_rad) continue;
    double known = 0.0;
    int learnt = -1;
    if (!NearestKnown(dir, config_.max_error_rad, &known, &learnt)) {
      if (!Learn(dir)) ++refused_;
      continue;
    }
    const double error = LineDifference(dir, known);
    const double plausible = config_.plausible_rad + config_.plausible_rad_m * driven_m_ +
                             config_.plausible_rad_rad * turned_rad_;
    if (std::abs(error) > plausible) {
      ++refused_;
      continue;
    }
    // The odometry's own error since the segment began (the estimate right there): what was
    // found less every turn applied since. It enters kappa unless kappa cannot explain it; then
    // a new segment begins here. Against a learnt direction, its change since the direction was
    // learnt, against the distance driven since.
    const double raw = error - segment_rad_;
    const double correction = -config_.gain * error;
    if (learnt >= 0) {
      const Learnt& l = learnt_[static_cast<std::size_t>(learnt)];
      const double ds = segment_m_ - l.segment_m;
      const double de = raw + l.segment_rad;
      if (l.segment == segment_id_ && std::abs(de - kappa_ * ds) <= config_.max_residual_rad) {
        AddToKappa(ds, de);
      }
      // Only a direction known better than the heading is now corrects it.
      if (l.bound_rad + config_.learn_gain_rad > HeadingBound()) continue;
      base_bound_rad_ = l.bound_rad;
      segment_rad_ += correction;
    } else if (std::abs(raw - kappa_ * segment_m_) <= config_.max_residual_rad) {
      AddToKappa(segment_m_, raw);
      base_bound_rad_ = 0.0;
      segment_rad_ += correction;
    } else {
      base_bound_rad_ = 0.0;
      segment_m_ = 0.0;
      segment_rad_ = 0.0;
      ++segment_id_;
    }
    driven_m_ = 0.0;
    turned_rad_ = 0.0;
    ++corrections_;
    corrected_rad_ += std::abs(correction);
    ClearSides();  // their echoes were placed with the heading about to change
    return correction;
  }
  return 0.0;
}

}  // namespace dbhg::perception
