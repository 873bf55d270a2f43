#include "sim_ode/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include <ode/ode.h>

#include "dbhg/device_t.hpp"
#include "sim_ode/p2at.h"
#include "sim_ode/physics.h"

namespace dbhg::sim {
namespace {

using geometry::WrapAngle;

double Approach(double value, double target, double max_step) {
  return value + std::clamp(target - value, -max_step, max_step);
}

// Warm-up after switching on [s]: data starts this long after the device is powered (model).
constexpr std::array<double, kDeviceCount> kWarmupS = {0.0, 0.1, 1.0, 0.5, 0.1, 0.1, 0.0, 0.0};
constexpr int kSonarRays = 5;
constexpr double kWheelTorqueNm = 20.0;
constexpr double kBrakeTorqueNm = 0.5;

void InitOdeOnce() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
}

void SetHeader(dbhg::header_t* h, std::int64_t utime, std::int64_t frame, std::int64_t* seq) {
  h->utime = utime;
  h->frame = frame;
  h->seq = (*seq)++;
}

}  // namespace

Simulator::Simulator(const WorldSpec& world, const SimOptions& options)
    : world_(world),
      options_(options),
      battery_(world.battery.capacity_wh, world.battery.initial_pct),
      rng_odometry_(options.seed * 8 + 1),
      rng_sonar_(options.seed * 8 + 2),
      rng_laser_(options.seed * 8 + 3),
      rng_camera_(options.seed * 8 + 4),
      rng_power_(options.seed * 8 + 5),
      rng_battery_(options.seed * 8 + 6) {
  InitOdeOnce();
  physics_ = std::make_unique<Physics>(world_);
  for (int i = 0; i < kDeviceCount; ++i) {
    devices_[i].powered = world_.initially_on[i];
    devices_[i].warmup_us = static_cast<std::int64_t>(kWarmupS[i] * 1e6);
    devices_[i].on_since_us = -devices_[i].warmup_us;  // powered before the run: no warm-up
  }
  devices_[static_cast<int>(Device::kEncoders)].powered = true;
  devices_[static_cast<int>(Device::kControllerPc)].powered = true;
  odo_x_ = world_.start.x_m;
  odo_y_ = world_.start.y_m;
  odo_th_ = world_.start.theta_rad;
  odo_scale_l_ = 1.0 + world_.noise.odometry_scale * rng_odometry_.Gaussian();
  odo_scale_r_ = 1.0 + world_.noise.odometry_scale * rng_odometry_.Gaussian();
  for (const TargetSpec& t : world_.targets) targets_.push_back(TargetRuntime{t.position, 0.0, 0});
  last_position_ = Vec2{world_.start.x_m, world_.start.y_m};
  const int window =
      std::max(1, static_cast<int>(std::lround(world_.stuck.window_s / p2at::kPeriodS)));
  stuck_ring_.resize(static_cast<std::size_t>(window) + 1);
  draw_factor_.fill(1.0);
}

Simulator::~Simulator() = default;

bool Simulator::motors_enabled() const {
  const DeviceRuntime& m = devices_[static_cast<int>(Device::kMotors)];
  return m.powered && !m.failed && !battery_.empty();
}

DeviceState Simulator::device_state(Device d) const {
  const DeviceRuntime& r = devices_[static_cast<int>(d)];
  if (r.failed) return DeviceState::kFailed;
  if (battery_.empty() && d != Device::kEncoders && d != Device::kControllerPc) {
    return DeviceState::kFailed;
  }
  if (!r.powered) return DeviceState::kOff;
  if (d == Device::kMotors || d == Device::kControllerPc) return DeviceState::kOn;
  return r.published ? DeviceState::kPublishing : DeviceState::kOn;
}

bool Simulator::DataAvailable(Device d) const {
  const DeviceRuntime& r = devices_[static_cast<int>(d)];
  if (r.failed || !r.powered) return false;
  if (battery_.empty() && d != Device::kEncoders) return false;
  return now_us_ - r.on_since_us >= r.warmup_us;
}

void Simulator::SetCommand(const dbhg::cmd_t& cmd) {
  cmd_v_m_s_ = std::clamp(cmd.velocity_m_s, -p2at::kMaxVelocityMS, p2at::kMaxVelocityMS);
  cmd_w_rad_s_ = std::clamp(cmd.rotation_velocity_rad_s, -p2at::kMaxRotVelocityRadS,
                            p2at::kMaxRotVelocityRadS);
  last_cmd_us_ = now_us_;
  if (cmd.gripper_set && DataAvailable(Device::kGripper)) {
    gripper_.Apply(static_cast<Gripper::Command>(std::clamp<int>(cmd.gripper, 0, 5)));
  }
  if (cmd.camera_set) {
    SetCamera(static_cast<double>(cmd.camera_pan_rad), static_cast<double>(cmd.camera_tilt_rad));
  }
}

