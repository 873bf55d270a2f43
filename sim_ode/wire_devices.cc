#include "sim_ode/wire_devices.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "dbhg/device_t.hpp"
#include "sim_ode/p2at.h"

namespace dbhg::sim {
namespace {

namespace p2os = wire::p2os;
namespace lms = wire::lms200;

int Round(double v) { return static_cast<int>(std::lround(v)); }

using geometry::WrapAngle;

std::uint8_t GripSwitches(const Gripper& g) {
  namespace b = p2os::grip_bits;
  std::uint8_t s = 0;
  const Gripper::Paddles paddles = g.paddles();
  if (paddles != Gripper::Paddles::kOpen) s |= b::kNotOpen;
  if (paddles == Gripper::Paddles::kMoving) s |= b::kPaddlesMoving;
  // The paddle contacts (active low) close on an object held between them.
  if (!g.holding()) s |= b::kLeftPaddle | b::kRightPaddle;
  if (g.lift() == Gripper::Lift::kMoving) s |= b::kLiftNotMaxed | b::kLiftMoving;
  if (g.outer_beam_broken()) s |= b::kOuterBeam;
  if (g.inner_beam_broken()) s |= b::kInnerBeam;
  return s;
}

}  // namespace

P2osDevice::P2osDevice(Simulator* sim) : sim_(sim) {}

void P2osDevice::Receive(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>* out) {
  reader_.Feed(data, n);
  p2os::Packet packet;
  while (reader_.Next(&packet)) Handle(packet, out);
}

void P2osDevice::Handle(const p2os::Packet& packet, std::vector<std::uint8_t>* out) {
  const std::uint8_t type = packet.type();
  const bool bare = packet.size == 1;
  auto echo = [&](std::uint8_t sync) {
    const auto bytes = p2os::EncodeCommand(sync);
    out->insert(out->end(), bytes.begin(), bytes.end());
  };
  switch (state_) {
    case State::kWaitSync0:
      if (bare && type == p2os::cmd::kSync0) {
        echo(p2os::cmd::kSync0);
        state_ = State::kWaitSync1;
      }
      return;
    case State::kWaitSync1:
    case State::kWaitSync2: {
      const std::uint8_t expected =
          state_ == State::kWaitSync1 ? p2os::cmd::kSync1 : p2os::cmd::kSync2;
      if (bare && type == expected && expected == p2os::cmd::kSync1) {
        echo(p2os::cmd::kSync1);
        state_ = State::kWaitSync2;
      } else if (bare && type == expected) {
        const auto reply = p2os::EncodeSync2Reply("dbhg_sim", "Pioneer", "p2at");
        out->insert(out->end(), reply.begin(), reply.end());
        state_ = State::kConnected;
      } else if (bare && type == p2os::cmd::kSync0) {
        echo(p2os::cmd::kSync0);  // the client started over
        state_ = State::kWaitSync1;
      } else {
        state_ = State::kWaitSync0;
      }
      return;
    }
    case State::kConnected:
    case State::kOpen: {
      p2os::Command c;
      if (!p2os::DecodeCommand(packet, &c)) {
        ++counters_.malformed;
        return;
      }
      ++counters_.commands;
      Execute(c);
      return;
    }
  }
}

void P2osDevice::Power(std::int8_t device, bool on) {
  dbhg::device_cmd_t d{};
  d.count = 1;
  d.device[0] = device;
  d.on[0] = on;
  sim_->ApplyDeviceCommand(d);
}

void P2osDevice::Drive() {
  // Every command restarts the firmware's watchdog with the velocities in force.
  drive_.gripper_set = false;
  drive_.camera_set = false;
  sim_->SetCommand(drive_);
}

void P2osDevice::Execute(const p2os::Command& c) {
  namespace k = p2os::cmd;
  const bool has_int = c.arg == p2os::Command::Arg::kInt;
  switch (c.number) {
    case k::kPulse:
      Drive();
      return;
    case k::kOpen:
      state_ = State::kOpen;
      return;
    case k::kClose:
      // The server stops the robot and waits for a new handshake.
      drive_.velocity_m_s = 0.0;
      drive_.rotation_velocity_rad_s = 0.0;
      Drive();
      state_ = State::kWaitSync0;
      return;
    case k::kEnable:
      if (has_int) Power(dbhg::device_t::MOTORS, c.value != 0);
      Drive();
      return;
    case k::kSonar:
      if (has_int) Power(dbhg::device_t::SONAR, c.value != 0);
      Drive();
      return;
    case k::kVel:
      if (has_int) drive_.velocity_m_s = c.value / 1000.0;
      Drive();
      return;
    case k::kRvel:
      if (has_int) drive_.rotation_velocity_rad_s = c.value * p2at::kDeg;
      Drive();
      return;
    case k::kVel2:
      if (has_int) {
        // ARIA sends the two bytes as one signed short (left high, right low): a negative short
        // travels as its magnitude after 0x1B, so rebuild the short's bits first.
        const int u = c.value & 0xFFFF;
        const double right = static_cast<std::int8_t>(u & 0xFF) * p2os::kVel2DivisorMmS / 1000.0;
        const double left = static_cast<std::int8_t>(u >> 8) * p2os::kVel2DivisorMmS / 1000.0;
        drive_.velocity_m_s = (left + right) / 2;
        drive_.rotation_velocity_rad_s = (right - left) / p2at::kEffectiveTrackM;
      }
      Drive();
      return;
    case k::kStop:
      drive_.velocity_m_s = 0.0;
      drive_.rotation_velocity_rad_s = 0.0;
      Drive();
      return;
    case k::kDigout:
      if (has_int) {
        const auto mask = static_cast<std::uint8_t>((c.value >> 8) & 0xFF);
        const auto levels = static_cast<std::uint8_t>(c.value & 0xFF);
        const auto next = static_cast<std::uint8_t>((digout_ & ~mask) | (levels & mask));
        // The selected level is applied even when unchanged: the laser may have started off.
        const std::uint8_t laser_bit = 1U << kLaserPowerDigout;
        if (mask & laser_bit) Power(dbhg::device_t::LASER, (next & laser_bit) != 0);
        digout_ = next;
      }
      Drive();
      return;
    case k::kGripper: {
      Gripper::Command g = Gripper::Command::kNone;
      switch (has_int ? c.value : 0) {
        case p2os::gripper::kOpen:
          g = Gripper::Command::kOpen;
          break;
        case p2os::gripper::kClose:
          g = Gripper::Command::kClose;
          break;
        case p2os::gripper::kStop:
        case p2os::gripper::kLiftStop:
          g = Gripper::Command::kStop;
          break;
        case p2os::gripper::kLiftUp:
          g = Gripper::Command::kLiftUp;
          break;
        case p2os::gripper::kLiftDown:
          g = Gripper::Command::kLiftDown;
          break;
        default:
          ++counters_.unknown_commands;
          break;
      }
      dbhg::cmd_t cmd = drive_;
      cmd.camera_set = false;
      cmd.gripper_set = g != Gripper::Command::kNone;
      cmd.gripper = static_cast<std::int8_t>(g);
      sim_->SetCommand(cmd);
      return;
    }
    default:
      ++counters_.unknown_commands;  // P2OS ignores what it does not know
      return;
  }
}

p2os::Sip P2osDevice::BuildSip(const FrameMessages& frame) const {
  p2os::Sip sip;
  // Position in the microcontroller's own frame: where it started, heading along x.
  const Pose2 start = sim_->world().start;
  const Pose2 odo = sim_->odometry_pose();
  const double c = std::cos(start.theta_rad);
  const double s = std::sin(start.theta_rad);
  const double dx = odo.x_m - start.x_m;
  const double dy = odo.y_m - start.y_m;
  const double x_mm = (c * dx + s * dy) * 1000.0;
  const double y_mm = (-s * dx + c * dy) * 1000.0;
  const auto counter = [](double mm) {
    int v = Round(mm / p2os::kDistConvMm) % p2os::kPositionModulus;
    if (v < 0) v += p2os::kPositionModulus;
    return static_cast<std::uint16_t>(v);
  };
  sip.x_raw = counter(x_mm);
  sip.y_raw = counter(y_mm);
  sip.theta_raw = static_cast<std::int16_t>(std::clamp(
      Round(WrapAngle(odo.theta_rad - start.theta_rad) / p2os::kAngleConvRad), -2048, 2047));
  const dbhg::odometry_t& o = frame.odometry;
  const bool have_odometry = (frame.channels & dbhg::frame_t::HAS_ODOMETRY) != 0;
  sip.left_vel = static_cast<std::int16_t>(have_odometry ? Round(o.left_wheel_m_s * 1000.0) : 0);
  sip.right_vel = static_cast<std::int16_t>(have_odometry ? Round(o.right_wheel_m_s * 1000.0) : 0);
  sip.moving = sip.left_vel != 0 || sip.right_vel != 0;
  const double volts = std::clamp(frame.power.voltage_v, 0.0, 25.5);
  sip.battery_dv = static_cast<std::uint8_t>(Round(volts * 10.0));
  sip.left_stall = have_odometry && o.stalled;
  sip.right_stall = sip.left_stall;
  if (frame.channels & dbhg::frame_t::HAS_BUMPERS) {
    // Bit 4 is switch 0 of the ring, bit 0 switch 4 (Player reads them from the top bit down).
    for (int i = 0; i < 5; ++i) {
      if (frame.bumpers.pressed[i]) sip.front_bumpers |= static_cast<std::uint8_t>(1U << (4 - i));
      if (frame.bumpers.pressed[5 + i])
        sip.rear_bumpers |= static_cast<std::uint8_t>(1U << (4 - i));
    }
  }
  sip.control = sip.theta_raw;
  if (sim_->motors_enabled()) sip.flags |= p2os::kFlagMotors;
  const DeviceState sonar = sim_->device_state(Device::kSonar);
  if (sonar == DeviceState::kOn || sonar == DeviceState::kPublishing) {
    sip.flags |= p2os::kFlagSonars;
  }
  if (frame.channels & dbhg::frame_t::HAS_SONAR) {
    sip.sonar_count = std::min<int>(frame.sonar.count, p2os::Sip::kMaxSonarReadings);
    for (int i = 0; i < sip.sonar_count; ++i) {
      sip.sonar_number[i] = static_cast<std::uint8_t>(i);
      sip.sonar_range[i] = static_cast<std::uint16_t>(std::clamp(
          Round(static_cast<double>(frame.sonar.range_m[i]) * 1000.0 / p2os::kRangeConvMm), 0,
          0xFFFF));
    }
  }
  sip.has_io = true;
  sip.grip_switches = GripSwitches(sim_->gripper());
  sip.digout = digout_;
  sip.has_battery_x10 = true;
  sip.battery_x10 = sip.battery_dv;
  return sip;
}

void P2osDevice::AppendSip(const FrameMessages& frame, std::vector<std::uint8_t>* out) {
  if (state_ != State::kOpen) return;
  if (!p2os::EncodeSip(BuildSip(frame), &payload_)) return;
  p2os::AppendPacket(payload_.data(), payload_.size(), out);
  ++counters_.sips;
}

Lms200Device::Lms200Device(const Simulator* sim, int readings) : sim_(sim), readings_(readings) {}

bool Lms200Device::UpdatePower() {
  const DeviceState s = sim_->device_state(Device::kLaser);
  const bool powered = s == DeviceState::kOn || s == DeviceState::kPublishing;
  if (powered && !was_powered_) {
    // Power came back: the scanner boots at 9600 baud, not streaming.
    streaming_ = false;
    baud_ = 9600;
  }
  was_powered_ = powered;
  return powered;
}

void Lms200Device::Reply(std::uint8_t command, const std::vector<std::uint8_t>& data,
                         std::vector<std::uint8_t>* out) {
  std::vector<std::uint8_t> body = data;
  body.push_back(0x00);  // status: no error
  lms::AppendTelegram(lms::kReplyAddress, command, body.data(), body.size(), out);
}

void Lms200Device::Receive(const std::uint8_t* data, std::size_t n,
                           std::vector<std::uint8_t>* out) {
  if (!UpdatePower()) {
    reader_.Reset();
    return;  // a scanner without power hears nothing
  }
  reader_.Feed(data, n);
  lms::Telegram t;
  while (reader_.Next(&t)) Handle(t, out);
}

void Lms200Device::Handle(const lms::Telegram& t, std::vector<std::uint8_t>* out) {
  ++counters_.requests;
  if (t.command == lms::cmd::kModeChange && t.size >= 1) {
    bool ok = true;
    switch (t.data[0]) {
      case lms::mode::kInstallation:
        ok = t.size == 9 && std::memcmp(&t.data[1], "SICK_LMS", 8) == 0;
        break;
      case lms::mode::kContinuousAll:
        streaming_ = true;
        break;
      case lms::mode::kStopContinuous:
        streaming_ = false;
        break;
      case lms::mode::kBaud38400:
        baud_ = 38400;
        break;
      case lms::mode::kBaud19200:
        baud_ = 19200;
        break;
      case lms::mode::kBaud9600:
        baud_ = 9600;
        break;
      case lms::mode::kBaud500k:
        baud_ = 500000;
        break;
      default:
        ok = false;
        break;
    }
    if (!ok) ++counters_.refused;
    out->push_back(lms::kAck);
    Reply(lms::cmd::kModeChangeReply, {static_cast<std::uint8_t>(ok ? 0x00 : 0x01)}, out);
    return;
  }
  if (t.command == lms::cmd::kVariant && t.size == 4) {
    const int width = t.data[0] | (t.data[1] << 8);
    const int res = t.data[2] | (t.data[3] << 8);
    // The simulated scanner's resolution is the world's; other variants are refused.
    const bool ok =
        width == 180 && ((res == 100 && readings_ == 181) || (res == 50 && readings_ == 361));
    if (!ok) ++counters_.refused;
    out->push_back(lms::kAck);
    Reply(lms::cmd::kVariantReply,
          {static_cast<std::uint8_t>(ok ? 1 : 0), t.data[0], t.data[1], t.data[2], t.data[3]}, out);
    return;
  }
  ++counters_.refused;
  out->push_back(lms::kNak);
}

void Lms200Device::AppendScan(const FrameMessages& frame, std::vector<std::uint8_t>* out) {
  if (!UpdatePower() || !streaming_ || !(frame.channels & dbhg::frame_t::HAS_LASER)) return;
  std::uint16_t mm[dbhg::laser_t::MAX_RANGES];
  const int n = std::clamp<int>(frame.laser.count, 0, dbhg::laser_t::MAX_RANGES);
  for (int i = 0; i < n; ++i) {
    mm[i] = static_cast<std::uint16_t>(
        std::clamp(Round(static_cast<double>(frame.laser.range_m[i]) * 1000.0), 0,
                   static_cast<int>(lms::kRangeMask)));
  }
  const auto bytes = lms::EncodeScan(mm, n, 0x00);
  out->insert(out->end(), bytes.begin(), bytes.end());
  ++counters_.scans;
}

}  // namespace dbhg::sim
