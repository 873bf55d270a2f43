#include "behaviors/predicates.h"

#include <cmath>
#include <initializer_list>
#include <optional>

#include "behaviors/common.h"

namespace dbhg::behaviors {
namespace {

using core::ConditionValue;
using core::DataSource;
using core::FromBool;
using core::Params;
using core::State;

constexpr ConditionValue kUnknown = ConditionValue::kUnknown;

ConditionValue Not(ConditionValue v) noexcept {
  if (v == kUnknown) return kUnknown;
  return v == ConditionValue::kTrue ? ConditionValue::kFalse : ConditionValue::kTrue;
}

// Each predicate reads typed Args that its Configure parsed from the condition's OP parameters
// once, when the hierarchy was built (core::PredicateRegistry); the tick looks nothing up.

using core::NoArgs;

// --- gripper (break beams, paddles, lift) ---

bool IsCarrying(const core::GripperData& g) noexcept {
  return g.holding || (g.paddles == core::Paddles::kClosed && g.inner_beam_broken);
}

ConditionValue Carrying(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kGripper)) return kUnknown;
  return FromBool(IsCarrying(s.gripper));
}
ConditionValue NotCarrying(const State& s, const NoArgs& a) noexcept { return Not(Carrying(s, a)); }
ConditionValue GripperOpen(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kGripper)) return kUnknown;
  return FromBool(s.gripper.paddles == core::Paddles::kOpen && !s.gripper.holding);
}
ConditionValue GripperClosed(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kGripper)) return kUnknown;
  return FromBool(s.gripper.paddles == core::Paddles::kClosed);
}
ConditionValue LiftUp(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kGripper)) return kUnknown;
  return FromBool(s.gripper.lift == core::Lift::kUp);
}
ConditionValue LiftDown(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kGripper)) return kUnknown;
  return FromBool(s.gripper.lift == core::Lift::kDown);
}
ConditionValue TargetInGripper(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kGripper)) return kUnknown;
  return FromBool(s.gripper.inner_beam_broken);
}

// --- blobfinder ---

struct TargetArgs {
  std::uint32_t color_rgb = kDefaultTargetColorRgb;
  double bearing_tolerance_rad = kDefaultThetaToleranceRad;
};

// The OP's colour, yellow when it names none; refused when it names something that is not one.
const char* ConfigureTarget(const Params& p, TargetArgs* a) noexcept {
  if (p.Find("color") != nullptr || p.Find("color_rgb") != nullptr) {
    const auto color = ReadColor(p);
    if (!color) {
      return "needs `color` (yellow, red, green, blue, orange, magenta, cyan, white, black, "
             "purple, #RRGGBB) or a numeric `color_rgb`";
    }
    a->color_rgb = *color;
  }
  a->bearing_tolerance_rad = p.NumberOr("bearing_tolerance_rad", kDefaultThetaToleranceRad);
  return nullptr;
}

// A target inside the paddles is below the camera's view; the inner break beam then stands in
// for the camera (docs/BEHAVIORS.md).
ConditionValue TargetVisible(const State& s, const TargetArgs& a) noexcept {
  const bool gripper = Fresh(s, DataSource::kGripper);
  if (gripper && s.gripper.inner_beam_broken) return ConditionValue::kTrue;
  if (!Fresh(s, DataSource::kBlobfinder)) return gripper ? ConditionValue::kFalse : kUnknown;
  return FromBool(FindBlob(s.blobs, a.color_rgb, kDefaultColorTolerance, kDefaultMinBlobAreaPx) !=
                  nullptr);
}

ConditionValue TargetCentered(const State& s, const TargetArgs& a) noexcept {
  if (!Fresh(s, DataSource::kBlobfinder)) return kUnknown;
  const core::Blob* b =
      FindBlob(s.blobs, a.color_rgb, kDefaultColorTolerance, kDefaultMinBlobAreaPx);
  return FromBool(b != nullptr &&
                  std::abs(static_cast<double>(b->bearing_rad)) <= a.bearing_tolerance_rad);
}

ConditionValue CameraCentered(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kBlobfinder)) return kUnknown;
  return FromBool(std::abs(static_cast<double>(s.blobs.camera_pan_rad)) <= 0.05 &&
                  std::abs(static_cast<double>(s.blobs.camera_tilt_rad)) <= 0.05);
}