void Simulator::SetCamera(double pan_rad, double tilt_rad) {
  if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad)) return;
  pan_target_rad_ = std::clamp(pan_rad, -p2at::kPanLimitRad, p2at::kPanLimitRad);
  tilt_target_rad_ = std::clamp(tilt_rad, -p2at::kTiltLimitRad, p2at::kTiltLimitRad);
}

void Simulator::ApplyDeviceCommand(const dbhg::device_cmd_t& cmd) {
  const int n = std::clamp<int>(cmd.count, 0, kDeviceCount);
  for (int i = 0; i < n; ++i) {
    if (cmd.device[i] < 0 || cmd.device[i] >= kDeviceCount) continue;
    const auto d = static_cast<Device>(cmd.device[i]);
    if (d == Device::kEncoders || d == Device::kControllerPc) continue;
    DeviceRuntime& r = devices_[cmd.device[i]];
    if (r.failed) continue;
    if (cmd.on[i] && !r.powered) {
      r.powered = true;
      r.published = false;
      r.on_since_us = now_us_;
    } else if (!cmd.on[i]) {
      r.powered = false;
      r.published = false;
    }
  }
  last_request_id_ = cmd.request_id;
}

void Simulator::UpdateFaults() {
  const double t = now_s();
  for (const FaultSpec& f : world_.faults) {
    DeviceRuntime& r = devices_[static_cast<int>(f.device)];
    const bool active = t >= f.at_s && t < f.until_s;
    if (active && !r.failed) {
      r.failed = true;
      r.published = false;
    } else if (!active && r.failed && t >= f.until_s) {
      // Recovered: comes back switched off; the Resource Manager may switch it on again.
      bool other_active = false;
      for (const FaultSpec& g : world_.faults) {
        other_active = other_active || (g.device == f.device && t >= g.at_s && t < g.until_s);
      }
      if (!other_active) {
        r.failed = false;
        r.powered = false;
        r.published = false;
      }
    }
  }
}

Pose2 Simulator::truth_pose() const { return physics_->pose(); }

double Simulator::truth_velocity_m_s() const { return physics_->forward_velocity_m_s(); }

Vec2 Simulator::RobotToWorld(const Pose2& pose, double x_m, double y_m) const {
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  return Vec2{pose.x_m + c * x_m - s * y_m, pose.y_m + s * x_m + c * y_m};
}

void Simulator::Step() {
  bumper_pressed_.fill(false);
  odo_dist_period_m_ = 0.0;
  odo_turn_period_rad_ = 0.0;
  odo_left_period_m_ = 0.0;
  odo_right_period_m_ = 0.0;
  motors_energy_j_ = 0.0;

  // Table 4's error band as noise: one draw per device and period, uniform within the band.
  for (int i = 0; i < kDeviceCount; ++i) {
    const double band = PowerModel::ErrorBand(static_cast<Device>(i)) * world_.noise.power_scale;
    draw_factor_[i] = 1.0 + band * rng_power_.Symmetric();
  }
  std::array<double, kDeviceCount> fixed{};
  const double fixed_w = FixedDraws(&fixed);

  const int n = std::max(1, options_.substeps_per_frame);
  const double dt = p2at::kPeriodS / n;
  for (int s = 0; s < n; ++s) {
    Substep(dt);
    // Motors draw with the wheel speed they actually run at.
    double motors_w = 0.0;
    if (motors_enabled()) {
      const auto rates = physics_->wheel_rates_rad_s();
      double mean = 0.0;
      for (double r : rates) mean += std::fabs(r) * p2at::kWheelRadiusM / 4;
      motors_w = PowerModel::MotorsW(mean);
    }
    motors_energy_j_ += motors_w * dt;
    battery_.Drain(fixed_w + motors_w, dt);
  }
  motors_period_w_ = motors_energy_j_ / p2at::kPeriodS;

  now_us_ += kPeriodUs;
  ++frame_;

  // Stall flag, as MobileSim sets it: the drive is commanded but the robot, blocked, does not
  // move (the wheels may spin: the encoders alone would not tell) for three periods.
  const double half_track = p2at::kEffectiveTrackM / 2;
  const double commanded = std::fabs(ramp_v_m_s_) + std::fabs(ramp_w_rad_s_) * half_track;
  const double moving = std::fabs(physics_->forward_velocity_m_s()) +
                        std::fabs(physics_->yaw_rate_rad_s()) * half_track;
  stall_frames_ = (motors_enabled() && commanded > 0.05 && moving < 0.25 * commanded && in_contact_)
                      ? stall_frames_ + 1
                      : 0;
  stalled_ = stall_frames_ >= 3;
  UpdateStuck();
}

