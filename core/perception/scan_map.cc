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
      std::uint8_t& c =
          cells_[static_cast<std::size_t>(iy) * kCells + static_cast<std::size_t>(ix)];
      c = std::max(c, splat_[k]);
    }
  }
}

void ScanMap::Insert(const core::LaserData& laser, const core::Pose2& pose) noexcept {
  if (!splat_ready_) {
    const double reach = (kReach + 0.5) * kCellM * std::sqrt(2.0);
    splat_scale_ = kTable / (reach * reach);
    const double two_s2 = 2.0 * config_.sigma_m * config_.sigma_m;
    for (int k = 0; k < kTable; ++k) {
      const double d2 = (k + 0.5) / splat_scale_;
      splat_[static_cast<std::size_t>(k)] =
          static_cast<std::uint8_t>(std::lround(255.0 * std::exp(-d2 / two_s2)));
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
  const int n = std::clamp(laser.count, 0, core::LaserData::kCapacity);
  const double max2 = config_.max_insert_range_m * config_.max_insert_range_m;
  // Only returns on ground the map does not hold yet are splatted, judged against the map as it
  // was before this scan: a surface is mapped once, from the first view of it, and a later view
  // that is a few centimetres off (the estimate's own error) does not widen it. A map that took
  // every view would grow a plateau as wide as the drift, on which any pose fits, and follow it.
  std::size_t fresh = 0;
  for (int i = 0; i < n; i += std::max(1, config_.stride)) {
    if (!ValidRange(laser, i)) continue;
    double px = 0.0;
    double py = 0.0;
    Point(laser, i, &px, &py);
    if (px * px + py * py > max2) continue;
    const double wx = pose.x_m + c * px - s * py;
    const double wy = pose.y_m + s * px + c * py;
    if (Likelihood(wx, wy) >= config_.mapped_likelihood) continue;
    fresh_x_[fresh] = wx;
    fresh_y_[fresh] = wy;
    ++fresh;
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

bool ScanMap::Match(const core::LaserData& laser, const core::Pose2& guess,
                    ScanMatch* out) noexcept {
  *out = ScanMatch{guess, 0, 0.0};
  if (!anchored_) return false;
  const int n = std::clamp(laser.count, 0, core::LaserData::kCapacity);
  const int stride = std::max(1, config_.stride);
  const double w = config_.prior_weight;
  double x = guess.x_m;
  double y = guess.y_m;
  double th = guess.theta_rad;
  int on_map = 0;
  double sum_m = 0.0;
  for (int it = 0; it <= config_.max_iterations; ++it) {
    const double c = std::cos(th);
    const double s = std::sin(th);
    double h[3][3];
    double g[3];
    detail::BeginNormalEquations(w, x, y, th, guess, h, g);
    on_map = 0;
    sum_m = 0.0;
    for (int i = 0; i < n; i += stride) {
      if (!ValidRange(laser, i)) continue;
      double qx = 0.0;
      double qy = 0.0;
      Point(laser, i, &qx, &qy);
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
  if (std::hypot(x - guess.x_m, y - guess.y_m) > config_.max_step_m) return false;
  if (std::abs(Wrap(th - guess.theta_rad)) > config_.max_step_rad) return false;
  return true;
}

}  // namespace dbhg::perception
