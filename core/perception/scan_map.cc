#include "core/perception/scan_map.h"

#include <algorithm>
#include <cmath>

#include "core/perception/scan_math.h"

namespace dbhg::perception {
namespace {

using detail::Solve3;
using detail::ValidRange;
using detail::Wrap;

constexpr int kReach = 3;  // cells either side of a return that its splat reaches

// The beam's return in the robot frame.
void Point(const core::LaserData& l, int i, double* x, double* y) noexcept {
  const double r = static_cast<double>(l.range_m[static_cast<std::size_t>(i)]);
  double c = 0.0;
  double s = 0.0;
  l.Direction(i, &c, &s);
  *x = static_cast<double>(l.mount_x_m) + r * c;
  *y = static_cast<double>(l.mount_y_m) + r * s;
}

}  // namespace

void ScanMap::Clear() noexcept {
  anchored_ = false;
  cells_.fill(0);
}

void ScanMap::Splat(double x_m, double y_m) noexcept {
  const double fx = (x_m - origin_x_m_) / kCellM;
  const double fy = (y_m - origin_y_m_) / kCellM;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < kCells && fy < kCells)) return;
  const int cx = static_cast<int>(fx);
  const int cy = static_cast<int>(fy);
  for (int iy = std::max(0, cy - kReach); iy <= std::min(kCells - 1, cy + kReach); ++iy) {
    const double dy = (iy + 0.5 - fy) * kCellM;
    for (int ix = std::max(0, cx - kReach); ix <= std::min(kCells - 1, cx + kReach); ++ix) {
      const double dx = (ix + 0.5 - fx) * kCellM;
      const auto k = static_cast<std::size_t>((dx * dx + dy * dy) * splat_scale_);
      if (k >= static_cast<std::size_t>(kTable)) continue;
      std::uint8_t& c = cells_[static_cast<std::size_t>(iy) * kCells + static_cast<std::size_t>(ix)];
      c = std::max(c, splat_[k]);
    }
  }
}

int ScanMap::SurfacePoints(const core::LaserData& laser, double max_range_m) noexcept {
  // A return counts when a neighbouring beam's return lies within kJoinM of it: the surface
  // there is sampled densely enough to stand for a surface. Returns at a grazing angle or alone
  // (an edge's last beam, a post) are left out: one such return lands in a different place on
  // every scan, and the map of it is a dot, not a surface.
  constexpr double kJoinM = 0.15;
  const int n = std::clamp(laser.count, 0, core::LaserData::kCapacity);
  const int stride = std::max(1, config_.stride);
  const double max2 = max_range_m * max_range_m;
  // The candidates in beam order, with whether each is near the one before.
  int count = 0;
  bool have_last = false;
  double lx = 0.0;
  double ly = 0.0;
  for (int i = 0; i < n; i += stride) {
    double px = 0.0;
    double py = 0.0;
    if (!ValidRange(laser, i) || (Point(laser, i, &px, &py), px * px + py * py > max2)) {
      have_last = false;
      continue;
    }
    const auto k = static_cast<std::size_t>(count);
    point_x_[k] = px;
    point_y_[k] = py;
    joined_[k] = have_last && std::hypot(px - lx, py - ly) < kJoinM;
    have_last = true;
    lx = px;
    ly = py;
    ++count;
  }
  // Keep those joined to the one before or to the one after (compacting in place; a kept
  // point's `joined_` stays true only when the point before it was kept and near).
  int kept = 0;
  bool last_kept = false;
  for (int k = 0; k < count; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const bool next = k + 1 < count && joined_[i + 1];
    const bool keep = joined_[i] || next;
    if (!keep) {
      last_kept = false;
      continue;
    }
    const auto o = static_cast<std::size_t>(kept);
    const bool join = joined_[i] && last_kept;
    point_x_[o] = point_x_[i];
    point_y_[o] = point_y_[i];
    joined_[o] = join;
    last_kept = true;
    ++kept;
  }
  return kept;
}