double Simulator::FixedDraws(std::array<double, kDeviceCount>* w) const {
  const bool laser_streaming = DataAvailable(Device::kLaser);
  const bool camera_streaming = DataAvailable(Device::kCamera);
  double total = 0.0;
  for (int i = 0; i < kDeviceCount; ++i) {
    const auto d = static_cast<Device>(i);
    const DeviceRuntime& r = devices_[i];
    double watts = 0.0;
    const bool drawing = r.powered && !r.failed && !battery_.empty();
    if (drawing && d == Device::kControllerPc) {
      watts = PowerModel::ControllerPcW(laser_streaming, camera_streaming);
    } else if (drawing && d != Device::kMotors) {
      watts = PowerModel::NominalW(d, 0.0) * draw_factor_[i];
    }
    (*w)[i] = watts;
    total += watts;
  }
  return total;
}

void Simulator::Substep(double dt_s) {
  // Firmware: watchdog, limits, acceleration ramps, skid-steer wheel speeds.
  double target_v = cmd_v_m_s_;
  double target_w = cmd_w_rad_s_;
  const std::int64_t watchdog_us = static_cast<std::int64_t>(p2at::kWatchdogS * 1e6);
  if (last_cmd_us_ < 0 || now_us_ - last_cmd_us_ >= watchdog_us) {
    target_v = 0.0;
    target_w = 0.0;
  }
  if (motors_enabled()) {
    ramp_v_m_s_ = Approach(ramp_v_m_s_, target_v, p2at::kTransAccelMS2 * dt_s);
    ramp_w_rad_s_ = Approach(ramp_w_rad_s_, target_w, p2at::kRotAccelRadS2 * dt_s);
    double vl = ramp_v_m_s_ - ramp_w_rad_s_ * p2at::kEffectiveTrackM / 2;
    double vr = ramp_v_m_s_ + ramp_w_rad_s_ * p2at::kEffectiveTrackM / 2;
    const double peak = std::max(std::fabs(vl), std::fabs(vr));
    if (peak > p2at::kMaxVelocityMS) {
      vl *= p2at::kMaxVelocityMS / peak;
      vr *= p2at::kMaxVelocityMS / peak;
    }
    wheel_target_l_m_s_ = vl;
    wheel_target_r_m_s_ = vr;
    physics_->SetWheelTargets(vl / p2at::kWheelRadiusM, vr / p2at::kWheelRadiusM, kWheelTorqueNm);
  } else {
    ramp_v_m_s_ = 0.0;
    ramp_w_rad_s_ = 0.0;
    wheel_target_l_m_s_ = 0.0;
    wheel_target_r_m_s_ = 0.0;
    physics_->SetWheelTargets(0.0, 0.0, kBrakeTorqueNm);
  }

  physics_->Step(dt_s);
  UpdateOdometry(dt_s);

  // Contacts: bumpers and collision count.
  const ChassisContacts& contacts = physics_->contacts();
  // A collision is a contact after at least 0.5 s free of contact: scraping along a wall, which
  // makes and breaks contact from step to step, is one collision.
  const bool touching = contacts.count > 0;
  if (touching && free_s_ >= 0.5) ++collisions_;
  free_s_ = touching ? 0.0 : free_s_ + dt_s;
  in_contact_ = touching;
  // A bumper ring touching a flat face touches along a span: ODE reports its end points, so
  // every segment between the outermost contacts of a ring is pressed.
  const double half = p2at::kLengthM / 2;
  double front_lo = 1e9, front_hi = -1e9, rear_lo = 1e9, rear_hi = -1e9;
  for (int i = 0; i < contacts.count; ++i) {
    const Vec2 p = contacts.points_robot[i];
    if (p.x > half - 0.1) {
      front_lo = std::min(front_lo, p.y);
      front_hi = std::max(front_hi, p.y);
    }
    if (p.x < -half + 0.1) {
      rear_lo = std::min(rear_lo, p.y);
      rear_hi = std::max(rear_hi, p.y);
    }
  }
  const auto segment = [](double y) {
    return std::clamp(static_cast<int>(std::floor((p2at::kWidthM / 2 - y) / (p2at::kWidthM / 5))),
                      0, 4);
  };
  if (front_lo <= front_hi) {
    for (int k = segment(front_hi); k <= segment(front_lo); ++k)
      bumper_pressed_[k] = true;  // left to right
  }
  if (rear_lo <= rear_hi) {
    for (int k = segment(rear_hi); k <= segment(rear_lo); ++k)
      bumper_pressed_[5 + (4 - k)] = true;  // right to left
  }

  // Camera pan/tilt unit.
  if (DataAvailable(Device::kCamera)) {
    pan_rad_ = Approach(pan_rad_, pan_target_rad_, p2at::kPanRateRadS * dt_s);
    tilt_rad_ = Approach(tilt_rad_, tilt_target_rad_, p2at::kTiltRateRadS * dt_s);
  }
  UpdateTargetsAndGripper(dt_s);

  const Pose2 pose = physics_->pose();
  path_length_m_ += std::hypot(pose.x_m - last_position_.x, pose.y_m - last_position_.y);
  last_position_ = Vec2{pose.x_m, pose.y_m};
}

