#include "behaviors/avoid.h"

#include <algorithm>
#include <cmath>

#include "behaviors/predicates.h"

namespace dbhg::behaviors {

using core::ConfigureResult;

namespace {
constexpr double kSideLimitRad = 1.75;  // "ahead of the flank line": bearings within +-100 deg
const double kCosSideLimit = std::cos(kSideLimitRad);
}  // namespace

core::ConfigureResult AroundObstacle::DoConfigure(const core::Params& params) noexcept {
  Config c;
  if (!ReadSensor(params, &c.sensor)) return ConfigureResult::Missing("sensor: sonar or laser");
  c.threshold_m = kDefaultThresholdM;
  c.side_margin_m = kDefaultSideMarginM;
  c.vote_close = c.sensor == RangeSensor::kLaser ? 7.0 : 4.0;
  if (!ReadNumber(params, "threshold_m", 0.05, 4.0, &c.threshold_m)) {
    return ConfigureResult::Bad("threshold_m: a number in [0.05, 4] m");
  }
  c.clear_m = c.threshold_m + 0.25;
  if (!ReadNumber(params, "clear_m", c.threshold_m, 5.0, &c.clear_m)) {
    return ConfigureResult::Bad("clear_m: a number in [threshold_m, 5] m");
  }
  if (!ReadNumber(params, "escape_m", 0.0, 5.0, &c.escape_m)) {
    return ConfigureResult::Bad("escape_m: a number in [0, 5] m");
  }
  if (!ReadNumber(params, "escape_min_m", 0.0, c.escape_m, &c.escape_min_m)) {
    return ConfigureResult::Bad("escape_min_m: a number in [0, escape_m] m");
  }
  if (!ReadNumber(params, "side_margin_m", 0.0, 1.0, &c.side_margin_m)) {
    return ConfigureResult::Bad("side_margin_m: a number in [0, 1] m");
  }
  if (!ReadNumber(params, "stop_m", 0.0, c.threshold_m, &c.stop_m)) {
    return ConfigureResult::Bad("stop_m: a number in [0, threshold_m] m");
  }
  if (!ReadNumber(params, "contact_m", 0.0, c.threshold_m, &c.contact_m)) {
    return ConfigureResult::Bad("contact_m: a number in [0, threshold_m] m");
  }
  if (!ReadNumber(params, "reach_s", 0.0, 10.0, &c.reach_s)) {
    return ConfigureResult::Bad("reach_s: a number in [0, 10] s");
  }
  if (!ReadNumber(params, "vote_close", 0.0, 100.0, &c.vote_close)) {
    return ConfigureResult::Bad("vote_close: a number in [0, 100]");
  }
  double episode_s = 10.0;
  double yield_s = 3.0;
  if (!ReadNumber(params, "episode_s", 1.0, 600.0, &episode_s))
    return ConfigureResult::Bad("episode_s: a number in [1, 600] s");
  if (!ReadNumber(params, "yield_s", 0.0, 60.0, &yield_s))
    return ConfigureResult::Bad("yield_s: a number in [0, 60] s");
  c.episode_us = static_cast<std::int64_t>(episode_s * 1e6);
  c.yield_us = static_cast<std::int64_t>(yield_s * 1e6);
  if (const char* why = ReadSpeedLimits(params, &c.limits)) return ConfigureResult::Bad(why);
  config_ = c;
  DoReset();
  return ConfigureResult::Ok();
}

void AroundObstacle::DoReset() noexcept {
  active_ = false;
  episode_since_us_ = 0;
  yield_until_us_ = -1;
  turn_sign_ = 1.0;
  clear_since_valid_ = false;
}

double AroundObstacle::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!HasRange(state, config_.sensor)) {
    active_ = false;
    return 0.0;
  }
  const double gap = PathGapM(state, config_.sensor, config_.side_margin_m, config_.clear_m);
  // Closest return ahead of the flank line (bearings within +-100 deg), from the flank; and the
  // closest return at all, from the circle the body's corners sweep in a turn in place.
  double side_m = kInf;
  double side_sign = 0.0;
  double swing_m = kInf;
  ForEachReturn(state, config_.sensor, [&](double x, double y) {
    const double r = std::sqrt(x * x + y * y);
    swing_m = std::min(swing_m, r - kSwingRadiusM);
    // |bearing| <= kSideLimitRad, as a comparison: cos is decreasing on [0, pi].
    if (x < r * kCosSideLimit) return;
    const double d = r - kHalfWidthM;
    if (d < side_m) {
      side_m = d;
      side_sign = y >= 0.0 ? 1.0 : -1.0;
    }
  });
  const core::Pose2& pose = state.odometry.pose;
  // Yielding after an episode that found no open space: the other behaviors have the floor,
  // unless something is about to be hit.
  if (!active_ && state.now_us < yield_until_us_ && !(gap < config_.stop_m)) return 0.0;
  if (active_ && state.now_us - episode_since_us_ >= config_.episode_us) {
    // Confined (a chamber, a dead end): turning away and moving on has found nowhere open for
    // episode_s. Give the goal's behaviors yield_s to turn the robot the way they want.
    active_ = false;
    yield_until_us_ = state.now_us + config_.yield_us;
    return 0.0;
  }
  if (!active_) {
    // What is in the way is what the robot reaches: a return on the path counts when it is
    // closer than the robot's forward speed carries it in reach_s, plus contact_m, and never
    // further than threshold_m. A goal behavior creeping onto a pose beside a wall (0.08 m/s)
    // reaches 0.2 m, and the wall beyond the goal is no obstacle to it; at cruising speed
    // (0.35 m/s and up) the threshold is threshold_m as before (docs/BEHAVIORS.md, "Near a
    // wall"). Without odometry the speed is unknown: threshold_m.
    const bool odometry = state.Has(core::DataSource::kOdometry);
    const double forward = odometry ? std::max(0.0, state.odometry.velocity_m_s) : kInf;
    const double reach_m =
        std::min(config_.threshold_m, config_.contact_m + forward * config_.reach_s);
    if (!(gap < reach_m)) return 0.0;
    // A robot that is not driving forward hits nothing along its projected path: turning in
    // place (a goal behavior aligning its heading, or turning before it drives) only its swing
    // circle can touch (its corners' 0.40 m; with side_margin_m, the paddle tips' 0.52 m). So it
    // enters its context then only for a return inside the swing circle plus side_margin_m;
    // otherwise the goal behavior's turn stands, and the path ahead is judged as soon as the
    // robot drives along it (the path's corners, wider than the robot, sweep over a wall
    // beside it while it turns: that is not in the way).
    const bool driving = !odometry || state.odometry.velocity_m_s > kMovingVelocityM_S;
    if (!driving && !(swing_m < config_.side_margin_m)) return 0.0;
    active_ = true;
    episode_since_us_ = state.now_us;
    clear_since_valid_ = false;
    // Turn towards the side whose closest return is farther away; left on a tie.
    const double left = SectorMinRangeM(state, config_.sensor, 0.0, kSideLimitRad);
    const double right = SectorMinRangeM(state, config_.sensor, -kSideLimitRad, 0.0);
    turn_sign_ = right > left + 0.02 ? -1.0 : 1.0;
  }
  if (gap < config_.clear_m) {
    // The path is obstructed: turn away, slowing with the gap.
    clear_since_valid_ = false;
    const double span = config_.clear_m - config_.stop_m;
    const double frac = Clamp((gap - config_.stop_m) / span, 0.0, 1.0);
    action->SetVelocity(config_.limits.max_speed_m_s * frac);
    action->SetRotationVelocity(turn_sign_ * config_.limits.max_rot_rad_s * (1.0 - 0.5 * frac));
    return config_.vote_close;
  }
  // The path is clear: move on to where nothing is close (paper 4.1: "moves to an area where
  // the obstacles are sufficiently far away as to be uninteresting, then votes 0"), at most
  // escape_m, steering off the closest return.
  if (!clear_since_valid_) {
    clear_since_valid_ = true;
    clear_since_ = pose;
  }
  const double driven = std::hypot(pose.x_m - clear_since_.x_m, pose.y_m - clear_since_.y_m);
  const bool odometry = state.Has(core::DataSource::kOdometry);
  // It always moves on at least escape_min_m: a sonar ring misses oblique faces, so "nothing
  // close" right after turning away is not to be trusted.
  if (!odometry || (driven >= config_.escape_min_m &&
                    (side_m >= config_.clear_m || driven >= config_.escape_m))) {
    active_ = false;
    return 0.0;
  }
  const double push = Clamp((config_.clear_m - side_m) / config_.clear_m, 0.0, 1.0);
  action->SetVelocity(config_.limits.max_speed_m_s);
  action->SetRotationVelocity(-side_sign * 0.5 * config_.limits.max_rot_rad_s * push);
  return config_.vote_close;
}