void ScanMap::Insert(const core::LaserData& laser, const core::Pose2& pose) noexcept {
  if (!splat_ready_) {
    const double reach = (kReach + 0.5) * kCellM * std::sqrt(2.0);
    splat_scale_ = kTable / (reach * reach);
    const double two_s2 = 2.0 * config_.sigma_m * config_.sigma_m;
    for (int k = 0; k < kTable; ++k) {
      const double d2 = (k + 0.5) / splat_scale_;
      splat_[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::lround(255.0 * std::exp(-d2 / two_s2)));
    }
    splat_ready_ = true;
  }
  if (!anchored_) {
    origin_x_m_ = pose.x_m - 0.5 * kCells * kCellM;
    origin_y_m_ = pose.y_m - 0.5 * kCells * kCellM;
    anchored_ = true;
  }
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  // Only returns on ground the map does not hold yet are splatted, judged against the map as it
  // was before this scan: a surface is mapped once, from the first view of it, and a later view
  // that is a few centimetres off (the estimate's own error) does not widen it. A map that took
  // every view would grow a plateau as wide as the drift, on which any pose fits, and follow it.
  // Neighbouring surface returns are joined, sampled every kSampleM between them, so that a
  // surface is a continuous ridge, not a row of dots whose ripple would hold a match in place.
  constexpr double kSampleM = 0.025;
  const int n = SurfacePoints(laser, config_.max_insert_range_m);
  std::size_t fresh = 0;
  auto consider = [&](double wx, double wy) {
    if (fresh >= fresh_x_.size() || Likelihood(wx, wy) >= config_.mapped_likelihood) return;
    fresh_x_[fresh] = wx;
    fresh_y_[fresh] = wy;
    ++fresh;
  };
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double wx = pose.x_m + c * point_x_[i] - s * point_y_[i];
    const double wy = pose.y_m + s * point_x_[i] + c * point_y_[i];
    if (k > 0 && joined_[i]) {
      const double lx = pose.x_m + c * point_x_[i - 1] - s * point_y_[i - 1];
      const double ly = pose.y_m + s * point_x_[i - 1] + c * point_y_[i - 1];
      const int steps = static_cast<int>(std::hypot(wx - lx, wy - ly) / kSampleM);
      for (int j = 1; j <= steps; ++j) {
        const double f = static_cast<double>(j) / (steps + 1);
        consider(lx + f * (wx - lx), ly + f * (wy - ly));
      }
    }
    consider(wx, wy);
  }
  for (std::size_t k = 0; k < fresh; ++k) Splat(fresh_x_[k], fresh_y_[k]);
}

double ScanMap::Sample(double x_m, double y_m, double* gx, double* gy) const noexcept {
  *gx = 0.0;
  *gy = 0.0;
  if (!anchored_) return 0.0;
  // Cell centres are the sample points: (fx, fy) in units of cells from the first centre.
  const double fx = (x_m - origin_x_m_) / kCellM - 0.5;
  const double fy = (y_m - origin_y_m_) / kCellM - 0.5;
  if (!(fx >= -1.0 && fy >= -1.0 && fx < kCells && fy < kCells)) return 0.0;
  const int ix = static_cast<int>(std::floor(fx));
  const int iy = static_cast<int>(std::floor(fy));
  const double ax = fx - ix;
  const double ay = fy - iy;
  const double m00 = At(ix, iy) / 255.0;
  const double m10 = At(ix + 1, iy) / 255.0;
  const double m01 = At(ix, iy + 1) / 255.0;
  const double m11 = At(ix + 1, iy + 1) / 255.0;
  const double bottom = m00 + ax * (m10 - m00);
  const double top = m01 + ax * (m11 - m01);
  *gx = ((1.0 - ay) * (m10 - m00) + ay * (m11 - m01)) / kCellM;
  *gy = (top - bottom) / kCellM;
  return bottom + ay * (top - bottom);
}

