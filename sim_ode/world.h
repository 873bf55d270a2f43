#pragma once

// World description for the P2AT simulator, parsed once from YAML into typed structs.
// Coordinates are metres in the world frame (x east, y north, z up); angles in the file are
// degrees (`*_deg` keys) and radians here. docs/SIMULATOR.md documents every key.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/geometry.h"

namespace dbhg::sim {

/// Device ids, the same numbers as `dbhg::device_t`.
enum class Device : std::uint8_t {
  kEncoders = 0,
  kSonar = 1,
  kLaser = 2,
  kCamera = 3,
  kGripper = 4,
  kBumpers = 5,
  kMotors = 6,
  kControllerPc = 7,
};
inline constexpr int kDeviceCount = 8;
/// Names used in world files and on the command line (`laser`, `controller_pc`, ...).
const char* DeviceName(Device d);
std::optional<Device> ParseDevice(const std::string& name);

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

/// [m, m, rad] (common/geometry.h).
using geometry::Pose2;

struct WallSpec {
  Vec2 from;
  Vec2 to;
  double thickness_m = 0.1;
  double height_m = 1.0;
};

struct BoxSpec {
  Vec2 center;
  double size_x_m = 0.5;
  double size_y_m = 0.5;
  double yaw_rad = 0.0;
  double height_m = 0.8;
};

struct CylinderSpec {
  Vec2 center;
  double radius_m = 0.1;
  double height_m = 1.0;
};

/// A coloured object the blobfinder sees and the gripper can hold. Targets sit below the sonar
/// and laser planes and do not collide with the robot (see docs/SIMULATOR.md).
struct TargetSpec {
  std::string name;
  Vec2 position;
  std::string color_name;
  std::int32_t color_rgb = 0xFFFF00;
  double radius_m = 0.04;
  double height_m = 0.2;
};

/// Axis-aligned rectangle where a released target counts as delivered.
struct AreaSpec {
  Vec2 center;
  double size_x_m = 1.0;
  double size_y_m = 1.0;
  bool Contains(const Vec2& p) const {
    return p.x >= center.x - size_x_m / 2 && p.x <= center.x + size_x_m / 2 &&
           p.y >= center.y - size_y_m / 2 && p.y <= center.y + size_y_m / 2;
  }
};

struct BatterySpec {
  double capacity_wh = 259.2;  // three 12 V 7.2 Ah lead-acid batteries
  double initial_pct = 100.0;
};

/// Noise levels. Each is a standard deviation unless said otherwise; 0 switches it off.
struct NoiseSpec {
  double sonar_m = 0.02;          // range noise per reading
  double laser_m = 0.01;          // range noise per beam
  double odometry_scale = 0.003;  // per-wheel radius error drawn once per run (fraction)
  double odometry_slip = 0.02;    // per-step wheel travel noise (fraction of the travel)
  double blob_px = 1.0;           // centroid and edge noise
  double blob_range_frac = 0.05;  // blob range estimate, fraction of the range
  double power_scale = 1.0;       // multiplies Table 4's error bands (uniform, +-band)
  double battery_pct = 0.05;      // measurement noise of the reported charge
};

struct FaultSpec {
  Device device = Device::kLaser;
  double at_s = 0.0;
  double until_s = std::numeric_limits<double>::infinity();  // recovers (reported OFF) after
};

struct StuckSpec {
  double window_s = 10.0;
  double distance_m = 0.3;
};

struct WorldSpec {
  std::string name;
  std::string path;  // file it came from, for messages
  Pose2 start;
  std::optional<Vec2> goal;  // informational (plots, experiments)
  std::vector<WallSpec> walls;
  std::vector<BoxSpec> boxes;
  std::vector<CylinderSpec> cylinders;
  std::vector<TargetSpec> targets;
  std::optional<AreaSpec> delivery;
  BatterySpec battery;
  NoiseSpec noise;
  std::vector<FaultSpec> faults;
  StuckSpec stuck;
  int laser_readings = 181;  // 181 (1 deg, 10 Hz) or 361 (0.5 deg, 5 Hz)
  std::array<bool, kDeviceCount> initially_on = {true, true, true, true, true, true, true, true};
};

/// A bad world file or override: the message names file, line, column, field and what is valid.
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Loads and validates a world file. @throws WorldError
WorldSpec LoadWorld(const std::string& path);
/// Same from a YAML string; `origin` names it in messages. @throws WorldError
WorldSpec ParseWorld(const std::string& yaml_text, const std::string& origin);

/// Parses a fault override "DEVICE@T" or "DEVICE@T:UNTIL" (seconds). @throws WorldError
FaultSpec ParseFaultOverride(const std::string& text);
/// Applies "key=value[,key=value]" noise overrides (keys of NoiseSpec). @throws WorldError
void ApplyNoiseOverrides(const std::string& text, NoiseSpec* noise);

/// Named colours of world files ("yellow", ...) or "#RRGGBB". @return false when unknown.
bool ParseColor(const std::string& text, std::int32_t* rgb);

}  // namespace dbhg::sim
