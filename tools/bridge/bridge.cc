#include "tools/bridge/bridge.h"

#include <algorithm>
#include <cmath>

#include "dbhg/device_t.hpp"
#include "sim_ode/battery.h"
#include "sim_ode/p2at.h"

namespace dbhg::bridge {
namespace {

namespace p2os = wire::p2os;
namespace p2at = sim::p2at;

constexpr std::int64_t kSecondUs = 1000000;
constexpr double kCyclePeriodS = 0.1;  // P2OS sends a SIP every 100 ms
// A streaming device with no data for this long after it was switched on, or since its last
// data, is reported failed.
constexpr std::int64_t kLaserGraceUs = 5 * kSecondUs;
constexpr std::int64_t kStreamGraceUs = 2 * kSecondUs;
constexpr std::int64_t kFreshUs = kSecondUs;  // data newer than this: the device is publishing

using geometry::WrapAngle;

void Stamp(dbhg::header_t* h, std::int64_t utime, std::int64_t frame, std::int64_t* seq) {
  h->utime = utime;
  h->frame = frame;
  h->seq = (*seq)++;
}

}  // namespace

Bridge::Bridge(const BridgeConfig& config) : config_(config) {
  wanted_ = config.initially_on;
  wanted_[dbhg::device_t::ENCODERS] = true;
  wanted_[dbhg::device_t::CONTROLLER_PC] = true;
  last_data_us_.fill(-1);
  sonar_m_.fill(static_cast<double>(p2at::kSonarMaxRangeM));
}

void Bridge::Send(const std::vector<std::uint8_t>& bytes, std::int64_t now_us,
                  std::vector<std::uint8_t>* p2os) {
  p2os->insert(p2os->end(), bytes.begin(), bytes.end());
  last_sent_us_ = now_us;
}

void Bridge::Switch(int device, bool on, std::int64_t now_us, std::vector<std::uint8_t>* p2os) {
  if (device == dbhg::device_t::ENCODERS || device == dbhg::device_t::CONTROLLER_PC) return;
  if (wanted_[device] != on) {
    switched_us_[device] = now_us;
    last_data_us_[device] = -1;
  }
  wanted_[device] = on;
  if (device == kSonar) Send(p2os::EncodeCommandInt(p2os::cmd::kSonar, on ? 1 : 0), now_us, p2os);
  if (device == kMotors) Send(p2os::EncodeCommandInt(p2os::cmd::kEnable, on ? 1 : 0), now_us, p2os);
  if (device == kLaser && config_.laser_digout >= 0) {
    const int bit = 1 << config_.laser_digout;
    Send(p2os::EncodeCommandInt(p2os::cmd::kDigout, (bit << 8) | (on ? bit : 0)), now_us, p2os);
  }
}

void Bridge::Start(std::int64_t now_us, std::vector<std::uint8_t>* p2os) {
  for (int d = 0; d < dbhg::device_t::COUNT; ++d) {
    switched_us_[d] = now_us;
    Switch(d, wanted_[d], now_us, p2os);
  }
}

void Bridge::SendGripper(std::int8_t command, std::int64_t now_us,
                         std::vector<std::uint8_t>* p2os) {
  auto send = [&](int arg) {
    Send(p2os::EncodeCommandInt(p2os::cmd::kGripper, arg), now_us, p2os);
  };
  switch (command) {
    case dbhg::cmd_t::GRIPPER_OPEN:
      send(p2os::gripper::kOpen);
      break;
    case dbhg::cmd_t::GRIPPER_CLOSE:
      send(p2os::gripper::kClose);
      break;
    case dbhg::cmd_t::GRIPPER_LIFT_UP:
      send(p2os::gripper::kLiftUp);
      lift_up_ = true;
      break;
    case dbhg::cmd_t::GRIPPER_LIFT_DOWN:
      send(p2os::gripper::kLiftDown);
      lift_up_ = false;
      break;
    case dbhg::cmd_t::GRIPPER_STOP:
      send(p2os::gripper::kStop);
      send(p2os::gripper::kLiftStop);
      break;
    default:
      return;
  }
  last_gripper_ = command;
  last_gripper_us_ = now_us;
}

void Bridge::OnCommand(const dbhg::cmd_t& cmd, std::int64_t now_us,
                       std::vector<std::uint8_t>* p2os) {
  ++counters_.commands;
  last_cmd_us_ = now_us;
  const double v = std::isfinite(cmd.velocity_m_s) ? cmd.velocity_m_s : 0.0;
  const double w = std::isfinite(cmd.rotation_velocity_rad_s) ? cmd.rotation_velocity_rad_s : 0.0;
  const int vel_mm_s = static_cast<int>(
      std::lround(std::clamp(v, -p2at::kMaxVelocityMS, p2at::kMaxVelocityMS) * 1000.0));
  const int rvel_deg_s = static_cast<int>(std::lround(
      std::clamp(w, -p2at::kMaxRotVelocityRadS, p2at::kMaxRotVelocityRadS) / p2at::kDeg));
  Send(p2os::EncodeCommandInt(p2os::cmd::kVel, vel_mm_s), now_us, p2os);
  Send(p2os::EncodeCommandInt(p2os::cmd::kRvel, rvel_deg_s), now_us, p2os);
  moving_sent_ = vel_mm_s != 0 || rvel_deg_s != 0;
  const bool resend = last_gripper_us_ < 0 || now_us - last_gripper_us_ >= kSecondUs;
  if (cmd.gripper_set && wanted_[kGripper] && cmd.gripper != dbhg::cmd_t::GRIPPER_NONE &&
      (cmd.gripper != last_gripper_ || resend)) {
    SendGripper(cmd.gripper, now_us, p2os);
  }
}

void Bridge::OnDeviceCommand(const dbhg::device_cmd_t& cmd, std::int64_t now_us,
                             std::vector<std::uint8_t>* p2os) {
  const int n = std::clamp<int>(cmd.count, 0, 8);
  for (int i = 0; i < n; ++i) {
    if (cmd.device[i] < 0 || cmd.device[i] >= dbhg::device_t::COUNT) continue;
    Switch(cmd.device[i], cmd.on[i], now_us, p2os);
  }
  last_request_id_ = cmd.request_id;
}

void Bridge::OnBlobs(std::int64_t now_us) {
  if (wanted_[kCamera]) last_data_us_[kCamera] = now_us;
}

void Bridge::OnScan(const std::vector<std::uint16_t>& ranges_mm, std::int64_t now_us) {
  if (ranges_mm.size() != 181 && ranges_mm.size() != 361) {
    ++counters_.scans_dropped;
    return;
  }
  ++counters_.scans;
  scan_mm_ = ranges_mm;
  scan_fresh_ = true;
  if (wanted_[kLaser]) last_data_us_[kLaser] = now_us;
}

void Bridge::KeepAlive(std::int64_t now_us, std::vector<std::uint8_t>* p2os) {
  if (last_sent_us_ < 0 || now_us - last_sent_us_ >= kSecondUs) {
    Send(p2os::EncodeCommand(p2os::cmd::kPulse), now_us, p2os);
  }
}

std::int8_t Bridge::device_state(int d, std::int64_t now_us) const {
  using D = dbhg::device_t;
  if (d == D::ENCODERS) return have_sip_ ? D::STATE_PUBLISHING : D::STATE_ON;
  if (d == D::CONTROLLER_PC) return D::STATE_ON;
  if (d == kLaser && !config_.have_laser) return D::STATE_FAILED;  // no scanner attached
  if (!wanted_[d]) return D::STATE_OFF;
  if (d == kMotors) {
    // Enabled but the firmware reports them off a second later: the stop button, or a fault.
    return motors_reported_ || now_us - switched_us_[d] < kSecondUs ? D::STATE_ON : D::STATE_FAILED;
  }
  const std::int64_t last = last_data_us_[d];
  if (last >= 0 && now_us - last <= kFreshUs) return D::STATE_PUBLISHING;
  const std::int64_t grace = d == kLaser ? kLaserGraceUs : kStreamGraceUs;
  const std::int64_t since = std::max(switched_us_[d], last);
  return now_us - since > grace ? D::STATE_FAILED : D::STATE_ON;
}

void Bridge::FillOdometry(const p2os::Sip& sip, dbhg::odometry_t* m) {
  int dtheta = 0;
  if (have_sip_) {
    x_counts_ += p2os::WrapDelta(last_x_raw_, sip.x_raw, p2os::kPositionModulus);
    y_counts_ += p2os::WrapDelta(last_y_raw_, sip.y_raw, p2os::kPositionModulus);
    dtheta = p2os::WrapDelta(last_theta_raw_, sip.theta_raw, p2os::kThetaModulus);
    theta_counts_ += dtheta;
  }
  have_sip_ = true;
  last_x_raw_ = sip.x_raw;
  last_y_raw_ = sip.y_raw;
  last_theta_raw_ = sip.theta_raw;
  // The firmware's frame starts where the bridge did; the world frame is the start pose's.
  const double lx = static_cast<double>(x_counts_) * p2os::kDistConvMm / 1000.0;
  const double ly = static_cast<double>(y_counts_) * p2os::kDistConvMm / 1000.0;
  const double c = std::cos(config_.start_theta_rad);
  const double s = std::sin(config_.start_theta_rad);
  m->x_m = config_.start_x_m + c * lx - s * ly;
  m->y_m = config_.start_y_m + s * lx + c * ly;
  m->theta_rad =
      WrapAngle(config_.start_theta_rad + static_cast<double>(theta_counts_) * p2os::kAngleConvRad);
  m->left_wheel_m_s = sip.left_vel * p2os::kVelConvMmS / 1000.0;
  m->right_wheel_m_s = sip.right_vel * p2os::kVelConvMmS / 1000.0;
  m->velocity_m_s = (m->left_wheel_m_s + m->right_wheel_m_s) / 2;
  m->rotation_velocity_rad_s = dtheta * p2os::kAngleConvRad / kCyclePeriodS;
  m->motors_enabled = (sip.flags & p2os::kFlagMotors) != 0;
  m->stalled = sip.left_stall || sip.right_stall;
  motors_reported_ = m->motors_enabled;
}

void Bridge::FillSonar(const p2os::Sip& sip, dbhg::sonar_t* m) {
  for (int i = 0; i < sip.sonar_count; ++i) {
    if (sip.sonar_number[i] >= p2at::kSonarCount) continue;
    sonar_m_[sip.sonar_number[i]] = sip.sonar_range[i] * p2os::kRangeConvMm / 1000.0;
  }
  m->count = p2at::kSonarCount;
  m->max_range_m = static_cast<float>(p2at::kSonarMaxRangeM);
  m->min_range_m = static_cast<float>(p2at::kSonarMinRangeM);
  m->cone_rad = static_cast<float>(p2at::kSonarConeRad);
  for (int i = 0; i < p2at::kSonarCount; ++i) {
    m->range_m[i] =
        static_cast<float>(std::clamp(sonar_m_[i], p2at::kSonarMinRangeM, p2at::kSonarMaxRangeM));
    m->pose_x_m[i] = static_cast<float>(p2at::kSonarPoses[i][0]);
    m->pose_y_m[i] = static_cast<float>(p2at::kSonarPoses[i][1]);
    m->pose_yaw_rad[i] = static_cast<float>(p2at::kSonarPoses[i][2]);
  }
}

void Bridge::FillGripper(const p2os::Sip& sip, dbhg::gripper_t* m) const {
  namespace b = p2os::grip_bits;
  const std::uint8_t g = sip.grip_switches;
  const bool holding = !(g & b::kLeftPaddle) && !(g & b::kRightPaddle);
  if (g & b::kPaddlesMoving) {
    m->paddles = dbhg::gripper_t::PADDLES_MOVING;
  } else {
    m->paddles =
        (g & b::kNotOpen) ? dbhg::gripper_t::PADDLES_CLOSED : dbhg::gripper_t::PADDLES_OPEN;
  }
  if ((g & b::kLiftMoving) || (g & b::kLiftNotMaxed)) {
    m->lift = dbhg::gripper_t::LIFT_MOVING;
  } else {
    m->lift = lift_up_ ? dbhg::gripper_t::LIFT_UP : dbhg::gripper_t::LIFT_DOWN;
  }
  // The SIP has limit switches, not positions: the gap and height at the limits.
  const double max_gap = p2at::kPaddleMaxGapM;
  m->paddle_gap_m = static_cast<float>(m->paddles == dbhg::gripper_t::PADDLES_OPEN     ? max_gap
                                       : m->paddles == dbhg::gripper_t::PADDLES_MOVING ? max_gap / 2
                                                                                       : 0.0);
  m->lift_height_m =
      static_cast<float>(m->lift == dbhg::gripper_t::LIFT_UP       ? p2at::kLiftMaxM
                         : m->lift == dbhg::gripper_t::LIFT_MOVING ? p2at::kLiftMaxM / 2
                                                                   : 0.0);
  m->inner_beam_broken = (g & b::kInnerBeam) != 0;
  m->outer_beam_broken = (g & b::kOuterBeam) != 0;
  m->holding = holding && m->paddles == dbhg::gripper_t::PADDLES_CLOSED;
}

void Bridge::FillBumpers(const p2os::Sip& sip, dbhg::bumpers_t* m) const {
  m->count = p2at::kBumperCount;
  const double half = p2at::kLengthM / 2;
  for (int i = 0; i < 5; ++i) {
    // Switch i of a ring is bit 4 - i (sim_ode/wire_devices.cc; Player's p2os reads the same).
    const double y = p2at::kWidthM / 2 - p2at::kWidthM / 10 * (2 * i + 1);
    m->pressed[i] = (sip.front_bumpers >> (4 - i)) & 1;
    m->pose_x_m[i] = static_cast<float>(half);
    m->pose_y_m[i] = static_cast<float>(y);
    m->pressed[5 + i] = (sip.rear_bumpers >> (4 - i)) & 1;
    m->pose_x_m[5 + i] = static_cast<float>(-half);
    m->pose_y_m[5 + i] = static_cast<float>(-y);
  }
}

void Bridge::FillPower(const p2os::Sip& sip, std::int64_t now_us, dbhg::power_t* m) {
  using sim::Device;
  using sim::PowerModel;
  const double v = (sip.has_battery_x10 ? sip.battery_x10 : sip.battery_dv) / 10.0;
  volts_[static_cast<std::size_t>(volts_head_)] = v;
  volts_head_ = (volts_head_ + 1) % static_cast<int>(volts_.size());
  volts_count_ = std::min(volts_count_ + 1, static_cast<int>(volts_.size()));
  double mean = 0.0;
  for (int i = 0; i < volts_count_; ++i) mean += volts_[static_cast<std::size_t>(i)];
  mean /= volts_count_;

  m->count = dbhg::device_t::COUNT;
  double total = 0.0;
  for (int d = 0; d < dbhg::device_t::COUNT; ++d) {
    const std::int8_t state = device_state(d, now_us);
    const bool on = state == dbhg::device_t::STATE_ON || state == dbhg::device_t::STATE_PUBLISHING;
    double w = 0.0;
    if (on && d == kMotors) {
      const double wheels = (std::abs(sip.left_vel) + std::abs(sip.right_vel)) / 2000.0;
      w = PowerModel::MotorsW(wheels);
    } else if (d == dbhg::device_t::CONTROLLER_PC) {
      w = PowerModel::ControllerPcW(
          device_state(kLaser, now_us) == dbhg::device_t::STATE_PUBLISHING,
          device_state(kCamera, now_us) == dbhg::device_t::STATE_PUBLISHING);
    } else if (on) {
      w = PowerModel::NominalW(static_cast<Device>(d), 0.0);
    }
    m->device[d] = static_cast<std::int8_t>(d);
    m->state[d] = state;
    m->device_draw_w[d] = static_cast<float>(w);
    total += w;
  }
  // Charge from the open-circuit voltage of a 12 V lead-acid pack, 11.5 V empty to 13.0 V full
  // (the simulator's model, docs/ROBOT.md), after the drop across 0.02 ohm.
  const double open_circuit = mean + 0.02 * total / std::max(mean, 1.0);
  m->charge_pct = std::clamp((open_circuit - 11.5) / 1.5 * 100.0, 0.0, 100.0);
  m->capacity_wh = config_.capacity_wh;
  m->energy_wh = config_.capacity_wh * m->charge_pct / 100.0;
  m->voltage_v = v;
  m->draw_w = total;
  m->last_request_id = last_request_id_;
}

void Bridge::OnSip(const p2os::Sip& sip, std::int64_t now_us, std::int64_t utime, BridgeFrame* out,
                   std::vector<std::uint8_t>* p2os) {
  using F = dbhg::frame_t;
  // The bridge's watchdog: commands stopped, so the motors stop, well before the firmware's 2 s.
  const std::int64_t timeout_us = static_cast<std::int64_t>(config_.cmd_timeout_s * 1e6);
  if (moving_sent_ && (last_cmd_us_ < 0 || now_us - last_cmd_us_ >= timeout_us)) {
    Send(p2os::EncodeCommandInt(p2os::cmd::kVel, 0), now_us, p2os);
    Send(p2os::EncodeCommandInt(p2os::cmd::kRvel, 0), now_us, p2os);
    moving_sent_ = false;
    ++counters_.watchdog_stops;
  }
  out->channels = 0;
  FillOdometry(sip, &out->odometry);
  Stamp(&out->odometry.header, utime, frame_, &seq_[0]);
  out->channels |= F::HAS_ODOMETRY;
  if (wanted_[kSonar] && sip.sonar_count > 0) {
    FillSonar(sip, &out->sonar);
    Stamp(&out->sonar.header, utime, frame_, &seq_[1]);
    out->channels |= F::HAS_SONAR;
    last_data_us_[kSonar] = now_us;
  }
  if (laser_wanted() && scan_fresh_) {
    dbhg::laser_t& l = out->laser;
    const int n = static_cast<int>(scan_mm_.size());
    l.count = static_cast<std::int16_t>(n);
    l.angle_min_rad = static_cast<float>(-p2at::kLaserFovRad / 2);
    l.angle_increment_rad = static_cast<float>(p2at::kLaserFovRad / (n - 1));
    l.range_max_m = static_cast<float>(p2at::kLaserMaxRangeM);
    l.mount_x_m = static_cast<float>(p2at::kLaserMountXM);
    l.mount_y_m = static_cast<float>(p2at::kLaserMountYM);
    l.mount_yaw_rad = 0.0F;
    for (int i = 0; i < dbhg::laser_t::MAX_RANGES; ++i) {
      l.range_m[i] =
          i < n ? static_cast<float>(scan_mm_[static_cast<std::size_t>(i)] / 1000.0) : 0.0F;
    }
    Stamp(&l.header, utime, frame_, &seq_[2]);
    out->channels |= F::HAS_LASER;
  }
  scan_fresh_ = false;
  if (wanted_[kGripper] && sip.has_io) {
    FillGripper(sip, &out->gripper);
    Stamp(&out->gripper.header, utime, frame_, &seq_[4]);
    out->channels |= F::HAS_GRIPPER;
    last_data_us_[kGripper] = now_us;
  }
  if (wanted_[kBumpers]) {
    FillBumpers(sip, &out->bumpers);
    Stamp(&out->bumpers.header, utime, frame_, &seq_[5]);
    out->channels |= F::HAS_BUMPERS;
    last_data_us_[kBumpers] = now_us;
  }
  FillPower(sip, now_us, &out->power);
  Stamp(&out->power.header, utime, frame_, &seq_[6]);
  out->channels |= F::HAS_POWER;
  Stamp(&out->frame.header, utime, frame_, &seq_[8]);
  out->frame.period_us = static_cast<std::int64_t>(kCyclePeriodS * 1e6);
  out->frame.channels = out->channels;
  out->frame.lockstep = false;
  out->frame.republished = 0;
  ++frame_;
  ++counters_.frames;
}

}  // namespace dbhg::bridge