core::ConfigureResult BackAway::DoConfigure(const core::Params& params) noexcept {
  too_close_m_ = kDefaultTooCloseM;
  clearance_m_ = kDefaultFrontClearanceM;
  rear_stop_m_ = 0.15;
  speed_m_s_ = 0.15;
  vote_ = 5.0;
  if (!ReadNumber(params, "too_close_m", 0.02, 2.0, &too_close_m_)) {
    return ConfigureResult::Bad("too_close_m: a number in [0.02, 2] m");
  }
  if (!ReadNumber(params, "clearance_m", too_close_m_, 4.0, &clearance_m_)) {
    return ConfigureResult::Bad("clearance_m: a number in [too_close_m, 4] m");
  }
  if (!ReadNumber(params, "rear_stop_m", 0.0, 2.0, &rear_stop_m_)) {
    return ConfigureResult::Bad("rear_stop_m: a number in [0, 2] m");
  }
  if (!ReadNumber(params, "speed_m_s", 0.02, 0.5, &speed_m_s_)) {
    return ConfigureResult::Bad("speed_m_s: a number in [0.02, 0.5] m/s");
  }
  if (!ReadNumber(params, "vote", 0.0, 100.0, &vote_))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  active_ = false;
  return ConfigureResult::Ok();
}

double BackAway::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kSonar)) {
    active_ = false;
    return 0.0;
  }
  const double gap = PathGapM(state, RangeSensor::kSonar, kDefaultSideMarginM, clearance_m_);
  if (!active_ && gap < too_close_m_) active_ = true;
  if (active_ && gap >= clearance_m_) active_ = false;
  if (!active_) return 0.0;
  const double rear = RearGapM(state, RangeSensor::kSonar, kDefaultSideMarginM, 1.0);
  action->SetVelocity(rear > rear_stop_m_ ? -speed_m_s_ : 0.0);
  action->SetRotationVelocity(0.0);
  return vote_;
}

