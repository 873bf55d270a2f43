#include "sequencer/executive.h"

#include <algorithm>
#include <exception>
#include <utility>

#include "sequencer/arbitration.h"
#include "sequencer/hierarchy_msg.h"

namespace dbhg::sequencer {

namespace {

constexpr std::size_t kSentKept = 8;
// Consecutive AllStop statuses while running before the hierarchy counts as lost.
constexpr int kLostAfterStatuses = 3;

bool SameParams(const core::Params& a, const core::Params& b) {
  if (a.size() != b.size()) return false;
  for (int i = 0; i < a.size(); ++i) {
    if (!core::SameParam(a[i], b[i])) return false;
  }
  return true;
}

bool SameGates(const core::IFixedVector<core::GateTerm>& a,
               const core::IFixedVector<core::GateTerm>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].condition != b[i].condition || a[i].value != b[i].value) return false;
  }
  return true;
}

// Structural equality: a replan that yields this needs no new dispatch.
bool SameHierarchy(const core::HierarchyDescription& a, const core::HierarchyDescription& b) {
  if (a.data_mask != b.data_mask || a.nodes.size() != b.nodes.size() ||
      a.conditions.size() != b.conditions.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const auto& x = a.nodes[i];
    const auto& y = b.nodes[i];
    if (x.kind != y.kind || x.parent != y.parent || x.type.view() != y.type.view() ||
        x.name.view() != y.name.view() || x.rank != y.rank || x.seq != y.seq ||
        x.vote_min != y.vote_min || x.vote_max != y.vote_max || x.controls != y.controls ||
        !SameGates(x.gates, y.gates) || !SameParams(x.params, y.params)) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.conditions.size(); ++i) {
    if (a.conditions[i].name.view() != b.conditions[i].name.view() ||
        !SameParams(a.conditions[i].params, b.conditions[i].params)) {
      return false;
    }
  }
  return true;
}

// The OP's parameters merged over all its tasks (a later task wins a clash), for conditions.
ParamMap MergedTaskParams(const Op& op) {
  ParamMap merged;
  for (const auto& task : op.tasks) {
    for (const auto& [name, value] : task.params) merged[name] = value;
  }
  return merged;
}

bool Live(ItemStatus s) {
  return s != ItemStatus::kComplete && s != ItemStatus::kFailed && s != ItemStatus::kCancelled;
}

}  // namespace

Executive::Executive(const Library* library, PlanFunction planner, ExecutiveOutput* output,
                     const ExecutiveOptions& options)
    : library_(library),
      planner_(std::move(planner)),
      output_(output),
      options_(options),
      resources_(options.resources),
      next_hierarchy_id_(std::max<std::int64_t>(1, options.first_hierarchy_id)),
      next_request_id_(std::max<std::int64_t>(1, options.first_request_id)) {
  desired_.fill(-1);
}

const Item* Executive::current() const {
  if (state_ == ExecState::kIdle || queue_.empty()) return nullptr;
  return &queue_.front();
}

const core::HierarchyDescription* Executive::SentHierarchy(std::int64_t hierarchy_id) const {
  const auto it = sent_.find(hierarchy_id);
  return it == sent_.end() ? nullptr : &it->second;
}

bool Executive::TakeChanged() {
  const bool changed = changed_;
  changed_ = false;
  return changed;
}

void Executive::Log(std::int64_t now_us, const std::string& event, const Item* item,
                    std::vector<std::string> detail, std::int64_t hierarchy_id) {
  changed_ = true;
  LogEntry entry;
  entry.time_us = now_us;
  entry.event = event;
  entry.detail = std::move(detail);
  if (item != nullptr) {
    entry.op_id = item->op.op_id;
    entry.op = item->op.name;
    entry.hierarchy_id = item->hierarchy_id;
    entry.status = ItemStatusName(item->status);
    if (item->planned && item->plan.status == PlanStatus::kOk) {
      entry.behaviors = item->plan.behaviors;
    }
  }
  if (hierarchy_id >= 0) entry.hierarchy_id = hierarchy_id;
  output_->Log(entry);
}

