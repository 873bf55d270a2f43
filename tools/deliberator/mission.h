#pragma once

// The collection mission as a plain state machine, driven by what DBHG_STATUS and P2AT_POWER
// say and by the wall clock; it returns the DBHG_OP messages to publish. No bus, no clock.
//
// - The plan's OP cycle is sent once per target, one OP at a time: the next goes out when the
//   sequencer reports the current one COMPLETE. The first OP of the mission, and every OP sent
//   after a failure, is COMMAND_RESET (dropping the failed item and its AllStop); the others are
//   COMMAND_ENQUEUE.
// - The first OP goes out at once (the predictive strategy first waits for P2AT_POWER). An OP is
//   resent with the same op_id until DBHG_STATUS shows it (lists its item, or names it
//   current, last completed or last failed): UDP may lose a datagram, and the sequencer may
//   not be up yet.
// - FAILED (or PLAN_FAILED while the executive sits in AllStop), or no COMPLETE within the OP's
//   timeout in sim time (stuck): the strategy decides again for the same target and OP, with
//   the failed option excluded while the available data stays as it was (after a timeout only
//   for strategies that do not model failure as chance). Nothing left to decide, max_attempts
//   failures at one target, a silent sequencer or simulator: the mission fails, and a RESET with
//   no task clears the sequencer's queue (AllStop).
// - Time: sim time from P2AT_POWER's header once one is seen, DBHG_STATUS's before that.
// - "Resources unchanged" means the same failed devices on P2AT_POWER (the hardware, whatever
//   an OP allows); without device reports, the same available_data on DBHG_STATUS.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tools/deliberator/plan.h"
#include "tools/deliberator/strategy.h"

