#include "behaviors/target.h"

#include <algorithm>
#include <cmath>

#include "behaviors/predicates.h"

namespace dbhg::behaviors {

using core::ConfigureResult;

namespace {
constexpr double kDeg = kPi / 180.0;
constexpr std::int64_t kEngagedMemoryUs = 2000000;
}  // namespace

const char* TargetSpec::Read(const core::Params& params) noexcept {
  const auto color = ReadColor(params);
  if (!color) return "color: a colour name (yellow, red, ...), #RRGGBB, or a numeric color_rgb";
  color_rgb = *color;
  double tol = kDefaultColorTolerance;
  double area = kDefaultMinBlobAreaPx;
  if (!ReadNumber(params, "color_tolerance", 0.0, 255.0, &tol))
    return "color_tolerance: a number in [0, 255]";
  if (!ReadNumber(params, "min_area_px", 1.0, 1e7, &area))
    return "min_area_px: a number in [1, 1e7]";
  tolerance = static_cast<int>(tol);
  min_area_px = static_cast<int>(area);
  return nullptr;
}

const core::Blob* TargetSpec::Find(const core::State& state) const noexcept {
  return FindBlob(state.blobs, color_rgb, tolerance, min_area_px);
}

core::ConfigureResult LocateTarget::DoConfigure(const core::Params& params) noexcept {
  if (const char* why = target_.Read(params)) return ConfigureResult::Missing(why);
  sweep_rad_ = 1.4;
  sweep_rate_rad_s_ = 0.6;
  tilt_rad_ = -0.1;
  vote_ = 1.0;
  if (!ReadNumber(params, "sweep_rad", 0.0, 1.75, &sweep_rad_))
    return ConfigureResult::Bad("sweep_rad: a number in [0, 1.75] rad");
  if (!ReadNumber(params, "sweep_rate_rad_s", 0.05, 2.0, &sweep_rate_rad_s_)) {
    return ConfigureResult::Bad("sweep_rate_rad_s: a number in [0.05, 2] rad/s");
  }
  if (!ReadNumber(params, "tilt_rad", -0.5, 0.5, &tilt_rad_))
    return ConfigureResult::Bad("tilt_rad: a number in [-0.5, 0.5] rad");
  if (!ReadNumber(params, "vote", 0.0, 100.0, &vote_))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  DoReset();
  return ConfigureResult::Ok();
}

void LocateTarget::DoReset() noexcept {
  pan_rad_ = 0.0;
  sweep_sign_ = 1.0;
  last_us_ = -1;
}

double LocateTarget::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kBlobfinder)) return 0.0;
  const double dt_s =
      last_us_ < 0 ? 0.1 : Clamp(static_cast<double>(state.now_us - last_us_) * 1e-6, 0.0, 0.5);
  last_us_ = state.now_us;
  if (const core::Blob* blob = target_.Find(state)) {
    // Lock on: move the camera half way to the blob's bearing each tick.
    pan_rad_ += 0.5 * (static_cast<double>(blob->bearing_rad) - pan_rad_);
  } else {
    pan_rad_ += sweep_sign_ * sweep_rate_rad_s_ * dt_s;
    if (pan_rad_ >= sweep_rad_) sweep_sign_ = -1.0;
    if (pan_rad_ <= -sweep_rad_) sweep_sign_ = 1.0;
  }
  pan_rad_ = Clamp(pan_rad_, -sweep_rad_, sweep_rad_);
  action->SetCamera(
      core::CameraCommand{static_cast<float>(pan_rad_), static_cast<float>(tilt_rad_)});
  return vote_;
}

core::ConfigureResult VisualTrackObject::DoConfigure(const core::Params& params) noexcept {
  if (const char* why = target_.Read(params)) return ConfigureResult::Missing(why);
  tolerance_rad_ = 0.05;
  vote_ = 3.0;
  limits_ = SpeedLimits{0.3, 0.6};
  if (!ReadNumber(params, "tolerance_rad", 0.005, 1.0, &tolerance_rad_)) {
    return ConfigureResult::Bad("tolerance_rad: a number in [0.005, 1] rad");
  }
  if (!ReadNumber(params, "vote", 0.0, 100.0, &vote_))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  if (const char* why = ReadSpeedLimits(params, &limits_)) return ConfigureResult::Bad(why);
  return ConfigureResult::Ok();
}

