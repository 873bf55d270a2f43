#pragma once

// Controller: the ubf_controller's logic without its I/O. It takes decoded messages in, and per
// tick fills the P2AT_CMD and UBF_STATUS to publish: runs the active hierarchy (or the
// built-in AllStop), swaps a staged hierarchy in at the tick boundary, applies the stale-data
// watchdog, and keeps the status counters and tick-time statistics. Constructed at configure
// time (it allocates its arenas once); every method after that is noexcept and allocation free.

#include <array>
#include <cstdint>

#include "core/hierarchy.h"
#include "core/perception/frontier.h"
#include "core/perception/frozen_scan.h"
#include "core/perception/laser_odometry.h"
#include "core/phase_profile.h"
#include "core/registry.h"
#include "core/state.h"
#include "dbhg/blobs_t.hpp"
#include "dbhg/bumpers_t.hpp"
#include "dbhg/cmd_t.hpp"
#include "dbhg/device_t.hpp"
#include "dbhg/gripper_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/sonar_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/hierarchy_codec.h"

namespace dbhg::controller {

using perception::LaserOdometry;
using perception::LaserOdometryConfig;

enum class Mode : std::uint8_t { kRealtime = 0, kLockstep = 1 };

struct ControllerConfig {
  Mode mode = Mode::kRealtime;
  std::int64_t period_us = 100'000;
  std::int64_t stale_limit_us = 500'000;  ///< needed data older than this stops the robot
  /// Correcting the odometry with the laser (docs/RUNTIME.md); `enabled = false` passes the
  /// odometry through as it comes.
  LaserOdometryConfig laser_odometry;
  /// Lockstep, true (what ubf_controller runs unless --perceive-before-tick): the perception of
  /// a frame (scan matching, the visit grid's sightings and the frontier search) runs after
  /// that frame's command, in Perceive(), and takes effect at the next frame's tick; false
  /// (this struct's default, for the tests that drive a Controller directly): before the tick,
  /// as the messages arrive (docs/RUNTIME.md). Real time always perceives as messages arrive.
  bool perceive_after_command = false;
};

/// The device that serves a data source (DESIGN.md section 12).
std::int8_t DeviceOf(core::DataSource d) noexcept;

class Controller {
 public:
  /// `registry` must outlive the controller.
  Controller(const core::Registry* registry, const ControllerConfig& config);
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // Sensor input. `receive_us` is the controller's clock when the message arrived; in
  // real time it stamps the data, in lockstep header.utime (sim time) does.
  void OnOdometry(const dbhg::odometry_t& m, std::int64_t receive_us) noexcept;
  void OnSonar(const dbhg::sonar_t& m, std::int64_t receive_us) noexcept;
  void OnLaser(const dbhg::laser_t& m, std::int64_t receive_us) noexcept;
  void OnBlobs(const dbhg::blobs_t& m, std::int64_t receive_us) noexcept;
  void OnGripper(const dbhg::gripper_t& m, std::int64_t receive_us) noexcept;
  void OnBumpers(const dbhg::bumpers_t& m, std::int64_t receive_us) noexcept;
  void OnPower(const dbhg::power_t& m) noexcept;

  /// A decoded UBF_HIERARCHY (bus::DecodeHierarchy): checked, built into the inactive arena,
  /// swapped in at the next Tick(); or rejected, with the reason in the next status.
  void OnHierarchy(const bus::HierarchyEnvelope& envelope,
                   const core::HierarchyDescription& desc) noexcept;
  /// A UBF_HIERARCHY the decoder refused (a count, name or index beyond the capacities):
  /// reported rejected, unless its id is the running or the staged hierarchy's (a damaged copy).
  void OnInvalidHierarchy(std::int64_t id, const core::BuildError& error) noexcept;
  /// Bus-level counters for the status (summed over the subscribers).
  void SetMessageCounters(std::uint64_t undecodable, std::uint64_t rejected) noexcept;
  void CountDeadlineMiss() noexcept { ++deadline_misses_; }
  /// Runs the perception waiting for it (lockstep with perceive_after_command: what the frame's
  /// laser and sonar messages left for after the command). A sensor message of a later frame
  /// runs it first, so a caller that never calls Perceive() gets the same results.
  void Perceive() noexcept;

  /// One tick at `now_us` (the clock the data is stamped with), answering sensor frame
  /// `frame`, with `header_utime` in the headers. Fills `*cmd` and `*status`.
  void Tick(std::int64_t now_us, std::int64_t header_utime, std::int64_t frame, dbhg::cmd_t* cmd,
            dbhg::ubf_status_t* status) noexcept;

