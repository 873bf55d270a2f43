#include "sim_ode/sensor_faults.h"

#include <cmath>
#include <cstdlib>

namespace dbhg::sim {
namespace {

const char* FlagName(SensorFaultSpec::Kind kind) {
  switch (kind) {
    case SensorFaultSpec::Kind::kStall:
      return "--stall";
    case SensorFaultSpec::Kind::kRepeat:
      return "--repeat";
    case SensorFaultSpec::Kind::kOdometryJump:
      return "--odometry-jump";
  }
  return "?";
}

std::int32_t ChannelBit(Device d) {
  switch (d) {
    case Device::kEncoders:
      return dbhg::frame_t::HAS_ODOMETRY;
    case Device::kSonar:
      return dbhg::frame_t::HAS_SONAR;
    case Device::kLaser:
      return dbhg::frame_t::HAS_LASER;
    case Device::kCamera:
      return dbhg::frame_t::HAS_BLOBS;
    case Device::kGripper:
      return dbhg::frame_t::HAS_GRIPPER;
    case Device::kBumpers:
      return dbhg::frame_t::HAS_BUMPERS;
    default:
      return 0;
  }
}

// The body of `saved`, the header of `*msg`.
template <class T>
void Freeze(const T& saved, T* msg) {
  const auto header = msg->header;
  *msg = saved;
  msg->header = header;
}

void Repeat(Device d, const FrameMessages& saved, FrameMessages* m) {
  switch (d) {
    case Device::kEncoders:
      Freeze(saved.odometry, &m->odometry);
      break;
    case Device::kSonar:
      Freeze(saved.sonar, &m->sonar);
      break;
    case Device::kLaser:
      Freeze(saved.laser, &m->laser);
      break;
    case Device::kCamera:
      Freeze(saved.blobs, &m->blobs);
      break;
    case Device::kGripper:
      Freeze(saved.gripper, &m->gripper);
      break;
    case Device::kBumpers:
      Freeze(saved.bumpers, &m->bumpers);
      break;
    default:
      break;
  }
}

}  // namespace

SensorFaultSpec ParseSensorFault(SensorFaultSpec::Kind kind, const std::string& text) {
  const std::string flag = FlagName(kind);
  SensorFaultSpec s;
  s.kind = kind;
  if (kind == SensorFaultSpec::Kind::kOdometryJump) {
    const auto at = text.find('@');
    char* end = nullptr;
    const std::string m_text = at == std::string::npos ? text : text.substr(0, at);
    s.jump_m = std::strtod(m_text.c_str(), &end);
    const bool m_ok = !m_text.empty() && *end == '\0' && std::isfinite(s.jump_m);
    const std::string t_text = at == std::string::npos ? "" : text.substr(at + 1);
    s.at_s = std::strtod(t_text.c_str(), &end);
    if (!m_ok || t_text.empty() || *end != '\0' || !std::isfinite(s.at_s) || s.at_s < 0.0 ||
        std::fabs(s.jump_m) > 100.0) {
      throw WorldError(flag + " '" + text +
                       "': expected METRES@SECONDS (|METRES| <= 100, SECONDS >= 0)");
    }
    s.device = Device::kEncoders;
    return s;
  }
  FaultSpec f;
  try {
    f = ParseFaultOverride(text);
  } catch (const WorldError& e) {
    throw WorldError(flag + ": " + e.what());
  }
  if (ChannelBit(f.device) == 0) {
    throw WorldError(flag + " '" + text +
                     "': not a sensor; valid: encoders, sonar, laser, camera, gripper, bumpers");
  }
  s.device = f.device;
  s.at_s = f.at_s;
  s.until_s = f.until_s;
  return s;
}

void SensorFaults::Apply(double now_s, FrameMessages* m) {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const SensorFaultSpec& s = specs_[i];
    const bool active = now_s >= s.at_s && now_s < s.until_s;
    if (s.kind == SensorFaultSpec::Kind::kOdometryJump) {
      if (!active || !(m->channels & dbhg::frame_t::HAS_ODOMETRY)) continue;
      Offset& o = offset_[i];
      if (!o.set) {
        o.dx = s.jump_m * std::cos(m->odometry.theta_rad);
        o.dy = s.jump_m * std::sin(m->odometry.theta_rad);
        o.set = true;
      }
      m->odometry.x_m += o.dx;
      m->odometry.y_m += o.dy;
      continue;
    }
    const std::int32_t bit = ChannelBit(s.device);
    if (!active) {
      saved_[i].reset();
      continue;
    }
    if (s.kind == SensorFaultSpec::Kind::kStall) {
      m->channels &= ~bit;
      m->frame.channels = m->channels;
    } else if (m->channels & bit) {
      if (!saved_[i]) {
        saved_[i] = *m;  // its data at the fault's start is what it repeats
      } else {
        Repeat(s.device, *saved_[i], m);
      }
    }
  }
}

}  // namespace dbhg::sim