void EscapeManeuver::Begin(const core::State& state, Phase phase) noexcept {
  phase_ = phase;
  start_ = state.odometry.pose;
  start_us_ = state.now_us;
}

void EscapeManeuver::Start(const core::State& state, double direction, double turn_sign) noexcept {
  direction_ = direction;
  turn_sign_ = turn_sign;
  Begin(state, Phase::kStraight);
}

bool EscapeManeuver::Step(const core::State& state, double distance_m, double turn_rad,
                          double speed_m_s, double rot_rad_s, std::int64_t timeout_us,
                          core::Action* action) noexcept {
  if (phase_ == Phase::kStraight) {
    const double moved =
        std::hypot(state.odometry.pose.x_m - start_.x_m, state.odometry.pose.y_m - start_.y_m);
    if (moved >= distance_m || state.now_us - start_us_ >= timeout_us) Begin(state, Phase::kTurn);
  }
  if (phase_ == Phase::kTurn) {
    const double turned = std::abs(WrapAngle(state.odometry.pose.theta_rad - start_.theta_rad));
    if (turned >= turn_rad || state.now_us - start_us_ >= timeout_us) phase_ = Phase::kIdle;
  }
  switch (phase_) {
    case Phase::kIdle:
      return false;
    case Phase::kStraight:
      action->SetVelocity(direction_ * speed_m_s);
      action->SetRotationVelocity(0.0);
      return true;
    case Phase::kTurn:
      action->SetVelocity(0.0);
      action->SetRotationVelocity(turn_sign_ * rot_rad_s);
      return true;
  }
  return false;
}

