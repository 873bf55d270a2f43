// The events loader of `dbhg_sequencer --script`: EVENTS.yaml into a Script (docs/EXECUTIVE.md
// gives the format). The driver that runs it is script.cc.
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "objectives/yaml_reader.h"
#include "sequencer/library_loader.h"
#include "sequencer/script.h"

namespace dbhg::sequencer {

namespace {

// ---------------------------------------------------------------- loading

using objectives::Join;

// The script's values on top of the plan format's reader (names, parameters, numbers).
class Reader : public objectives::Reader {
 public:
  explicit Reader(std::string file) : objectives::Reader(std::move(file)) {}

  std::int64_t Micros(const YAML::Node& node, const std::string& field, double max_s) const {
    return static_cast<std::int64_t>(std::llround(Number(node, field, 0.0, max_s) * 1e6));
  }

  long Integer(const YAML::Node& node, const std::string& field, long min, long max) const {
    const double value = Number(node, field, static_cast<double>(min), static_cast<double>(max));
    if (value != std::floor(value)) Fail(node, field, "expected an integer");
    return static_cast<long>(value);
  }

  bool Bool(const YAML::Node& node, const std::string& field) const {
    if (node.IsScalar()) {
      const std::string& s = node.Scalar();
      if (s == "true") return true;
      if (s == "false") return false;
    }
    Fail(node, field, "expected true or false");
  }

  std::string String(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar() || node.Scalar().empty()) Fail(node, field, "expected a non-empty name");
    return node.Scalar();
  }

