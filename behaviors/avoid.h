#pragma once

// Range-based obstacle avoidance and recovery: AroundObstacle (sonar or laser, paper Tables 1
// and 2), BackAway, BumperBackOff and StallRecovery.

#include <cstdint>

#include "behaviors/common.h"
#include "core/behavior.h"

namespace dbhg::behaviors {

/// AroundObstacle / LaserAroundObstacle: votes `vote_close` (4 sonar, 7 laser) from the moment a
/// return enters the projected path closer than what the robot's measured forward speed covers
/// in reach_s, plus contact_m, at most threshold_m (threshold-min); while the robot is not
/// driving forward, only a return inside the circle its corners sweep plus side_margin_m, or on
/// the path within contact_m (docs/BEHAVIORS.md, "Near a wall") until it has moved
/// to where nothing is close, 0 otherwise. While the path is obstructed within clear_m it turns
/// towards the more open side (latched for the episode, so it does not dither) and slows down,
/// with no forward motion inside stop_m. Once the path is clear it drives on, steering off the
/// closest return, for at least escape_min_m and then until every return ahead of its flanks is
/// clear_m away or it has driven escape_m; then it votes 0 (paper 4.1). Odometry, when present,
/// measures the distances (without it the episode ends when the path is clear).
/// Params: sensor (sonar|laser, required), threshold_m (0.6), clear_m (threshold + 0.25),
/// escape_min_m (0.25), escape_m (0.6), side_margin_m (0.1), stop_m (0.2), contact_m (0.08),
/// reach_s (1.5), vote_close,
/// max_speed_m_s (0.3), max_rot_rad_s (0.8).
class AroundObstacle final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  void DoReset() noexcept override;
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  struct Config {
    RangeSensor sensor = RangeSensor::kSonar;
    double threshold_m = 0.6;
    double clear_m = 0.85;
    double escape_m = 0.6;
    double escape_min_m = 0.25;
    double side_margin_m = 0.1;
    double stop_m = 0.2;
    double contact_m = 0.08;
    double reach_s = 1.5;
    double vote_close = 4.0;
    std::int64_t episode_us = 10'000'000;
    std::int64_t yield_us = 3'000'000;
    SpeedLimits limits{0.3, 0.8};
  };
  Config config_;
  bool active_ = false;
  std::int64_t episode_since_us_ = 0;
  std::int64_t yield_until_us_ = -1;
  double turn_sign_ = 1.0;
  bool clear_since_valid_ = false;
  core::Pose2 clear_since_;  ///< where the path became clear in this episode
};

/// BackAway: when the front gap falls below too_close_m (front-blocked) it reverses slowly on
/// sonar until the gap reaches clearance_m (front-clear), stopping if the rear gap drops below
/// rear_stop_m. Votes `vote` (5) while reversing. Params: too_close_m (0.25), clearance_m (0.5),
/// rear_stop_m (0.15), speed_m_s (0.15), vote.
class BackAway final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  void DoReset() noexcept override { active_ = false; }
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  double too_close_m_ = 0.25;
  double clearance_m_ = 0.5;
  double rear_stop_m_ = 0.15;
  double speed_m_s_ = 0.15;
  double vote_ = 5.0;
  bool active_ = false;
};

/// A timed two-phase escape shared by BumperBackOff and StallRecovery: drive straight a
/// distance (odometry), then turn in place an angle, each with a timeout.
class EscapeManeuver {
 public:
  enum class Phase : std::uint8_t { kIdle = 0, kStraight, kTurn };
  void Start(const core::State& state, double direction, double turn_sign) noexcept;
  /// @return true while the maneuver runs (and sets the velocities).
  bool Step(const core::State& state, double distance_m, double turn_rad, double speed_m_s,
            double rot_rad_s, std::int64_t timeout_us, core::Action* action) noexcept;
  void Reset() noexcept { phase_ = Phase::kIdle; }
  Phase phase() const noexcept { return phase_; }

 private:
  void Begin(const core::State& state, Phase phase) noexcept;
  Phase phase_ = Phase::kIdle;
  double direction_ = -1.0;
  double turn_sign_ = 1.0;
  core::Pose2 start_;
  std::int64_t start_us_ = 0;
};

/// BumperBackOff (goal RECOVER_BUMP): after contact, backs off back_m (forward if a rear bumper
/// was hit), then turns turn_rad away from the side that was hit. Votes `vote` (9) during the
/// maneuver, 0 otherwise. Params: back_m (0.25), turn_rad (0.6), speed_m_s (0.15),
/// max_rot_rad_s (0.8), vote.
class BumperBackOff final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  void DoReset() noexcept override { maneuver_.Reset(); }
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  double back_m_ = 0.25;
  double turn_rad_ = 0.6;
  double speed_m_s_ = 0.15;
  double rot_rad_s_ = 0.8;
  double vote_ = 9.0;
  EscapeManeuver maneuver_;
};

/// StallRecovery (goal RECOVER_STALL): when the drive reports a stall, reverses (or drives
/// forward when the sonar sees the rear blocked) escape_m, then turns turn_rad towards the more
/// open side. Votes `vote` (8) during the maneuver. Params: escape_m (0.3), turn_rad (0.8),
/// speed_m_s (0.2), max_rot_rad_s (0.8), vote.
class StallRecovery final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  void DoReset() noexcept override { maneuver_.Reset(); }
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  double escape_m_ = 0.3;
  double turn_rad_ = 0.8;
  double speed_m_s_ = 0.2;
  double rot_rad_s_ = 0.8;
  double vote_ = 8.0;
  EscapeManeuver maneuver_;
};

}  // namespace dbhg::behaviors
