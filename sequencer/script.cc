// The executive driver of `dbhg_sequencer --script`: a scripted robot where the bus would be,
// and the loop that plays a loaded Script (script_loader.cc) through the Behavior Executive.
#include "sequencer/script.h"

#include <algorithm>
#include <array>
#include <limits>
#include <set>
#include <utility>

#include "common/yaml_reader.h"
#include "sequencer/json_writer.h"

namespace dbhg::sequencer {

namespace {

using yaml::Join;

// ---------------------------------------------------------------- the scripted robot

std::string DeviceList(const std::vector<Device>& devices) {
  std::vector<std::string> names;
  for (Device d : devices) names.push_back(DeviceName(d));
  return Join(names);
}

// Stands where the bus would be: a controller that echoes, rejects and reports conditions, and
// a power board that applies device commands after a warm-up.
class ScriptedRobot : public ExecutiveOutput {
 public:
  ScriptedRobot(const Script& script, ScriptRun* run, std::ostream* out)
      : script_(script),
        run_(run),
        out_(out),
        charge_pct_(script.charge_pct),
        world_(script.world) {
    state_.fill(DeviceState::kOff);
    state_[static_cast<int>(Device::kEncoders)] = DeviceState::kPublishing;
    state_[static_cast<int>(Device::kMotors)] = DeviceState::kPublishing;
    state_[static_cast<int>(Device::kControllerPc)] = DeviceState::kPublishing;
    for (const auto& [d, s] : script.devices) state_[static_cast<int>(d)] = s;
    publish_at_.fill(-1);
  }

  void set_now(std::int64_t now_us) { now_us_ = now_us; }

  void SendHierarchy(const HierarchyDispatch& d) override {
    run_->hierarchies.push_back(d);
    if (!d.clear) {
      previous_id_ = current_id_;
      current_id_ = d.hierarchy_id;
    }
    if (drop_ > 0) {
      --drop_;
      Note("hierarchy " + std::to_string(d.hierarchy_id) + " lost");
      return;
    }
    if (script_.auto_robot) deliveries_.push_back({now_us_ + script_.echo_delay_us, d});
  }

  void SendDevices(const DeviceCommand& command) override {
    run_->device_commands.push_back(command);
    if (!script_.auto_robot) return;
    for (const auto& sw : command.switches) {
      const int i = static_cast<int>(sw.device);
      if (state_[i] == DeviceState::kFailed) continue;
      if (sw.on && state_[i] == DeviceState::kOff) {
        state_[i] = DeviceState::kOn;
        publish_at_[i] = now_us_ + script_.warmup_us;
      } else if (!sw.on) {
        state_[i] = DeviceState::kOff;
        publish_at_[i] = -1;
      }
    }
    last_request_id_ = command.request_id;
  }

  void Log(const LogEntry& entry) override {
    run_->log.push_back(entry);
    if (out_ != nullptr) *out_ << LogEntryToJson(entry) << "\n";
  }

  void Note(const std::string& what) {
    LogEntry entry;
    entry.time_us = now_us_;
    entry.event = "script";
    entry.detail = {what};
    Log(entry);
  }

  std::int64_t NextDelivery() const {
    std::int64_t next = std::numeric_limits<std::int64_t>::max();
    for (const auto& d : deliveries_) next = std::min(next, d.at_us);
    return next;
  }

  /// Hierarchies reaching the controller by now.
  void Deliver() {
    std::vector<Delivery> due;
    std::vector<Delivery> later;
    for (auto& d : deliveries_) (d.at_us <= now_us_ ? due : later).push_back(std::move(d));
    deliveries_ = std::move(later);
    for (const auto& d : due) {
      const HierarchyDispatch& h = d.dispatch;
      // What a controller refuses it refuses every time (a resend of that id is refused again).
      if (reject_armed_ || rejected_ids_.count(h.hierarchy_id) != 0) {
        const bool once = reject_armed_ && reject_damaged_armed_;
        if (reject_armed_) {
          reject_armed_ = false;
          reject_reason_ = reject_reason_armed_;
          reject_detail_ = reject_detail_armed_;
        }
        Reject(h.hierarchy_id, once);
        continue;
      }
      if (h.clear) {
        running_id_ = 0;
        running_conditions_.clear();
      } else if (h.hierarchy_id != running_id_) {
        running_id_ = h.hierarchy_id;
        running_conditions_.clear();
        for (const auto& c : h.hierarchy.conditions)
          running_conditions_.emplace_back(c.name.view());
      }
    }
  }

