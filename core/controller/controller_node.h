#pragma once

// ControllerNode: the Controller on the bus. Subscribes to the sensor channels, P2AT_POWER,
// P2AT_FRAME and UBF_HIERARCHY through dbhg::bus (raw handlers decoding into preallocated
// messages), publishes P2AT_CMD then UBF_STATUS from preallocated buffers, and runs one of the
// two timing modes of docs/CONTRACTS.md:
//  - lockstep: one tick per new P2AT_FRAME, stamped with the frame's sim time; a repeated frame
//    (a republication) gets the same P2AT_CMD again without a tick;
//  - real time: ticks on CLOCK_MONOTONIC at absolute deadlines every period, handling messages
//    while it waits.
// Create() is configure time; once it returns, handling, ticking and publishing allocate nothing.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "core/controller/controller.h"
#include "core/controller/pose_state.h"
#include "core/latency_histogram.h"
#include "core/registry.h"
#include "dbhg/frame_t.hpp"
#include "lcmtypes/bus/bus.h"

namespace dbhg::controller {

/// CLOCK_MONOTONIC in microseconds.
std::int64_t MonotonicUs() noexcept;
/// CLOCK_REALTIME in microseconds.
std::int64_t RealtimeUs() noexcept;

class ControllerNode {
 public:
  /// Opens the bus and subscribes; nullptr with `*error` set when LCM refuses the URL.
  static std::unique_ptr<ControllerNode> Create(const std::string& lcm_url,
                                                const core::Registry* registry,
                                                const ControllerConfig& config, std::string* error);
  ~ControllerNode();
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  /// Runs the configured mode until `stop` becomes true or `max_ticks` (> 0) ticks were made.
  /// @return 0, or 1 when the bus failed.
  int Run(const std::atomic<bool>& stop, std::int64_t max_ticks = 0) noexcept;
  /// Handles what arrived within `timeout_ms` (lockstep ticks happen inside). For tests.
  int HandleFor(int timeout_ms) noexcept { return bus_->Handle(timeout_ms); }
  /// One real-time tick now (what Run does at each deadline). For tests.
  void TickNow() noexcept;

  Controller& controller() noexcept { return *controller_; }
  const dbhg::cmd_t& last_cmd() const noexcept { return *cmd_; }
  const dbhg::ubf_status_t& last_status() const noexcept { return *status_; }
  /// Republications answered without a tick.
  std::uint64_t repeated_frames() const noexcept { return repeated_frames_; }
  /// Lockstep frames not answered because one of their messages had not arrived (answered
  /// when the republication completes them).
  std::uint64_t incomplete_frames() const noexcept { return incomplete_frames_; }
  /// Real time: how late each tick started after its deadline [us], over the whole run.
  const core::LatencyHistogram& lateness() const noexcept { return lateness_; }
  bus::Bus* bus() noexcept { return bus_.get(); }
  /// Saves the laser odometry's correction there after each tick's publication and
  /// perception (ubf_controller --state-file); nullptr: not kept.
  void KeepPoseState(PoseStateFile* file) noexcept { pose_state_ = file; }

  /// From now on UBF_HIERARCHY is accepted only with a valid trailer of `session`'s keys and
  /// P2AT_CMD carries one (docs/SECURITY.md). Configure time; `session` outlives the node.
  void Authenticate(bus::auth::Session* session);

  /// A datagram as if it had arrived on `channel` (the replay's input; unknown channels ignored).
  void Inject(const char* channel, const void* data, std::size_t size) noexcept;
  /// The clocks the handlers and real-time ticks read (a replay substitutes recorded times).
  using Clock = std::int64_t (*)() noexcept;
  void SetClocks(Clock monotonic, Clock realtime) noexcept {
    monotonic_ = monotonic;
    realtime_ = realtime;
  }

 private:
  ControllerNode(std::unique_ptr<bus::Bus> bus, const core::Registry* registry,
                 const ControllerConfig& config);
  void OnFrame(const dbhg::frame_t& frame) noexcept;
  /// Handles one message now, measuring its receive and checks phases.
  int HandleMeasured() noexcept;
  /// The receive and checks phases of the message being handled, from marks_.
  void AccountReceive() noexcept;
  /// A sensor message of channel `bit` (frame_t::HAS_*) arrived with header `h`.
  void Seen(std::int32_t bit, const dbhg::header_t& h) noexcept;
  /// Every channel the frame lists (truth aside: not the controller's) arrived for it.
  bool Complete(const dbhg::frame_t& frame) const noexcept;
  void Publish() noexcept;
  void UpdateCounters() noexcept;
  int RunLockstep(const std::atomic<bool>& stop, std::int64_t max_ticks) noexcept;
  int RunRealtime(const std::atomic<bool>& stop, std::int64_t max_ticks) noexcept;

  std::unique_ptr<bus::Bus> bus_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<dbhg::cmd_t> cmd_;
  std::unique_ptr<dbhg::ubf_status_t> status_;
  bus::Publisher<dbhg::cmd_t> cmd_pub_;
  bus::Publisher<dbhg::ubf_status_t> status_pub_;
  struct Subscriptions;
  std::unique_ptr<Subscriptions> subs_;

  bool answered_ = false;
  PoseStateFile* pose_state_ = nullptr;
  std::int64_t answered_frame_ = -1;
  std::int64_t answered_utime_ = -1;
  std::int64_t last_frame_seen_ = -1;
  std::uint64_t repeated_frames_ = 0;
  std::uint64_t incomplete_frames_ = 0;
  core::LatencyHistogram lateness_;
  static constexpr int kSeenChannels = 7;  // HAS_ODOMETRY .. HAS_POWER
  std::array<std::int64_t, kSeenChannels> seen_frame_{-1, -1, -1, -1, -1, -1, -1};
  std::array<std::int64_t, kSeenChannels> seen_utime_{-1, -1, -1, -1, -1, -1, -1};
  Clock monotonic_ = MonotonicUs;
  bus::ReceiveMarks marks_;           // where the subscriber handling a message got to
  std::int64_t handle_start_ns_ = 0;  // when that message's handling began; 0: not measured
  Clock realtime_ = RealtimeUs;
};

}  // namespace dbhg::controller