// ---------------------------------------------------------------- planning

std::set<std::string> Executive::BeliefTrue() const {
  std::set<std::string> state;
  for (const auto& [name, value] : belief_) {
    if (value) state.insert(name);
  }
  return state;
}

std::set<std::string> Executive::ProjectedState(std::size_t index) const {
  std::set<std::string> state = BeliefTrue();
  for (std::size_t j = 0; j < index && j < queue_.size(); ++j) {
    const Item& before = queue_[j];
    if (!before.planned || before.plan.status != PlanStatus::kOk) continue;
    for (const auto& c : before.plan.composite.deletes) state.erase(c);
    for (const auto& c : before.plan.composite.adds) state.insert(c);
  }
  return state;
}

void Executive::PlanItem(Item* item, const std::set<std::string>& state) {
  PlanContext context;
  context.available = resources_.Available(item->op.policy, item->op.allowed);
  context.state = state;
  context.state.insert(item->op.state.begin(), item->op.state.end());
  item->planned_with = context.available;
  item->planned = true;
  try {
    item->plan = planner_(*library_, item->op, context);
  } catch (const std::exception& e) {
    item->plan = PlanResult{};
    item->plan.op_name = item->op.name;
    item->plan.status = PlanStatus::kFailed;
    item->plan.explanation.push_back(std::string("planner error: ") + e.what());
  }
  PlanResult& plan = item->plan;
  if (plan.status == PlanStatus::kOk) {
    // Completion is judged on the controller's report of the composite's net adds and deletes,
    // so each must be monitored, with the OP's parameters.
    const ParamMap params = MergedTaskParams(item->op);
    std::string error;
    bool fits = true;
    for (const auto* list : {&plan.composite.adds, &plan.composite.deletes}) {
      for (const auto& name : *list) {
        fits = fits && MonitorCondition(name, params, &plan.hierarchy, &error) >= 0;
      }
    }
    for (const auto& step : plan.step_completion) {
      for (const auto& term : step) {
        fits = fits && MonitorCondition(term.first, params, &plan.hierarchy, &error) >= 0;
      }
    }
    if (!fits || !CheckFits(plan.hierarchy, item->op.name, &error)) {
      plan.status = PlanStatus::kFailed;
      plan.explanation.push_back("the hierarchy does not fit UBF_HIERARCHY: " + error);
    }
  }
  item->explanation = plan.explanation;
  if (plan.status != PlanStatus::kOk) {
    for (const auto& why : resources_.Unavailable(item->op.policy, item->op.allowed)) {
      item->explanation.push_back("unavailable " + why);
    }
  }
}

void Executive::PlanQueuedAhead(std::int64_t now_us) {
  const std::size_t first = (state_ == ExecState::kIdle) ? 0 : 1;
  for (std::size_t i = first; i < queue_.size(); ++i) {
    Item& item = queue_[i];
    const bool was_ok = item.planned && item.plan.status == PlanStatus::kOk;
    const std::vector<std::string> was_behaviors = item.plan.behaviors;
    const bool first_time = !item.planned;
    PlanItem(&item, ProjectedState(i));
    const bool ok = item.plan.status == PlanStatus::kOk;
    item.status = ok ? ItemStatus::kPlanned : ItemStatus::kPlanFailed;
    if (first_time || ok != was_ok || item.plan.behaviors != was_behaviors) {
      Log(now_us, ok ? "planned" : "plan_failed", &item,
          ok ? std::vector<std::string>{} : item.explanation);
    }
  }
}

// ---------------------------------------------------------------- events