// --- range sensing ---

// Gap to the closest return in the projected path over every fresh range sensor; nullopt when
// none is fresh.
std::optional<double> FreshPathGapM(const State& s, double margin_m, double lookahead_m) noexcept {
  std::optional<double> gap;
  for (RangeSensor sensor : {RangeSensor::kSonar, RangeSensor::kLaser}) {
    if (!Fresh(s, ToDataSource(sensor))) continue;
    const double g = PathGapM(s, sensor, margin_m, lookahead_m);
    if (!gap || g < *gap) gap = g;
  }
  return gap;
}

struct ThresholdArgs {
  double threshold_m = kDefaultThresholdM;
  double side_margin_m = kDefaultSideMarginM;
};

const char* ConfigureThreshold(const Params& p, ThresholdArgs* a) noexcept {
  if (!ReadNumber(p, "threshold_m", 0.05, 4.0, &a->threshold_m)) {
    return "threshold_m: a number in [0.05, 4] m";
  }
  if (!ReadNumber(p, "side_margin_m", 0.0, 1.0, &a->side_margin_m)) {
    return "side_margin_m: a number in [0, 1] m";
  }
  return nullptr;
}

ConditionValue ThresholdMin(const State& s, const ThresholdArgs& a) noexcept {
  const auto gap = FreshPathGapM(s, a.side_margin_m, a.threshold_m);
  if (!gap) return kUnknown;
  return FromBool(*gap < a.threshold_m);
}
ConditionValue AvoidObstacleTarget(const State& s, const ThresholdArgs& a) noexcept {
  return Not(ThresholdMin(s, a));
}

// One distance ahead [m]: front-clear's clearance, front-blocked's too-close gap.
struct GapArgs {
  double distance_m = 0.0;
};

const char* ConfigureFrontClear(const Params& p, GapArgs* a) noexcept {
  a->distance_m = kDefaultFrontClearanceM;
  if (!ReadNumber(p, "clearance_m", 0.05, 4.0, &a->distance_m)) {
    return "clearance_m: a number in [0.05, 4] m";
  }
  return nullptr;
}
ConditionValue FrontClear(const State& s, const GapArgs& a) noexcept {
  const auto gap = FreshPathGapM(s, kDefaultSideMarginM, a.distance_m);
  if (!gap) return kUnknown;
  return FromBool(*gap >= a.distance_m);
}

const char* ConfigureFrontBlocked(const Params& p, GapArgs* a) noexcept {
  a->distance_m = kDefaultTooCloseM;
  if (!ReadNumber(p, "too_close_m", 0.02, 2.0, &a->distance_m)) {
    return "too_close_m: a number in [0.02, 2] m";
  }
  return nullptr;
}
ConditionValue FrontBlocked(const State& s, const GapArgs& a) noexcept {
  const auto gap = FreshPathGapM(s, kDefaultSideMarginM, a.distance_m);
  if (!gap) return kUnknown;
  return FromBool(*gap < a.distance_m);
}

// --- odometry against the OP's goal ---

struct GoalArgs {
  double goal = 0.0;       ///< x or y [m], or theta [rad]
  double tolerance = 0.0;  ///< [m] or [rad]
};

const char* ConfigureX(const Params& p, GoalArgs* a) noexcept {
  a->tolerance = kDefaultXyToleranceM;
  if (!ReadRequired(p, "x", -1e6, 1e6, &a->goal)) return "needs a numeric parameter x [m]";
  if (!ReadNumber(p, "tolerance_m", 0.01, 5.0, &a->tolerance)) {
    return "tolerance_m: a number in [0.01, 5] m";
  }
  double unused = 0.0;
  return ApplyLead(p, &a->goal, &unused);
}
const char* ConfigureY(const Params& p, GoalArgs* a) noexcept {
  a->tolerance = kDefaultXyToleranceM;
  if (!ReadRequired(p, "y", -1e6, 1e6, &a->goal)) return "needs a numeric parameter y [m]";
  if (!ReadNumber(p, "tolerance_m", 0.01, 5.0, &a->tolerance)) {
    return "tolerance_m: a number in [0.01, 5] m";
  }
  double unused = 0.0;
  return ApplyLead(p, &unused, &a->goal);
}
const char* ConfigureTheta(const Params& p, GoalArgs* a) noexcept {
  a->tolerance = kDefaultThetaToleranceRad;
  if (!ReadRequired(p, "theta", -100.0, 100.0, &a->goal)) {
    return "needs a numeric parameter theta [rad]";
  }
  if (!ReadNumber(p, "tolerance_rad", 0.005, 3.14, &a->tolerance)) {
    return "tolerance_rad: a number in [0.005, 3.14]";
  }
  return nullptr;
}

