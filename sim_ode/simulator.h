#pragma once

// The P2AT simulator with no bus and no clock: the robot (ODE physics, P2OS-like firmware with
// acceleration limits and the 2 s watchdog), its sensors, gripper, camera, battery, device
// switching and faults. A caller applies commands, steps one frame period at a time, and asks
// for the frame's messages (the LCM types of the channels), exactly as p2at_sim publishes them.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "dbhg/blobs_t.hpp"
#include "dbhg/bumpers_t.hpp"
#include "dbhg/cmd_t.hpp"
#include "dbhg/device_cmd_t.hpp"
#include "dbhg/frame_t.hpp"
#include "dbhg/gripper_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/sonar_t.hpp"
#include "dbhg/truth_t.hpp"
#include "sim_ode/battery.h"
#include "sim_ode/gripper.h"
#include "sim_ode/rng.h"
#include "sim_ode/world.h"

namespace dbhg::sim {

class Physics;

struct SimOptions {
  std::uint64_t seed = 1;
  int substeps_per_frame = 10;  // physics step = 100 ms / substeps
};

/// Every message of one frame; `channels` holds the frame_t::HAS_* bits of those present.
struct FrameMessages {
  std::int32_t channels = 0;
  dbhg::odometry_t odometry{};
  dbhg::sonar_t sonar{};
  dbhg::laser_t laser{};
  dbhg::blobs_t blobs{};
  dbhg::gripper_t gripper{};
  dbhg::bumpers_t bumpers{};
  dbhg::power_t power{};
  dbhg::truth_t truth{};
  dbhg::frame_t frame{};
};

/// The same numbers as device_t::STATE_*.
enum class DeviceState : std::uint8_t { kOff = 0, kOn = 1, kPublishing = 2, kFailed = 3 };

class Simulator {
 public:
  static constexpr std::int64_t kPeriodUs = 100000;