void Executive::OnOp(std::int64_t now_us, const Op& op, OpCommand command) {
  // The deliberator resends an OP until DBHG_STATUS acknowledges it: a copy of an OP already
  // queued, running or finished (not failed) is a repeated datagram, whatever its command.
  if (op.op_id > 0) {
    for (const auto* list : {&queue_, &history_}) {
      for (const Item& item : *list) {
        if (item.op.op_id == op.op_id && item.status != ItemStatus::kFailed) {
          Log(now_us, "duplicate_op", &item, {"already received; ignored"});
          return;
        }
      }
    }
  }
  if (command == OpCommand::kReset) {
    while (!queue_.empty()) {
      Item item = std::move(queue_.front());
      queue_.pop_front();
      if (Live(item.status)) {
        item.status = ItemStatus::kCancelled;
        Log(now_us, "cancelled", &item, {"reset by a new OP"});
      }
      Retire(std::move(item));
    }
    state_ = ExecState::kIdle;
    if (pending_echo_ && !pending_.clear) pending_echo_ = false;  // cancelled: stop resending
    if (op.tasks.empty()) {
      Log(now_us, "reset", nullptr, {"queue cleared"});
      SendAllStop(now_us);
      return;
    }
  } else if (state_ == ExecState::kAllStop && !queue_.empty()) {
    // A new OP is the deliberator's answer to the failure: the failed item retires.
    Item failed = std::move(queue_.front());
    queue_.pop_front();
    Log(now_us, "retired", &failed, {"a new OP arrived"});
    Retire(std::move(failed));
    state_ = ExecState::kIdle;
  }
  if (queue_.size() >= static_cast<std::size_t>(std::max(options_.max_queue, 1))) {
    OnBadOp(now_us, op.op_id, op.name,
            "the queue is full (" + std::to_string(options_.max_queue) + " OPs)");
    return;
  }
  Item item;
  item.op = op;
  queue_.push_back(std::move(item));
  Log(now_us, "op", &queue_.back());
  PlanQueuedAhead(now_us);
  Advance(now_us);
}

void Executive::OnBadOp(std::int64_t now_us, std::int64_t op_id, const std::string& name,
                        const std::string& reason) {
  // A rejected message's fields are not to be trusted, and what is kept here goes out in every
  // DBHG_STATUS: the name is cut at a NUL and to 256 characters, and an op_id no OP can have
  // (below 0) makes no item (the deliberator's check would drop every status that listed it).
  const std::string safe_name = name.substr(0, std::min<std::size_t>(name.find('\0'), 256));
  if (op_id < 0) {
    Log(now_us, "bad_op", nullptr, {"bad OP '" + safe_name + "' with op_id < 0: " + reason});
    return;
  }
  // A bad message carrying the id of an OP already received is a damaged copy of it (as a good
  // one is a repeated datagram, OnOp): it leaves that OP as it is.
  for (const auto* list : {&queue_, &history_}) {
    for (const Item& item : *list) {
      if (item.op.op_id == op_id) {
        Log(now_us, "bad_op", &item, {"bad copy of a known OP, ignored: " + reason});
        return;
      }
    }
  }
  Item item;
  item.op.op_id = op_id;
  item.op.name = safe_name;
  item.status = ItemStatus::kFailed;
  item.explanation = {"bad OP: " + reason};
  last_failed_op_id_ = op_id;
  Log(now_us, "bad_op", &item, item.explanation);
  Retire(std::move(item));
}

void Executive::OnPower(std::int64_t now_us, const PowerReport& report) {
  const bool low_before = resources_.low_charge();
  resources_.OnPower(report);
  if (resources_.low_charge() != low_before) {
    Log(now_us, resources_.low_charge() ? "low_charge" : "charge_restored", current(),
        {"charge " + std::to_string(resources_.charge_pct()).substr(0, 5) + " %"});
  }
  OnResourceChange(now_us);
  if (state_ == ExecState::kSwitchingOn && !queue_.empty() &&
      resources_.Ready(Head().plan.hierarchy.data_mask)) {
    Dispatch(now_us);
  }
  ReconcileDevices(now_us, false);
}

