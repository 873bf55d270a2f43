#include "tools/deliberator/mission.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace dbhg::deliberator {
namespace {

std::string Num(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const auto& s : items) {
    if (!out.empty()) out += sep;
    out += s;
  }
  return out;
}

// The summary's spelling of a status: the constant's name in lower case ("plan_failed").
std::string StatusSpelling(ItemStatus s) {
  std::string name = objectives::ItemStatusName(s);
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

}  // namespace

const char* OutcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kPending:
      return "pending";
    case Outcome::kComplete:
      return "complete";
    case Outcome::kFailed:
      return "failed";
    case Outcome::kTimeout:
      return "timeout";
    case Outcome::kCancelled:
      return "cancelled";
    case Outcome::kUnacknowledged:
      return "unacknowledged";
    case Outcome::kAbandoned:
      return "abandoned";
  }
  return "?";
}

Mission::Mission(const Plan& plan, Strategy* strategy, std::int64_t first_op_id,
                 double start_wall_s, std::function<double()> wall)
    : plan_(plan),
      strategy_(strategy),
      next_op_id_(first_op_id),
      wall_(std::move(wall)),
      start_clock_s_(start_wall_s),
      start_wall_s_(wall_ ? wall_() : start_wall_s) {}

void Mission::Emit(const std::string& name, std::vector<std::pair<std::string, std::string>> fields,
                   double wall_s) {
  events_.push_back(Event{now_s_, ReportWall(wall_s) - start_wall_s_, name, std::move(fields)});
}

std::vector<Event> Mission::TakeEvents() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

void Mission::ClockKnown() {
  if (clock_known_) return;
  clock_known_ = true;
  if (times_resumed_) return;  // stamps of the run before the restart, on the same clock
  for (OpRecord& rec : records_) rec.sent_time_s = now_s_;
  if (start_time_s_) start_time_s_ = now_s_;
}

void Mission::OnPower(const PowerView& power, double wall_s) {
  power_seen_ = true;
  last_power_wall_s_ = wall_s;
  now_s_ = power.time_s;
  ClockKnown();
  charge_pct_ = power.charge_pct;
  if (!start_charge_pct_) start_charge_pct_ = power.charge_pct;
  if (power.capacity_wh > 0.0) capacity_wh_ = power.capacity_wh;
  if (power.devices_reported && (!devices_reported_ || power.failed_devices != failed_devices_)) {
    if (devices_reported_ || !power.failed_devices.empty()) {
      Emit("devices",
           {{"failed", power.failed_devices.empty() ? "none" : Join(power.failed_devices, ",")}},
           wall_s);
    }
    failed_devices_ = power.failed_devices;
  }
  devices_reported_ = power.devices_reported;
  // A progress line each time the charge falls below a multiple of 5 % (or rises 10 %): a
  // noisy gauge near a multiple does not repeat it.
  const int band = static_cast<int>(std::floor(power.charge_pct / 5.0));
  if (battery_band_ == kNoBand) {
    battery_band_ = band;
  } else if ((band < battery_band_ || band > battery_band_ + 1) && !done()) {
    battery_band_ = band;
    Emit("battery", {{"charge_pct", Num(power.charge_pct, 1)}}, wall_s);
  }
}