  void Apply(const ScriptEvent& e, Executive* executive) {
    switch (e.kind) {
      case ScriptEvent::Kind::kOp:
        break;  // the caller hands it to the executive
      case ScriptEvent::Kind::kWorld: {
        std::vector<std::string> parts;
        for (const auto& [name, value] : e.conditions) {
          world_[name] = value;
          parts.push_back(name + (value ? "=true" : "=false"));
        }
        Note("world " + Join(parts));
        break;
      }
      case ScriptEvent::Kind::kFail:
        for (Device d : e.devices) {
          state_[static_cast<int>(d)] = DeviceState::kFailed;
          publish_at_[static_cast<int>(d)] = -1;
        }
        Note("fail " + DeviceList(e.devices));
        if (!script_.auto_robot) Report(executive);
        break;
      case ScriptEvent::Kind::kMute:
        for (Device d : e.devices) muted_[static_cast<int>(d)] = true;
        Note("mute " + DeviceList(e.devices));
        break;
      case ScriptEvent::Kind::kRestore:
        for (Device d : e.devices) {
          muted_[static_cast<int>(d)] = false;
          if (state_[static_cast<int>(d)] == DeviceState::kFailed) {
            state_[static_cast<int>(d)] = DeviceState::kOff;
          }
        }
        Note("restore " + DeviceList(e.devices));
        if (!script_.auto_robot) Report(executive);
        break;
      case ScriptEvent::Kind::kCharge:
        charge_pct_ = e.charge_pct;
        Note("charge " + json::NumberText(e.charge_pct) + " %");
        if (!script_.auto_robot) Report(executive);
        break;
      case ScriptEvent::Kind::kPower: {
        std::vector<std::string> parts;
        for (const auto& [d, s] : e.device_states) {
          state_[static_cast<int>(d)] = s;
          publish_at_[static_cast<int>(d)] = -1;
          parts.push_back(DeviceName(d) + "=" + DeviceStateName(s));
        }
        Note("power " + Join(parts));
        Report(executive);
        break;
      }
      case ScriptEvent::Kind::kStatus: {
        std::int64_t id = 0;
        if (e.hierarchy == "current") {
          id = current_id_;
        } else if (e.hierarchy == "previous") {
          id = previous_id_;
        } else if (e.hierarchy != "allstop") {
          id = std::stoll(e.hierarchy);
        }
        // Values laid out in the order of the latest hierarchy's conditions whatever id the
        // status carries: a stale id is then the only thing wrong with it.
        ControllerStatus status = BaseStatus();
        status.hierarchy_id = id;
        status.condition_values.clear();
        const core::HierarchyDescription* h = executive->SentHierarchy(current_id_);
        if (h != nullptr) {
          for (const auto& c : h->conditions) {
            const auto it = e.conditions.find(std::string(c.name.view()));
            status.condition_values.push_back(it == e.conditions.end() ? kCondUnknown
                                              : it->second             ? kCondTrue
                                                                       : kCondFalse);
          }
        }
        Note("status for hierarchy " + std::to_string(id));
        executive->OnStatus(now_us_, status);
        break;
      }
      case ScriptEvent::Kind::kReject:
        if (script_.auto_robot) {
          reject_armed_ = true;
          reject_reason_armed_ = e.reject_reason;
          reject_detail_armed_ = e.reject_detail;
          reject_damaged_armed_ = e.reject_damaged;
          Note("the controller will reject the next hierarchy");
        } else {
          reject_reason_ = e.reject_reason;
          reject_detail_ = e.reject_detail;
          Reject(current_id_, e.reject_damaged);
          ControllerStatus status = BaseStatus();
          status.hierarchy_id = running_id_;
          executive->OnStatus(now_us_, status);
        }
        break;
      case ScriptEvent::Kind::kControllerRestart:
        running_id_ = 0;
        running_conditions_.clear();
        last_rejected_id_ = 0;
        rejections_ = 0;
        rejected_ids_.clear();
        reject_reason_ = 0;
        reject_detail_.clear();
        Note("the controller restarts (AllStop)");
        break;
      case ScriptEvent::Kind::kDropHierarchies:
        drop_ += e.count;
        Note("the next " + std::to_string(e.count) + " hierarchies will be lost");
        break;
    }
  }

  /// One P2AT_POWER.
  void Report(Executive* executive) {
    PowerReport report;
    report.charge_pct = charge_pct_;
    report.last_request_id = last_request_id_;
    for (int i = 0; i < kDeviceCount; ++i) {
      if (state_[i] == DeviceState::kOn && !muted_[i] && publish_at_[i] >= 0 &&
          publish_at_[i] <= now_us_) {
        state_[i] = DeviceState::kPublishing;
      }
      report.state[i] = state_[i];
    }
    executive->OnPower(now_us_, report);
  }

  /// One UBF_STATUS of the running hierarchy, conditions from the world.
  void Status(Executive* executive) {
    ControllerStatus status = BaseStatus();
    status.hierarchy_id = running_id_;
    for (const auto& name : running_conditions_) {
      const auto it = world_.find(name);
      status.condition_values.push_back(it == world_.end() ? kCondUnknown
                                        : it->second       ? kCondTrue
                                                           : kCondFalse);
    }
    executive->OnStatus(now_us_, status);
  }