void Executive::OnResourceChange(std::int64_t now_us) {
  // Which items were planned with data that is no longer (or newly) available?
  bool head_changed = false;
  bool queued_changed = false;
  for (std::size_t i = 0; i < queue_.size(); ++i) {
    const Item& item = queue_[i];
    if (!item.planned) continue;
    if (resources_.Available(item.op.policy, item.op.allowed) == item.planned_with) continue;
    if (i == 0 && state_ != ExecState::kIdle) {
      head_changed = true;
    } else {
      queued_changed = true;
    }
  }
  if (head_changed) {
    Item& head = Head();
    const std::set<std::string> state = BeliefTrue();
    if (state_ == ExecState::kAllStop) {
      PlanItem(&head, state);
      if (head.plan.status == PlanStatus::kOk) {
        head.status = ItemStatus::kPlanned;
        Log(now_us, "replan", &head, {"resources changed: the failed OP now plans"});
        StartHead(now_us, "recovery");
      } else {
        Log(now_us, "replan_failed", &head, head.explanation);
      }
    } else {
      const core::HierarchyDescription before = head.plan.hierarchy;
      PlanItem(&head, state);
      if (head.plan.status != PlanStatus::kOk) {
        FailHead(now_us, "failed", head.explanation);
      } else if (SameHierarchy(before, head.plan.hierarchy)) {
        Log(now_us, "replan_unchanged", &head, {"resources changed; the hierarchy is the same"});
      } else {
        Log(now_us, "replan", &head, {"resources changed"});
        StartHead(now_us, "replan");
      }
    }
  }
  if (queued_changed || head_changed) PlanQueuedAhead(now_us);
}

void Executive::OnStatus(std::int64_t now_us, const ControllerStatus& status) {
  if (pending_echo_) {
    // The pending hierarchy still belongs to the head item unless a reset cancelled it.
    const bool ours = !pending_.clear && state_ == ExecState::kDispatching && !queue_.empty() &&
                      Head().hierarchy_id == pending_.hierarchy_id;
    const bool echoed =
        pending_.clear ? status.hierarchy_id == 0 : status.hierarchy_id == pending_.hierarchy_id;
    // A rejection is believed when the resend is rejected too. A hierarchy the controller cannot
    // run is refused every time it arrives; a damaged copy (the datagram mangled on a noisy or
    // hostile bus, the original lost) is refused once, and the intact resend runs. A controller
    // that runs the hierarchy has it, whatever it refused under the same id.
    if (!pending_.clear && !echoed && status.last_rejected_id == pending_.hierarchy_id) {
      const std::string why = "controller rejected hierarchy " +
                              std::to_string(status.last_rejected_id) + " (reason " +
                              std::to_string(status.reject_reason) + "): " + status.reject_detail;
      if (!ours) {
        pending_echo_ = false;
      } else if (!reject_seen_) {
        reject_seen_ = true;
        rejections_at_reject_ = status.hierarchies_rejected;
        Log(now_us, "rejected_once", &Head(), {why, "resending it to confirm"});
        last_send_us_ = now_us;
        ++total_resends_;
        output_->SendHierarchy(pending_);
        return;
      } else if (status.hierarchies_rejected != rejections_at_reject_) {  // a restart resets it
        pending_echo_ = false;
        FailHead(now_us, "rejected", {why + " (again, after a resend)"});
        return;
      }
    }
    if (pending_echo_ && echoed) {
      pending_echo_ = false;
      running_mask_ = pending_.clear ? 0 : pending_.hierarchy.data_mask;
      if (pending_.clear) {
        Log(now_us, "all_stop_running", current(), {}, pending_.hierarchy_id);
        // Off goes what no hierarchy needs: a new item may already be switching on.
        const bool starting = state_ == ExecState::kSwitchingOn && !queue_.empty();
        WantDevices(now_us, starting ? Head().plan.hierarchy.data_mask : 0, true);
      } else if (ours) {
        state_ = ExecState::kRunning;
        Head().status = ItemStatus::kRunning;
        Log(now_us, "running", &Head());
        WantDevices(now_us, running_mask_, true);
      }
    }
  }
  if (state_ != ExecState::kRunning || queue_.empty()) return;
  // AllStop we did not ask for, several times running: the controller lost the hierarchy (it
  // restarted, say). Dispatch it again under a new id (a restarted controller runs AllStop).
  all_stop_statuses_ = status.hierarchy_id == 0 ? all_stop_statuses_ + 1 : 0;
  if (all_stop_statuses_ >= kLostAfterStatuses) {
    all_stop_statuses_ = 0;
    Log(now_us, "hierarchy_lost", &Head(),
        {"the controller runs AllStop instead of hierarchy " + std::to_string(dispatched_id_)});
    StartHead(now_us, "next");
    return;
  }
  if (status.hierarchy_id != dispatched_id_) {
    if (status.hierarchy_id != last_stale_logged_) {
      last_stale_logged_ = status.hierarchy_id;
      Log(now_us, "stale_status", &Head(),
          {"status for hierarchy " + std::to_string(status.hierarchy_id) + " ignored; running " +
           std::to_string(dispatched_id_)});
    }
    return;
  }
  const core::HierarchyDescription& running = Head().plan.hierarchy;
  if (status.condition_values.size() != running.conditions.size()) {
    if (last_stale_logged_ != -2) {
      last_stale_logged_ = -2;
      Log(now_us, "status_mismatch", &Head(),
          {"status reports " + std::to_string(status.condition_values.size()) +
           " conditions, the hierarchy monitors " + std::to_string(running.conditions.size())});
    }
    return;
  }
  for (std::size_t i = 0; i < running.conditions.size(); ++i) {
    const std::int8_t v = status.condition_values[i];
    if (v == kCondUnknown) {
      belief_.erase(std::string(running.conditions[i].name.view()));
    } else {
      belief_[std::string(running.conditions[i].name.view())] = (v == kCondTrue);
    }
  }
  if (CompletionHolds(now_us, status)) CompleteHead(now_us);
}