void Mission::OnStatus(const StatusView& status, double wall_s) {
  status_seen_ = true;
  last_status_wall_s_ = wall_s;
  if (!power_seen_) now_s_ = status.time_s;
  // A status stamped 0 left a sequencer that had no clock yet (0 is "no time yet",
  // docs/CONTRACTS.md; across a lossy link its first P2AT_POWER may be lost): the clock is known
  // from the first real stamp.
  if (power_seen_ || status.time_s > 0.0) ClockKnown();
  if (!available_known_ || status.available != available_) {
    available_ = status.available;
    available_known_ = true;
    Emit("resources", {{"available", Join(available_, ",")}}, wall_s);
  }
  if (phase_ != Phase::kAwaitingAck && phase_ != Phase::kRunning) return;

  OpRecord& rec = current();
  const ItemView* item = nullptr;
  for (const auto& it : status.items) {
    if (it.op_id == rec.op_id) item = &it;
  }
  const bool acked = item != nullptr || status.current_op_id == rec.op_id ||
                     status.last_completed_op_id == rec.op_id ||
                     status.last_failed_op_id == rec.op_id;
  CheckLost(acked, wall_s);
  if (acked && !rec.acknowledged) {
    rec.acknowledged = true;
    phase_ = Phase::kRunning;
    Emit("ack", {{"op_id", std::to_string(rec.op_id)}, {"op", rec.name}}, wall_s);
  }
  if (item != nullptr) {
    rec.hierarchy_id = item->hierarchy_id;
    rec.arbiter = item->arbiter;
    rec.behaviors = item->behaviors;
    rec.explanation = item->explanation;
    if (item->status != last_item_status_) {
      last_item_status_ = item->status;
      Emit("item",
           {{"op_id", std::to_string(rec.op_id)},
            {"op", rec.name},
            {"status", StatusSpelling(item->status)},
            {"hierarchy_id", std::to_string(item->hierarchy_id)},
            {"arbiter", item->arbiter},
            {"behaviors", Join(item->behaviors, ",")}},
           wall_s);
    }
  }

  const bool complete = (item != nullptr && item->status == ItemStatus::kComplete) ||
                        status.last_completed_op_id == rec.op_id;
  const bool failed = (item != nullptr && item->status == ItemStatus::kFailed) ||
                      status.last_failed_op_id == rec.op_id ||
                      (item != nullptr && item->status == ItemStatus::kPlanFailed &&
                       status.executive_state == ExecutiveState::kAllStop);
  if (complete) {
    Finish(Outcome::kComplete, wall_s);
    Emit("complete",
         {{"op_id", std::to_string(rec.op_id)},
          {"op", rec.name},
          {"target", rec.target_name},
          {"duration_s", Num(rec.end_time_s - rec.sent_time_s, 3)},
          {"charge_pct", charge_pct_ ? Num(*charge_pct_, 1) : "unknown"}},
         wall_s);
    exclusions_.clear();
    ++op_index_;
    if (op_index_ < static_cast<int>(plan_.ops.size())) {
      Send(OpMessage::Command::kEnqueue, wall_s, &outbox_);
      return;
    }
    op_index_ = 0;
    failures_at_target_ = 0;
    ++targets_completed_;
    ++target_;
    if (target_ >= static_cast<int>(plan_.deliberator.targets.size())) {
      phase_ = Phase::kComplete;
      reason_ = "every target delivered";
      end_time_s_ = now_s_;
      end_wall_s_ = ReportWall(wall_s);
      Emit("mission_complete",
           {{"targets", std::to_string(targets_completed_)},
            {"mission_time_s", Num(now_s_ - start_time_s_.value_or(now_s_), 3)},
            {"charge_pct", charge_pct_ ? Num(*charge_pct_, 1) : "unknown"}},
           wall_s);
      return;
    }
    next_reset_ = false;
    Decide(wall_s);
  } else if (failed) {
    std::string why = item != nullptr ? Join(item->explanation, "; ") : "";
    if (why.empty()) why = "the sequencer reported the OP failed";
    AttemptFailed(Outcome::kFailed, why, wall_s);
  } else if (item != nullptr && item->status == ItemStatus::kCancelled) {
    Finish(Outcome::kCancelled, wall_s);
    Fail("OP " + std::to_string(rec.op_id) + " (" + rec.name +
             ") was cancelled by someone else on the bus",
         wall_s);
  }
}

