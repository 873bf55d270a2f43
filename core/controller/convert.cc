#include "core/controller/convert.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "core/action.h"
#include "core/condition_set.h"
#include "core/node.h"
#include "core/registry.h"
#include "core/reject.h"
#include "core/vocabulary.h"
#include "dbhg/cmd_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/ubf_status.h"

namespace dbhg::controller {
namespace {

using core::RejectReason;
using S = dbhg::ubf_status_t;

// The core's enumerations are the messages' constants (docs/CONTRACTS.md); the hierarchy's
// bits and capacities are checked next to its codec (lcmtypes/bus/hierarchy_codec.cc).
static_assert(static_cast<int>(core::GripperCommand::kNone) == dbhg::cmd_t::GRIPPER_NONE);
static_assert(static_cast<int>(core::GripperCommand::kOpen) == dbhg::cmd_t::GRIPPER_OPEN);
static_assert(static_cast<int>(core::GripperCommand::kClose) == dbhg::cmd_t::GRIPPER_CLOSE);
static_assert(static_cast<int>(core::GripperCommand::kLiftUp) == dbhg::cmd_t::GRIPPER_LIFT_UP);
static_assert(static_cast<int>(core::GripperCommand::kLiftDown) == dbhg::cmd_t::GRIPPER_LIFT_DOWN);
static_assert(static_cast<int>(core::GripperCommand::kStop) == dbhg::cmd_t::GRIPPER_STOP);
static_assert(static_cast<int>(core::ConditionValue::kUnknown) == S::COND_UNKNOWN);
static_assert(static_cast<int>(core::ConditionValue::kFalse) == S::COND_FALSE);
static_assert(static_cast<int>(core::ConditionValue::kTrue) == S::COND_TRUE);
static_assert(static_cast<int>(RejectReason::kNone) == S::REJECT_NONE);
static_assert(static_cast<int>(RejectReason::kShape) == S::REJECT_SHAPE);
static_assert(static_cast<int>(RejectReason::kCapacity) == S::REJECT_CAPACITY);
static_assert(static_cast<int>(RejectReason::kUnknownBehavior) == S::REJECT_UNKNOWN_BEHAVIOR);
static_assert(static_cast<int>(RejectReason::kUnknownArbiter) == S::REJECT_UNKNOWN_ARBITER);
static_assert(static_cast<int>(RejectReason::kUnknownPredicate) == S::REJECT_UNKNOWN_PREDICATE);
static_assert(static_cast<int>(RejectReason::kParameter) == S::REJECT_PARAMETER);
static_assert(static_cast<int>(RejectReason::kDuplicateId) == S::REJECT_DUPLICATE_ID);
static_assert(static_cast<int>(RejectReason::kGate) == S::REJECT_GATE);
static_assert(static_cast<int>(RejectReason::kName) == S::REJECT_NAME);
static_assert(static_cast<int>(core::Paddles::kOpen) == dbhg::gripper_t::PADDLES_OPEN &&
              static_cast<int>(core::Paddles::kClosed) == dbhg::gripper_t::PADDLES_CLOSED &&
              static_cast<int>(core::Paddles::kMoving) == dbhg::gripper_t::PADDLES_MOVING);
static_assert(static_cast<int>(core::Lift::kDown) == dbhg::gripper_t::LIFT_DOWN &&
              static_cast<int>(core::Lift::kUp) == dbhg::gripper_t::LIFT_UP &&
              static_cast<int>(core::Lift::kMoving) == dbhg::gripper_t::LIFT_MOVING);
// Capacities: the core holds whatever the messages can carry.
static_assert(core::ConditionSet::kCapacity >= core::kMaxConditions);
static_assert(core::kMaxNodes <= bus::status_wire::kMaxNodes &&
              core::kMaxConditions <= bus::status_wire::kMaxConditions);
static_assert(core::LaserData::kCapacity == dbhg::laser_t::MAX_RANGES);
static_assert(core::SonarData::kCapacity == dbhg::sonar_t::MAX_SONARS);
static_assert(core::BlobData::kCapacity == dbhg::blobs_t::MAX_BLOBS);
static_assert(core::BumperData::kCapacity == dbhg::bumpers_t::MAX_BUMPERS);
static_assert(core::BuildError::kDetailBytes == sizeof(S{}.reject_detail));

}  // namespace

void Fill(const dbhg::odometry_t& m, std::int64_t stamp_us, core::State* state) noexcept {
  core::OdometryData& o = state->odometry;
  o.stamp_us = stamp_us;
  o.pose = core::Pose2{m.x_m, m.y_m, m.theta_rad};
  o.velocity_m_s = m.velocity_m_s;
  o.rotation_velocity_rad_s = m.rotation_velocity_rad_s;
  o.stalled = m.stalled;
  o.motors_enabled = m.motors_enabled;
  state->visits.Mark(m.x_m, m.y_m, stamp_us);
}

void Fill(const dbhg::sonar_t& m, std::int64_t stamp_us, core::State* state) noexcept {
  core::SonarData& s = state->sonar;
  s.stamp_us = stamp_us;
  s.count = std::clamp<int>(m.count, 0, core::SonarData::kCapacity);
  s.max_range_m = m.max_range_m;
  s.min_range_m = m.min_range_m;
  s.cone_rad = m.cone_rad;
  for (int i = 0; i < s.count; ++i) {
    s.range_m[i] = m.range_m[i];
    s.x_m[i] = m.pose_x_m[i];
    s.y_m[i] = m.pose_y_m[i];
    s.yaw_rad[i] = m.pose_yaw_rad[i];
  }
}

void Fill(const dbhg::laser_t& m, std::int64_t stamp_us, core::State* state) noexcept {
  core::LaserData& l = state->laser;
  l.stamp_us = stamp_us;
  l.count = std::clamp<int>(m.count, 0, core::LaserData::kCapacity);
  l.angle_min_rad = m.angle_min_rad;
  l.angle_increment_rad = m.angle_increment_rad;
  l.range_max_m = m.range_max_m;
  l.mount_x_m = m.mount_x_m;
  l.mount_y_m = m.mount_y_m;
  l.mount_yaw_rad = m.mount_yaw_rad;
  std::copy(m.range_m, m.range_m + l.count, l.range_m.begin());
  if (!l.BearingsCurrent()) l.UpdateBearings();  // only when the geometry changed
}

void Fill(const dbhg::blobs_t& m, std::int64_t stamp_us, core::State* state) noexcept {
  core::BlobData& b = state->blobs;
  b.stamp_us = stamp_us;
  b.image_width_px = m.image_width_px;
  b.image_height_px = m.image_height_px;
  b.fov_h_rad = m.fov_h_rad;
  b.camera_pan_rad = m.camera_pan_rad;
  b.camera_tilt_rad = m.camera_tilt_rad;
  b.count = std::clamp<int>(m.count, 0, core::BlobData::kCapacity);
  for (int i = 0; i < b.count; ++i) {
    const dbhg::blob_t& s = m.blobs[i];
    core::Blob& d = b.blobs[i];
    d.color_rgb = static_cast<std::uint32_t>(s.color_rgb);
    d.area_px = s.area_px;
    d.x_px = s.x_px;
    d.y_px = s.y_px;
    d.left_px = s.left_px;
    d.right_px = s.right_px;
    d.top_px = s.top_px;
    d.bottom_px = s.bottom_px;
    d.range_m = s.range_m;
    d.bearing_rad = s.bearing_rad;
  }
}

void Fill(const dbhg::gripper_t& m, std::int64_t stamp_us, core::State* state) noexcept {
  core::GripperData& g = state->gripper;
  g.stamp_us = stamp_us;
  g.paddles = static_cast<core::Paddles>(m.paddles);
  g.lift = static_cast<core::Lift>(m.lift);
  g.paddle_gap_m = m.paddle_gap_m;
  g.lift_height_m = m.lift_height_m;
  g.inner_beam_broken = m.inner_beam_broken;
  g.outer_beam_broken = m.outer_beam_broken;
  g.holding = m.holding;
}

void Fill(const dbhg::bumpers_t& m, std::int64_t stamp_us, core::State* state) noexcept {
  core::BumperData& b = state->bumpers;
  b.stamp_us = stamp_us;
  b.count = std::clamp<int>(m.count, 0, core::BumperData::kCapacity);
  for (int i = 0; i < b.count; ++i) {
    b.pressed[i] = m.pressed[i];
    b.x_m[i] = m.pose_x_m[i];
    b.y_m[i] = m.pose_y_m[i];
  }
}

}  // namespace dbhg::controller