// The plan's sequence steps are seen complete in order, each latched when a status shows it:
// what an earlier step made true may be gone by the time the last one is done (one OP for a
// whole collection: Find/Get's `target-visible` once Drop's release puts the target in the bin).
// The OP is complete once the last step is. A plan without steps (made by hand) is judged on the
// composite's net adds and deletes, as the paper's monitor does (3.3.3).
bool Executive::CompletionHolds(std::int64_t now_us, const ControllerStatus& status) {
  Item& head = queue_.front();
  const core::HierarchyDescription& h = head.plan.hierarchy;
  auto value = [&](const std::string& name) -> std::int8_t {
    for (std::size_t i = 0; i < h.conditions.size(); ++i) {
      if (h.conditions[i].name == name) return status.condition_values[i];
    }
    return kCondUnknown;
  };
  auto holds = [&](const std::vector<std::pair<std::string, bool>>& terms) {
    for (const auto& [c, v] : terms) {
      if (value(c) != (v ? kCondTrue : kCondFalse)) return false;
    }
    return true;
  };
  const auto& steps = head.plan.step_completion;
  if (steps.empty()) {
    std::vector<std::pair<std::string, bool>> terms;
    for (const auto& c : head.plan.composite.adds) terms.emplace_back(c, true);
    for (const auto& c : head.plan.composite.deletes) terms.emplace_back(c, false);
    return holds(terms);
  }
  while (head.steps_done < steps.size() && holds(steps[head.steps_done])) {
    ++head.steps_done;
    if (steps.size() > 1 && head.steps_done < steps.size()) {
      Log(now_us, "step_complete", &head,
          {"sequence step " + std::to_string(head.steps_done) + " of " +
           std::to_string(steps.size()) + " complete"});
    }
  }
  return head.steps_done >= steps.size();
}

