#pragma once

// The Resource Manager (paper 3.2, DESIGN.md section 12 "Resources and power"): what data the
// robot can supply now, from P2AT_POWER (devices on, publishing, off, failed; battery) and the
// OP's power policy and allowed data; and which devices to switch on before a hierarchy runs and
// off once no running hierarchy needs them. Plain class: no bus, no clock.
//
// - Off but allowed is plannable (the manager switches it on); failed and forbidden are not.
// - `none`: every data source; `strict`: range sensing by sonar only (laser forbidden);
//   `lenient`: laser allowed until the charge falls to 15 %, then sonar only (with 1 % of
//   hysteresis, so a noisy gauge cannot flap the plan).
// - A device switched on that does not publish within the executive's timeout is treated as
//   failed until a report shows it publishing.

#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/vocabulary.h"
#include "sequencer/model.h"

namespace dbhg::sequencer {

/// Device ids: the same values as dbhg::device_t (checked in hierarchy_msg.cc).
enum class Device : std::uint8_t {
  kEncoders = 0,
  kSonar,
  kLaser,
  kCamera,
  kGripper,
  kBumpers,
  kMotors,
  kControllerPc,
};
inline constexpr int kDeviceCount = 8;

enum class DeviceState : std::uint8_t {
  kUnknown = 0,  ///< never reported
  kOff,
  kOn,  ///< powered, no data yet
  kPublishing,
  kFailed,
};

/// Lower-case device name ("laser", "camera", "controller_pc").
std::string DeviceName(Device device);
std::optional<Device> ParseDevice(const std::string& name);
std::string DeviceStateName(DeviceState state);
using objectives::ParsePolicy;
using objectives::PolicyName;

/// The device that supplies a data source (DESIGN.md section 12).
Device DeviceFor(core::DataSource data);
/// Devices the Resource Manager may switch: sonar, laser, camera, gripper, bumpers.
bool Switchable(Device device);
/// The devices a hierarchy needing `data_mask` uses, switchable ones only, in id order.
std::vector<Device> DevicesFor(core::DataMask data_mask);

/// One P2AT_POWER message.
struct PowerReport {
  double charge_pct = 100.0;
  std::int64_t last_request_id = 0;
  std::array<DeviceState, kDeviceCount> state{};  ///< kUnknown for devices not listed
};

struct DeviceSwitch {
  Device device = Device::kSonar;
  bool on = false;
};

struct ResourceOptions {
  double lenient_threshold_pct = 15.0;  ///< at or below: lenient forbids the laser
  double lenient_resume_pct = 16.0;     ///< above: lenient allows it again
};

class ResourceManager {
 public:
  explicit ResourceManager(ResourceOptions options = ResourceOptions{});

  /// Applies a P2AT_POWER report.
  void OnPower(const PowerReport& report);
  /// The device was switched on but did not publish in time: unavailable until it does.
  void MarkNotStarting(Device device);

  /// The data an OP with this policy and allowed set may plan with now.
  std::set<core::DataSource> Available(
      PowerPolicy policy, const std::optional<std::set<core::DataSource>>& allowed) const;
  /// Why each data source outside Available() is out ("laser: device failed"), in data order.
  std::vector<std::string> Unavailable(
      PowerPolicy policy, const std::optional<std::set<core::DataSource>>& allowed) const;

  /// Needed switchable devices not powered yet (off or never reported), in id order.
  std::vector<Device> ToSwitchOn(core::DataMask needed) const;
  /// Every needed device publishes (the encoders only need not have failed).
  bool Ready(core::DataMask needed) const;
  /// Needed devices that do not publish yet.
  std::vector<Device> NotReady(core::DataMask needed) const;
  /// Switchable devices that are powered (on or publishing) but not needed, in id order.
  std::vector<Device> ToSwitchOff(core::DataMask needed) const;

  DeviceState state(Device device) const { return state_[static_cast<int>(device)]; }
  bool not_starting(Device device) const { return not_starting_[static_cast<int>(device)]; }
  double charge_pct() const { return charge_pct_; }
  bool low_charge() const { return low_charge_; }
  std::int64_t last_request_id() const { return last_request_id_; }
  bool reported() const { return reported_; }

 private:
  bool DeviceUsable(Device device) const;

  ResourceOptions options_;
  std::array<DeviceState, kDeviceCount> state_{};
  std::array<bool, kDeviceCount> not_starting_{};
  double charge_pct_ = 100.0;
  bool low_charge_ = false;
  bool reported_ = false;
  std::int64_t last_request_id_ = 0;
};

}  // namespace dbhg::sequencer