  Simulator(const WorldSpec& world, const SimOptions& options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// The controller's command, in force from now (resets the firmware watchdog).
  void SetCommand(const dbhg::cmd_t& cmd);
  /// Points the pan/tilt unit (within its limits); what SetCommand does with `camera_set`.
  void SetCamera(double pan_rad, double tilt_rad);
  /// Switches devices; failed devices, the encoders and the controller PC ignore it.
  void ApplyDeviceCommand(const dbhg::device_cmd_t& cmd);
  /// Advances one frame period (100 ms of simulated time).
  void Step();
  /// The messages due at the current frame, stamped with its sim time, frame number and each
  /// channel's next sequence number. Call once per frame.
  void BuildFrame(bool lockstep, FrameMessages* out);

  std::int64_t frame() const { return frame_; }
  std::int64_t now_us() const { return now_us_; }
  double now_s() const { return static_cast<double>(now_us_) * 1e-6; }
  const WorldSpec& world() const { return world_; }

  DeviceState device_state(Device d) const;
  Pose2 truth_pose() const;
  Pose2 odometry_pose() const { return Pose2{odo_x_, odo_y_, odo_th_}; }
  double truth_velocity_m_s() const;
  const Battery& battery() const { return battery_; }
  /// Total draw [W] as last reported in P2AT_POWER.
  double draw_w() const { return draw_total_w_; }
  double device_draw_w(Device d) const { return draw_w_[static_cast<int>(d)]; }
  const Gripper& gripper() const { return gripper_; }
  int target_count() const { return static_cast<int>(targets_.size()); }
  Vec2 target_position(int i) const { return targets_[i].position; }
  /// truth_t::TARGET_* of target i.
  int target_state(int i) const { return targets_[i].state; }
  int collisions() const { return collisions_; }
  bool stuck() const { return stuck_; }
  double path_length_m() const { return path_length_m_; }
  bool motors_enabled() const;

 private:
  struct DeviceRuntime {
    bool powered = true;
    bool failed = false;
    bool published = false;  // data published since it was last switched on
    std::int64_t on_since_us = 0;
    std::int64_t warmup_us = 0;
  };
  struct TargetRuntime {
    Vec2 position;
    double z_m = 0.0;
    int state = 0;  // truth_t::TARGET_*
  };
  struct StuckSample {
    Vec2 position;
    bool moving_commanded = false;
  };

  bool DataAvailable(Device d) const;
  /// Draws [W] of every device but the motors in their present state; @return their sum.
  double FixedDraws(std::array<double, kDeviceCount>* w) const;
  void UpdateFaults();
  void Substep(double dt_s);
  void UpdateOdometry(double dt_s);
  void UpdateTargetsAndGripper(double dt_s);
  void UpdateStuck();
  Vec2 RobotToWorld(const Pose2& pose, double x_m, double y_m) const;

  void FillOdometry(dbhg::odometry_t* m);
  void FillSonar(dbhg::sonar_t* m);
  void FillLaser(dbhg::laser_t* m);
  void FillBlobs(dbhg::blobs_t* m);
  void FillGripper(dbhg::gripper_t* m) const;
  void FillBumpers(dbhg::bumpers_t* m) const;
  void FillPower(dbhg::power_t* m);
  void FillTruth(dbhg::truth_t* m) const;

  WorldSpec world_;
  SimOptions options_;
  std::unique_ptr<Physics> physics_;
  std::int64_t now_us_ = 0;
  std::int64_t frame_ = 0;
  std::array<std::int64_t, 9> seq_{};

  // Firmware.
  double cmd_v_m_s_ = 0.0;
  double cmd_w_rad_s_ = 0.0;
  std::int64_t last_cmd_us_ = -1;  // none yet: the motors hold still
  double ramp_v_m_s_ = 0.0;
  double ramp_w_rad_s_ = 0.0;
  double wheel_target_l_m_s_ = 0.0;
  double wheel_target_r_m_s_ = 0.0;
  int stall_frames_ = 0;
  bool stalled_ = false;

  // Devices and power.
  std::array<DeviceRuntime, kDeviceCount> devices_{};
  std::int64_t last_request_id_ = 0;
  Battery battery_;
  std::array<double, kDeviceCount> draw_w_{};
  std::array<double, kDeviceCount> draw_factor_{};
  double draw_total_w_ = 0.0;
  double motors_energy_j_ = 0.0;  // over the current period
  double motors_period_w_ = 0.0;  // average of the last period

  // Odometry.
  double odo_x_ = 0.0;
  double odo_y_ = 0.0;
  double odo_th_ = 0.0;
  double odo_scale_l_ = 1.0;
  double odo_scale_r_ = 1.0;
  double odo_dist_period_m_ = 0.0;
  double odo_turn_period_rad_ = 0.0;
  double odo_left_period_m_ = 0.0;
  double odo_right_period_m_ = 0.0;

  // Gripper, camera, targets.
  Gripper gripper_;
  double pan_rad_ = 0.0;
  double tilt_rad_ = 0.0;
  double pan_target_rad_ = 0.0;
  double tilt_target_rad_ = 0.0;
  std::vector<TargetRuntime> targets_;
  int delivered_ = 0;

  // Contacts, truth.
  std::array<bool, 10> bumper_pressed_{};
  bool in_contact_ = false;
  double free_s_ = 1e9;  // time since the chassis last touched static geometry
  int collisions_ = 0;
  double path_length_m_ = 0.0;
  Vec2 last_position_;
  std::vector<StuckSample> stuck_ring_;
  int stuck_head_ = 0;
  int stuck_filled_ = 0;
  bool stuck_ = false;

  Rng rng_odometry_;
  Rng rng_sonar_;
  Rng rng_laser_;
  Rng rng_camera_;
  Rng rng_power_;
  Rng rng_battery_;
};

}  // namespace dbhg::sim