void Simulator::UpdateOdometry(double dt_s) {
  const auto rates = physics_->wheel_rates_rad_s();
  const double r = p2at::kWheelRadiusM;
  // One encoder per side (the P2-AT's two motors on a side share a belt): mean of the wheels.
  double dl = (rates[0] + rates[1]) / 2 * r * odo_scale_l_ * dt_s;
  double dr = (rates[2] + rates[3]) / 2 * r * odo_scale_r_ * dt_s;
  const double slip = world_.noise.odometry_slip;
  if (slip > 0.0) {
    dl *= 1.0 + slip * rng_odometry_.Gaussian();
    dr *= 1.0 + slip * rng_odometry_.Gaussian();
  }
  const double d = (dl + dr) / 2;
  const double dth = (dr - dl) / p2at::kEffectiveTrackM;
  odo_x_ += d * std::cos(odo_th_ + dth / 2);
  odo_y_ += d * std::sin(odo_th_ + dth / 2);
  odo_th_ = WrapAngle(odo_th_ + dth);
  odo_dist_period_m_ += d;
  odo_turn_period_rad_ += dth;
  odo_left_period_m_ += dl;
  odo_right_period_m_ += dr;
}

void Simulator::UpdateTargetsAndGripper(double dt_s) {
  const Pose2 pose = physics_->pose();
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  std::array<GripperCandidate, Gripper::kMaxCandidates> candidates{};
  int count = 0;
  for (int i = 0; i < static_cast<int>(targets_.size()) && count < Gripper::kMaxCandidates; ++i) {
    if (targets_[i].state != dbhg::truth_t::TARGET_FREE) continue;
    const double dx = targets_[i].position.x - pose.x_m;
    const double dy = targets_[i].position.y - pose.y_m;
    if (dx * dx + dy * dy > 1.0) continue;
    candidates[count++] =
        GripperCandidate{i, c * dx + s * dy, -s * dx + c * dy, world_.targets[i].radius_m};
  }
  if (DataAvailable(Device::kGripper)) {
    Gripper::Events events;
    gripper_.Update(dt_s, candidates.data(), count, &events);
    if (events.grabbed >= 0) targets_[events.grabbed].state = dbhg::truth_t::TARGET_HELD;
    if (events.released >= 0) {
      TargetRuntime& t = targets_[events.released];
      t.z_m = 0.0;
      if (world_.delivery && world_.delivery->Contains(t.position)) {
        t.state = dbhg::truth_t::TARGET_DELIVERED;  // dropped into the bin: gone from view
        ++delivered_;
      } else {
        t.state = dbhg::truth_t::TARGET_FREE;
      }
    }
  }
  if (gripper_.holding()) {
    TargetRuntime& t = targets_[gripper_.held_index()];
    t.position = RobotToWorld(pose, gripper_.held_x_m(), 0.0);
    t.z_m = gripper_.lift_m();
  }
}

