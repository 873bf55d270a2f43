#pragma once

// The Behavior Executive (paper 3.2, 3.3.3 and 4.2; DESIGN.md section 12): OPs in, one
// hierarchy per OP through a dispatch queue, progress monitoring on the controller's reported
// conditions, replanning on resource changes, AllStop on failure. A plain class driven by events
// and a clock (microseconds, any monotonic origin): the live process (`dbhg_sequencer`) and the
// `--script` timeline are two thin adapters over it.
//
// Life cycle of the item at the head of the queue:
//   planned -> [switching on its devices, until each publishes] -> dispatched (resent every
//   resend period until the controller's status echoes the id) -> running (devices no running
//   hierarchy needs are switched off) -> complete (the composite's net adds all TRUE and net
//   deletes all FALSE, in a status for this id) -> next item, or AllStop when the queue is empty.
// - Every queued item is planned ahead (over the state the items before it are expected to
//   leave) so an item that cannot be planned shows PLAN_FAILED early; the head is replanned over
//   the conditions the controller reports when it is reached.
// - A rejection of the dispatched id is believed when the resend is rejected too (a damaged copy
//   is refused once; what the controller cannot run is refused every time).
// - A failure (no plan, a rejected hierarchy, a lost device with no alternative) marks the item
//   FAILED, dispatches AllStop and waits: a resource change replans it (and dispatches it when it
//   now plans), a new OP retires it.
// - A resource change (device failed or back, policy threshold crossed) replans the current item
//   and every queued one; the current hierarchy is replaced only when the new plan differs.

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "sequencer/model.h"
#include "sequencer/resource_manager.h"

namespace dbhg::sequencer {

// The OP item status and the executive state are the deliberator's too (objectives/).
using objectives::ExecState;
using objectives::ExecStateName;
using objectives::ItemStatus;
using objectives::ItemStatusName;

using objectives::OpCommand;

/// Condition values as UBF_STATUS reports them (ubf_status_t COND_*).
inline constexpr std::int8_t kCondUnknown = -1;
inline constexpr std::int8_t kCondFalse = 0;
inline constexpr std::int8_t kCondTrue = 1;

/// One UBF_STATUS, as the executive needs it.
struct ControllerStatus {
  std::int64_t hierarchy_id = 0;              ///< running hierarchy, 0 for AllStop
  std::vector<std::int8_t> condition_values;  ///< in the running hierarchy's condition order
  std::int64_t last_rejected_id = 0;
  std::int64_t hierarchies_rejected = 0;  ///< the controller's count: a new rejection raises it
  int reject_reason = 0;
  std::string reject_detail;
};

/// A hierarchy to publish on UBF_HIERARCHY (clear: AllStop).
struct HierarchyDispatch {
  std::int64_t hierarchy_id = 0;
  bool clear = false;
  std::string name;  ///< the OP's name, "AllStop" for a clear
  core::HierarchyDescription hierarchy;
};

/// A P2AT_DEVICE_CMD.
struct DeviceCommand {
  std::int64_t request_id = 0;
  std::vector<DeviceSwitch> switches;
};

/// One line of the dispatch log.
struct LogEntry {
  std::int64_t time_us = 0;
  std::string event;
  std::int64_t hierarchy_id = 0;
  std::int64_t op_id = -1;
  std::string op;
  std::vector<std::string> behaviors;
  std::string status;  ///< the item's status after the event ("" when no item)
  std::vector<std::string> detail;
};

/// Where the executive's decisions go: the bus, or a script's log.
class ExecutiveOutput {
 public:
  virtual ~ExecutiveOutput() = default;
  virtual void SendHierarchy(const HierarchyDispatch& dispatch) = 0;
  virtual void SendDevices(const DeviceCommand& command) = 0;
  virtual void Log(const LogEntry& entry) = 0;
};

using PlanFunction = std::function<PlanResult(const Library&, const Op&, const PlanContext&)>;

struct ExecutiveOptions {
  std::int64_t resend_period_us = 250'000;        ///< hierarchy and device command resends
  std::int64_t switch_on_timeout_us = 5'000'000;  ///< a device must publish within this
  std::int64_t first_hierarchy_id = 1;            ///< live: derived from the start time
  std::int64_t first_request_id = 1;
  int history = 16;  ///< finished items kept for DBHG_STATUS
  /// OPs queued at most (the deliberator sends one at a time): an OP beyond is FAILED, so a flood
  /// of OPs cannot grow the queue or DBHG_STATUS without bound (docs/RELIABILITY.md).
  int max_queue = 64;
  /// Devices never switched off (say, a gripper that must keep holding); default none.
  std::set<Device> keep_on;
  ResourceOptions resources;
};

/// One dispatch item: one OP, one hierarchy.
struct Item {
  Op op;
  ItemStatus status = ItemStatus::kQueued;
  PlanResult plan;
  bool planned = false;
  std::set<core::DataSource> planned_with;  ///< the data its plan assumed
  std::int64_t hierarchy_id = 0;            ///< last dispatched for it, 0 when none
  std::vector<std::string> explanation;     ///< plan explanation, or why it failed
  std::size_t steps_done = 0;               ///< sequence steps seen complete, in order
};

class Executive {
 public:
  /// `library` must outlive the executive.
  Executive(const Library* library, PlanFunction planner, ExecutiveOutput* output,
            const ExecutiveOptions& options = ExecutiveOptions{});