double VisualTrackObject::DoTick(const core::State& state, core::Action* action) noexcept {
  const core::Blob* blob = target_.Find(state);
  if (blob == nullptr) return 0.0;
  const double bearing = static_cast<double>(blob->bearing_rad);
  action->SetVelocity(0.0);
  action->SetRotationVelocity(
      std::abs(bearing) <= tolerance_rad_
          ? 0.0
          : Clamp(1.5 * bearing, -limits_.max_rot_rad_s, limits_.max_rot_rad_s));
  return vote_;
}

core::ConfigureResult ApproachTarget::DoConfigure(const core::Params& params) noexcept {
  if (!ReadSensor(params, &sensor_)) return ConfigureResult::Missing("sensor: sonar or laser");
  if (const char* why = target_.Read(params)) return ConfigureResult::Missing(why);
  slow_m_ = 1.0;
  creep_m_s_ = 0.06;
  turn_first_rad_ = 0.5;
  vote_ = sensor_ == RangeSensor::kLaser ? 6.0 : 5.0;
  limits_ = SpeedLimits{0.35, 0.6};
  if (!ReadNumber(params, "slow_m", 0.1, 5.0, &slow_m_))
    return ConfigureResult::Bad("slow_m: a number in [0.1, 5] m");
  if (!ReadNumber(params, "creep_m_s", 0.01, 0.2, &creep_m_s_))
    return ConfigureResult::Bad("creep_m_s: a number in [0.01, 0.2] m/s");
  block_m_ = 0.3;
  if (!ReadNumber(params, "block_m", 0.05, 2.0, &block_m_))
    return ConfigureResult::Bad("block_m: a number in [0.05, 2] m");
  camera_x_m_ = 0.15;
  if (!ReadNumber(params, "camera_x_m", -0.5, 0.5, &camera_x_m_))
    return ConfigureResult::Bad("camera_x_m: a number in [-0.5, 0.5] m");
  if (!ReadNumber(params, "turn_first_rad", 0.05, 3.14, &turn_first_rad_)) {
    return ConfigureResult::Bad("turn_first_rad: a number in [0.05, 3.14] rad");
  }
  if (!ReadNumber(params, "vote", 0.0, 100.0, &vote_))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  if (const char* why = ReadSpeedLimits(params, &limits_)) return ConfigureResult::Bad(why);
  engaged_until_us_ = -1;
  return ConfigureResult::Ok();
}

double ApproachTarget::TargetGapM(const core::State& state, const core::Blob& blob) const noexcept {
  // The blobfinder's own estimate first (it ranges from the camera): targets may stand below the
  // range sensors' planes (in the simulator they do), and then the sensor sees what is behind.
  if (blob.range_m >= 0.0F)
    return std::max(0.0, static_cast<double>(blob.range_m) - (kFrontReachM - camera_x_m_));
  const double b = static_cast<double>(blob.bearing_rad);
  // The sonar's returns lie on the transducer axes (10 deg either side of the centre line), so it
  // needs a wider window than the laser's beams.
  const double window = sensor_ == RangeSensor::kLaser ? 8.0 * kDeg : 20.0 * kDeg;
  const double r =
      HasRange(state, sensor_) ? SectorMinRangeM(state, sensor_, b - window, b + window) : kInf;
  return r == kInf ? slow_m_ : std::max(0.0, r - kFrontReachM);
}