void Simulator::UpdateStuck() {
  const Pose2 pose = physics_->pose();
  const bool moving =
      last_cmd_us_ >= 0 && (std::fabs(cmd_v_m_s_) > 0.02 || std::fabs(cmd_w_rad_s_) > 0.05);
  const int cap = static_cast<int>(stuck_ring_.size());
  stuck_ring_[stuck_head_] = StuckSample{Vec2{pose.x_m, pose.y_m}, moving};
  stuck_head_ = (stuck_head_ + 1) % cap;
  stuck_filled_ = std::min(stuck_filled_ + 1, cap);
  stuck_ = false;
  if (stuck_filled_ < cap) return;
  bool all_moving = true;
  for (const StuckSample& sample : stuck_ring_) all_moving = all_moving && sample.moving_commanded;
  if (!all_moving) return;
  const StuckSample& oldest = stuck_ring_[stuck_head_];  // the slot written next is the oldest
  stuck_ = std::hypot(pose.x_m - oldest.position.x, pose.y_m - oldest.position.y) <
           world_.stuck.distance_m;
}

void Simulator::BuildFrame(bool lockstep, FrameMessages* out) {
  UpdateFaults();
  out->channels = 0;
  if (DataAvailable(Device::kEncoders)) {
    FillOdometry(&out->odometry);
    SetHeader(&out->odometry.header, now_us_, frame_, seq_.data());
    out->channels |= dbhg::frame_t::HAS_ODOMETRY;
    devices_[static_cast<int>(Device::kEncoders)].published = true;
  }
  if (DataAvailable(Device::kSonar)) {
    FillSonar(&out->sonar);
    SetHeader(&out->sonar.header, now_us_, frame_, &seq_[1]);
    out->channels |= dbhg::frame_t::HAS_SONAR;
    devices_[static_cast<int>(Device::kSonar)].published = true;
  }
  // 181 beams at 10 Hz (every frame), 361 beams at 5 Hz (even frames).
  if (DataAvailable(Device::kLaser) && (world_.laser_readings == 181 || frame_ % 2 == 0)) {
    FillLaser(&out->laser);
    SetHeader(&out->laser.header, now_us_, frame_, &seq_[2]);
    out->channels |= dbhg::frame_t::HAS_LASER;
    devices_[static_cast<int>(Device::kLaser)].published = true;
  }
  if (DataAvailable(Device::kCamera)) {
    FillBlobs(&out->blobs);
    SetHeader(&out->blobs.header, now_us_, frame_, &seq_[3]);
    out->channels |= dbhg::frame_t::HAS_BLOBS;
    devices_[static_cast<int>(Device::kCamera)].published = true;
  }
  if (DataAvailable(Device::kGripper)) {
    FillGripper(&out->gripper);
    SetHeader(&out->gripper.header, now_us_, frame_, &seq_[4]);
    out->channels |= dbhg::frame_t::HAS_GRIPPER;
    devices_[static_cast<int>(Device::kGripper)].published = true;
  }
  if (DataAvailable(Device::kBumpers)) {
    FillBumpers(&out->bumpers);
    SetHeader(&out->bumpers.header, now_us_, frame_, &seq_[5]);
    out->channels |= dbhg::frame_t::HAS_BUMPERS;
    devices_[static_cast<int>(Device::kBumpers)].published = true;
  }
  FillPower(&out->power);
  SetHeader(&out->power.header, now_us_, frame_, &seq_[6]);
  out->channels |= dbhg::frame_t::HAS_POWER;
  FillTruth(&out->truth);
  SetHeader(&out->truth.header, now_us_, frame_, &seq_[7]);
  out->channels |= dbhg::frame_t::HAS_TRUTH;

  SetHeader(&out->frame.header, now_us_, frame_, &seq_[8]);
  out->frame.period_us = kPeriodUs;
  out->frame.channels = out->channels;
  out->frame.lockstep = lockstep;
  out->frame.republished = 0;
}

void Simulator::FillOdometry(dbhg::odometry_t* m) {
  m->x_m = odo_x_;
  m->y_m = odo_y_;
  m->theta_rad = odo_th_;
  m->velocity_m_s = odo_dist_period_m_ / p2at::kPeriodS;
  m->rotation_velocity_rad_s = odo_turn_period_rad_ / p2at::kPeriodS;
  m->left_wheel_m_s = odo_left_period_m_ / p2at::kPeriodS;
  m->right_wheel_m_s = odo_right_period_m_ / p2at::kPeriodS;
  m->motors_enabled = motors_enabled();
  m->stalled = stalled_;
}

