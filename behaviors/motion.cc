#include "behaviors/motion.h"

#include <algorithm>
#include <cmath>

#include "behaviors/predicates.h"

namespace dbhg::behaviors {

double TurnRate(double error_rad, double gain, double max_rot_rad_s) noexcept {
  constexpr double kMinRotRad_S = 0.15;
  double w = Clamp(gain * error_rad, -max_rot_rad_s, max_rot_rad_s);
  if (std::abs(w) < kMinRotRad_S)
    w = std::copysign(std::min(kMinRotRad_S, max_rot_rad_s), error_rad);
  return w;
}

core::ConfigureResult GoToXY::DoConfigure(const core::Params& params) noexcept {
  Config c;
  if (!ReadRequired(params, "x", -1e6, 1e6, &c.x_m))
    return core::ConfigureResult::Missing("x: goal x [m], a number");
  if (!ReadRequired(params, "y", -1e6, 1e6, &c.y_m))
    return core::ConfigureResult::Missing("y: goal y [m], a number");
  c.tolerance_m = kDefaultXyToleranceM;
  if (!ReadNumber(params, "tolerance_m", 0.01, 5.0, &c.tolerance_m)) {
    return core::ConfigureResult::Bad("tolerance_m: a number in [0.01, 5] m");
  }
  if (!ReadNumber(params, "turn_first_rad", 0.05, 3.14, &c.turn_first_rad)) {
    return core::ConfigureResult::Bad("turn_first_rad: a number in [0.05, 3.14] rad");
  }
  if (!ReadNumber(params, "slow_m", 0.05, 10.0, &c.slow_m)) {
    return core::ConfigureResult::Bad("slow_m: a number in [0.05, 10] m");
  }
  if (!ReadNumber(params, "vote", 0.0, 100.0, &c.vote))
    return core::ConfigureResult::Bad("vote: a number in [0, 100]");
  c.final_m = std::max(kFinalApproachM, 2.0 * c.tolerance_m);
  if (!ReadNumber(params, "final_m", c.tolerance_m, 5.0, &c.final_m)) {
    return core::ConfigureResult::Bad("final_m: a number in [tolerance_m, 5] m");
  }
  if (const char* why = ReadSpeedLimits(params, &c.limits)) return core::ConfigureResult::Bad(why);
  config_ = c;
  return core::ConfigureResult::Ok();
}

bool GoToXY::DriveTo(const core::State& state, double tolerance_m,
                     core::Action* action) const noexcept {
  const core::Pose2& pose = state.odometry.pose;
  const double dx = config_.x_m - pose.x_m;
  const double dy = config_.y_m - pose.y_m;
  const double dist = std::hypot(dx, dy);
  if (dist <= tolerance_m) {
    action->SetVelocity(0.0);
    action->SetRotationVelocity(0.0);
    return true;
  }
  if (dist < config_.final_m) return FinalApproach(pose, dx, dy, tolerance_m, action);
  const double err = WrapAngle(std::atan2(dy, dx) - pose.theta_rad);
  const double w = TurnRate(err, config_.k_rot, config_.limits.max_rot_rad_s);
  if (std::abs(err) > config_.turn_first_rad) {
    action->SetVelocity(0.0);
    action->SetRotationVelocity(w);
    return false;
  }
  // Slow down linearly inside slow_m, never below a creep that still reaches the tolerance.
  const double creep = std::min(0.08, config_.limits.max_speed_m_s);
  const double v =
      std::max(creep, config_.limits.max_speed_m_s * std::min(1.0, dist / config_.slow_m));
  action->SetVelocity(v * std::cos(err));
  action->SetRotationVelocity(std::abs(err) < 0.02 ? 0.0 : w);
  return false;
}

bool GoToXY::FinalApproach(const core::Pose2& pose, double dx, double dy, double tolerance_m,
                           core::Action* action) const noexcept {
  // A few decimetres from the goal its bearing swings with every centimetre the pose moves (a
  // turn in place moves the estimate's centre too), so turning to face it is a limit cycle: the
  // robot turned back and forth at full rate beside a goal 0.11 m away for 120 s (predictive,
  // seed 8). Here the goal is split along and across the heading: within 0.6 tolerance across,
  // the robot creeps straight onto it, forwards or backwards; else it turns, slowly, to face it
  // or to put it straight behind, whichever is the smaller turn (docs/BEHAVIORS.md).
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  const double along = dx * c + dy * s;
  const double across = -dx * s + dy * c;
  const double creep = std::min(kFinalCreepM_S, config_.limits.max_speed_m_s);
  if (std::abs(across) <= 0.6 * tolerance_m) {
    action->SetVelocity(std::copysign(creep, along));
    action->SetRotationVelocity(0.0);
    return false;
  }
  double err = WrapAngle(std::atan2(dy, dx) - pose.theta_rad);
  if (std::abs(err) > 0.5 * kPi) err = WrapAngle(err + kPi);  // back onto it
  action->SetVelocity(0.0);
  action->SetRotationVelocity(
      TurnRate(err, config_.k_rot, std::min(kFinalRotRad_S, config_.limits.max_rot_rad_s)));
  return false;
}

double GoToXY::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kOdometry)) {
    action->SetVelocity(0.0);
    action->SetRotationVelocity(0.0);
    return config_.vote;
  }
  DriveTo(state, config_.tolerance_m, action);
  return config_.vote;
}

