#include "sequencer/resource_manager.h"

namespace dbhg::sequencer {

namespace {

constexpr std::array<const char*, kDeviceCount> kDeviceNames = {
    "encoders", "sonar", "laser", "camera", "gripper", "bumpers", "motors", "controller_pc"};

bool PolicyForbids(PowerPolicy policy, bool low_charge, core::DataSource data) {
  if (data != core::DataSource::kLaser) return false;
  switch (policy) {
    case PowerPolicy::kNone:
      return false;
    case PowerPolicy::kStrict:
      return true;
    case PowerPolicy::kLenient:
      return low_charge;
  }
  return false;
}

// An OP's allowed data: a derived source (pose-estimate, map) is allowed with what it is made
// from, so that an OP written before they existed, or one that lists only devices' data, does
// not forbid the behaviors that read them.
bool Allowed(const std::optional<std::set<core::DataSource>>& allowed, core::DataSource data) {
  if (!allowed.has_value() || allowed->count(data) != 0) return true;
  const auto from = core::DerivedFrom(data);
  return from.has_value() && allowed->count(*from) != 0;
}

}  // namespace

std::string DeviceName(Device device) { return kDeviceNames[static_cast<int>(device)]; }

std::optional<Device> ParseDevice(const std::string& name) {
  for (int i = 0; i < kDeviceCount; ++i) {
    if (name == kDeviceNames[i]) return static_cast<Device>(i);
  }
  return std::nullopt;
}

std::string DeviceStateName(DeviceState state) {
  switch (state) {
    case DeviceState::kUnknown:
      return "unknown";
    case DeviceState::kOff:
      return "off";
    case DeviceState::kOn:
      return "on";
    case DeviceState::kPublishing:
      return "publishing";
    case DeviceState::kFailed:
      return "failed";
  }
  return "unknown";
}

Device DeviceFor(core::DataSource data) {
  switch (data) {
    case core::DataSource::kPosition:
    case core::DataSource::kOdometry:
    case core::DataSource::kPoseEstimate:  // derived from the odometry (core/vocabulary.h)
    case core::DataSource::kMap:
      return Device::kEncoders;
    case core::DataSource::kSonar:
      return Device::kSonar;
    case core::DataSource::kLaser:
      return Device::kLaser;
    case core::DataSource::kBlobfinder:
      return Device::kCamera;
    case core::DataSource::kGripper:
      return Device::kGripper;
    case core::DataSource::kBumpers:
      return Device::kBumpers;
  }
  return Device::kEncoders;
}

bool Switchable(Device device) {
  return device == Device::kSonar || device == Device::kLaser || device == Device::kCamera ||
         device == Device::kGripper || device == Device::kBumpers;
}

std::vector<Device> DevicesFor(core::DataMask data_mask) {
  std::array<bool, kDeviceCount> used{};
  for (int i = 0; i < core::kDataSourceCount; ++i) {
    const auto data = static_cast<core::DataSource>(i);
    if ((data_mask & core::Bit(data)) != 0) used[static_cast<int>(DeviceFor(data))] = true;
  }
  std::vector<Device> devices;
  for (int i = 0; i < kDeviceCount; ++i) {
    if (used[i] && Switchable(static_cast<Device>(i))) devices.push_back(static_cast<Device>(i));
  }
  return devices;
}

ResourceManager::ResourceManager(ResourceOptions options) : options_(options) {}

void ResourceManager::OnPower(const PowerReport& report) {
  reported_ = true;
  charge_pct_ = report.charge_pct;
  if (charge_pct_ <= options_.lenient_threshold_pct) low_charge_ = true;
  if (charge_pct_ > options_.lenient_resume_pct) low_charge_ = false;
  last_request_id_ = report.last_request_id;
  for (int i = 0; i < kDeviceCount; ++i) {
    state_[i] = report.state[i];
    // A device that publishes again (a repaired or late sensor) is usable again.
    if (state_[i] == DeviceState::kPublishing) not_starting_[i] = false;
  }
}

void ResourceManager::MarkNotStarting(Device device) {
  not_starting_[static_cast<int>(device)] = true;
}

bool ResourceManager::DeviceUsable(Device device) const {
  const int i = static_cast<int>(device);
  return state_[i] != DeviceState::kFailed && !not_starting_[i];
}

std::set<core::DataSource> ResourceManager::Available(
    PowerPolicy policy, const std::optional<std::set<core::DataSource>>& allowed) const {
  std::set<core::DataSource> available;
  for (int i = 0; i < core::kDataSourceCount; ++i) {
    const auto data = static_cast<core::DataSource>(i);
    if (!Allowed(allowed, data)) continue;
    if (PolicyForbids(policy, low_charge_, data)) continue;
    if (!DeviceUsable(DeviceFor(data))) continue;
    available.insert(data);
  }
  return available;
}

std::vector<std::string> ResourceManager::Unavailable(
    PowerPolicy policy, const std::optional<std::set<core::DataSource>>& allowed) const {
  std::vector<std::string> reasons;
  for (int i = 0; i < core::kDataSourceCount; ++i) {
    const auto data = static_cast<core::DataSource>(i);
    const std::string name(core::Name(data));
    const Device device = DeviceFor(data);
    if (!Allowed(allowed, data)) {
      reasons.push_back(name + ": not allowed by the OP");
    } else if (PolicyForbids(policy, low_charge_, data)) {
      reasons.push_back(name + ": forbidden by power policy " + PolicyName(policy) +
                        (policy == PowerPolicy::kLenient ? " (charge at or below 15 %)" : ""));
    } else if (state_[static_cast<int>(device)] == DeviceState::kFailed) {
      reasons.push_back(name + ": device " + DeviceName(device) + " failed");
    } else if (not_starting_[static_cast<int>(device)]) {
      reasons.push_back(name + ": device " + DeviceName(device) +
                        " was switched on but never published");
    }
  }
  return reasons;
}

std::vector<Device> ResourceManager::ToSwitchOn(core::DataMask needed) const {
  std::vector<Device> devices;
  for (Device d : DevicesFor(needed)) {
    const DeviceState s = state(d);
    if (s == DeviceState::kOff || s == DeviceState::kUnknown) devices.push_back(d);
  }
  return devices;
}

std::vector<Device> ResourceManager::NotReady(core::DataMask needed) const {
  std::vector<Device> devices;
  if (needed != 0 && !DeviceUsable(Device::kEncoders)) {
    for (auto data : {core::DataSource::kPosition, core::DataSource::kOdometry}) {
      if ((needed & core::Bit(data)) != 0) {
        devices.push_back(Device::kEncoders);
        break;
      }
    }
  }
  for (Device d : DevicesFor(needed)) {
    if (state(d) != DeviceState::kPublishing) devices.push_back(d);
  }
  return devices;
}

bool ResourceManager::Ready(core::DataMask needed) const { return NotReady(needed).empty(); }

std::vector<Device> ResourceManager::ToSwitchOff(core::DataMask needed) const {
  std::array<bool, kDeviceCount> keep{};
  for (Device d : DevicesFor(needed)) keep[static_cast<int>(d)] = true;
  std::vector<Device> devices;
  for (int i = 0; i < kDeviceCount; ++i) {
    const auto d = static_cast<Device>(i);
    if (!Switchable(d) || keep[i]) continue;
    if (state_[i] == DeviceState::kOn || state_[i] == DeviceState::kPublishing) {
      devices.push_back(d);
    }
  }
  return devices;
}

}  // namespace dbhg::sequencer