double ApproachTarget::DoTick(const core::State& state, core::Action* action) noexcept {
  const bool gripper = state.Has(core::DataSource::kGripper);
  const core::GripperData& g = state.gripper;
  if (gripper && g.holding) {
    engaged_until_us_ = -1;
    return 0.0;
  }
  const core::Blob* blob = state.Has(core::DataSource::kBlobfinder) ? target_.Find(state) : nullptr;
  const bool engaged = engaged_until_us_ >= 0 && state.now_us <= engaged_until_us_;
  if (gripper && (g.inner_beam_broken || g.outer_beam_broken) && (engaged || blob != nullptr)) {
    engaged_until_us_ = state.now_us + kEngagedMemoryUs;
    action->SetVelocity(g.inner_beam_broken ? 0.0 : creep_m_s_);
    action->SetRotationVelocity(0.0);
    return vote_;
  }
  if (blob == nullptr) return 0.0;
  const double bearing = static_cast<double>(blob->bearing_rad);
  const double target_gap = TargetGapM(state, *blob);
  // Something taller than the target in the projected path, nearer than the target: slow down
  // for it, and leave the approach to the avoiders and explorers when it blocks the way.
  double obstacle_gap = kInf;
  if (HasRange(state, sensor_)) {
    const double g_path = PathGapM(state, sensor_, 0.05, target_gap + 0.5);
    if (g_path < target_gap - 0.15) obstacle_gap = g_path;
  }
  if (obstacle_gap < block_m_) {
    engaged_until_us_ = -1;
    return 0.0;
  }
  if (target_gap < 1.0) engaged_until_us_ = state.now_us + kEngagedMemoryUs;
  const double w = Clamp(1.5 * bearing, -limits_.max_rot_rad_s, limits_.max_rot_rad_s);
  if (std::abs(bearing) > turn_first_rad_) {
    action->SetVelocity(0.0);
    action->SetRotationVelocity(w);
    return vote_;
  }
  const double gap = std::min(target_gap, obstacle_gap);
  const double v = std::max(creep_m_s_, limits_.max_speed_m_s * std::min(1.0, gap / slow_m_));
  action->SetVelocity(v * std::cos(bearing));
  action->SetRotationVelocity(w);
  return vote_;
}

core::ConfigureResult ScanForTarget::DoConfigure(const core::Params& params) noexcept {
  if (const char* why = target_.Read(params)) return ConfigureResult::Missing(why);
  vote_ = 2.0;
  limits_ = SpeedLimits{0.3, 0.5};
  if (!ReadNumber(params, "vote", 0.0, 100.0, &vote_))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  if (const char* why = ReadSpeedLimits(params, &limits_)) return ConfigureResult::Bad(why);
  return ConfigureResult::Ok();
}

double ScanForTarget::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kBlobfinder) || target_.Find(state) != nullptr) return 0.0;
  // Turning counterclockwise swings the rear corners to the right: check that side.
  double turn = 1.0;
  if (state.Has(core::DataSource::kSonar)) {
    constexpr double kClearM = kSwingRadiusM + 0.08;
    const double rear_right = SectorMinRangeM(state, RangeSensor::kSonar, -kPi, -kPi / 2.0);
    const double rear_left = SectorMinRangeM(state, RangeSensor::kSonar, kPi / 2.0, kPi);
    if (rear_right < kClearM && rear_left < kClearM) {
      action->SetVelocity(0.0);
      action->SetRotationVelocity(0.0);
      return vote_;
    }
    if (rear_right < kClearM) turn = -1.0;
  }
  action->SetVelocity(0.0);
  action->SetRotationVelocity(turn * limits_.max_rot_rad_s);
  return vote_;
}

core::ConfigureResult CameraHome::DoConfigure(const core::Params& params) noexcept {
  vote_ = 1.0;
  if (!ReadNumber(params, "vote", 0.0, 100.0, &vote_))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  return ConfigureResult::Ok();
}

double CameraHome::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kBlobfinder)) return 0.0;
  if (std::abs(static_cast<double>(state.blobs.camera_pan_rad)) <= 0.05 &&
      std::abs(static_cast<double>(state.blobs.camera_tilt_rad)) <= 0.05) {
    return 0.0;
  }
  action->SetCamera(core::CameraCommand{0.0F, 0.0F});
  return vote_;
}

}  // namespace dbhg::behaviors
