#include "core/perception/sightings.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace dbhg::perception {

void See(const core::LaserData& l, const core::Pose2& pose, core::VisitGrid* grid) noexcept {
  constexpr double kFreeReachM = 6.0;
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  const double mx = static_cast<double>(l.mount_x_m);
  const double my = static_cast<double>(l.mount_y_m);
  const double ox = pose.x_m + c * mx - s * my;
  const double oy = pose.y_m + s * mx + c * my;
  const double max_m = static_cast<double>(l.range_max_m) - 1e-3;
  const int n = std::clamp(l.count, 0, core::LaserData::kCapacity);
  for (int i = 0; i < n; i += 2) {
    const double r = static_cast<double>(l.range_m[static_cast<std::size_t>(i)]);
    if (!(r > 0.02)) continue;
    const bool hit = r < max_m;
    const double reach = hit ? r : kFreeReachM;
    double bc = 0.0;
    double bs = 0.0;
    l.Direction(i, &bc, &bs);
    const double wx = c * bc - s * bs;  // the beam's direction, odometry frame
    const double wy = s * bc + c * bs;
    grid->SeeRay(ox, oy, ox + reach * wx, oy + reach * wy, hit, /*exact=*/true);
  }
}

void See(const core::SonarData& so, const core::Pose2& pose, core::VisitGrid* grid) noexcept {
  constexpr double kReachM = 3.0;
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  const int n = std::clamp(so.count, 0, core::SonarData::kCapacity);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double r = static_cast<double>(so.range_m[k]);
    if (!(r > static_cast<double>(so.min_range_m)) || r > kReachM ||
        r >= static_cast<double>(so.max_range_m) - 1e-3)
      continue;
    const double sx = static_cast<double>(so.x_m[k]);
    const double sy = static_cast<double>(so.y_m[k]);
    const double yaw = static_cast<double>(so.yaw_rad[k]);
    const double ox = pose.x_m + c * sx - s * sy;
    const double oy = pose.y_m + s * sx + c * sy;
    const double a = pose.theta_rad + yaw;
    grid->SeeRay(ox, oy, ox + r * std::cos(a), oy + r * std::sin(a), true);
  }
}

}  // namespace dbhg::perception