namespace {
constexpr std::int64_t kEscapeTimeoutUs = 3000000;  // per phase: a wheel slipping must not trap it

const char* ReadEscape(const core::Params& params, const char* distance_name, double* distance_m,
                       double* turn_rad, double* speed_m_s, double* rot_rad_s,
                       double* vote) noexcept {
  if (!ReadNumber(params, distance_name, 0.02, 2.0, distance_m))
    return "distance: a number in [0.02, 2] m";
  if (!ReadNumber(params, "turn_rad", 0.0, 3.14, turn_rad))
    return "turn_rad: a number in [0, 3.14] rad";
  if (!ReadNumber(params, "speed_m_s", 0.02, 0.5, speed_m_s))
    return "speed_m_s: a number in [0.02, 0.5] m/s";
  if (!ReadNumber(params, "max_rot_rad_s", 0.05, 2.0, rot_rad_s))
    return "max_rot_rad_s: a number in [0.05, 2] rad/s";
  if (!ReadNumber(params, "vote", 0.0, 100.0, vote)) return "vote: a number in [0, 100]";
  return nullptr;
}
}  // namespace

core::ConfigureResult BumperBackOff::DoConfigure(const core::Params& params) noexcept {
  back_m_ = 0.25;
  turn_rad_ = 0.6;
  speed_m_s_ = 0.15;
  rot_rad_s_ = 0.8;
  vote_ = 9.0;
  if (const char* why =
          ReadEscape(params, "back_m", &back_m_, &turn_rad_, &speed_m_s_, &rot_rad_s_, &vote_)) {
    return ConfigureResult::Bad(why);
  }
  maneuver_.Reset();
  return ConfigureResult::Ok();
}

double BumperBackOff::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kBumpers)) {
    maneuver_.Reset();
    return 0.0;
  }
  const core::BumperData& b = state.bumpers;
  const bool straight = maneuver_.phase() == EscapeManeuver::Phase::kStraight;
  if (b.AnyPressed() && !straight) {
    // A new contact (or one during the turn) restarts the back-off, away from the contact.
    double front = 0.0;
    double side = 0.0;
    for (int i = 0; i < b.count && i < core::BumperData::kCapacity; ++i) {
      if (!b.pressed[i]) continue;
      front += b.x_m[i] >= 0.0F ? 1.0 : -1.0;
      side += static_cast<double>(b.y_m[i]);
    }
    maneuver_.Start(state, front >= 0.0 ? -1.0 : 1.0, side > 0.0 ? -1.0 : 1.0);
  }
  return maneuver_.Step(state, back_m_, turn_rad_, speed_m_s_, rot_rad_s_, kEscapeTimeoutUs, action)
             ? vote_
             : 0.0;
}

core::ConfigureResult StallRecovery::DoConfigure(const core::Params& params) noexcept {
  escape_m_ = 0.3;
  turn_rad_ = 0.8;
  speed_m_s_ = 0.2;
  rot_rad_s_ = 0.8;
  vote_ = 8.0;
  if (const char* why = ReadEscape(params, "escape_m", &escape_m_, &turn_rad_, &speed_m_s_,
                                   &rot_rad_s_, &vote_)) {
    return ConfigureResult::Bad(why);
  }
  maneuver_.Reset();
  return ConfigureResult::Ok();
}

double StallRecovery::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kOdometry)) {
    maneuver_.Reset();
    return 0.0;
  }
  if (state.odometry.stalled && maneuver_.phase() == EscapeManeuver::Phase::kIdle) {
    double direction = -1.0;
    double turn_sign = 1.0;
    if (state.Has(core::DataSource::kSonar)) {
      const double rear = RearGapM(state, RangeSensor::kSonar, 0.05, 1.0);
      const double front = PathGapM(state, RangeSensor::kSonar, 0.05, 1.0);
      direction = rear >= 0.2 || rear >= front ? -1.0 : 1.0;
      const double left = SectorMinRangeM(state, RangeSensor::kSonar, 0.0, kPi);
      const double right = SectorMinRangeM(state, RangeSensor::kSonar, -kPi, 0.0);
      turn_sign = right > left ? -1.0 : 1.0;
    }
    maneuver_.Start(state, direction, turn_sign);
  }
  return maneuver_.Step(state, escape_m_, turn_rad_, speed_m_s_, rot_rad_s_, kEscapeTimeoutUs,
                        action)
             ? vote_
             : 0.0;
}

}  // namespace dbhg::behaviors