void Simulator::FillSonar(dbhg::sonar_t* m) {
  const Pose2 pose = physics_->pose();
  const double cos_critical = std::cos(p2at::kSonarCriticalAngleRad);
  m->count = p2at::kSonarCount;
  m->max_range_m = static_cast<float>(p2at::kSonarMaxRangeM);
  m->min_range_m = static_cast<float>(p2at::kSonarMinRangeM);
  m->cone_rad = static_cast<float>(p2at::kSonarConeRad);
  for (int i = 0; i < p2at::kSonarCount; ++i) {
    const auto& sp = p2at::kSonarPoses[i];
    const Vec2 o = RobotToWorld(pose, sp[0], sp[1]);
    const double yaw = pose.theta_rad + sp[2];
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < kSonarRays; ++k) {
      const double off = p2at::kSonarConeRad * (static_cast<double>(k) / (kSonarRays - 1) - 0.5);
      const RayHit hit =
          physics_->CastRay(o.x, o.y, p2at::kSonarHeightM, yaw + off, p2at::kSonarMaxRangeM);
      // Specular reflection: a surface struck too obliquely sends the echo away.
      if (hit.hit && hit.cos_incidence >= cos_critical) best = std::min(best, hit.distance_m);
    }
    double range = p2at::kSonarMaxRangeM;
    if (std::isfinite(best)) {
      range = best + world_.noise.sonar_m * rng_sonar_.Gaussian();
      range = std::clamp(range, p2at::kSonarMinRangeM, p2at::kSonarMaxRangeM);
    }
    m->range_m[i] = static_cast<float>(range);
    m->pose_x_m[i] = static_cast<float>(sp[0]);
    m->pose_y_m[i] = static_cast<float>(sp[1]);
    m->pose_yaw_rad[i] = static_cast<float>(sp[2]);
  }
}

void Simulator::FillLaser(dbhg::laser_t* m) {
  const Pose2 pose = physics_->pose();
  const int n = world_.laser_readings;
  const double inc = p2at::kLaserFovRad / (n - 1);
  const Vec2 o = RobotToWorld(pose, p2at::kLaserMountXM, p2at::kLaserMountYM);
  m->count = static_cast<std::int16_t>(n);
  m->angle_min_rad = static_cast<float>(-p2at::kLaserFovRad / 2);
  m->angle_increment_rad = static_cast<float>(inc);
  m->range_max_m = static_cast<float>(p2at::kLaserMaxRangeM);
  m->mount_x_m = static_cast<float>(p2at::kLaserMountXM);
  m->mount_y_m = static_cast<float>(p2at::kLaserMountYM);
  m->mount_yaw_rad = 0.0F;
  for (int i = 0; i < n; ++i) {
    const double a = -p2at::kLaserFovRad / 2 + inc * i;
    const RayHit hit =
        physics_->CastRay(o.x, o.y, p2at::kLaserHeightM, pose.theta_rad + a, p2at::kLaserMaxRangeM);
    double range = p2at::kLaserMaxRangeM;
    if (hit.hit) {
      range = std::clamp(hit.distance_m + world_.noise.laser_m * rng_laser_.Gaussian(), 0.0,
                         p2at::kLaserMaxRangeM);
    }
    m->range_m[i] = static_cast<float>(range);
  }
  for (int i = n; i < dbhg::laser_t::MAX_RANGES; ++i) m->range_m[i] = 0.0F;
}