std::vector<OpMessage> Mission::Step(double wall_s) {
  const auto& d = plan_.deliberator;
  switch (phase_) {
    case Phase::kStarting:
      // The first OP goes out at once (resent until the sequencer shows it), so that a
      // lockstep simulator started beside the sequencer loses no sim time to an idle status
      // period; only a strategy that needs the charge waits for P2AT_POWER.
      if (!strategy_->NeedsCharge() || power_seen_) {
        next_reset_ = true;
        Decide(wall_s);
      } else if (wall_s - start_clock_s_ > d.start_timeout_s) {
        Fail("no P2AT_POWER report within " + Num(d.start_timeout_s, 1) +
                 " s (the predictive strategy needs the charge)",
             wall_s);
      }
      break;
    case Phase::kAwaitingAck:
    case Phase::kRunning: {
      OpRecord& rec = current();
      const double timeout_s = plan_.ops[static_cast<std::size_t>(op_index_)].timeout_s;
      if (phase_ == Phase::kAwaitingAck && wall_s - last_send_wall_s_ > d.ack_timeout_s) {
        if (rec.resends >= d.max_resends) {
          Finish(Outcome::kUnacknowledged, wall_s);
          Fail(std::string(status_seen_
                               ? "the sequencer never acknowledged OP "
                               : "no DBHG_STATUS from a sequencer: it never acknowledged OP ") +
                   std::to_string(rec.op_id) + " (" + rec.name + ") after " +
                   std::to_string(rec.resends) + " resends",
               wall_s);
          break;
        }
        ++rec.resends;
        last_send_wall_s_ = wall_s;  // the timers' clock (sim time in lockstep), not the report's
        outbox_.push_back(last_message_);
        Emit("resend",
             {{"op_id", std::to_string(rec.op_id)},
              {"op", rec.name},
              {"resends", std::to_string(rec.resends)}},
             wall_s);
      }
      if (now_s_ - std::max(rec.sent_time_s, rec.timeout_from_s) > timeout_s) {
        AttemptFailed(Outcome::kTimeout,
                      "not complete within " + Num(timeout_s, 1) + " s of sim time (stuck)",
                      wall_s);
      } else if (status_seen_ && wall_s - last_status_wall_s_ > d.silence_timeout_s) {
        Fail("DBHG_STATUS silent for " + Num(d.silence_timeout_s, 1) + " s", wall_s);
      } else if (power_seen_ && wall_s - last_power_wall_s_ > d.silence_timeout_s) {
        Fail("P2AT_POWER silent for " + Num(d.silence_timeout_s, 1) + " s", wall_s);
      }
      break;
    }
    case Phase::kComplete:
    case Phase::kFailed:
      break;
  }
  std::vector<OpMessage> out;
  out.swap(outbox_);
  return out;
}

std::vector<OpMessage> Mission::Abort(const std::string& reason, double wall_s) {
  if (!done()) Fail(reason, wall_s);
  std::vector<OpMessage> out;
  out.swap(outbox_);
  return out;
}

std::string Mission::ResourceKey() const {
  return devices_reported_ ? "failed devices: " + Join(failed_devices_, ",")
                           : "available data: " + Join(available_, ",");
}

std::vector<std::string> Mission::ExcludedNow() const {
  std::vector<std::string> names;
  const std::string key = ResourceKey();
  for (const auto& e : exclusions_) {
    if (e.target == target_ && e.op_index == op_index_ && e.resources == key) {
      names.push_back(e.option);
    }
  }
  return names;
}

void Mission::Decide(double wall_s) {
  if (capacity_wh_ > 0.0) strategy_->SetCapacity(capacity_wh_);
  DecisionContext context;
  context.target = target_;
  context.attempt = failures_at_target_;
  context.charge_known = charge_pct_.has_value();
  context.charge_pct = charge_pct_.value_or(100.0);
  context.excluded = ExcludedNow();
  const Decision decision = strategy_->Decide(context);

  const auto& target = plan_.deliberator.targets[static_cast<std::size_t>(target_)];
  const auto& op = plan_.ops[static_cast<std::size_t>(op_index_)];
  DecisionRecord rec;
  rec.time_s = now_s_;
  rec.wall_s = ReportWall(wall_s) - start_wall_s_;
  rec.target = target_;
  rec.target_name = target.name;
  rec.op = op.name;
  rec.attempt = failures_at_target_ + 1;
  rec.charge_pct = charge_pct_.value_or(-1.0);
  rec.decision = decision;
  rec.excluded = context.excluded;
  decisions_.push_back(rec);

  std::vector<std::pair<std::string, std::string>> fields = {
      {"target", target.name},
      {"op", op.name},
      {"attempt", std::to_string(failures_at_target_ + 1)},
      {"choice", decision.status == Decision::Status::kSend ? decision.option.name : "none"},
      {"charge_pct", charge_pct_ ? Num(*charge_pct_, 1) : "unknown"}};
  for (const auto& [name, q] : decision.q) fields.emplace_back("q_" + name, Num(q, 3));
  if (!context.excluded.empty()) fields.emplace_back("excluded", Join(context.excluded, ","));
  fields.emplace_back("reason", decision.reason);
  Emit("decide", std::move(fields), wall_s);

  if (decision.status == Decision::Status::kGiveUp) {
    Fail("nothing left to decide for " + op.name + " at target " + target.name + ": " +
             decision.reason,
         wall_s);
    return;
  }
  option_ = decision.option;
  Send(next_reset_ ? OpMessage::Command::kReset : OpMessage::Command::kEnqueue, wall_s, &outbox_);
  next_reset_ = false;
}

