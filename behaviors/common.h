#pragma once

// Shared, allocation-free helpers of the behavior library: the P2AT's geometry
// (../shared/p2at_reference.yaml), range-sensor geometry over sonar or laser, blob lookup by
// colour, and typed parameter reading for DoConfigure().

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

#include "core/behavior.h"
#include "core/params.h"
#include "core/state.h"

namespace dbhg::behaviors {

// P2AT geometry and limits (ARIA's p2at.p): robot frame x forward, y left, origin at the
// centre of rotation.
using geometry::kPi;
inline constexpr double kBodyLengthM = 0.626;
inline constexpr double kBodyWidthM = 0.505;
inline constexpr double kFrontM = 0.313;  ///< centre of rotation to the front bumper
/// Front-most point: the tips of the 2-DOF gripper's paddles, mounted ahead of the bumper
/// (sim_ode/p2at.h kPaddleTipXM). Gaps ahead are measured from here.
inline constexpr double kFrontReachM = 0.50;
inline constexpr double kRearM = 0.313;
inline constexpr double kHalfWidthM = kBodyWidthM / 2.0;
inline constexpr double kMaxVelocityM_S = 1.2;
inline constexpr double kMaxRotVelocityRad_S = 300.0 * kPi / 180.0;
/// Circle swept by the body's corners when turning in place.
inline constexpr double kSwingRadiusM = 0.4017;  // hypot(0.313, 0.2525)

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Which range sensor a behavior (or a predicate) reads.
enum class RangeSensor : std::uint8_t { kSonar = 0, kLaser = 1 };

constexpr core::DataSource ToDataSource(RangeSensor s) {
  return s == RangeSensor::kSonar ? core::DataSource::kSonar : core::DataSource::kLaser;
}

/// Wraps an angle into (-pi, pi].
inline double WrapAngle(double a) noexcept {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

inline double Clamp(double v, double lo, double hi) noexcept {
  return v < lo ? lo : (v > hi ? hi : v);
}

/// Calls f(x_m, y_m) for every valid return of the sensor, in the robot frame. A reading at or
/// beyond the sensor's maximum means "nothing seen" and yields no point.
template <class F>
void ForEachReturn(const core::State& state, RangeSensor sensor, F&& f) noexcept {
  if (sensor == RangeSensor::kSonar) {
    const core::SonarData& s = state.sonar;
    const double max_m = static_cast<double>(s.max_range_m) - 1e-3;
    for (int i = 0; i < s.count && i < core::SonarData::kCapacity; ++i) {
      const double r = static_cast<double>(s.range_m[i]);
      if (!(r >= 0.0) || r >= max_m) continue;
      const double yaw = static_cast<double>(s.yaw_rad[i]);
      f(static_cast<double>(s.x_m[i]) + r * std::cos(yaw),
        static_cast<double>(s.y_m[i]) + r * std::sin(yaw));
    }
  } else {
    const core::LaserData& l = state.laser;
    const double max_m = static_cast<double>(l.range_max_m) - 1e-3;
    const double mx = static_cast<double>(l.mount_x_m);
    const double my = static_cast<double>(l.mount_y_m);
    const int n = l.count < core::LaserData::kCapacity ? l.count : core::LaserData::kCapacity;
    if (l.BearingsCurrent()) {
      // The controller keeps cos and sin of every bearing with the scan: no trigonometry here.
      for (int i = 0; i < n; ++i) {
        const double r = static_cast<double>(l.range_m[i]);
        if (!(r > 0.0) || r >= max_m) continue;
        f(mx + r * static_cast<double>(l.cos_bearing[i]),
          my + r * static_cast<double>(l.sin_bearing[i]));
      }
      return;
    }
    // A scan filled by hand without UpdateBearings() (tests, tools): compute per beam.
    for (int i = 0; i < n; ++i) {
      const double r = static_cast<double>(l.range_m[i]);
      if (!(r > 0.0) || r >= max_m) continue;
      const double b = static_cast<double>(l.BearingRad(i));
      f(mx + r * std::cos(b), my + r * std::sin(b));
    }
  }
}

/// A pseudo-angle of the direction (x, y): strictly increasing with std::atan2(y, x) over
/// (-pi, pi], in [-2, 2], with no trigonometry (0 for the origin, as atan2(0, 0) = 0). Bearing
/// comparisons against fixed limits compare pseudo-angles instead of calling atan2 per return.
inline double PseudoAngle(double x, double y) noexcept {
  const double l1 = std::abs(x) + std::abs(y);
  if (!(l1 > 0.0)) return 0.0;
  return std::copysign(1.0 - x / l1, y);
}

/// The bearing interval [lo_rad, hi_rad] (as std::atan2 results are compared) in pseudo-angles:
/// Contains(x, y) is lo_rad <= atan2(y, x) <= hi_rad up to rounding at the limits.
class BearingInterval {
 public:
  BearingInterval(double lo_rad, double hi_rad) noexcept
      : lo_(lo_rad <= -kPi ? -kInf : PseudoAngle(std::cos(lo_rad), std::sin(lo_rad))),
        hi_(hi_rad >= kPi ? kInf : PseudoAngle(std::cos(hi_rad), std::sin(hi_rad))),
        empty_(!(lo_rad <= hi_rad) || lo_rad > kPi || hi_rad < -kPi) {}
  bool Contains(double x, double y) const noexcept {
    if (empty_) return false;
    const double p = PseudoAngle(x, y);
    return p >= lo_ && p <= hi_;
  }

 private:
  double lo_;
  double hi_;
  bool empty_;
};

/// True when the sensor has delivered data at least once.
inline bool HasRange(const core::State& state, RangeSensor sensor) noexcept {
  return state.Has(ToDataSource(sensor));
}

/// Gap [m] from the front-most point (kFrontReachM) to the closest return inside the projected
/// path: the rectangle ahead of the bumper, |y| <= half width + side_margin_m, up to
/// lookahead_m beyond the front-most point. A return between the bumper and the paddle tips is
/// a gap of 0. kInf when the path is clear.
double PathGapM(const core::State& state, RangeSensor sensor, double side_margin_m,
                double lookahead_m) noexcept;

/// Same for driving backwards: gap from the rear bumper to the closest return behind.
double RearGapM(const core::State& state, RangeSensor sensor, double side_margin_m,
                double lookahead_m) noexcept;

/// Closest return [m] from the centre of rotation with a bearing in [lo_rad, hi_rad]
/// (robot frame, lo < hi, within (-pi, pi]). kInf when none.
double SectorMinRangeM(const core::State& state, RangeSensor sensor, double lo_rad,
                       double hi_rad) noexcept;

/// Closest return [m] from the centre of rotation, any bearing. kInf when none.
double ClosestRangeM(const core::State& state, RangeSensor sensor) noexcept;

/// Colour names understood by `color` parameters.
std::optional<std::uint32_t> ParseColor(std::string_view name) noexcept;

/// True when every channel of a and b differs by at most tolerance (0..255).
bool ColorMatches(std::uint32_t a, std::uint32_t b, int tolerance) noexcept;

/// The largest blob of the colour with at least min_area_px, or nullptr.
const core::Blob* FindBlob(const core::BlobData& blobs, std::uint32_t color_rgb, int tolerance,
                           int min_area_px) noexcept;

/// Reads the colour of a parameter set: `color` (a name, "#RRGGBB" or "0xRRGGBB") or
/// `color_rgb` (a number). nullopt when neither is present or the text is not a colour.
std::optional<std::uint32_t> ReadColor(const core::Params& params) noexcept;

/// Reads an optional number: leaves *value as it is when absent; false when present but not a
/// number or outside [lo, hi].
inline bool ReadNumber(const core::Params& params, std::string_view name, double lo, double hi,
                       double* value) noexcept {
  const core::Param* p = params.Find(name);
  if (p == nullptr) return true;
  if (p->is_text || !(p->value >= lo && p->value <= hi)) return false;
  *value = p->value;
  return true;
}

/// Reads a required number; false when absent, not a number or outside [lo, hi].
inline bool ReadRequired(const core::Params& params, std::string_view name, double lo, double hi,
                         double* value) noexcept {
  return params.Find(name) != nullptr && ReadNumber(params, name, lo, hi, value);
}

/// A goal's `lead_m` (default 0, at most 1 m): the goal (x, y) is where the point lead_m ahead of
/// the centre must end (the object a Deliver carries in the gripper, about 0.42 m ahead), at the
/// goal heading `theta`; the centre's goal is then (x, y) - lead_m (cos theta, sin theta). Moves
/// *x, *y so; nullptr, or why the parameters are bad (lead_m out of range, or without theta).
/// GoToXYT, VFH and the desired-x/y-location conditions read it alike, so that they agree on
/// where the robot's centre has to be (docs/BEHAVIORS.md, "Placing what it carries").
const char* ApplyLead(const core::Params& params, double* x, double* y) noexcept;

/// Reads `sensor: sonar|laser`. false when absent or another value.
bool ReadSensor(const core::Params& params, RangeSensor* sensor) noexcept;

/// Parameters every moving behavior shares: speed limits well inside the P2AT's 1.2 m/s and
/// 300 deg/s.
struct SpeedLimits {
  double max_speed_m_s = 0.5;
  double max_rot_rad_s = 1.0;
};
/// Reads `max_speed_m_s` (0, 1.2] and `max_rot_rad_s` (0, 5.23]; nullptr or a static reason.
const char* ReadSpeedLimits(const core::Params& params, SpeedLimits* limits) noexcept;

}  // namespace dbhg::behaviors