ConditionValue DesiredX(const State& s, const GoalArgs& a) noexcept {
  if (!Fresh(s, DataSource::kOdometry)) return kUnknown;
  return FromBool(std::abs(s.odometry.pose.x_m - a.goal) <= a.tolerance);
}
ConditionValue DesiredY(const State& s, const GoalArgs& a) noexcept {
  if (!Fresh(s, DataSource::kOdometry)) return kUnknown;
  return FromBool(std::abs(s.odometry.pose.y_m - a.goal) <= a.tolerance);
}
ConditionValue DesiredTheta(const State& s, const GoalArgs& a) noexcept {
  if (!Fresh(s, DataSource::kOdometry)) return kUnknown;
  return FromBool(std::abs(WrapAngle(a.goal - s.odometry.pose.theta_rad)) <= a.tolerance);
}

ConditionValue AllStop(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kOdometry)) return kUnknown;
  return FromBool(std::abs(s.odometry.velocity_m_s) < kStillVelocityM_S &&
                  std::abs(s.odometry.rotation_velocity_rad_s) < kStillRotVelocityRad_S);
}
ConditionValue Moving(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kOdometry)) return kUnknown;
  return FromBool(std::abs(s.odometry.velocity_m_s) >= kMovingVelocityM_S);
}
ConditionValue Stalled(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kOdometry)) return kUnknown;
  return FromBool(s.odometry.stalled);
}
ConditionValue NotStalled(const State& s, const NoArgs& a) noexcept { return Not(Stalled(s, a)); }

// --- bumpers ---

ConditionValue Bumped(const State& s, const NoArgs& /*a*/) noexcept {
  if (!Fresh(s, DataSource::kBumpers)) return kUnknown;
  return FromBool(s.bumpers.AnyPressed());
}
ConditionValue BumpClear(const State& s, const NoArgs& a) noexcept { return Not(Bumped(s, a)); }

}  // namespace

bool RegisterPredicates(core::PredicateRegistry* r) noexcept {
  bool ok = true;
  ok &= r->Add<Carrying>("carrying");
  ok &= r->Add<NotCarrying>("not-carrying");
  ok &= r->Add<GripperOpen>("gripper-open");
  ok &= r->Add<GripperClosed>("gripper-closed");
  ok &= r->Add<LiftUp>("lift-up");
  ok &= r->Add<LiftDown>("lift-down");
  ok &= r->Add<TargetInGripper>("target-in-gripper");
  ok &= r->Add<TargetVisible, ConfigureTarget>("target-visible");
  ok &= r->Add<TargetCentered, ConfigureTarget>("target-centered");
  ok &= r->Add<CameraCentered>("camera-centered");
  ok &= r->Add<ThresholdMin, ConfigureThreshold>("threshold-min");
  ok &= r->Add<AvoidObstacleTarget, ConfigureThreshold>("avoid-obstacle-target");
  ok &= r->Add<FrontClear, ConfigureFrontClear>("front-clear");
  ok &= r->Add<FrontBlocked, ConfigureFrontBlocked>("front-blocked");
  ok &= r->Add<DesiredX, ConfigureX>("desired-x-location");
  ok &= r->Add<DesiredY, ConfigureY>("desired-y-location");
  ok &= r->Add<DesiredTheta, ConfigureTheta>("desired-theta");
  ok &= r->Add<AllStop>("all-stop");
  ok &= r->Add<Moving>("moving");
  ok &= r->Add<Stalled>("stalled");
  ok &= r->Add<NotStalled>("not-stalled");
  ok &= r->Add<Bumped>("bumped");
  ok &= r->Add<BumpClear>("bump-clear");
  return ok;
}

}  // namespace dbhg::behaviors
