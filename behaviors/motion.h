#pragma once

// Odometry-driven motion: GoToXY and GoToXYT (paper Table 2: turn to the goal first, then drive;
// vote 3 constant) and TurnToHeading.

#include "behaviors/common.h"
#include "core/behavior.h"

namespace dbhg::behaviors {

/// Drives to (x, y) from odometry: turns in place while the bearing error exceeds
/// turn_first_rad, then drives with proportional heading correction, slowing inside slow_m,
/// and stops inside tolerance_m. Inside final_m (0.35 m, at least twice the tolerance) it no
/// longer turns to the goal's bearing: it creeps straight onto the goal, forwards or
/// backwards, once the goal is within 0.6 tolerance across its heading, and otherwise turns
/// slowly to face the goal or put it behind (docs/BEHAVIORS.md, "The last decimetres").
/// Votes 3 (configurable `vote`) on every tick; without odometry it commands a stop.
/// Params: x, y [m] (required), tolerance_m, turn_first_rad, slow_m, final_m,
/// max_speed_m_s, max_rot_rad_s, vote.
class GoToXY : public core::Behavior {
 protected:
  struct Config {
    double x_m = 0.0;
    double y_m = 0.0;
    double tolerance_m = 0.1;
    double turn_first_rad = 0.35;  // 20 deg: turn first, then drive (paper 4.1)
    double slow_m = 0.8;           // start slowing this far from the goal
    double final_m = 0.35;         // the last decimetres: no turning to the goal's bearing
    double k_rot = 1.5;            // [1/s] heading gain
    double vote = 3.0;
    SpeedLimits limits;
  };
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  double DoTick(const core::State& state, core::Action* action) noexcept override;
  /// Sets the velocities towards (x, y); @return true when inside the tolerance (stopped).
  bool DriveTo(const core::State& state, double tolerance_m, core::Action* action) const noexcept;
  /// DriveTo() inside final_m; (dx, dy): goal minus pose. Always false (not yet inside).
  bool FinalApproach(const core::Pose2& pose, double dx, double dy, double tolerance_m,
                     core::Action* action) const noexcept;
  static constexpr double kFinalApproachM = 0.35;
  static constexpr double kFinalCreepM_S = 0.08;
  static constexpr double kFinalRotRad_S = 0.4;

  Config config_;
};

/// GoToXY, then turns in place to theta [rad] (required) within tolerance_rad. Once arrived it
/// keeps turning while the position stays within twice tolerance_m, and drives again only at
/// the heading and outside tolerance_m (docs/BEHAVIORS.md, "The last decimetres").
class GoToXYT final : public GoToXY {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  double DoTick(const core::State& state, core::Action* action) noexcept override;
  void DoReset() noexcept override { arrived_ = false; }

 private:
  double theta_rad_ = 0.0;
  double tolerance_rad_ = 0.1;
  bool arrived_ = false;  ///< reached the position, now turning to theta
};

/// Turns in place to theta [rad] (required); votes `vote` (3) until within tolerance_rad, then 0.
class TurnToHeading final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  double theta_rad_ = 0.0;
  double tolerance_rad_ = 0.1;
  double vote_ = 3.0;
  double k_rot_ = 1.5;
  SpeedLimits limits_;
};

/// Proportional rotation towards a heading error, with a floor so that small errors still
/// overcome skid-steer friction. @return [rad/s]
double TurnRate(double error_rad, double gain, double max_rot_rad_s) noexcept;

}  // namespace dbhg::behaviors
