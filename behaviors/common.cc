#include "behaviors/common.h"

#include <array>
#include <cmath>
#include <cstdlib>

namespace dbhg::behaviors {

double PathGapM(const core::State& state, RangeSensor sensor, double side_margin_m,
                double lookahead_m) noexcept {
  const double half = kHalfWidthM + side_margin_m;
  double gap = kInf;
  ForEachReturn(state, sensor, [&](double x, double y) {
    if (std::abs(y) > half) return;
    // Returns a little behind the bumper line (a sonar cone's edge) still count as touching.
    if (x < kFrontM - 0.05 || x > kFrontReachM + lookahead_m) return;
    const double g = x - kFrontReachM > 0.0 ? x - kFrontReachM : 0.0;
    if (g < gap) gap = g;
  });
  return gap;
}

double RearGapM(const core::State& state, RangeSensor sensor, double side_margin_m,
                double lookahead_m) noexcept {
  const double half = kHalfWidthM + side_margin_m;
  double gap = kInf;
  ForEachReturn(state, sensor, [&](double x, double y) {
    if (std::abs(y) > half) return;
    if (-x < kRearM - 0.05 || -x > kRearM + lookahead_m) return;
    const double g = -x - kRearM > 0.0 ? -x - kRearM : 0.0;
    if (g < gap) gap = g;
  });
  return gap;
}

double SectorMinRangeM(const core::State& state, RangeSensor sensor, double lo_rad,
                       double hi_rad) noexcept {
  const BearingInterval sector(lo_rad, hi_rad);
  double best2 = kInf;  // squared: one square root at the end
  ForEachReturn(state, sensor, [&](double x, double y) {
    if (!sector.Contains(x, y)) return;
    const double r2 = x * x + y * y;
    if (r2 < best2) best2 = r2;
  });
  return std::sqrt(best2);
}

double ClosestRangeM(const core::State& state, RangeSensor sensor) noexcept {
  double best2 = kInf;
  ForEachReturn(state, sensor, [&](double x, double y) {
    const double r2 = x * x + y * y;
    if (r2 < best2) best2 = r2;
  });
  return std::sqrt(best2);
}

namespace {

struct NamedColor {
  std::string_view name;
  std::uint32_t rgb;
};
constexpr std::array<NamedColor, 10> kColors = {{
    {"yellow", 0xFFFF00},
    {"red", 0xFF0000},
    {"green", 0x00FF00},
    {"blue", 0x0000FF},
    {"orange", 0xFF8000},
    {"magenta", 0xFF00FF},
    {"cyan", 0x00FFFF},
    {"white", 0xFFFFFF},
    {"black", 0x000000},
    {"purple", 0x800080},
}};

std::optional<std::uint32_t> ParseHex(std::string_view digits) noexcept {
  if (digits.size() != 6) return std::nullopt;
  std::uint32_t v = 0;
  for (char c : digits) {
    std::uint32_t d = 0;
    if (c >= '0' && c <= '9') {
      d = static_cast<std::uint32_t>(c - '0');
    } else if (c >= 'a' && c <= 'f') {
      d = static_cast<std::uint32_t>(c - 'a' + 10);
    } else if (c >= 'A' && c <= 'F') {
      d = static_cast<std::uint32_t>(c - 'A' + 10);
    } else {
      return std::nullopt;
    }
    v = (v << 4U) | d;
  }
  return v;
}

}  // namespace

std::optional<std::uint32_t> ParseColor(std::string_view name) noexcept {
  for (const auto& c : kColors) {
    if (c.name == name) return c.rgb;
  }
  if (!name.empty() && name[0] == '#') return ParseHex(name.substr(1));
  if (name.size() > 2 && name[0] == '0' && (name[1] == 'x' || name[1] == 'X')) {
    return ParseHex(name.substr(2));
  }
  return std::nullopt;
}

bool ColorMatches(std::uint32_t a, std::uint32_t b, int tolerance) noexcept {
  for (unsigned shift = 0; shift <= 16; shift += 8) {
    const int ca = static_cast<int>((a >> shift) & 0xFFU);
    const int cb = static_cast<int>((b >> shift) & 0xFFU);
    if (std::abs(ca - cb) > tolerance) return false;
  }
  return true;
}

const core::Blob* FindBlob(const core::BlobData& blobs, std::uint32_t color_rgb, int tolerance,
                           int min_area_px) noexcept {
  const core::Blob* best = nullptr;
  for (int i = 0; i < blobs.count && i < core::BlobData::kCapacity; ++i) {
    const core::Blob& b = blobs.blobs[i];
    if (b.area_px < min_area_px || !ColorMatches(b.color_rgb, color_rgb, tolerance)) continue;
    if (best == nullptr || b.area_px > best->area_px) best = &b;
  }
  return best;
}

std::optional<std::uint32_t> ReadColor(const core::Params& params) noexcept {
  if (const auto text = params.Text("color")) return ParseColor(*text);
  if (const auto number = params.Number("color_rgb")) {
    if (*number >= 0.0 && *number <= 16777215.0) return static_cast<std::uint32_t>(*number);
    return std::nullopt;
  }
  return std::nullopt;
}

bool ReadSensor(const core::Params& params, RangeSensor* sensor) noexcept {
  const auto text = params.Text("sensor");
  if (!text) return false;
  if (*text == "sonar") {
    *sensor = RangeSensor::kSonar;
    return true;
  }
  if (*text == "laser") {
    *sensor = RangeSensor::kLaser;
    return true;
  }
  return false;
}

const char* ReadSpeedLimits(const core::Params& params, SpeedLimits* limits) noexcept {
  if (!ReadNumber(params, "max_speed_m_s", 0.01, kMaxVelocityM_S, &limits->max_speed_m_s)) {
    return "max_speed_m_s: a number in [0.01, 1.2] m/s (P2AT maximum)";
  }
  if (!ReadNumber(params, "max_rot_rad_s", 0.01, kMaxRotVelocityRad_S, &limits->max_rot_rad_s)) {
    return "max_rot_rad_s: a number in [0.01, 5.23] rad/s (P2AT maximum 300 deg/s)";
  }
  return nullptr;
}

const char* ApplyLead(const core::Params& params, double* x, double* y) noexcept {
  double lead = 0.0;
  if (!ReadNumber(params, "lead_m", 0.0, 1.0, &lead)) return "lead_m: a number in [0, 1] m";
  if (lead == 0.0) return nullptr;
  double theta = 0.0;
  if (!ReadRequired(params, "theta", -100.0, 100.0, &theta)) {
    return "lead_m needs theta: the heading at which the point lead_m ahead reaches (x, y)";
  }
  *x -= lead * std::cos(theta);
  *y -= lead * std::sin(theta);
  return nullptr;
}

}  // namespace dbhg::behaviors