core::ConfigureResult GoToXYT::DoConfigure(const core::Params& params) noexcept {
  const core::ConfigureResult base = GoToXY::DoConfigure(params);
  if (!base.ok()) return base;
  if (!ReadRequired(params, "theta", -100.0, 100.0, &theta_rad_)) {
    return core::ConfigureResult::Missing("theta: goal heading [rad], a number");
  }
  tolerance_rad_ = kDefaultThetaToleranceRad;
  if (!ReadNumber(params, "tolerance_rad", 0.005, 3.14, &tolerance_rad_)) {
    return core::ConfigureResult::Bad("tolerance_rad: a number in [0.005, 3.14] rad");
  }
  if (const char* why = ApplyLead(params, &config_.x_m, &config_.y_m)) {
    return core::ConfigureResult::Bad(why);
  }
  return core::ConfigureResult::Ok();
}

double GoToXYT::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kOdometry)) {
    action->SetVelocity(0.0);
    action->SetRotationVelocity(0.0);
    return config_.vote;
  }
  // Arrived, it keeps turning to theta while the position stays within twice the tolerance:
  // the turn moves the estimate by a few centimetres (the pose is not the centre of rotation),
  // which must not send it back to face the goal. Only at the heading, and outside the
  // tolerance, does it drive again (docs/BEHAVIORS.md, "The last decimetres").
  const core::Pose2& pose = state.odometry.pose;
  const double err = WrapAngle(theta_rad_ - pose.theta_rad);
  const double dist = std::hypot(config_.x_m - pose.x_m, config_.y_m - pose.y_m);
  const bool hold = arrived_ && dist <= 2.0 * config_.tolerance_m &&
                    !(std::abs(err) <= tolerance_rad_ && dist > config_.tolerance_m);
  if (!hold) {
    arrived_ = DriveTo(state, 0.75 * config_.tolerance_m, action);
    if (!arrived_) return config_.vote;
  }
  action->SetVelocity(0.0);
  action->SetRotationVelocity(std::abs(err) <= tolerance_rad_
                                  ? 0.0
                                  : TurnRate(err, config_.k_rot, config_.limits.max_rot_rad_s));
  return config_.vote;
}

core::ConfigureResult TurnToHeading::DoConfigure(const core::Params& params) noexcept {
  if (!ReadRequired(params, "theta", -100.0, 100.0, &theta_rad_)) {
    return core::ConfigureResult::Missing("theta: heading [rad], a number");
  }
  tolerance_rad_ = kDefaultThetaToleranceRad;
  if (!ReadNumber(params, "tolerance_rad", 0.005, 3.14, &tolerance_rad_)) {
    return core::ConfigureResult::Bad("tolerance_rad: a number in [0.005, 3.14] rad");
  }
  vote_ = 3.0;
  if (!ReadNumber(params, "vote", 0.0, 100.0, &vote_))
    return core::ConfigureResult::Bad("vote: a number in [0, 100]");
  limits_ = SpeedLimits{};
  if (const char* why = ReadSpeedLimits(params, &limits_)) return core::ConfigureResult::Bad(why);
  return core::ConfigureResult::Ok();
}

double TurnToHeading::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kOdometry)) return 0.0;
  const double err = WrapAngle(theta_rad_ - state.odometry.pose.theta_rad);
  if (std::abs(err) <= tolerance_rad_) return 0.0;
  action->SetVelocity(0.0);
  action->SetRotationVelocity(TurnRate(err, k_rot_, limits_.max_rot_rad_s));
  return vote_;
}

}  // namespace dbhg::behaviors