namespace dbhg::deliberator {

/// dbhg_item_t status values and dbhg_status_t EXEC_* (objectives/, shared with the sequencer).
using objectives::ItemStatus;
using ExecutiveState = objectives::ExecState;

struct ItemView {
  std::int64_t op_id = 0;
  ItemStatus status = ItemStatus::kQueued;
  std::int64_t hierarchy_id = 0;
  std::string arbiter;
  std::vector<std::string> behaviors;
  std::vector<std::string> explanation;
};

/// What the mission reads from one DBHG_STATUS.
struct StatusView {
  double time_s = 0.0;  ///< header.utime
  ExecutiveState executive_state = ExecutiveState::kIdle;
  std::int64_t current_op_id = -1;
  std::int64_t hierarchy_id = 0;
  std::int64_t last_completed_op_id = 0;
  std::int64_t last_failed_op_id = 0;
  std::vector<std::string> available;  ///< sorted
  std::vector<ItemView> items;
};

/// What the mission reads from one P2AT_POWER.
struct PowerView {
  double time_s = 0.0;
  double charge_pct = 0.0;
  double capacity_wh = 0.0;
  bool devices_reported = false;            ///< the report listed devices (count > 0)
  std::vector<std::string> failed_devices;  ///< names of the devices in STATE_FAILED, sorted
};

/// One DBHG_OP to publish.
struct OpMessage {
  using Command = objectives::OpCommand;
  std::int64_t op_id = 0;
  Command command = Command::kEnqueue;
  PowerPolicy policy = PowerPolicy::kNone;
  std::vector<core::DataSource> allowed;
  OpSpec op;  ///< no tasks: a RESET that only clears the queue
  double time_s = 0.0;
};

enum class Outcome : std::uint8_t {
  kPending = 0,
  kComplete,
  kFailed,          ///< the sequencer reported FAILED (or PLAN_FAILED in AllStop)
  kTimeout,         ///< not complete within the OP's timeout: stuck
  kCancelled,       ///< someone else reset the sequencer's queue
  kUnacknowledged,  ///< never shown in DBHG_STATUS
  kAbandoned,       ///< the mission ended while it was in flight
};
const char* OutcomeName(Outcome outcome);

struct OpRecord {
  std::int64_t op_id = 0;
  std::string name;
  int target = 0;
  std::string target_name;
  int attempt = 1;  ///< 1-based attempt at the target
  std::string option;
  OpMessage::Command command = OpMessage::Command::kEnqueue;
  PowerPolicy policy = PowerPolicy::kNone;
  std::vector<core::DataSource> allowed;
  Outcome outcome = Outcome::kPending;
  double sent_time_s = 0.0;
  double end_time_s = 0.0;
  double sent_wall_s = 0.0;
  double end_wall_s = 0.0;
  double charge_at_send_pct = -1.0;  ///< -1: unknown
  double charge_at_end_pct = -1.0;
  std::int64_t hierarchy_id = 0;
  std::string arbiter;
  std::vector<std::string> behaviors;
  std::vector<std::string> explanation;
  std::vector<std::string> available_at_end;
  int resends = 0;
  bool acknowledged = false;
  int lost = 0;                 ///< times a (restarted) sequencer no longer held it: resent
  double timeout_from_s = 0.0;  ///< the OP's timeout counts from here (its last (re)send)
};

/// Where the mission stands, as a restarted deliberator needs it (tools/deliberator/progress.h
/// writes and reads it): the target and OP of the cycle, and the OP in flight with its op_id.
struct Progress {
  int target = 0;
  int op_index = 0;
  int targets_completed = 0;
  int failures_at_target = 0;
  std::int64_t op_id = 0;  ///< the OP in flight (0: none sent yet)
  OpMessage::Command command = OpMessage::Command::kReset;
  SensorOption option;  ///< name, policy and allowed data of the OP in flight
  /// Sim times (us; -1: unknown, the clock was not known when written) of the mission's start,
  /// of the OP in flight's send and of its last resend after a loss: a restarted deliberator
  /// keeps counting the OP's timeout from where it stood, not from its restart.
  std::int64_t start_time_us = -1;
  std::int64_t sent_time_us = -1;
  std::int64_t timeout_from_us = -1;
};

struct DecisionRecord {
  double time_s = 0.0;
  double wall_s = 0.0;
  int target = 0;
  std::string target_name;
  std::string op;
  int attempt = 1;
  double charge_pct = -1.0;
  Decision decision;
  std::vector<std::string> excluded;
};

/// One progress line: `name` and key=value fields.
struct Event {
  double time_s = 0.0;
  double wall_s = 0.0;
  std::string name;
  std::vector<std::pair<std::string, std::string>> fields;
};

class Mission {
 public:
  enum class Phase : std::uint8_t { kStarting = 0, kAwaitingAck, kRunning, kComplete, kFailed };

  /// `strategy` must outlive the mission. op ids count up from `first_op_id`.
  /// The `wall_s` arguments of every method are the deliberator's clock for its timers (resend,
  /// silence, start): the wall clock in real time, the frame's sim time in lockstep. `wall`, when
  /// given, is the wall clock for the report's wall-time fields (default: that same clock).
  Mission(const Plan& plan, Strategy* strategy, std::int64_t first_op_id, double start_wall_s,
          std::function<double()> wall = nullptr);

  void OnStatus(const StatusView& status, double wall_s);
  void OnPower(const PowerView& power, double wall_s);
  /// Advances the timers and decisions. @return the messages to publish now, in order.
  std::vector<OpMessage> Step(double wall_s);
  /// Ends the mission now (signal): @return the clearing RESET to publish.
  std::vector<OpMessage> Abort(const std::string& reason, double wall_s);

  /// Where the mission stands (valid once an OP was sent: progress().op_id != 0).
  Progress progress() const;
  /// A restarted deliberator takes up a mission where progress says it stood, before any
  /// message: it waits for DBHG_STATUS to show the OP in flight (complete, failed or running),
  /// and resends it with its op_id if the sequencer does not hold it. Never repeats a target
  /// delivered before. The exclusions of failed options are not kept across the restart.
  void Resume(const Progress& progress);

  Phase phase() const { return phase_; }
  bool done() const { return phase_ == Phase::kComplete || phase_ == Phase::kFailed; }
  const std::string& reason() const { return reason_; }
  /// Moves out the progress events since the last call.
  std::vector<Event> TakeEvents();