double ScanMap::Likelihood(double x_m, double y_m) const noexcept {
  double gx = 0.0;
  double gy = 0.0;
  return Sample(x_m, y_m, &gx, &gy);
}

bool ScanMap::Match(const core::LaserData& laser, const core::Pose2& guess, ScanMatch* out) noexcept {
  *out = ScanMatch{guess, 0, 0.0};
  if (!anchored_) return false;
  // Only surface returns well inside the range the map is built from: one near that range
  // lands where the map ends (not inserted from here yet), and the end of a mapped wall would
  // pull it, and the pose, back along the wall.
  const int n = SurfacePoints(laser, config_.max_insert_range_m - config_.match_margin_m);
  const double w = config_.prior_weight;
  double x = guess.x_m;
  double y = guess.y_m;
  double th = guess.theta_rad;
  int on_map = 0;
  double sum_m = 0.0;
  double hxx = 0.0;  // the data's own information on the translation (prior left out)
  double hxy = 0.0;
  double hyy = 0.0;
  for (int it = 0; it <= config_.max_iterations; ++it) {
    const double c = std::cos(th);
    const double s = std::sin(th);
    double h[3][3];
    double g[3];
    detail::BeginNormalEquations(w, x, y, th, guess, h, g);
    on_map = 0;
    sum_m = 0.0;
    hxx = hxy = hyy = 0.0;
    for (int k = 0; k < n; ++k) {
      const double qx = point_x_[static_cast<std::size_t>(k)];
      const double qy = point_y_[static_cast<std::size_t>(k)];
      const double rx = c * qx - s * qy;  // the point rotated into the map frame
      const double ry = s * qx + c * qy;
      double gx = 0.0;
      double gy = 0.0;
      const double m = Sample(x + rx, y + ry, &gx, &gy);
      if (m <= 0.05) continue;  // unmapped ground says nothing about the pose
      ++on_map;
      sum_m += m;
      // r = 1 - M(T p); dr/d(x, y, th) = -(gx, gy, gx * -ry + gy * rx).
      const double jac[3] = {-gx, -gy, -(gx * -ry + gy * rx)};
      hxx += gx * gx;
      hxy += gx * gy;
      hyy += gy * gy;
      const double r = 1.0 - m;
      detail::AddResidual(jac, r, h, g);
    }
    if (it == config_.max_iterations) break;  // the last pass only scores the solution
    double rhs[3] = {-g[0], -g[1], -g[2]};
    double step[3] = {0.0, 0.0, 0.0};
    if (!Solve3(h, rhs, step)) return false;
    x += step[0];
    y += step[1];
    th = Wrap(th + step[2]);
    if (std::abs(step[0]) + std::abs(step[1]) < 1e-4 && std::abs(step[2]) < 1e-4) {
      it = config_.max_iterations - 1;  // converged: one more pass to score it
    }
  }
  out->pose = core::Pose2{x, y, th};
  out->points = on_map;
  out->fit = on_map > 0 ? sum_m / on_map : 0.0;
  if (on_map < config_.min_points || out->fit < config_.min_fit) return false;
  // Degenerate: the scan fixes the position in one direction only (a corridor's parallel walls).
  // Along the other the map holds nothing but the small ripples of its own making; the
  // keyframe match's (odometry-led) estimate is the better one there, so the map's is refused.
  const double mean = 0.5 * (hxx + hyy);
  const double dev = std::sqrt(0.25 * (hxx - hyy) * (hxx - hyy) + hxy * hxy);
  if (!(mean - dev >= config_.min_conditioning * (mean + dev))) return false;
  if (std::hypot(x - guess.x_m, y - guess.y_m) > config_.max_step_m) return false;
  if (std::abs(Wrap(th - guess.theta_rad)) > config_.max_step_rad) return false;
  return true;
}

}  // namespace dbhg::perception