  const core::State& state() const noexcept { return state_; }
  const LaserOdometry& laser_odometry() const noexcept { return laser_odometry_; }
  LaserOdometry& laser_odometry() noexcept { return laser_odometry_; }
  /// Scans the laser repeated while the robot moved, not taken as news (frozen_scan.h).
  const perception::FrozenScan& frozen_scan() const noexcept { return frozen_scan_; }
  /// Takes up the visit grid a controller before this one kept (core/controller/pose_state.h).
  void RestoreVisits(const core::VisitGrid& visits) noexcept { state_.visits = visits; }
  const ControllerConfig& config() const noexcept { return config_; }
  std::int64_t ticks() const noexcept { return tick_; }
  std::uint64_t swaps() const noexcept { return runner_.swaps(); }
  std::int64_t running_id() noexcept { return runner_.active_id(); }
  /// Tick durations [us] over the last 1024 ticks (wall clock; in lockstep only here, not in
  /// the status).
  float tick_us_p50() const noexcept { return tick_us_p50_; }
  float tick_us_p99() const noexcept { return tick_us_p99_; }
  float tick_us_max() const noexcept { return tick_us_max_; }
  /// Wall time per phase of each frame (core/phase_profile.h): the controller adds sense,
  /// perception and tick; ControllerNode adds receive, checks and publish and closes each frame.
  core::PhaseProfile& phases() noexcept { return phases_; }
  const core::PhaseProfile& phases() const noexcept { return phases_; }

 private:
  std::int64_t Stamp(const dbhg::header_t& h, std::int64_t receive_us) const noexcept {
    return config_.mode == Mode::kLockstep ? h.utime : receive_us;
  }
  void Reject(std::int64_t id, core::RejectReason reason, const char* detail) noexcept;
  /// The frame from which a received hierarchy (or clear) may run (HierarchyRunner::Stage).
  std::int64_t DueFrame(const bus::HierarchyEnvelope& envelope) const noexcept;
  void FillStatus(std::int64_t header_utime, std::int64_t frame, std::int8_t state,
                  core::DataMask needed, core::DataMask stale, core::DataMask off,
                  dbhg::ubf_status_t* status) noexcept;
  void RecordTickTime(float us) noexcept;
  void MatchPendingScan() noexcept;
  /// The perception of the sonar ring's last message: its sightings, the frontier.
  void SeeSonar() noexcept;
  /// Lockstep with perceive_after_command: perception is left for after the command.
  bool Deferred() const noexcept {
    return config_.mode == Mode::kLockstep && config_.perceive_after_command;
  }
  /// Runs the perception a tick before this one left (a caller that did not call Perceive()).
  void PerceiveEarlier() noexcept {
    if ((scan_pending_ || sonar_pending_) && pending_tick_ < tick_) Perceive();
  }
  void UpdateFrontier(std::int64_t now_us) noexcept;

  ControllerConfig config_;
  core::HierarchyRunner runner_;
  core::State state_;
  LaserOdometry laser_odometry_;
  perception::FrozenScan frozen_scan_;  // a laser repeating its scan while the robot moves
  perception::FrontierScratch frontier_scratch_;
  std::int64_t frontier_us_ = core::kNever;  // when the frontier was last searched
  bool scan_pending_ = false;      // lockstep: a scan waiting for its odometry, or the command
  bool sonar_pending_ = false;     // lockstep, deferred: sonar sightings waiting for the command
  std::int64_t pending_tick_ = 0;  // tick_ when the waiting perception's messages arrived
  core::PhaseProfile phases_;
  std::array<float, core::kPhaseCount> phase_us_p50_{};
  std::array<float, core::kPhaseCount> phase_us_p99_{};
  std::array<std::int8_t, dbhg::device_t::COUNT> device_state_{};
  bool power_seen_ = false;

  std::int64_t tick_ = 0;
  std::int64_t ticked_frame_ = -1;  // the frame the last tick answered (lockstep)
  std::int64_t cmd_seq_ = 0;
  std::int64_t status_seq_ = 0;
  std::int64_t last_rejected_id_ = 0;
  core::RejectReason reject_reason_ = core::RejectReason::kNone;
  core::FixedString<core::BuildError::kDetailBytes> reject_detail_;
  std::int64_t accepted_ = 0;
  std::int64_t rejected_ = 0;
  std::uint64_t undecodable_messages_ = 0;
  std::uint64_t rejected_messages_ = 0;
  std::int64_t deadline_misses_ = 0;

  static constexpr int kTickSamples = 1024;
  std::array<float, kTickSamples> tick_us_{};
  std::array<float, kTickSamples> scratch_{};
  int tick_samples_ = 0;
  int tick_next_ = 0;
  float tick_us_last_ = 0.0F;
  float tick_us_p50_ = 0.0F;
  float tick_us_p99_ = 0.0F;
  float tick_us_max_ = 0.0F;
};

}  // namespace dbhg::controller