  const std::vector<OpRecord>& records() const { return records_; }
  const std::vector<DecisionRecord>& decisions() const { return decisions_; }
  const Strategy& strategy() const { return *strategy_; }
  const Plan& plan() const { return plan_; }
  int targets_completed() const { return targets_completed_; }
  double time_s() const { return now_s_; }
  std::optional<double> start_time_s() const { return start_time_s_; }
  std::optional<double> charge_pct() const { return charge_pct_; }
  std::optional<double> start_charge_pct() const { return start_charge_pct_; }
  double start_wall_s() const { return start_wall_s_; }
  double end_wall_s() const { return end_wall_s_; }
  std::optional<double> end_time_s() const { return end_time_s_; }

 private:
  struct Exclusion {
    int target;
    int op_index;
    std::string option;
    std::string resources;  // ResourceKey() when the OP failed
  };
  std::string ResourceKey() const;

  void Emit(const std::string& name, std::vector<std::pair<std::string, std::string>> fields,
            double wall_s);
  void Decide(double wall_s);
  // A new OP record and last_message_ for the current target, OP and option.
  void NewOp(std::int64_t op_id, OpMessage::Command command);
  void Send(OpMessage::Command command, double wall_s, std::vector<OpMessage>* out);
  void Finish(Outcome outcome, double wall_s);
  void AttemptFailed(Outcome outcome, const std::string& why, double wall_s);
  void Fail(const std::string& reason, double wall_s);
  OpRecord& current() { return records_.back(); }
  std::vector<std::string> ExcludedNow() const;

  const Plan& plan_;
  Strategy* strategy_;
  std::int64_t next_op_id_;
  double ReportWall(double clock_s) const { return wall_ ? wall_() : clock_s; }
  std::function<double()> wall_;
  double start_clock_s_;
  double start_wall_s_;
  double end_wall_s_ = 0.0;
  Phase phase_ = Phase::kStarting;
  std::string reason_;

  int target_ = 0;
  int op_index_ = 0;
  int failures_at_target_ = 0;
  int targets_completed_ = 0;
  SensorOption option_;
  std::vector<Exclusion> exclusions_;

  bool status_seen_ = false;
  bool power_seen_ = false;
  /// The first stamp from the bus: OPs sent before it (at the clock's 0) count from it, so that
  /// in real time, where stamps are the wall clock's, a timeout is not counted from 1970.
  void ClockKnown();
  double last_status_wall_s_ = 0.0;
  double last_power_wall_s_ = 0.0;
  double last_send_wall_s_ = 0.0;
  double now_s_ = 0.0;
  bool clock_known_ =
      false;  // now_s_ came from a message (before that, OPs sent at 0 are re-timed)
  bool times_resumed_ = false;  // Resume took the OP's times from the state file: never re-timed
  std::optional<double> start_time_s_;
  std::optional<double> end_time_s_;
  std::optional<double> charge_pct_;
  std::optional<double> start_charge_pct_;
  double capacity_wh_ = 0.0;
  static constexpr int kNoBand = -1000;
  int battery_band_ = kNoBand;  // floor(charge / 5 %) last reported
  std::vector<std::string> available_;
  bool available_known_ = false;
  bool devices_reported_ = false;
  std::vector<std::string> failed_devices_;
  ItemStatus last_item_status_ = ItemStatus::kQueued;
  // Since when (wall_s clock) DBHG_STATUS has not shown the acknowledged OP in flight: a
  // sequencer restarted after a crash holds no OP; after ack_timeout_s the OP is resent.
  std::optional<double> lost_since_s_;
  void CheckLost(bool shown, double wall_s);
  bool next_reset_ = true;  // the next OP sent is COMMAND_RESET
  OpMessage last_message_;  // resent until acknowledged
  std::vector<OpMessage> outbox_;

  std::vector<OpRecord> records_;
  std::vector<DecisionRecord> decisions_;
  std::vector<Event> events_;
};

}  // namespace dbhg::deliberator