void Mission::NewOp(std::int64_t op_id, OpMessage::Command command) {
  const auto& target = plan_.deliberator.targets[static_cast<std::size_t>(target_)];
  OpMessage msg;
  msg.op_id = op_id;
  msg.command = command;
  msg.policy = option_.policy;
  msg.allowed = option_.allowed;
  msg.op = OpForTarget(plan_.ops[static_cast<std::size_t>(op_index_)], target);
  msg.time_s = now_s_;
  OpRecord rec;
  rec.op_id = msg.op_id;
  rec.name = msg.op.name;
  rec.target = target_;
  rec.target_name = target.name;
  rec.attempt = failures_at_target_ + 1;
  rec.option = option_.name;
  rec.command = command;
  rec.policy = option_.policy;
  rec.allowed = option_.allowed;
  records_.push_back(rec);
  last_message_ = msg;
  last_item_status_ = static_cast<ItemStatus>(-1);
}

void Mission::Send(OpMessage::Command command, double wall_s, std::vector<OpMessage>* out) {
  const auto& target = plan_.deliberator.targets[static_cast<std::size_t>(target_)];
  if (!start_time_s_) start_time_s_ = now_s_;
  NewOp(next_op_id_++, command);
  const OpMessage& msg = last_message_;
  OpRecord& rec = current();
  rec.sent_time_s = now_s_;
  rec.sent_wall_s = ReportWall(wall_s) - start_wall_s_;
  rec.charge_at_send_pct = charge_pct_.value_or(-1.0);
  last_send_wall_s_ = wall_s;  // the timers' clock (sim time in lockstep), not the report's
  phase_ = Phase::kAwaitingAck;
  out->push_back(msg);
  Emit("send",
       {{"op_id", std::to_string(msg.op_id)},
        {"op", msg.op.name},
        {"target", target.name},
        {"attempt", std::to_string(rec.attempt)},
        {"choice", option_.name},
        {"command", command == OpMessage::Command::kReset ? "reset" : "enqueue"},
        {"policy", PolicyName(option_.policy)},
        {"allowed", JoinData(option_.allowed)},
        {"charge_pct", charge_pct_ ? Num(*charge_pct_, 1) : "unknown"}},
       wall_s);
}

void Mission::CheckLost(bool shown, double wall_s) {
  OpRecord& rec = current();
  if (shown || !rec.acknowledged || phase_ != Phase::kRunning) {
    lost_since_s_.reset();
    return;
  }
  if (!lost_since_s_) {
    lost_since_s_ = wall_s;
    return;
  }
  if (wall_s - *lost_since_s_ < plan_.deliberator.ack_timeout_s) return;
  // The sequencer that acknowledged the OP is gone (a restarted one reports no such item, and
  // neither current, last completed nor last failed): send it again with its op_id, as a RESET
  // (the new sequencer's queue is empty), resent like a new OP until shown. Its timeout counts
  // from now: the new sequencer starts the OP from its beginning with a new hierarchy id.
  lost_since_s_.reset();
  ++rec.lost;
  rec.acknowledged = false;
  rec.timeout_from_s = now_s_;
  phase_ = Phase::kAwaitingAck;
  last_message_.command = OpMessage::Command::kReset;
  last_message_.time_s = now_s_;
  last_send_wall_s_ = wall_s;  // the timers' clock (sim time in lockstep), not the report's
  last_item_status_ = static_cast<ItemStatus>(-1);
  outbox_.push_back(last_message_);
  Emit("lost",
       {{"op_id", std::to_string(rec.op_id)},
        {"op", rec.name},
        {"lost", std::to_string(rec.lost)},
        {"why", "DBHG_STATUS no longer shows it (sequencer restarted?): resent as reset"}},
       wall_s);
}

Progress Mission::progress() const {
  Progress p;
  p.target = target_;
  p.op_index = op_index_;
  p.targets_completed = targets_completed_;
  p.failures_at_target = failures_at_target_;
  if (!records_.empty()) {
    p.op_id = last_message_.op_id;
    p.command = last_message_.command;
  }
  p.option = option_;
  if (clock_known_ || times_resumed_) {
    const auto us = [](double s) { return static_cast<std::int64_t>(std::llround(s * 1e6)); };
    if (start_time_s_) p.start_time_us = us(*start_time_s_);
    if (!records_.empty()) {
      p.sent_time_us = us(records_.back().sent_time_s);
      p.timeout_from_us = us(records_.back().timeout_from_s);
    }
  }
  return p;
}

