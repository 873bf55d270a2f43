#pragma once

// Small helpers the laser odometry and the scan map share: angle wrapping, a valid laser return,
// a 3 x 3 Cholesky solve. Header-only, std only.

#include <cmath>
#include <cstddef>

#include "core/state.h"

namespace dbhg::perception::detail {

inline constexpr double kPi = 3.14159265358979323846;

inline double Wrap(double a) noexcept { return std::remainder(a, 2.0 * kPi); }

/// Beam i holds a return: finite, beyond 2 cm and short of the range maximum.
inline bool ValidRange(const core::LaserData& l, int i) noexcept {
  const float r = l.range_m[static_cast<std::size_t>(i)];
  return std::isfinite(r) && r > 0.02F && r < l.range_max_m - 1e-3F;
}

// Solves the symmetric positive definite 3x3 system H x = b (Cholesky). False when H is not
// positive definite.
inline bool Solve3(const double (&h)[3][3], const double (&b)[3], double (&x)[3]) noexcept {
  double l[3][3] = {};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = h[i][j];
      for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
      if (i == j) {
        if (!(s > 1e-12)) return false;
        l[i][i] = std::sqrt(s);
      } else {
        l[i][j] = s / l[j][j];
      }
    }
  }
  double y[3];
  for (int i = 0; i < 3; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * y[k];
    y[i] = s / l[i][i];
  }
  for (int i = 2; i >= 0; --i) {
    double s = y[i];
    for (int k = i + 1; k < 3; ++k) s -= l[k][i] * x[k];
    x[i] = s / l[i][i];
  }
  return true;
}

/// Gauss-Newton's normal equations h, g at pose (x, y, th), begun with a prior of weight w
/// (per residual) on `guess`.
inline void BeginNormalEquations(double w, double x, double y, double th, const core::Pose2& guess,
                                 double (&h)[3][3], double (&g)[3]) noexcept {
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) h[a][b] = a == b ? w : 0.0;
  }
  g[0] = w * (x - guess.x_m);
  g[1] = w * (y - guess.y_m);
  g[2] = w * Wrap(th - guess.theta_rad);
}

/// Adds one residual e with Jacobian jac (d e / d(x, y, th)).
inline void AddResidual(const double (&jac)[3], double e, double (&h)[3][3],
                        double (&g)[3]) noexcept {
  for (int a = 0; a < 3; ++a) {
    g[a] += jac[a] * e;
    for (int b = 0; b < 3; ++b) h[a][b] += jac[a] * jac[b];
  }
}

}  // namespace dbhg::perception::detail
