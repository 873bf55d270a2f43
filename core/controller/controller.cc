#include "core/controller/controller.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/controller/convert.h"
#include "core/perception/sightings.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "lcmtypes/bus/limits.h"
#include "lcmtypes/bus/lockstep.h"
#include "lcmtypes/bus/ubf_status.h"

namespace dbhg::controller {
namespace {

using S = dbhg::ubf_status_t;

static_assert(S::PHASE_COUNT == core::kPhaseCount &&
                  S::PHASE_RECEIVE == static_cast<int>(core::Phase::kReceive) &&
                  S::PHASE_CHECKS == static_cast<int>(core::Phase::kChecks) &&
                  S::PHASE_SENSE == static_cast<int>(core::Phase::kSense) &&
                  S::PHASE_PERCEPTION == static_cast<int>(core::Phase::kPerception) &&
                  S::PHASE_TICK == static_cast<int>(core::Phase::kTick) &&
                  S::PHASE_PUBLISH == static_cast<int>(core::Phase::kPublish) &&
                  sizeof(S::phase_us_p50) / sizeof(float) == core::kPhaseCount,
              "UBF_STATUS's PHASE_* are core::Phase");

template <std::size_t N>
void Copy(std::int8_t (&dst)[N], const char* src) noexcept {
  bus::SetName(dst, src);
}

double FiniteOrZero(double v) { return std::isfinite(v) ? v : 0.0; }
/// Finite and within +-max: the command never leaves what the robot can do (bus/limits.h), so the
/// robot's own input check never drops it.
double Bounded(double v, double max) { return std::clamp(FiniteOrZero(v), -max, max); }

}  // namespace

std::int8_t DeviceOf(core::DataSource d) noexcept {
  switch (d) {
    case core::DataSource::kPosition:
    case core::DataSource::kOdometry:
    case core::DataSource::kPoseEstimate:  // derived from the odometry
    case core::DataSource::kMap:
      return dbhg::device_t::ENCODERS;
    case core::DataSource::kSonar:
      return dbhg::device_t::SONAR;
    case core::DataSource::kLaser:
      return dbhg::device_t::LASER;
    case core::DataSource::kBlobfinder:
      return dbhg::device_t::CAMERA;
    case core::DataSource::kGripper:
      return dbhg::device_t::GRIPPER;
    case core::DataSource::kBumpers:
      return dbhg::device_t::BUMPERS;
  }
  return dbhg::device_t::ENCODERS;
}

Controller::Controller(const core::Registry* registry, const ControllerConfig& config)
    : config_(config), runner_(registry), laser_odometry_(config.laser_odometry) {
  device_state_.fill(-1);  // unknown until P2AT_POWER says otherwise
}

void Controller::OnOdometry(const dbhg::odometry_t& m, std::int64_t receive_us) noexcept {
  PerceiveEarlier();
  // The pose is corrected on entry, so that the behaviors, the visit grid and the status all
  // see the estimate.
  dbhg::odometry_t corrected = m;
  core::Pose2 pose;
  {
    core::ScopedPhase t(&phases_, core::Phase::kPerception);
    pose = laser_odometry_.Correct(core::Pose2{m.x_m, m.y_m, m.theta_rad});
  }
  corrected.x_m = pose.x_m;
  corrected.y_m = pose.y_m;
  corrected.theta_rad = pose.theta_rad;
  {
    core::ScopedPhase t(&phases_, core::Phase::kSense);
    Fill(corrected, Stamp(m.header, receive_us), &state_);
  }
  if (scan_pending_ && !Deferred() && state_.odometry.stamp_us >= state_.laser.stamp_us) {
    core::ScopedPhase t(&phases_, core::Phase::kPerception);
    MatchPendingScan();
  }
}
void Controller::OnSonar(const dbhg::sonar_t& m, std::int64_t receive_us) noexcept {
  PerceiveEarlier();
  {
    core::ScopedPhase t(&phases_, core::Phase::kSense);
    Fill(m, Stamp(m.header, receive_us), &state_);
  }
  if (Deferred()) {
    sonar_pending_ = true;
    pending_tick_ = tick_;
    return;
  }
  core::ScopedPhase t(&phases_, core::Phase::kPerception);
  SeeSonar();
}
void Controller::SeeSonar() noexcept {
  sonar_pending_ = false;
  if (state_.odometry.stamp_us == core::kNever) return;
  laser_odometry_.OnSonar(state_.sonar, state_.sonar.stamp_us);
  perception::See(state_.sonar, laser_odometry_.estimate(), &state_.visits);
  UpdateFrontier(state_.sonar.stamp_us);
}
void Controller::OnLaser(const dbhg::laser_t& m, std::int64_t receive_us) noexcept {
  PerceiveEarlier();
  {
    core::ScopedPhase t(&phases_, core::Phase::kSense);
    Fill(m, Stamp(m.header, receive_us), &state_);
  }
  // A scan that repeats the one before bit for bit while the robot moves is old data under a
  // fresh header: the laser keeps the stamp of its last real scan (so the stale-data watchdog
  // sees it go silent) and the scan is not matched (core/perception/frozen_scan.h).
  // The wheels' own motion decides: the corrected pose is what matching the repeats froze.
  if (frozen_scan_.Frozen(state_.laser, laser_odometry_.odometry())) {
    state_.laser.stamp_us = frozen_scan_.fresh_stamp_us();
    return;
  }
  // A scan is matched at the odometry of its own time: in lockstep both carry the frame's sim
  // time, and the scan waits if its odometry has not arrived yet (at the latest until the tick,
  // or, deferred, until after the command). In real time the two are not synchronised; the
  // latest odometry is the nearest there is.
  scan_pending_ = true;
  pending_tick_ = tick_;
  if (Deferred()) return;
  if (config_.mode != Mode::kLockstep || state_.odometry.stamp_us >= state_.laser.stamp_us) {
    core::ScopedPhase t(&phases_, core::Phase::kPerception);
    MatchPendingScan();
  }
}

void Controller::Perceive() noexcept {
  if (!scan_pending_ && !sonar_pending_) return;
  core::ScopedPhase t(&phases_, core::Phase::kPerception);
  // In the order the simulator publishes them (sonar, then laser), so that the grid and the
  // frontier come out as when each message was perceived on arrival.
  if (sonar_pending_) SeeSonar();
  if (scan_pending_) MatchPendingScan();
}

void Controller::MatchPendingScan() noexcept {
  scan_pending_ = false;
  laser_odometry_.OnScan(state_.laser, state_.laser.stamp_us);
  // What the scan saw, from the pose as now corrected (the grid is in that frame).
  if (state_.odometry.stamp_us == core::kNever) return;
  const core::Pose2 pose = laser_odometry_.estimate();
  perception::See(state_.laser, pose, &state_.visits);
  UpdateFrontier(state_.laser.stamp_us);
}

void Controller::UpdateFrontier(std::int64_t now_us) noexcept {
  // The nearest frontier of what has been seen, twice a second: a breadth-first search of the
  // grid (docs/RUNTIME.md), here in a sensor handler rather than in a behavior's tick.
  constexpr std::int64_t kFrontierPeriodUs = 500'000;
  if (frontier_us_ != core::kNever && now_us - frontier_us_ < kFrontierPeriodUs &&
      now_us >= frontier_us_)
    return;
  frontier_us_ = now_us;
  state_.visits.SetFrontier(perception::FindFrontier(state_.visits, laser_odometry_.estimate(),
                                                     now_us, &frontier_scratch_));
}
void Controller::OnBlobs(const dbhg::blobs_t& m, std::int64_t receive_us) noexcept {
  PerceiveEarlier();
  core::ScopedPhase t(&phases_, core::Phase::kSense);
  Fill(m, Stamp(m.header, receive_us), &state_);
}
void Controller::OnGripper(const dbhg::gripper_t& m, std::int64_t receive_us) noexcept {
  PerceiveEarlier();
  core::ScopedPhase t(&phases_, core::Phase::kSense);
  Fill(m, Stamp(m.header, receive_us), &state_);
}
void Controller::OnBumpers(const dbhg::bumpers_t& m, std::int64_t receive_us) noexcept {
  PerceiveEarlier();
  core::ScopedPhase t(&phases_, core::Phase::kSense);
  Fill(m, Stamp(m.header, receive_us), &state_);
}

void Controller::OnPower(const dbhg::power_t& m) noexcept {
  core::ScopedPhase t(&phases_, core::Phase::kSense);
  power_seen_ = true;
  device_state_.fill(-1);
  for (int i = 0; i < m.count && i < dbhg::device_t::COUNT; ++i) {
    if (m.device[i] >= 0 && m.device[i] < dbhg::device_t::COUNT) {
      device_state_[m.device[i]] = m.state[i];
    }
  }
}

void Controller::Reject(std::int64_t id, core::RejectReason reason, const char* detail) noexcept {
  // A message whose id is not positive has no id anyone dispatched: it is reported as 0, never
  // as the negative number it carried (UBF_STATUS's receivers drop a negative id, and the
  // sequencer could not match it anyway). Found by fuzz_lcm_ubf_hierarchy_t.
  last_rejected_id_ = id > 0 ? id : 0;
  reject_reason_ = reason;
  reject_detail_.Assign(detail == nullptr ? "" : detail);
  ++rejected_;
}

std::int64_t Controller::DueFrame(const bus::HierarchyEnvelope& envelope) const noexcept {
  if (config_.mode != Mode::kLockstep) return core::HierarchyRunner::kDueNow;
  // Sent while the sequencer acted on frame f: taken at f + 1 (bus::ActedOnAt). That is the next
  // tick anyway, except when the hierarchy arrives before this controller ticked f (it ticks f
  // only at the frame's republication): then it is held for f + 1. Nobody acts on the roll call
  // (frame 0), and a frame beyond the next one no participant can have acted on: not held.
  if (envelope.frame < 1 || envelope.frame != ticked_frame_ + 1) {
    return core::HierarchyRunner::kDueNow;
  }
  return bus::ActedOnAt(bus::kChannelHierarchy, envelope.frame);
}

void Controller::OnHierarchy(const bus::HierarchyEnvelope& envelope,
                             const core::HierarchyDescription& desc) noexcept {
  if (envelope.clear) {
    runner_.StageClear(DueFrame(envelope));
    return;
  }
  core::BuildError error;
  switch (runner_.Stage(desc, &error, DueFrame(envelope))) {
    case core::HierarchyRunner::StageStatus::kStaged:
      ++accepted_;
      break;
    case core::HierarchyRunner::StageStatus::kIgnored:
      break;
    case core::HierarchyRunner::StageStatus::kRejected:
      Reject(desc.id, error.reason, error.detail.c_str());
      break;
  }
}

void Controller::OnInvalidHierarchy(std::int64_t id, const core::BuildError& error) noexcept {
  // A message with the id of the hierarchy that runs or is staged is a copy of it, and a good
  // copy is ignored (HierarchyRunner::Stage): so is a damaged one. Reporting it rejected made
  // the sequencer fail the OP it had just dispatched (the bus flood, docs/RELIABILITY.md).
  if (id > 0 && id == runner_.active_id()) return;
  const core::Hierarchy* staged = runner_.staged();
  if (id > 0 && staged != nullptr && staged->id() == id) return;
  Reject(id, error.reason, error.detail.c_str());
}

void Controller::SetMessageCounters(std::uint64_t undecodable, std::uint64_t rejected) noexcept {
  undecodable_messages_ = undecodable;
  rejected_messages_ = rejected;
}

void Controller::Tick(std::int64_t now_us, std::int64_t header_utime, std::int64_t frame,
                      dbhg::cmd_t* cmd, dbhg::ubf_status_t* status) noexcept {
  const std::int64_t start_ns = core::PhaseProfile::NowNs();
  runner_.BeginTick(frame);  // the tick boundary: a staged hierarchy due by now becomes active
  ticked_frame_ = frame;
  if (scan_pending_ && !Deferred()) MatchPendingScan();
  state_.now_us = now_us;
  state_.tick = tick_;

  core::Action action;
  core::Hierarchy* h = runner_.active();
  std::int8_t run_state = S::STATE_ALL_STOP;
  if (h != nullptr) {
    h->Tick(state_, &action);
    run_state = S::STATE_RUNNING;
  } else {
    // The built-in AllStop: zero velocities, nothing else.
    action.SetVelocity(0.0);
    action.SetRotationVelocity(0.0);
  }

  // Stale-data watchdog over exactly the data the running hierarchy needs.
  const core::DataMask needed = h == nullptr ? 0 : h->data_mask();
  core::DataMask stale = 0;
  core::DataMask off = 0;
  for (int i = 0; i < core::kDataSourceCount; ++i) {
    const auto d = static_cast<core::DataSource>(i);
    if ((needed & core::Bit(d)) == 0) continue;
    if (device_state_[DeviceOf(d)] == dbhg::device_t::STATE_OFF) {
      off |= core::Bit(d);  // switched off on purpose by the sequencer
    } else if (state_.AgeUs(d) > config_.stale_limit_us) {
      stale |= core::Bit(d);
    }
  }
  if (stale != 0) run_state = S::STATE_STALE_STOP;

  *cmd = dbhg::cmd_t{};
  cmd->header.utime = header_utime;
  cmd->header.seq = cmd_seq_++;
  cmd->header.frame = frame;
  cmd->hierarchy_id = h == nullptr ? 0 : h->id();
  cmd->stale_stop = stale != 0;
  if (stale == 0) {
    cmd->velocity_m_s = action.Has(core::Control::kVelocity)
                            ? Bounded(action.velocity_m_s(), bus::limits::kMaxVelocityMS)
                            : 0.0;
    cmd->rotation_velocity_rad_s =
        action.Has(core::Control::kRotationVelocity)
            ? Bounded(action.rotation_velocity_rad_s(), bus::limits::kMaxRotVelocityRadS)
            : 0.0;
  }
  cmd->gripper_set = action.Has(core::Control::kGripper);
  cmd->gripper =
      static_cast<std::int8_t>(cmd->gripper_set ? action.gripper() : core::GripperCommand::kNone);
  cmd->camera_set = action.Has(core::Control::kCamera);
  if (cmd->camera_set) {
    const core::CameraCommand c = action.camera();
    const double pan = Bounded(static_cast<double>(c.pan_rad), bus::limits::kMaxPanRad);
    const double tilt = Bounded(static_cast<double>(c.tilt_rad), bus::limits::kMaxTiltRad);
    cmd->camera_pan_rad = static_cast<float>(pan);
    cmd->camera_tilt_rad = static_cast<float>(tilt);
  }

  FillStatus(header_utime, frame, run_state, needed, stale, off, status);
  ++tick_;
  const std::int64_t tick_ns = core::PhaseProfile::NowNs() - start_ns;
  phases_.Add(core::Phase::kTick, tick_ns);
  RecordTickTime(static_cast<float>(tick_ns) / 1000.0F);
  // In lockstep the status carries no wall-clock measurement: two runs of one seed publish the
  // same bytes (docs/CONTRACTS.md). The figures stay readable through tick_us_p50(), phases()
  // and friends.
  const bool wall_figures = config_.mode != Mode::kLockstep;
  status->tick_us_last = wall_figures ? tick_us_last_ : 0.0F;
  status->tick_us_p50 = wall_figures ? tick_us_p50_ : 0.0F;
  status->tick_us_p99 = wall_figures ? tick_us_p99_ : 0.0F;
  status->tick_us_max = wall_figures ? tick_us_max_ : 0.0F;
  if (wall_figures && (tick_ <= 64 || tick_ % 64 == 0)) {
    for (int i = 0; i < core::kPhaseCount; ++i) {
      const auto p = static_cast<core::Phase>(i);
      phase_us_p50_[static_cast<std::size_t>(i)] = phases_.PercentileUs(p, 0.50);
      phase_us_p99_[static_cast<std::size_t>(i)] = phases_.PercentileUs(p, 0.99);
    }
  }
  for (std::size_t i = 0; i < phase_us_p50_.size(); ++i) {
    status->phase_us_p50[i] = wall_figures ? phase_us_p50_[i] : 0.0F;
    status->phase_us_p99[i] = wall_figures ? phase_us_p99_[i] : 0.0F;
  }
}

void Controller::FillStatus(std::int64_t header_utime, std::int64_t frame, std::int8_t run_state,
                            core::DataMask needed, core::DataMask stale, core::DataMask off,
                            dbhg::ubf_status_t* s) noexcept {
  core::Hierarchy* h = runner_.active();
  s->header.utime = header_utime;
  s->header.seq = status_seq_++;
  s->header.frame = frame;
  s->tick = tick_;
  s->mode = config_.mode == Mode::kLockstep ? S::MODE_LOCKSTEP : S::MODE_REALTIME;
  s->state = run_state;
  s->hierarchy_id = h == nullptr ? 0 : h->id();
  Copy(s->hierarchy_name, h == nullptr ? "AllStop" : h->name().c_str());
  s->last_rejected_id = last_rejected_id_;
  s->reject_reason = static_cast<std::int8_t>(reject_reason_);
  Copy(s->reject_detail, reject_detail_.c_str());
  s->hierarchies_accepted = accepted_;
  s->pose_x_m = state_.odometry.pose.x_m;
  s->pose_y_m = state_.odometry.pose.y_m;
  s->pose_theta_rad = state_.odometry.pose.theta_rad;
  s->scan_matches = laser_odometry_.matches();
  s->scan_rejects = laser_odometry_.rejects();
  s->hierarchies_rejected = rejected_;
  // Only the nodes and conditions in use go on the wire: the counts say how many, into the
  // storage bus::MakeUbfStatus sized at configure time (no allocation here).
  const bool reserved = bus::UbfStatusReserved(*s);
  const int nodes = h == nullptr || !reserved ? 0 : h->node_count();
  s->node_count = static_cast<std::int16_t>(nodes);
  for (int i = 0; i < nodes; ++i) {
    s->node_vote[i] = static_cast<float>(h->node(i).vote());
    s->node_gate[i] = h->node(i).gate_open();
  }
  for (int c = 0; c < core::kControlCount; ++c) {
    s->winner[c] = nodes > 0 ? h->winners()[c] : std::int16_t{-1};
  }
  const int conditions = h == nullptr || !reserved ? 0 : h->conditions().size();
  s->condition_count = static_cast<std::int16_t>(conditions);
  for (int i = 0; i < conditions; ++i) {
    s->condition_value[i] = static_cast<std::int8_t>(h->conditions().value(i));
  }
  s->data_mask = static_cast<std::int32_t>(needed);
  s->stale_mask = static_cast<std::int32_t>(stale);
  s->off_mask = static_cast<std::int32_t>(off);
  s->undecodable_messages = static_cast<std::int64_t>(undecodable_messages_);
  s->rejected_messages = static_cast<std::int64_t>(rejected_messages_);
  s->deadline_misses = deadline_misses_;
  s->votes_clamped = h == nullptr ? 0 : static_cast<std::int64_t>(h->out_of_range_votes());
}

void Controller::RecordTickTime(float us) noexcept {
  tick_us_last_ = us;
  tick_us_max_ = std::max(tick_us_max_, us);
  tick_us_[static_cast<std::size_t>(tick_next_)] = us;
  tick_next_ = (tick_next_ + 1) % kTickSamples;
  if (tick_samples_ < kTickSamples) ++tick_samples_;
  // Percentiles over the last kTickSamples ticks, refreshed every 64 ticks (and at the start).
  if (tick_samples_ < 64 || tick_ % 64 == 0) {
    const auto n = static_cast<std::size_t>(tick_samples_);
    std::copy(tick_us_.begin(), tick_us_.begin() + static_cast<std::ptrdiff_t>(n),
              scratch_.begin());
    auto at = [&](double q) {
      const auto k = std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n)));
      std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(k),
                       scratch_.begin() + static_cast<std::ptrdiff_t>(n));
      return scratch_[k];
    };
    tick_us_p50_ = at(0.50);
    tick_us_p99_ = at(0.99);
  }
}

}  // namespace dbhg::controller