void Executive::Tick(std::int64_t now_us) {
  if (pending_echo_ && now_us - last_send_us_ >= options_.resend_period_us) {
    last_send_us_ = now_us;
    ++resends_;
    ++total_resends_;
    output_->SendHierarchy(pending_);
    // Logged the first few times, then now and then: a controller that is not up yet would
    // otherwise fill the log.
    if (resends_ <= 3 || resends_ % 40 == 0) {
      Log(now_us, "resend", pending_.clear ? nullptr : current(),
          {"not echoed yet (resend " + std::to_string(resends_) + ")"}, pending_.hierarchy_id);
    }
  }
  if (state_ == ExecState::kSwitchingOn && !queue_.empty()) {
    const core::DataMask needed = Head().plan.hierarchy.data_mask;
    if (resources_.Ready(needed)) {
      Dispatch(now_us);
    } else if (now_us >= switch_on_deadline_us_ && !resources_.reported()) {
      // No P2AT_POWER yet: the robot is not up, there is nothing to plan around. Keep waiting.
      switch_on_deadline_us_ = now_us + options_.switch_on_timeout_us;
      Log(now_us, "waiting_for_power", &Head(), {"no P2AT_POWER received yet"});
    } else if (now_us >= switch_on_deadline_us_) {
      std::vector<std::string> detail;
      for (Device d : resources_.NotReady(needed)) {
        resources_.MarkNotStarting(d);
        detail.push_back(DeviceName(d) + " did not publish within the switch-on timeout");
      }
      Log(now_us, "device_not_starting", &Head(), detail);
      OnResourceChange(now_us);
      // Nothing changed for the planner (a device it cannot do without): wait again.
      if (state_ == ExecState::kSwitchingOn) {
        switch_on_deadline_us_ = now_us + options_.switch_on_timeout_us;
      }
    }
  }
  ReconcileDevices(now_us, false);
}

// ---------------------------------------------------------------- transitions

void Executive::Advance(std::int64_t now_us) {
  if (state_ == ExecState::kIdle && !queue_.empty()) StartHead(now_us, "next");
}

void Executive::StartHead(std::int64_t now_us, const char* why) {
  Item& head = Head();
  if (std::string(why) == "next") {
    // Plan over what the controller reports now (the plan made ahead assumed a forecast).
    PlanItem(&head, BeliefTrue());
  }
  if (head.plan.status != PlanStatus::kOk) {
    FailHead(now_us, "failed", head.explanation);
    return;
  }
  head.status = ItemStatus::kPlanned;
  const core::DataMask needed = head.plan.hierarchy.data_mask;
  // Switch on what the new hierarchy needs; what the running one needs stays on.
  WantDevices(now_us, needed | running_mask_, false);
  if (resources_.Ready(needed)) {
    Dispatch(now_us);
    return;
  }
  state_ = ExecState::kSwitchingOn;
  switch_on_deadline_us_ = now_us + options_.switch_on_timeout_us;
  std::vector<std::string> detail;
  for (Device d : resources_.NotReady(needed)) detail.push_back(DeviceName(d));
  Log(now_us, "switching_on", &head, detail);
}

void Executive::Dispatch(std::int64_t now_us) {
  Item& head = Head();
  HierarchyDispatch d;
  d.hierarchy_id = NextHierarchyId();
  d.clear = false;
  d.name = head.op.name;
  d.hierarchy = head.plan.hierarchy;
  head.hierarchy_id = d.hierarchy_id;
  head.status = ItemStatus::kDispatched;
  dispatched_id_ = d.hierarchy_id;
  sent_[d.hierarchy_id] = d.hierarchy;
  while (sent_.size() > kSentKept) sent_.erase(sent_.begin());
  pending_ = std::move(d);
  pending_echo_ = true;
  resends_ = 0;
  reject_seen_ = false;
  last_send_us_ = now_us;
  last_stale_logged_ = -1;
  all_stop_statuses_ = 0;
  state_ = ExecState::kDispatching;
  output_->SendHierarchy(pending_);
  Log(now_us, "dispatch", &head);
}

void Executive::SendAllStop(std::int64_t now_us) {
  HierarchyDispatch d;
  d.hierarchy_id = NextHierarchyId();
  d.clear = true;
  d.name = "AllStop";
  pending_ = std::move(d);
  pending_echo_ = true;
  resends_ = 0;
  reject_seen_ = false;
  all_stop_id_ = pending_.hierarchy_id;
  dispatched_id_ = 0;
  last_send_us_ = now_us;
  output_->SendHierarchy(pending_);
  Log(now_us, "all_stop", current(), {}, all_stop_id_);
}