 private:
  struct Delivery {
    std::int64_t at_us;
    HierarchyDispatch dispatch;
  };

  // A damaged copy is refused once; a hierarchy the controller cannot run, every time.
  void Reject(std::int64_t id, bool damaged_copy) {
    last_rejected_id_ = id;
    ++rejections_;
    if (!damaged_copy) rejected_ids_.insert(id);
    Note("controller rejects " + std::string(damaged_copy ? "a damaged copy of " : "") +
         "hierarchy " + std::to_string(id));
  }

  ControllerStatus BaseStatus() const {
    ControllerStatus s;
    s.last_rejected_id = last_rejected_id_;
    s.hierarchies_rejected = rejections_;
    s.reject_reason = reject_reason_;
    s.reject_detail = reject_detail_;
    return s;
  }

  const Script& script_;
  ScriptRun* run_;
  std::ostream* out_;
  std::int64_t now_us_ = 0;
  std::vector<Delivery> deliveries_;
  int drop_ = 0;
  std::int64_t current_id_ = 0;
  std::int64_t previous_id_ = 0;
  std::int64_t running_id_ = 0;
  std::vector<std::string> running_conditions_;
  std::int64_t last_rejected_id_ = 0;
  std::int64_t rejections_ = 0;
  std::set<std::int64_t> rejected_ids_;
  int reject_reason_ = 0;
  std::string reject_detail_;
  bool reject_armed_ = false;
  int reject_reason_armed_ = 0;
  std::string reject_detail_armed_;
  bool reject_damaged_armed_ = false;
  std::array<DeviceState, kDeviceCount> state_{};
  std::array<std::int64_t, kDeviceCount> publish_at_{};
  std::array<bool, kDeviceCount> muted_{};
  std::int64_t last_request_id_ = 0;
  double charge_pct_;
  std::map<std::string, bool> world_;
};

}  // namespace

std::string LogEntryToJson(const LogEntry& e) {
  // time_us / 1e6 is the double nearest the decimal seconds, so it prints as that decimal.
  return json::Dump({{"t", json::Number(static_cast<double>(e.time_us) / 1e6)},
                     {"event", e.event},
                     {"hierarchy_id", e.hierarchy_id},
                     {"op_id", e.op_id},
                     {"op", e.op},
                     {"behaviors", json::StringArray(e.behaviors)},
                     {"status", e.status},
                     {"detail", json::StringArray(e.detail)}});
}

ScriptRun RunScript(const Library& library, const Script& script, const PlanFunction& planner,
                    std::ostream* out) {
  ScriptRun run;
  ScriptedRobot robot(script, &run, out);
  Executive executive(&library, planner, &robot, script.executive);
  const std::int64_t last_event = script.events.empty() ? 0 : script.events.back().time_us;
  const std::int64_t end_us = script.end_us >= 0 ? script.end_us : last_event + 3'000'000;
  constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  std::size_t next_event = 0;
  std::int64_t next_tick = 0;
  while (true) {
    const std::int64_t event_at =
        next_event < script.events.size() ? script.events[next_event].time_us : kNever;
    const std::int64_t now = std::min({next_tick, event_at, robot.NextDelivery()});
    if (now > end_us) break;
    robot.set_now(now);
    robot.Deliver();
    while (next_event < script.events.size() && script.events[next_event].time_us <= now) {
      const ScriptEvent& e = script.events[next_event++];
      if (e.kind == ScriptEvent::Kind::kOp) {
        robot.Note("op " + (e.op.name.empty() ? std::string("(reset)") : e.op.name) +
                   (e.command == OpCommand::kReset ? " reset" : " enqueue"));
        executive.OnOp(now, e.op, e.command);
      } else {
        robot.Apply(e, &executive);
      }
    }
    if (now == next_tick) {
      if (script.auto_robot) {
        robot.Report(&executive);
        robot.Status(&executive);
      }
      executive.Tick(now);
      next_tick += script.tick_us;
    }
  }
  auto add = [&run](const Item& item) {
    ScriptItem s;
    s.op_id = item.op.op_id;
    s.name = item.op.name;
    s.status = item.status;
    if (item.planned && item.plan.status == PlanStatus::kOk) s.behaviors = item.plan.behaviors;
    run.items.push_back(s);
  };
  for (const Item& item : executive.history()) add(item);
  for (const Item& item : executive.queue()) add(item);
  LogEntry end;
  end.time_us = end_us;
  end.event = "end";
  end.status = ExecStateName(executive.state());
  for (const auto& item : run.items) {
    end.detail.push_back(std::to_string(item.op_id) + " " + item.name + " " +
                         ItemStatusName(item.status));
  }
  robot.Log(end);
  return run;
}

}  // namespace dbhg::sequencer
