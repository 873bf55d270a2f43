#pragma once

// Planar geometry for every layer (core, behaviors, simulator, bridge, bus checks): pi, angle
// wrapping and 2-D poses with their composition. Header-only, std only, so that core/ (std and
// Eigen) and sim_ode/ (no core) can both use it. The arithmetic is written out (not Eigen's
// matrix product, which sums in another order) so that every result stays bit-identical to
// the copies this header replaced.

#include <cmath>

namespace dbhg::geometry {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

/// A pose in the plane: position [m] and heading [rad], counter-clockwise from +x.
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
};

/// `a` wrapped into (-pi, pi]; exact (returns `a` itself when it is already in range).
inline double WrapAngle(double a) noexcept {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

/// `a` then `b` (b given in a's frame); the heading wrapped into (-pi, pi].
inline Pose2 Compose(const Pose2& a, const Pose2& b) noexcept {
  const double c = std::cos(a.theta_rad);
  const double s = std::sin(a.theta_rad);
  return Pose2{a.x_m + c * b.x_m - s * b.y_m, a.y_m + s * b.x_m + c * b.y_m,
               WrapAngle(a.theta_rad + b.theta_rad)};
}

/// The pose that composed with `a` gives the identity.
inline Pose2 Invert(const Pose2& a) noexcept {
  const double c = std::cos(a.theta_rad);
  const double s = std::sin(a.theta_rad);
  return Pose2{-c * a.x_m - s * a.y_m, s * a.x_m - c * a.y_m, WrapAngle(-a.theta_rad)};
}

}  // namespace dbhg::geometry