void Executive::FailHead(std::int64_t now_us, const std::string& event,
                         std::vector<std::string> why) {
  Item& head = Head();
  head.status = ItemStatus::kFailed;
  head.explanation = std::move(why);
  last_failed_op_id_ = head.op.op_id;
  state_ = ExecState::kAllStop;
  Log(now_us, event, &head, head.explanation);
  SendAllStop(now_us);
}

void Executive::CompleteHead(std::int64_t now_us) {
  Item item = std::move(queue_.front());
  queue_.pop_front();
  item.status = ItemStatus::kComplete;
  last_completed_op_id_ = item.op.op_id;
  Log(now_us, "complete", &item);
  Retire(std::move(item));
  state_ = ExecState::kIdle;
  if (queue_.empty()) {
    SendAllStop(now_us);
  } else {
    StartHead(now_us, "next");
  }
}

void Executive::Retire(Item item) {
  history_.push_back(std::move(item));
  while (static_cast<int>(history_.size()) > std::max(0, options_.history)) history_.pop_front();
  changed_ = true;
}

// ---------------------------------------------------------------- devices

void Executive::WantDevices(std::int64_t now_us, core::DataMask on, bool off_others) {
  std::array<bool, kDeviceCount> wanted{};
  for (Device d : DevicesFor(on)) wanted[static_cast<int>(d)] = true;
  for (int i = 0; i < kDeviceCount; ++i) {
    if (!Switchable(static_cast<Device>(i))) continue;
    if (wanted[i]) {
      desired_[i] = 1;
    } else if (off_others && options_.keep_on.count(static_cast<Device>(i)) == 0) {
      desired_[i] = 0;
    }
  }
  ReconcileDevices(now_us, true);
}

void Executive::ReconcileDevices(std::int64_t now_us, bool force) {
  if (!force && device_sent_ && now_us - device_sent_us_ < options_.resend_period_us) return;
  DeviceCommand command;
  std::vector<std::string> detail;
  for (int i = 0; i < kDeviceCount; ++i) {
    const auto d = static_cast<Device>(i);
    const DeviceState s = resources_.state(d);
    if (desired_[i] == 1 && (s == DeviceState::kOff || s == DeviceState::kUnknown)) {
      command.switches.push_back({d, true});
      detail.push_back(DeviceName(d) + " on");
    } else if (desired_[i] == 0 && (s == DeviceState::kOn || s == DeviceState::kPublishing)) {
      command.switches.push_back({d, false});
      detail.push_back(DeviceName(d) + " off");
    }
  }
  if (command.switches.empty()) return;
  // A forced call repeats nothing already sent this period (the report may lag the command).
  if (force && device_sent_ && now_us - device_sent_us_ < options_.resend_period_us) {
    bool all_sent = true;
    for (const auto& sw : command.switches) {
      bool found = false;
      for (const auto& prev : last_devices_.switches) {
        if (prev.device == sw.device && prev.on == sw.on) found = true;
      }
      all_sent = all_sent && found;
    }
    if (all_sent) return;
  }
  bool repeat = device_sent_ && command.switches.size() == last_devices_.switches.size();
  for (std::size_t i = 0; repeat && i < command.switches.size(); ++i) {
    repeat = command.switches[i].device == last_devices_.switches[i].device &&
             command.switches[i].on == last_devices_.switches[i].on;
  }
  device_repeats_ = repeat ? device_repeats_ + 1 : 0;
  command.request_id = next_request_id_++;
  device_sent_ = true;
  device_sent_us_ = now_us;
  last_devices_ = command;
  output_->SendDevices(command);
  if (device_repeats_ == 0 || device_repeats_ % 40 == 0) {
    if (repeat) detail.push_back("repeated " + std::to_string(device_repeats_) + " times");
    Log(now_us, "devices", current(), detail);
  }
}

}  // namespace dbhg::sequencer