  void OnOp(std::int64_t now_us, const Op& op, OpCommand command);
  /// An OP that could not be read (bad names, counts): reported FAILED with `reason`, unless its
  /// id is that of an OP already received (a damaged copy: that OP is left as it is).
  void OnBadOp(std::int64_t now_us, std::int64_t op_id, const std::string& name,
               const std::string& reason);
  void OnPower(std::int64_t now_us, const PowerReport& report);
  void OnStatus(std::int64_t now_us, const ControllerStatus& status);
  /// Resends, switch-on timeouts. Call often (every frame or every few tens of ms).
  void Tick(std::int64_t now_us);

  ExecState state() const { return state_; }
  /// The head item (current), or nullptr when idle with an empty queue.
  const Item* current() const;
  const std::deque<Item>& queue() const { return queue_; }
  const std::deque<Item>& history() const { return history_; }
  const ResourceManager& resources() const { return resources_; }
  /// The hierarchy id last dispatched (0 when none or when AllStop was the last).
  std::int64_t dispatched_id() const { return dispatched_id_; }
  /// The hierarchy last dispatched with this id, or nullptr (kept for the last few ids).
  const core::HierarchyDescription* SentHierarchy(std::int64_t hierarchy_id) const;
  std::int64_t last_completed_op_id() const { return last_completed_op_id_; }
  std::int64_t last_failed_op_id() const { return last_failed_op_id_; }
  /// What the executive believes about conditions, from the controller's reports.
  const std::map<std::string, bool>& belief() const { return belief_; }
  /// Set by every change worth a DBHG_STATUS; cleared by the caller.
  bool TakeChanged();
  /// Hierarchies sent again because the controller had not echoed them yet, over the run.
  std::int64_t total_resends() const { return total_resends_; }

 private:
  Item& Head() { return queue_.front(); }
  void Advance(std::int64_t now_us);
  void StartHead(std::int64_t now_us, const char* why);
  void PlanItem(Item* item, const std::set<std::string>& state);
  std::set<std::string> BeliefTrue() const;
  std::set<std::string> ProjectedState(std::size_t index) const;
  void PlanQueuedAhead(std::int64_t now_us);
  void Dispatch(std::int64_t now_us);
  void SendAllStop(std::int64_t now_us);
  /// Sets what the devices should be: `on` needed now, every other switchable one off (when
  /// `off_others`). Sends a command for what differs from the reports.
  void WantDevices(std::int64_t now_us, core::DataMask on, bool off_others);
  void ReconcileDevices(std::int64_t now_us, bool force);
  void FailHead(std::int64_t now_us, const std::string& event, std::vector<std::string> why);
  void CompleteHead(std::int64_t now_us);
  void Retire(Item item);
  void OnResourceChange(std::int64_t now_us);
  bool CompletionHolds(std::int64_t now_us, const ControllerStatus& status);
  void Log(std::int64_t now_us, const std::string& event, const Item* item,
           std::vector<std::string> detail = {}, std::int64_t hierarchy_id = -1);
  std::int64_t NextHierarchyId() { return next_hierarchy_id_++; }

  const Library* library_;
  PlanFunction planner_;
  ExecutiveOutput* output_;
  ExecutiveOptions options_;
  ResourceManager resources_;

  std::deque<Item> queue_;    // front is the current item unless state_ is kIdle
  std::deque<Item> history_;  // finished items, newest last
  ExecState state_ = ExecState::kIdle;
  bool changed_ = true;

  std::int64_t next_hierarchy_id_;
  std::int64_t next_request_id_;
  std::int64_t dispatched_id_ = 0;
  HierarchyDispatch pending_;  // what is being dispatched (resent until echoed)
  bool pending_echo_ = false;
  int resends_ = 0;
  bool reject_seen_ = false;               ///< the pending hierarchy was rejected once
  std::int64_t rejections_at_reject_ = 0;  ///< the controller's rejection count then
  std::int64_t total_resends_ = 0;
  std::int64_t last_send_us_ = 0;
  std::int64_t all_stop_id_ = 0;
  std::int64_t switch_on_deadline_us_ = 0;
  core::DataMask running_mask_ = 0;  // data the running hierarchy needs (0 under AllStop)
  std::array<std::int8_t, kDeviceCount> desired_{};  // -1 leave alone, 0 off, 1 on
  std::int64_t device_sent_us_ = 0;
  bool device_sent_ = false;
  DeviceCommand last_devices_;
  int device_repeats_ = 0;
  std::int64_t last_stale_logged_ = -1;
  int all_stop_statuses_ = 0;
  std::map<std::int64_t, core::HierarchyDescription>
      sent_;  // last few dispatched hierarchies by id
  std::map<std::string, bool> belief_;
  std::int64_t last_completed_op_id_ = -1;
  std::int64_t last_failed_op_id_ = -1;
};

}  // namespace dbhg::sequencer