void Simulator::FillBlobs(dbhg::blobs_t* m) {
  const Pose2 pose = physics_->pose();
  const Vec2 cam = RobotToWorld(pose, p2at::kCameraXM, 0.0);
  const double cam_yaw = pose.theta_rad + pan_rad_;
  const double half_fov = p2at::kCameraFovHRad / 2;
  const double w = p2at::kImageWidthPx;
  const double h = p2at::kImageHeightPx;
  const double f = (w / 2) / std::tan(half_fov);
  const double cos_t = std::cos(tilt_rad_);
  const double sin_t = std::sin(tilt_rad_);
  m->image_width_px = p2at::kImageWidthPx;
  m->image_height_px = p2at::kImageHeightPx;
  m->fov_h_rad = static_cast<float>(p2at::kCameraFovHRad);
  m->camera_pan_rad = static_cast<float>(pan_rad_);
  m->camera_tilt_rad = static_cast<float>(tilt_rad_);
  m->count = 0;

  struct Found {
    dbhg::blob_t blob;
    int index;
  };
  std::array<Found, 16> found{};
  int nfound = 0;
  const int ntargets = static_cast<int>(targets_.size());
  for (int i = 0; i < ntargets && nfound < 16; ++i) {
    const TargetRuntime& t = targets_[i];
    if (t.state == dbhg::truth_t::TARGET_DELIVERED) continue;
    const TargetSpec& spec = world_.targets[i];
    const double dx = t.position.x - cam.x;
    const double dy = t.position.y - cam.y;
    const double dist = std::hypot(dx, dy);
    if (dist < spec.radius_m + 0.02 || dist > p2at::kCameraMaxRangeM) continue;
    const double bearing = WrapAngle(std::atan2(dy, dx) - cam_yaw);
    const double alpha = std::asin(std::min(1.0, spec.radius_m / dist));
    if (std::fabs(bearing) > half_fov + alpha) continue;
    // Occlusion: sample the target's silhouette; keep the samples with a clear line of sight.
    constexpr int kSamples = 7;
    double vis_min = std::numeric_limits<double>::infinity();
    double vis_max = -std::numeric_limits<double>::infinity();
    const double z_ray = t.z_m + spec.height_m / 2;
    for (int k = 0; k < kSamples; ++k) {
      const double rel = 0.9 * alpha * (2.0 * k / (kSamples - 1) - 1.0);
      const double a = bearing + rel;
      const double lateral = dist * std::sin(rel);
      const double d_surface =
          dist * std::cos(rel) -
          std::sqrt(std::max(0.0, spec.radius_m * spec.radius_m - lateral * lateral));
      const RayHit hit = physics_->CastRay(cam.x, cam.y, z_ray, cam_yaw + a, d_surface);
      bool occluded = hit.hit && hit.distance_m < d_surface - 0.01;
      const double ux = std::cos(cam_yaw + a);
      const double uy = std::sin(cam_yaw + a);
      for (int j = 0; j < ntargets && !occluded; ++j) {
        if (j == i || targets_[j].state == dbhg::truth_t::TARGET_DELIVERED) continue;
        const double ox = targets_[j].position.x - cam.x;
        const double oy = targets_[j].position.y - cam.y;
        const double along = ox * ux + oy * uy;
        const double perp = std::fabs(-ox * uy + oy * ux);
        occluded = along > 0.0 && along < d_surface && perp < world_.targets[j].radius_m;
      }
      if (!occluded) {
        vis_min = std::min(vis_min, a);
        vis_max = std::max(vis_max, a);
      }
    }
    if (!std::isfinite(vis_min)) continue;
    const double edge = alpha * 0.1;  // the outermost samples stop at 90 % of the silhouette
    auto column = [&](double a) { return w / 2 - f * std::tan(std::clamp(a, -1.5, 1.5)); };
    double left = column(vis_max + edge);
    double right = column(vis_min - edge);
    // Vertical: the target's top and bottom at its depth, through the tilted camera.
    const double depth = dist * std::cos(bearing);
    auto row = [&](double z) {
      const double up = z - p2at::kCameraHeightM;
      const double fwd = depth * cos_t + up * sin_t;
      const double upc = -depth * sin_t + up * cos_t;
      return fwd > 1e-3 ? h / 2 - f * upc / fwd : (upc > 0 ? -1e6 : 1e6);
    };
    double top = row(t.z_m + spec.height_m);
    double bottom = row(t.z_m);
    if (right < 0.0 || left > w - 1 || bottom < 0.0 || top > h - 1) continue;
    left = std::clamp(left, 0.0, w - 1);
    right = std::clamp(right, 0.0, w - 1);
    top = std::clamp(top, 0.0, h - 1);
    bottom = std::clamp(bottom, 0.0, h - 1);
    const double width_px = right - left + 1;
    const double height_px = bottom - top + 1;
    const double area = width_px * height_px;
    if (area < p2at::kBlobMinAreaPx) continue;

    dbhg::blob_t b{};
    const double np = world_.noise.blob_px;
    b.color_rgb = spec.color_rgb;
    b.area_px = static_cast<std::int32_t>(std::lround(area));
    b.x_px = static_cast<float>((left + right) / 2 + np * rng_camera_.Gaussian());
    b.y_px = static_cast<float>((top + bottom) / 2 + np * rng_camera_.Gaussian());
    b.left_px = static_cast<std::int16_t>(std::lround(left));
    b.right_px = static_cast<std::int16_t>(std::lround(right));
    b.top_px = static_cast<std::int16_t>(std::lround(top));
    b.bottom_px = static_cast<std::int16_t>(std::lround(bottom));
    const double range =
        (dist - spec.radius_m) * (1.0 + world_.noise.blob_range_frac * rng_camera_.Gaussian());
    b.range_m = static_cast<float>(std::max(0.0, range));
    // Bearing of the blob's centroid from the robot's centre, from the centroid column.
    const double cam_angle = std::atan((w / 2 - static_cast<double>(b.x_px)) / f) + pan_rad_;
    const double rx = p2at::kCameraXM + dist * std::cos(cam_angle);
    const double ry = dist * std::sin(cam_angle);
    b.bearing_rad = static_cast<float>(std::atan2(ry, rx));
    found[nfound++] = Found{b, i};
  }
  // Largest first (CMVision orders by area); ties by target order.
  std::sort(found.begin(), found.begin() + nfound, [](const Found& a, const Found& b) {
    return a.blob.area_px != b.blob.area_px ? a.blob.area_px > b.blob.area_px : a.index < b.index;
  });
  for (int i = 0; i < nfound; ++i) m->blobs[i] = found[i].blob;
  for (int i = nfound; i < dbhg::blobs_t::MAX_BLOBS; ++i) m->blobs[i] = dbhg::blob_t{};
  m->count = static_cast<std::int8_t>(nfound);
}