  std::vector<std::string> Strings(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence()) Fail(node, field, "expected a list of names");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < node.size(); ++i) {
      out.push_back(String(node[i], field + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  Device DeviceNamed(const YAML::Node& node, const std::string& field) const {
    const std::string name = String(node, field);
    const auto device = ParseDevice(name);
    if (!device || !Switchable(*device)) {
      Fail(node, field,
           "device '" + name + "' unknown; valid: sonar, laser, camera, gripper, bumpers");
    }
    return *device;
  }

  std::vector<Device> Devices(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence()) Fail(node, field, "expected a list of devices");
    std::vector<Device> out;
    for (std::size_t i = 0; i < node.size(); ++i) {
      out.push_back(DeviceNamed(node[i], field + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  std::map<Device, DeviceState> DeviceStates(const YAML::Node& node,
                                             const std::string& field) const {
    if (!node.IsMap()) Fail(node, field, "expected a map of device: state");
    std::map<Device, DeviceState> out;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const Device d = DeviceNamed(it->first, field);
      const std::string s = String(it->second, field + "." + DeviceName(d));
      DeviceState state = DeviceState::kUnknown;
      if (s == "off") {
        state = DeviceState::kOff;
      } else if (s == "on") {
        state = DeviceState::kOn;
      } else if (s == "publishing") {
        state = DeviceState::kPublishing;
      } else if (s == "failed") {
        state = DeviceState::kFailed;
      } else {
        Fail(it->second, field + "." + DeviceName(d),
             "state '" + s + "' unknown; valid: off, on, publishing, failed");
      }
      if (!out.emplace(d, state).second) Fail(it->first, field, "device given twice");
    }
    return out;
  }

  std::map<std::string, bool> Conditions(const YAML::Node& node, const std::string& field) const {
    if (!node.IsMap()) Fail(node, field, "expected a map of condition: true|false");
    std::map<std::string, bool> out;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string name = String(it->first, field);
      if (name.size() > static_cast<std::size_t>(core::kMaxNameLength)) {
        Fail(it->first, field + "." + name, "condition names are at most 31 bytes");
      }
      out[name] = Bool(it->second, field + "." + name);
    }
    return out;
  }

  Task TaskAt(const YAML::Node& node, const std::string& field) const {
    CheckMap(node, field, {"goal", "seq", "rank", "maintain", "params"});
    if (!node["goal"]) Fail(node, field, "a task needs a goal");
    Task task;
    task.goal = String(node["goal"], field + ".goal");
    if (node["seq"]) task.seq = static_cast<int>(Integer(node["seq"], field + ".seq", 1, 1000));
    if (node["rank"]) {
      task.rank = static_cast<int>(Integer(node["rank"], field + ".rank", 0, 1000000));
    }
    if (node["maintain"]) task.maintain = Bool(node["maintain"], field + ".maintain");
    if (node["params"]) task.params = Params(node["params"], field + ".params");
    return task;
  }

  void OpAt(const YAML::Node& node, const std::string& field, ScriptEvent* event) const {
    CheckMap(node, field, {"id", "name", "command", "policy", "allowed", "state", "tasks", "from"});
    Op& op = event->op;
    if (node["command"]) {
      const std::string c = String(node["command"], field + ".command");
      if (c == "enqueue") {
        event->command = OpCommand::kEnqueue;
      } else if (c == "reset") {
        event->command = OpCommand::kReset;
      } else {
        Fail(node["command"], field + ".command", "'" + c + "' unknown; valid: enqueue, reset");
      }
    }
    if (node["from"]) {
      if (node["tasks"]) Fail(node["tasks"], field + ".tasks", "give tasks or from, not both");
      if (!node["name"]) Fail(node, field + ".name", "with from, name picks the OP of the file");
      const std::string name = String(node["name"], field + ".name");
      std::string path = String(node["from"], field + ".from");
      if (!path.empty() && path[0] != '/') {
        const auto slash = file().find_last_of('/');
        if (slash != std::string::npos) path = file().substr(0, slash + 1) + path;
      }
      bool found = false;
      for (Op& candidate : LoadOps(path)) {
        if (candidate.name == name) {
          op = std::move(candidate);
          found = true;
          break;
        }
      }
      if (!found) Fail(node["name"], field + ".name", "no OP named '" + name + "' in " + path);
    } else {
      if (node["name"]) op.name = String(node["name"], field + ".name");
      if (node["tasks"]) {
        const YAML::Node& tasks = node["tasks"];
        if (!tasks.IsSequence()) Fail(tasks, field + ".tasks", "expected a list of tasks");
        for (std::size_t i = 0; i < tasks.size(); ++i) {
          op.tasks.push_back(TaskAt(tasks[i], field + ".tasks[" + std::to_string(i) + "]"));
        }
      }
      if (op.tasks.empty() && event->command == OpCommand::kEnqueue) {
        Fail(node, field + ".tasks", "an enqueued OP needs at least one task");
      }
      if (!op.tasks.empty() && op.name.empty()) Fail(node, field + ".name", "an OP needs a name");
    }
    if (node["id"]) {
      op.op_id = Integer(node["id"], field + ".id", 0, std::numeric_limits<int>::max());
    }
    if (node["policy"]) {
      const std::string p = String(node["policy"], field + ".policy");
      const auto policy = ParsePolicy(p);
      if (!policy) {
        Fail(node["policy"], field + ".policy",
             "'" + p + "' unknown; valid: none, strict, lenient");
      }
      op.policy = *policy;
    }
    if (node["allowed"]) {
      std::set<core::DataSource> allowed;
      const YAML::Node& list = node["allowed"];
      if (!list.IsSequence()) Fail(list, field + ".allowed", "expected a list of data sources");
      for (const auto& item : list) {
        const std::string name = String(item, field + ".allowed");
        const auto data = core::ParseDataSource(name);
        if (!data) {
          Fail(item, field + ".allowed",
               "'" + name + "' unknown; valid: " + core::DataSourceNameList());
        }
        allowed.insert(*data);
      }
      op.allowed = allowed;
    }
    if (node["state"]) {
      for (const auto& s : Strings(node["state"], field + ".state")) op.state.insert(s);
    }
  }

  ScriptEvent EventAt(const YAML::Node& node, const std::string& field) const {
    static const std::vector<std::string> kActions = {"op",
                                                      "world",
                                                      "fail",
                                                      "mute",
                                                      "restore",
                                                      "charge_pct",
                                                      "power",
                                                      "status",
                                                      "reject",
                                                      "drop_hierarchies",
                                                      "controller_restart"};
    std::vector<std::string> keys = kActions;
    keys.insert(keys.begin(), "at");
    CheckMap(node, field, keys);
    ScriptEvent event;
    event.line = node.Mark().line + 1;
    if (!node["at"]) Fail(node, field + ".at", "every event needs a time 'at' [s]");
    event.time_us = Micros(node["at"], field + ".at", 1e6);
    int actions = 0;
    for (const auto& k : kActions) actions += node[k] ? 1 : 0;
    if (actions != 1) Fail(node, field, "an event has exactly one of: " + Join(kActions));
    if (node["op"]) {
      event.kind = ScriptEvent::Kind::kOp;
      OpAt(node["op"], field + ".op", &event);
    } else if (node["world"]) {
      event.kind = ScriptEvent::Kind::kWorld;
      event.conditions = Conditions(node["world"], field + ".world");
    } else if (node["fail"]) {
      event.kind = ScriptEvent::Kind::kFail;
      event.devices = Devices(node["fail"], field + ".fail");
    } else if (node["mute"]) {
      event.kind = ScriptEvent::Kind::kMute;
      event.devices = Devices(node["mute"], field + ".mute");
    } else if (node["restore"]) {
      event.kind = ScriptEvent::Kind::kRestore;
      event.devices = Devices(node["restore"], field + ".restore");
    } else if (node["charge_pct"]) {
      event.kind = ScriptEvent::Kind::kCharge;
      event.charge_pct = Number(node["charge_pct"], field + ".charge_pct", 0.0, 100.0);
    } else if (node["power"]) {
      event.kind = ScriptEvent::Kind::kPower;
      event.device_states = DeviceStates(node["power"], field + ".power");
    } else if (node["status"]) {
      event.kind = ScriptEvent::Kind::kStatus;
      const YAML::Node& s = node["status"];
      CheckMap(s, field + ".status", {"hierarchy", "conditions"});
      if (s["hierarchy"]) {
        event.hierarchy = String(s["hierarchy"], field + ".status.hierarchy");
        const std::string& h = event.hierarchy;
        const bool number = !h.empty() && std::all_of(h.begin(), h.end(),
                                                      [](char c) { return c >= '0' && c <= '9'; });
        if (!number && h != "current" && h != "previous" && h != "allstop") {
          Fail(s["hierarchy"], field + ".status.hierarchy",
               "'" + h + "' unknown; valid: current, previous, allstop or an id");
        }
      }
      if (s["conditions"]) {
        event.conditions = Conditions(s["conditions"], field + ".status.conditions");
      }
    } else if (node["reject"]) {
      event.kind = ScriptEvent::Kind::kReject;
      const YAML::Node& r = node["reject"];
      CheckMap(r, field + ".reject", {"reason", "detail", "damaged"});
      event.reject_damaged = r["damaged"] && Bool(r["damaged"], field + ".reject.damaged");
      if (r["reason"]) {
        event.reject_reason =
            static_cast<int>(Integer(r["reason"], field + ".reject.reason", 1, 9));
      }
      event.reject_detail =
          r["detail"] ? String(r["detail"], field + ".reject.detail") : "rejected";
    } else if (node["controller_restart"]) {
      event.kind = ScriptEvent::Kind::kControllerRestart;
      if (!Bool(node["controller_restart"], field + ".controller_restart")) {
        Fail(node["controller_restart"], field + ".controller_restart", "valid: true");
      }
    } else {
      event.kind = ScriptEvent::Kind::kDropHierarchies;
      event.count =
          static_cast<int>(Integer(node["drop_hierarchies"], field + ".drop_hierarchies", 1, 1000));
    }
    return event;
  }

  Script Load(const YAML::Node& root) const {
    Script script;
    script.file = file();
    CheckMap(root, "script", {"settings", "robot", "events"});
    if (const YAML::Node s = root["settings"]) {
      CheckMap(s, "settings",
               {"id_base", "resend_s", "switch_on_timeout_s", "tick_s", "end_s", "keep_on"});
      if (s["keep_on"]) {
        for (Device d : Devices(s["keep_on"], "settings.keep_on")) {
          script.executive.keep_on.insert(d);
        }
      }
      if (s["id_base"]) {
        script.executive.first_hierarchy_id =
            Integer(s["id_base"], "settings.id_base", 1, 1L << 52);
      }
      if (s["resend_s"]) {
        script.executive.resend_period_us = Micros(s["resend_s"], "settings.resend_s", 60);
      }
      if (s["switch_on_timeout_s"]) {
        script.executive.switch_on_timeout_us =
            Micros(s["switch_on_timeout_s"], "settings.switch_on_timeout_s", 600);
      }
      if (s["tick_s"]) script.tick_us = Micros(s["tick_s"], "settings.tick_s", 10);
      if (script.tick_us <= 0) Fail(s["tick_s"], "settings.tick_s", "must be above 0");
      if (s["end_s"]) script.end_us = Micros(s["end_s"], "settings.end_s", 1e6);
    }
    if (const YAML::Node r = root["robot"]) {
      CheckMap(r, "robot",
               {"auto", "echo_delay_s", "warmup_s", "charge_pct", "devices", "conditions"});
      if (r["auto"]) script.auto_robot = Bool(r["auto"], "robot.auto");
      if (r["echo_delay_s"]) {
        script.echo_delay_us = Micros(r["echo_delay_s"], "robot.echo_delay_s", 60);
      }
      if (r["warmup_s"]) script.warmup_us = Micros(r["warmup_s"], "robot.warmup_s", 600);
      if (r["charge_pct"]) script.charge_pct = Number(r["charge_pct"], "robot.charge_pct", 0, 100);
      if (r["devices"]) script.devices = DeviceStates(r["devices"], "robot.devices");
      if (r["conditions"]) script.world = Conditions(r["conditions"], "robot.conditions");
    }
    const YAML::Node events = root["events"];
    if (!events) Fail(root, "events", "a script needs a list of events");
    if (!events.IsSequence()) Fail(events, "events", "expected a list of events");
    std::int64_t last = 0;
    for (std::size_t i = 0; i < events.size(); ++i) {
      const std::string field = "events[" + std::to_string(i) + "]";
      ScriptEvent e = EventAt(events[i], field);
      if (e.time_us < last) Fail(events[i]["at"], field + ".at", "events must be in time order");
      last = e.time_us;
      script.events.push_back(std::move(e));
    }
    return script;
  }
};

}  // namespace

Script LoadScriptFromString(const std::string& yaml_text, const std::string& file_label) {
  return Reader(file_label).Load(yaml::Parse(yaml_text, file_label));
}

Script LoadScript(const std::string& path) {
  return LoadScriptFromString(yaml::ReadFile(path), path);
}

}  // namespace dbhg::sequencer