void Mission::Resume(const Progress& p) {
  const auto& targets = plan_.deliberator.targets;
  if (p.target < 0 || p.target >= static_cast<int>(targets.size()) || p.op_index < 0 ||
      p.op_index >= static_cast<int>(plan_.ops.size()) || p.op_id <= 0) {
    return;  // nothing in flight: start from the beginning
  }
  target_ = p.target;
  op_index_ = p.op_index;
  targets_completed_ = p.targets_completed;
  failures_at_target_ = p.failures_at_target;
  option_ = p.option;
  NewOp(p.op_id, p.command);
  OpRecord& rec = current();
  rec.acknowledged = true;  // shown to the sequencer before the restart, as far as we know
  next_reset_ = false;
  phase_ = Phase::kRunning;
  if (p.sent_time_us >= 0 && p.timeout_from_us >= 0 && p.start_time_us >= 0) {
    // The OP goes on on the sequencer as it was: its timeout counts from its send (or its last
    // resend after a loss) before the restart, and the mission's time from its start.
    rec.sent_time_s = static_cast<double>(p.sent_time_us) * 1e-6;
    rec.timeout_from_s = static_cast<double>(p.timeout_from_us) * 1e-6;
    start_time_s_ = static_cast<double>(p.start_time_us) * 1e-6;
    times_resumed_ = true;
  } else {
    start_time_s_ = now_s_;  // a state file without times: re-timed with the first stamp
  }
  Emit("resume",
       {{"op_id", std::to_string(rec.op_id)},
        {"op", rec.name},
        {"target", rec.target_name},
        {"targets_completed", std::to_string(targets_completed_)}},
       0.0);
}

void Mission::Finish(Outcome outcome, double wall_s) {
  OpRecord& rec = current();
  rec.outcome = outcome;
  rec.end_time_s = now_s_;
  rec.end_wall_s = ReportWall(wall_s) - start_wall_s_;
  rec.charge_at_end_pct = charge_pct_.value_or(-1.0);
  rec.available_at_end = available_;
}

void Mission::AttemptFailed(Outcome outcome, const std::string& why, double wall_s) {
  Finish(outcome, wall_s);
  OpRecord& rec = current();
  Emit("failed",
       {{"op_id", std::to_string(rec.op_id)},
        {"op", rec.name},
        {"target", rec.target_name},
        {"attempt", std::to_string(rec.attempt)},
        {"outcome", OutcomeName(outcome)},
        {"why", why}},
       wall_s);
  ++failures_at_target_;
  if (outcome == Outcome::kFailed || !strategy_->RetriesAfterTimeout()) {
    exclusions_.push_back(Exclusion{target_, op_index_, option_.name, ResourceKey()});
  }
  const int max_attempts = plan_.deliberator.mdp.max_attempts;
  if (failures_at_target_ >= max_attempts) {
    Fail("stuck: " + std::to_string(failures_at_target_) + " failed attempts at target " +
             rec.target_name + " (max_attempts " + std::to_string(max_attempts) + ")",
         wall_s);
    return;
  }
  next_reset_ = true;
  Decide(wall_s);
}

void Mission::Fail(const std::string& reason, double wall_s) {
  if (!records_.empty() && current().outcome == Outcome::kPending) {
    Finish(current().acknowledged ? Outcome::kAbandoned : Outcome::kUnacknowledged, wall_s);
  }
  phase_ = Phase::kFailed;
  reason_ = reason;
  end_time_s_ = now_s_;
  end_wall_s_ = ReportWall(wall_s);
  Emit("mission_failed",
       {{"targets", std::to_string(targets_completed_)},
        {"charge_pct", charge_pct_ ? Num(*charge_pct_, 1) : "unknown"},
        {"reason", reason}},
       wall_s);
  if (status_seen_) {
    // Clear the sequencer's queue so that it runs AllStop rather than a stuck hierarchy.
    OpMessage clear;
    clear.op_id = next_op_id_++;
    clear.command = OpMessage::Command::kReset;
    clear.time_s = now_s_;
    outbox_.push_back(clear);
  }
}

}  // namespace dbhg::deliberator
