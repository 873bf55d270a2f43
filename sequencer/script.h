#pragma once

// `dbhg_sequencer --script EVENTS.yaml`: the Behavior Executive over a timeline, with no bus.
// The script holds OPs, condition changes, device faults, battery levels and controller answers;
// a scripted robot (a controller and a power board that answer as docs/CONTRACTS.md says) sits
// where the bus would be. The format is documented in docs/EXECUTIVE.md.

#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "sequencer/executive.h"
#include "sequencer/model.h"
#include "sequencer/resource_manager.h"

namespace dbhg::sequencer {

/// One timed event of a script.
struct ScriptEvent {
  enum class Kind : std::uint8_t {
    kOp,                 ///< an OP arrives on DBHG_OP
    kWorld,              ///< conditions the scripted controller reports from now on
    kFail,               ///< devices fail (report FAILED, ignore commands)
    kMute,               ///< devices power on when told but never publish (until restored)
    kRestore,            ///< failed devices come back, off; muted ones publish again
    kCharge,             ///< the battery gauge reads this
    kPower,              ///< device states set directly, then one P2AT_POWER
    kStatus,             ///< one UBF_STATUS with a chosen hierarchy id
    kReject,             ///< the controller rejects the next hierarchy it receives
    kDropHierarchies,    ///< the next n UBF_HIERARCHY messages are lost
    kControllerRestart,  ///< the controller restarts: AllStop, it forgets every id
  };
  Kind kind = Kind::kOp;
  std::int64_t time_us = 0;
  int line = 0;
  // kOp
  Op op;
  OpCommand command = OpCommand::kEnqueue;
  // kWorld, kStatus
  std::map<std::string, bool> conditions;
  // kFail, kMute, kRestore, kPower
  std::vector<Device> devices;
  std::map<Device, DeviceState> device_states;
  // kCharge
  double charge_pct = 100.0;
  // kStatus: "current", "previous", "allstop" or a number
  std::string hierarchy = "current";
  // kReject
  int reject_reason = 0;
  std::string reject_detail;
  bool reject_damaged = false;  ///< a damaged copy: refused once, its resend runs
  // kDropHierarchies
  int count = 0;
};

struct Script {
  std::string file;
  ExecutiveOptions executive;
  std::int64_t tick_us = 100'000;        ///< the frame period: robot reports and executive ticks
  std::int64_t end_us = -1;              ///< -1: 3 s after the last event
  bool auto_robot = true;                ///< echo hierarchies, apply device commands, report
  std::int64_t echo_delay_us = 100'000;  ///< a hierarchy reaches the controller after this
  std::int64_t warmup_us = 200'000;      ///< a device switched on publishes after this
  double charge_pct = 100.0;
  std::map<Device, DeviceState> devices;  ///< initial states; unlisted switchable ones are off
  std::map<std::string, bool> world;      ///< initial conditions
  std::vector<ScriptEvent> events;        ///< in time order
};

/// Loads a script. Throws LoadError (file, line, column, field, what is valid).
Script LoadScript(const std::string& path);
Script LoadScriptFromString(const std::string& yaml_text, const std::string& file_label);

/// Final state of one item after a run.
struct ScriptItem {
  std::int64_t op_id = -1;
  std::string name;
  ItemStatus status = ItemStatus::kQueued;
  std::vector<std::string> behaviors;
};

struct ScriptRun {
  std::vector<LogEntry> log;      ///< executive decisions and script events, in time order
  std::vector<ScriptItem> items;  ///< history then queue, at the end
  std::vector<HierarchyDispatch> hierarchies;  ///< every UBF_HIERARCHY sent, in order
  std::vector<DeviceCommand> device_commands;  ///< every P2AT_DEVICE_CMD sent, in order
};

/// Runs `script` over `library`; writes each log line as JSON to `out` when given.
ScriptRun RunScript(const Library& library, const Script& script, const PlanFunction& planner,
                    std::ostream* out);

/// One log line: {"t":..,"event":..,"hierarchy_id":..,"op_id":..,"op":..,"behaviors":[..],
/// "status":..,"detail":[..]}.
std::string LogEntryToJson(const LogEntry& entry);

}  // namespace dbhg::sequencer
