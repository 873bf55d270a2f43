#pragma once

// Sensor faults beyond a device failing (`--fail`, FaultSpec), applied to a built frame before
// it is published (p2at_sim `--stall`, `--repeat`, `--odometry-jump`):
// - stall DEV@T[:U]: the device keeps reporting STATE_PUBLISHING on P2AT_POWER but its channel
//   goes silent (left out of the frame and of P2AT_FRAME.channels) from T until U;
// - repeat DEV@T[:U]: the device publishes, with fresh headers, the data of its message at T
//   again and again until U (a frozen driver);
// - odometry jump M@T: from T on, P2AT_ODOMETRY's pose is displaced by M metres along the
//   odometry heading at T (a slip or an encoder glitch; the truth is unchanged).
// Devices: encoders (P2AT_ODOMETRY), sonar, laser, camera (P2AT_BLOBS), gripper, bumpers.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sim_ode/simulator.h"
#include "sim_ode/world.h"

namespace dbhg::sim {

struct SensorFaultSpec {
  enum class Kind : std::uint8_t { kStall, kRepeat, kOdometryJump };
  Kind kind = Kind::kStall;
  Device device = Device::kLaser;
  double at_s = 0.0;
  double until_s = std::numeric_limits<double>::infinity();
  double jump_m = 0.0;
};

/// Parses a `--stall`/`--repeat` value (DEV@T[:U]) or an `--odometry-jump` value (M@T).
/// @throws WorldError naming the flag and what is valid
SensorFaultSpec ParseSensorFault(SensorFaultSpec::Kind kind, const std::string& text);

class SensorFaults {
 public:
  explicit SensorFaults(std::vector<SensorFaultSpec> specs) : specs_(std::move(specs)) {
    saved_.resize(specs_.size());
    offset_.resize(specs_.size());
  }
  /// Applies the faults active at `now_s` to a frame just built. Call once per new frame.
  void Apply(double now_s, FrameMessages* m);
  bool empty() const { return specs_.empty(); }

 private:
  std::vector<SensorFaultSpec> specs_;
  std::vector<std::optional<FrameMessages>> saved_;  // repeat: the frame at the fault's start
  struct Offset {
    double dx = 0.0, dy = 0.0;
    bool set = false;
  };
  std::vector<Offset> offset_;
};

}  // namespace dbhg::sim
