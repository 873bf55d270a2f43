#pragma once

// p2at_bridge's logic with no bus, no clock and no serial line: P2OS SIPs and LMS200 scans in,
// the frame of LCM messages p2at_sim publishes in real time out (docs/CONTRACTS.md); P2AT_CMD
// and P2AT_DEVICE_CMD in, P2OS command bytes out. It owns the device power states it reports on
// P2AT_POWER and its own command watchdog. docs/ROBOT.md describes the mapping.

#include <array>
#include <cstdint>
#include <vector>

#include "dbhg/bumpers_t.hpp"
#include "dbhg/cmd_t.hpp"
#include "dbhg/device_cmd_t.hpp"
#include "dbhg/frame_t.hpp"
#include "dbhg/gripper_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/sonar_t.hpp"
#include "sim_ode/wire/p2os.h"

namespace dbhg::bridge {

struct BridgeConfig {
  double start_x_m = 0.0;  ///< the robot's pose in the world frame when the bridge starts
  double start_y_m = 0.0;
  double start_theta_rad = 0.0;
  bool have_laser = true;      ///< a laser port was given
  int laser_digout = 0;        ///< digital output powering the laser; -1: none (always powered)
  double cmd_timeout_s = 0.5;  ///< no P2AT_CMD for this long: the bridge stops the motors
  double capacity_wh = 259.0;  ///< three 12 V 7.2 Ah batteries (DESIGN.md section 12)
  std::array<bool, 8> initially_on{true, true, true, true, true, true, true, true};
};

/// One frame's messages; `channels` has the frame_t::HAS_* bits of those filled.
struct BridgeFrame {
  std::int32_t channels = 0;
  dbhg::odometry_t odometry{};
  dbhg::sonar_t sonar{};
  dbhg::laser_t laser{};
  dbhg::gripper_t gripper{};
  dbhg::bumpers_t bumpers{};
  dbhg::power_t power{};
  dbhg::frame_t frame{};
};

class Bridge {
 public:
  struct Counters {
    std::uint64_t frames = 0;
    std::uint64_t commands = 0;
    std::uint64_t watchdog_stops = 0;  ///< times the bridge zeroed the velocities itself
    std::uint64_t scans = 0;
    std::uint64_t scans_dropped = 0;  ///< wrong beam count
  };

  explicit Bridge(const BridgeConfig& config);

  /// The commands that put the robot's devices in their initial states (after OPEN).
  void Start(std::int64_t now_us, std::vector<std::uint8_t>* p2os);
  /// The controller's command: VEL and RVEL, GRIPPER when it changes (or every second).
  void OnCommand(const dbhg::cmd_t& cmd, std::int64_t now_us, std::vector<std::uint8_t>* p2os);
  /// The Resource Manager's switches: SONAR, ENABLE, DIGOUT (laser), the rest logically.
  void OnDeviceCommand(const dbhg::device_cmd_t& cmd, std::int64_t now_us,
                       std::vector<std::uint8_t>* p2os);
  /// A blobfinder message was seen on the bus (the camera is not on P2OS).
  void OnBlobs(std::int64_t now_us);
  /// A laser scan [mm] arrived.
  void OnScan(const std::vector<std::uint16_t>& ranges_mm, std::int64_t now_us);
  /// A SIP arrived at `now_us` (monotonic), stamped `utime` (CLOCK_REALTIME): fills the frame.
  /// Runs the watchdog, which may append a stop to `p2os`.
  void OnSip(const wire::p2os::Sip& sip, std::int64_t now_us, std::int64_t utime, BridgeFrame* out,
             std::vector<std::uint8_t>* p2os);
  /// Appends a PULSE when nothing was sent for a second (keeps the link alive).
  void KeepAlive(std::int64_t now_us, std::vector<std::uint8_t>* p2os);

  /// Whether the laser should stream (switched on and present).
  bool laser_wanted() const { return config_.have_laser && wanted_[kLaser]; }
  /// The device_t::STATE_* of device `d` now.
  std::int8_t device_state(int d, std::int64_t now_us) const;
  const Counters& counters() const { return counters_; }

 private:
  static constexpr int kSonar = 1, kLaser = 2, kCamera = 3, kGripper = 4, kBumpers = 5, kMotors = 6;
  void Send(const std::vector<std::uint8_t>& bytes, std::int64_t now_us,
            std::vector<std::uint8_t>* p2os);
  void SendGripper(std::int8_t command, std::int64_t now_us, std::vector<std::uint8_t>* p2os);
  void Switch(int device, bool on, std::int64_t now_us, std::vector<std::uint8_t>* p2os);
  void FillOdometry(const wire::p2os::Sip& sip, dbhg::odometry_t* m);
  void FillSonar(const wire::p2os::Sip& sip, dbhg::sonar_t* m);
  void FillGripper(const wire::p2os::Sip& sip, dbhg::gripper_t* m) const;
  void FillBumpers(const wire::p2os::Sip& sip, dbhg::bumpers_t* m) const;
  void FillPower(const wire::p2os::Sip& sip, std::int64_t now_us, dbhg::power_t* m);

  BridgeConfig config_;
  Counters counters_;
  std::array<bool, 8> wanted_{};
  std::array<std::int64_t, 8> switched_us_{};   // when each device was last switched
  std::array<std::int64_t, 8> last_data_us_{};  // its last data (-1: none since switched on)
  std::array<std::int64_t, 9> seq_{};
  std::int64_t frame_ = 0;
  std::int64_t last_request_id_ = 0;

  // Odometry: 15-bit counters and the 12-bit heading, accumulated from the first SIP.
  bool have_sip_ = false;
  int last_x_raw_ = 0, last_y_raw_ = 0, last_theta_raw_ = 0;
  std::int64_t x_counts_ = 0, y_counts_ = 0, theta_counts_ = 0;
  bool motors_reported_ = false;
  std::array<double, 16> sonar_m_{};
  std::vector<std::uint16_t> scan_mm_;
  bool scan_fresh_ = false;

  // Commands and the watchdog.
  std::int64_t last_cmd_us_ = -1;
  std::int64_t last_sent_us_ = -1;
  bool moving_sent_ = false;
  std::int8_t last_gripper_ = 0;
  std::int64_t last_gripper_us_ = -1;
  bool lift_up_ = false;  // the SIP tells the lift is at a limit, not which one

  // Battery: the SIP's 0.1 V steps averaged over 5 s.
  std::array<double, 50> volts_{};
  int volts_count_ = 0;
  int volts_head_ = 0;
};

}  // namespace dbhg::bridge