void Simulator::FillGripper(dbhg::gripper_t* m) const {
  m->paddles = static_cast<std::int8_t>(gripper_.paddles());
  m->lift = static_cast<std::int8_t>(gripper_.lift());
  m->paddle_gap_m = static_cast<float>(gripper_.gap_m());
  m->lift_height_m = static_cast<float>(gripper_.lift_m());
  m->inner_beam_broken = gripper_.inner_beam_broken();
  m->outer_beam_broken = gripper_.outer_beam_broken();
  m->holding = gripper_.holding();
}

void Simulator::FillBumpers(dbhg::bumpers_t* m) const {
  m->count = p2at::kBumperCount;
  const double half = p2at::kLengthM / 2;
  for (int i = 0; i < 5; ++i) {
    const double y = p2at::kWidthM / 2 - p2at::kWidthM / 10 * (2 * i + 1);
    m->pressed[i] = bumper_pressed_[i];
    m->pose_x_m[i] = static_cast<float>(half);
    m->pose_y_m[i] = static_cast<float>(y);
    m->pressed[5 + i] = bumper_pressed_[5 + i];
    m->pose_x_m[5 + i] = static_cast<float>(-half);
    m->pose_y_m[5 + i] = static_cast<float>(-y);
  }
}

void Simulator::FillPower(dbhg::power_t* m) {
  m->charge_pct = std::clamp(
      battery_.charge_pct() + world_.noise.battery_pct * rng_battery_.Gaussian(), 0.0, 100.0);
  m->energy_wh = battery_.energy_wh();
  m->capacity_wh = battery_.capacity_wh();
  // The draw now: the devices as they are at this frame, the motors as in the last period.
  std::array<double, kDeviceCount> now_w{};
  double total = FixedDraws(&now_w);
  now_w[static_cast<int>(Device::kMotors)] = motors_enabled() ? motors_period_w_ : 0.0;
  total += now_w[static_cast<int>(Device::kMotors)];
  draw_w_ = now_w;
  draw_total_w_ = total;
  m->voltage_v = battery_.voltage_v(total);
  m->draw_w = total;
  m->last_request_id = last_request_id_;
  m->count = kDeviceCount;
  for (int i = 0; i < kDeviceCount; ++i) {
    m->device[i] = static_cast<std::int8_t>(i);
    m->state[i] = static_cast<std::int8_t>(device_state(static_cast<Device>(i)));
    m->device_draw_w[i] = static_cast<float>(draw_w_[i]);
  }
}

void Simulator::FillTruth(dbhg::truth_t* m) const {
  const Pose2 pose = physics_->pose();
  m->x_m = pose.x_m;
  m->y_m = pose.y_m;
  m->theta_rad = pose.theta_rad;
  m->velocity_m_s = physics_->forward_velocity_m_s();
  m->rotation_velocity_rad_s = physics_->yaw_rate_rad_s();
  m->odometry_error_m = std::hypot(odo_x_ - pose.x_m, odo_y_ - pose.y_m);
  m->charge_pct = battery_.charge_pct();
  m->path_length_m = path_length_m_;
  m->collisions = collisions_;
  m->stuck = stuck_;
  const int n = std::min<int>(static_cast<int>(targets_.size()), 16);
  m->target_count = static_cast<std::int8_t>(n);
  for (int i = 0; i < 16; ++i) {
    m->target_x_m[i] = i < n ? static_cast<float>(targets_[i].position.x) : 0.0F;
    m->target_y_m[i] = i < n ? static_cast<float>(targets_[i].position.y) : 0.0F;
    m->target_state[i] = i < n ? static_cast<std::int8_t>(targets_[i].state) : 0;
  }
  m->delivered = delivered_;
}

}  // namespace dbhg::sim
