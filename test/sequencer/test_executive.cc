// The Behavior Executive's life cycle, through --script timelines (test/fixtures/sequencer/
// scripts/) over the real library loader and planner, and driven directly.

#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lcmtypes/bus/validate.h"
#include "sequencer/executive.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sequencer/script.h"

namespace dbhg::sequencer {
namespace {

const std::string kScripts = std::string(DBHG_SEQ_FIXTURES) + "/scripts/";

PlanResult Plan(const Library& library, const Op& op, const PlanContext& context) {
  return PlanOp(library, op, context);
}

const Library& Lib() {
  static const Library library = LoadLibrary({kScripts + "lib.yaml"});
  return library;
}

ScriptRun Run(const std::string& name, std::string* json = nullptr) {
  std::ostringstream out;
  ScriptRun run = RunScript(Lib(), LoadScript(kScripts + name), Plan, &out);
  if (json != nullptr) *json = out.str();
  return run;
}

// Entries of `event` (for `op_id` when >= 0), in order.
std::vector<LogEntry> Events(const ScriptRun& run, const std::string& event,
                             std::int64_t op_id = -2) {
  std::vector<LogEntry> out;
  for (const auto& e : run.log) {
    if (e.event == event && (op_id == -2 || e.op_id == op_id)) out.push_back(e);
  }
  return out;
}

bool Contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

std::int64_t Us(double s) { return static_cast<std::int64_t>(s * 1e6 + 0.5); }

ItemStatus FinalStatus(const ScriptRun& run, std::int64_t op_id) {
  for (const auto& item : run.items) {
    if (item.op_id == op_id) return item.status;
  }
  FAIL("no item " << op_id);
  return ItemStatus::kQueued;
}

TEST_CASE("progress: Table 5's cycle runs to completion, one hierarchy per OP", "[executive]") {
  const ScriptRun run = Run("progress.yaml");
  CHECK(FinalStatus(run, 1) == ItemStatus::kComplete);
  CHECK(FinalStatus(run, 2) == ItemStatus::kComplete);
  CHECK(FinalStatus(run, 3) == ItemStatus::kComplete);
  const auto dispatches = Events(run, "dispatch");
  REQUIRE(dispatches.size() == 3);
  CHECK(dispatches[0].op == "Find/Get");
  CHECK(dispatches[1].op == "Deliver");
  CHECK(dispatches[2].op == "Drop");
  CHECK(dispatches[0].hierarchy_id == 1000);
  // Completion follows the world: Find/Get needs carrying (t = 3), Deliver the goal pose (5).
  const auto complete = Events(run, "complete");
  REQUIRE(complete.size() == 3);
  CHECK(complete[0].time_us == Us(3.0));
  CHECK(complete[1].time_us == Us(5.0));
  CHECK(complete[2].time_us == Us(7.0));
  // The empty queue ends in AllStop.
  REQUIRE(!run.hierarchies.empty());
  CHECK(run.hierarchies.back().clear);
  // Every id sent is new and increasing.
  std::int64_t last = 0;
  std::set<std::int64_t> ids;
  for (const auto& h : run.hierarchies) {
    CHECK(h.hierarchy_id >= last);
    last = h.hierarchy_id;
    ids.insert(h.hierarchy_id);
  }
  CHECK(ids.size() == 4);  // 3 OPs + AllStop, no resends needed
}

TEST_CASE("one OP for the whole cycle: its sequence steps are seen complete in order",
          "[executive]") {
  const ScriptRun run = Run("one_op.yaml");
  REQUIRE(Events(run, "dispatch").size() == 1);
  // Step 1 (Find/Get) once carrying (t = 3), step 2 (Deliver) at the goal pose (t = 5); Drop's
  // "not carrying", true since t = 0, completes the OP only after them (t = 7), although
  // Find/Get's target-centered is gone by then.
  std::vector<std::int64_t> steps, complete;
  for (const auto& e : Events(run, "step_complete", 1)) steps.push_back(e.time_us);
  for (const auto& e : Events(run, "complete", 1)) complete.push_back(e.time_us);
  CHECK(steps == std::vector<std::int64_t>{Us(3.0), Us(5.0)});
  CHECK(complete == std::vector<std::int64_t>{Us(7.0)});
  CHECK(FinalStatus(run, 1) == ItemStatus::kComplete);
}

TEST_CASE("devices: on before dispatch, off once the new hierarchy runs", "[executive]") {
  const ScriptRun run = Run("progress.yaml");
  // Walk the log: a device switched on must come before the dispatch that needs it; the
  // switch-off of what Deliver does not need comes after Deliver's echo.
  std::size_t deliver_dispatch = 0;
  std::size_t deliver_running = 0;
  std::size_t gripper_off = 0;
  std::size_t first_on = 0;
  std::size_t first_dispatch = 0;
  for (std::size_t i = 0; i < run.log.size(); ++i) {
    const auto& e = run.log[i];
    if (e.event == "dispatch" && first_dispatch == 0) first_dispatch = i;
    if (e.event == "devices" && Contains(e.detail, "camera on") && first_on == 0) first_on = i;
    if (e.event == "dispatch" && e.op == "Deliver") deliver_dispatch = i;
    if (e.event == "running" && e.op == "Deliver") deliver_running = i;
    if (e.event == "devices" && Contains(e.detail, "gripper off") && gripper_off == 0)
      gripper_off = i;
  }
  CHECK(first_on > 0);
  CHECK(first_on < first_dispatch);
  CHECK(deliver_dispatch < deliver_running);
  CHECK(gripper_off > deliver_running);
  // The Find/Get dispatch waited for the camera's warm-up (0.2 s).
  CHECK(Events(run, "dispatch")[0].time_us == Us(0.2));
  // keep_on: the same run never switches the gripper off.
  Script script = LoadScript(kScripts + "progress.yaml");
  script.executive.keep_on.insert(Device::kGripper);
  const ScriptRun kept = RunScript(Lib(), script, Plan, nullptr);
  for (const auto& command : kept.device_commands) {
    for (const auto& sw : command.switches) CHECK_FALSE((sw.device == Device::kGripper && !sw.on));
  }
}

TEST_CASE("a status for a stale hierarchy id is ignored", "[executive]") {
  const ScriptRun run = Run("stale.yaml");
  const auto stale = Events(run, "stale_status", 7);
  REQUIRE(stale.size() == 2);
  CHECK(stale[0].time_us == Us(1.0));
  CHECK(stale[1].time_us == Us(1.5));
  // The stale statuses reported the OP's completion conditions; only the matching one counts.
  const auto complete = Events(run, "complete", 7);
  REQUIRE(complete.size() == 1);
  CHECK(complete[0].time_us == Us(2.5));
  CHECK(complete[0].hierarchy_id == 500);
}

TEST_CASE("replanning when a device is lost", "[executive]") {
  const ScriptRun run = Run("device_loss.yaml");
  const auto dispatches = Events(run, "dispatch", 1);
  REQUIRE(dispatches.size() == 2);
  CHECK(Contains(dispatches[0].behaviors, "LaserAroundObstacle"));
  CHECK(Contains(dispatches[0].behaviors, "SonarAroundObstacle"));
  CHECK(dispatches[1].time_us == Us(2.0));
  CHECK_FALSE(Contains(dispatches[1].behaviors, "LaserAroundObstacle"));
  CHECK(Contains(dispatches[1].behaviors, "SonarAroundObstacle"));
  CHECK(Contains(dispatches[1].behaviors, "GoToXYT"));
  CHECK(dispatches[1].hierarchy_id > dispatches[0].hierarchy_id);
  // The old id's status at t = 3 claims the goal: ignored; the new hierarchy completes at 4.
  REQUIRE(Events(run, "stale_status", 1).size() == 1);
  CHECK(Events(run, "stale_status", 1)[0].time_us == Us(3.0));
  const auto complete = Events(run, "complete", 1);
  REQUIRE(complete.size() == 1);
  CHECK(complete[0].time_us == Us(4.0));
  CHECK(complete[0].hierarchy_id == dispatches[1].hierarchy_id);
  // The sent hierarchy no longer needs the laser.
  const auto& second = run.hierarchies[1];
  CHECK((second.hierarchy.data_mask & core::Bit(core::DataSource::kLaser)) == 0);
}

TEST_CASE("failure dispatches AllStop, is reported, and recovers on a replanning trigger",
          "[executive]") {
  const ScriptRun run = Run("failure_recovery.yaml");
  const auto failed = Events(run, "failed", 4);
  REQUIRE(failed.size() == 1);
  CHECK(failed[0].time_us == Us(2.0));
  CHECK(failed[0].status == "FAILED");
  bool names_goal = false;
  for (const auto& d : failed[0].detail)
    names_goal |= d.find("AVOID_OBSTACLE_TARGET") != std::string::npos;
  CHECK(names_goal);
  // AllStop is sent right after the failure.
  const auto all_stop = Events(run, "all_stop", 4);
  REQUIRE(!all_stop.empty());
  CHECK(all_stop[0].time_us == Us(2.0));
  bool clear_sent = false;
  for (const auto& h : run.hierarchies)
    clear_sent |= h.clear && h.hierarchy_id == all_stop[0].hierarchy_id;
  CHECK(clear_sent);
  // Nothing is dispatched while the sonar is down; when it returns the OP runs again.
  const auto dispatches = Events(run, "dispatch", 4);
  REQUIRE(dispatches.size() == 3);
  CHECK(dispatches[2].time_us > Us(4.0));
  CHECK(dispatches[2].time_us < Us(4.5));
  CHECK(Events(run, "complete", 4).size() == 1);
  CHECK(FinalStatus(run, 4) == ItemStatus::kComplete);
}

TEST_CASE("a queued item that cannot be planned is marked failed early", "[executive]") {
  const ScriptRun run = Run("plan_ahead.yaml");
  const auto plan_failed = Events(run, "plan_failed", 2);
  REQUIRE(plan_failed.size() == 1);
  CHECK(plan_failed[0].time_us == 0);
  CHECK(plan_failed[0].status == "PLAN_FAILED");
  bool says_data = false;
  for (const auto& d : plan_failed[0].detail)
    says_data |= d.find("lacks blobfinder") != std::string::npos;
  CHECK(says_data);
  // Reached at t = 1 (Drop complete): failed, AllStop; the new OP at t = 3 retires it.
  REQUIRE(Events(run, "failed", 2).size() == 1);
  CHECK(Events(run, "failed", 2)[0].time_us == Us(1.0));
  REQUIRE(Events(run, "retired", 2).size() == 1);
  const auto deliver = Events(run, "dispatch", 3);
  REQUIRE(deliver.size() == 1);
  CHECK_FALSE(Contains(deliver[0].behaviors, "LaserAroundObstacle"));  // strict
  CHECK(FinalStatus(run, 1) == ItemStatus::kComplete);
  CHECK(FinalStatus(run, 2) == ItemStatus::kFailed);
  CHECK(FinalStatus(run, 3) == ItemStatus::kComplete);
}

TEST_CASE("resend until echoed, and a rejected hierarchy fails its OP", "[executive]") {
  const ScriptRun run = Run("reject_resend.yaml");
  const auto resends = Events(run, "resend", 1);
  CHECK(resends.size() == 2);  // two lost, the third copy arrives
  // The first rejection is confirmed by a resend; the second fails the OP.
  const auto once = Events(run, "rejected_once", 1);
  REQUIRE(once.size() == 1);
  const auto rejected = Events(run, "rejected", 1);
  REQUIRE(rejected.size() == 1);
  CHECK(rejected[0].time_us > once[0].time_us);
  CHECK(rejected[0].detail[0].find("no predicate for not-carrying") != std::string::npos);
  CHECK(rejected[0].detail[0].find("again, after a resend") != std::string::npos);
  CHECK(FinalStatus(run, 1) == ItemStatus::kFailed);
  CHECK(FinalStatus(run, 2) == ItemStatus::kComplete);
  // The same hierarchy id was sent four times (two lost, one refused, its confirming resend
  // refused), then AllStop under a new id.
  int copies = 0;
  for (const auto& h : run.hierarchies) copies += h.hierarchy_id == 5000 ? 1 : 0;
  CHECK(copies == 4);
}

TEST_CASE("a damaged copy refused once does not fail its OP: the resend runs", "[executive]") {
  const ScriptRun run = Run("reject_damaged.yaml");
  const auto once = Events(run, "rejected_once", 1);
  REQUIRE(once.size() == 1);
  CHECK(once[0].detail[0].find("parameter index 4 of 4") != std::string::npos);
  CHECK(Events(run, "rejected", 1).empty());
  const auto running = Events(run, "running", 1);
  REQUIRE(running.size() == 1);
  CHECK(running[0].time_us >= once[0].time_us);
  CHECK(FinalStatus(run, 1) == ItemStatus::kComplete);
}

TEST_CASE("power policies and a device that never publishes", "[executive]") {
  const ScriptRun run = Run("power_policy.yaml");
  // 15.5 % changes nothing; 14.9 % replans Deliver onto the sonar.
  const auto replans = Events(run, "replan", 1);
  REQUIRE(replans.size() == 1);
  CHECK(replans[0].time_us == Us(2.0));
  CHECK_FALSE(Contains(replans[0].behaviors, "LaserAroundObstacle"));
  bool laser_off = false;
  for (const auto& e : Events(run, "devices")) {
    if (e.time_us > Us(2.0) && e.time_us < Us(3.0)) laser_off |= Contains(e.detail, "laser off");
  }
  CHECK(laser_off);
  // Strict: no laser.
  const auto strict = Events(run, "dispatch", 2);
  REQUIRE(strict.size() == 1);
  CHECK_FALSE(Contains(strict[0].behaviors, "LaserAroundObstacle"));
  // Find/Get waits for a laser that never publishes, then plans around it.
  const auto not_starting = Events(run, "device_not_starting", 3);
  REQUIRE(not_starting.size() == 1);
  CHECK(not_starting[0].time_us == Us(7.0));
  const auto find = Events(run, "dispatch", 3);
  REQUIRE(find.size() == 1);
  CHECK(find[0].time_us >= Us(7.0));
  CHECK_FALSE(Contains(find[0].behaviors, "LaserWallFollow"));
  CHECK(Contains(find[0].behaviors, "SonarWallFollow"));
  CHECK(FinalStatus(run, 3) == ItemStatus::kComplete);
}

TEST_CASE("the dispatch log is deterministic JSON lines", "[executive]") {
  std::string a;
  std::string b;
  Run("failure_recovery.yaml", &a);
  Run("failure_recovery.yaml", &b);
  CHECK(a == b);
  std::istringstream lines(a);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    ++n;
    INFO(line);
    // One object a line, DESIGN.md section 5's fields in order, each of its type.
    const auto entry = nlohmann::ordered_json::parse(line);
    std::vector<std::string> keys;
    for (const auto& item : entry.items()) keys.push_back(item.key());
    CHECK(keys == std::vector<std::string>{"t", "event", "hierarchy_id", "op_id", "op", "behaviors",
                                           "status", "detail"});
    CHECK(entry.at("t").is_number());
    CHECK(entry.at("event").is_string());
    CHECK(entry.at("hierarchy_id").is_number_integer());
    CHECK(entry.at("op_id").is_number_integer());
    CHECK(entry.at("behaviors").is_array());
    CHECK(entry.at("status").is_string());
    CHECK(entry.at("detail").is_array());
  }
  CHECK(n > 10);
}

// Driven directly: an output that records.
class Recorder : public ExecutiveOutput {
 public:
  void SendHierarchy(const HierarchyDispatch& d) override { hierarchies.push_back(d); }
  void SendDevices(const DeviceCommand& c) override { devices.push_back(c); }
  void Log(const LogEntry& e) override { log.push_back(e); }
  std::vector<HierarchyDispatch> hierarchies;
  std::vector<DeviceCommand> devices;
  std::vector<LogEntry> log;
};

Op DropOp(std::int64_t id) {
  Op op;
  op.op_id = id;
  op.name = "Drop";
  Task t;
  t.goal = "RELEASE_OBJECT";
  op.tasks.push_back(t);
  return op;
}

PowerReport AllPublishing() {
  PowerReport r;
  r.state.fill(DeviceState::kPublishing);
  return r;
}

TEST_CASE("executive: resends on its clock, duplicate OPs ignored, DBHG_STATUS content",
          "[executive]") {
  Recorder out;
  ExecutiveOptions options;
  options.first_hierarchy_id = 77;
  options.resend_period_us = 100'000;
  Executive exec(&Lib(), Plan, &out, options);
  exec.OnPower(0, AllPublishing());
  exec.OnOp(0, DropOp(9), OpCommand::kEnqueue);
  REQUIRE(out.hierarchies.size() == 1);
  CHECK(out.hierarchies[0].hierarchy_id == 77);
  CHECK(exec.state() == ExecState::kDispatching);
  exec.OnOp(10, DropOp(9), OpCommand::kEnqueue);  // a repeated datagram
  CHECK(exec.queue().size() == 1);
  exec.Tick(50'000);
  CHECK(out.hierarchies.size() == 1);
  exec.Tick(100'000);
  exec.Tick(150'000);
  exec.Tick(200'000);
  CHECK(out.hierarchies.size() == 3);
  CHECK(out.hierarchies[2].hierarchy_id == 77);

  // Echo: running. Conditions by index in the hierarchy's monitored order.
  const dbhg::core::HierarchyDescription* sent = exec.SentHierarchy(77);
  REQUIRE(sent != nullptr);
  ControllerStatus status;
  status.hierarchy_id = 77;
  status.condition_values.assign(sent->conditions.size(), kCondUnknown);
  exec.OnStatus(250'000, status);
  CHECK(exec.state() == ExecState::kRunning);
  exec.Tick(400'000);
  CHECK(out.hierarchies.size() == 3);  // echoed: no more resends

  dbhg::dbhg_status_t msg;
  ToStatusMessage(exec, 1, 2, &msg);
  CHECK(msg.executive_state == dbhg::dbhg_status_t::EXEC_RUNNING);
  CHECK(msg.current_op_id == 9);
  CHECK(msg.hierarchy_id == 77);
  REQUIRE(msg.item_count == 1);
  CHECK(msg.items[0].status == dbhg::dbhg_item_t::RUNNING);
  CHECK(msg.items[0].behaviors == std::vector<std::string>{"Release"});
  CHECK(msg.items[0].arbiter == "highest_activation");
  CHECK(msg.available_count == dbhg::core::kDataSourceCount);

  // Complete: net adds TRUE, net deletes FALSE.
  for (std::size_t i = 0; i < sent->conditions.size(); ++i) {
    status.condition_values[i] = sent->conditions[i].name == "carrying" ? kCondFalse : kCondTrue;
  }
  exec.OnStatus(500'000, status);
  CHECK(exec.last_completed_op_id() == 9);
  CHECK(exec.state() == ExecState::kIdle);
  REQUIRE(out.hierarchies.size() == 4);
  CHECK(out.hierarchies[3].clear);
  ToStatusMessage(exec, 1, 3, &msg);
  CHECK(msg.last_completed_op_id == 9);
  REQUIRE(msg.item_count == 1);
  CHECK(msg.items[0].status == dbhg::dbhg_item_t::COMPLETE);
}

TEST_CASE("executive: UNKNOWN never completes, and a reset cancels the queue", "[executive]") {
  Recorder out;
  Executive exec(&Lib(), Plan, &out);
  exec.OnPower(0, AllPublishing());
  exec.OnOp(0, DropOp(1), OpCommand::kEnqueue);
  exec.OnOp(0, DropOp(2), OpCommand::kEnqueue);
  const std::int64_t id = exec.dispatched_id();
  const dbhg::core::HierarchyDescription* sent = exec.SentHierarchy(id);
  REQUIRE(sent != nullptr);
  ControllerStatus status;
  status.hierarchy_id = id;
  status.condition_values.assign(sent->conditions.size(), kCondUnknown);
  exec.OnStatus(1, status);
  CHECK(exec.state() == ExecState::kRunning);
  CHECK(exec.last_completed_op_id() == -1);
  exec.OnOp(2, Op{}, OpCommand::kReset);
  CHECK(exec.queue().empty());
  CHECK(exec.history().size() == 2);
  CHECK(exec.history()[0].status == ItemStatus::kCancelled);
  CHECK(exec.history()[1].status == ItemStatus::kCancelled);
  CHECK(out.hierarchies.back().clear);
}

TEST_CASE("executive: a flood of OPs cannot grow the queue beyond max_queue", "[executive]") {
  Recorder out;
  ExecutiveOptions options;
  options.max_queue = 4;
  Executive exec(&Lib(), Plan, &out, options);
  for (int i = 1; i <= 10; ++i) exec.OnOp(0, DropOp(i), OpCommand::kEnqueue);
  CHECK(exec.queue().size() == 4);
  CHECK(exec.last_failed_op_id() == 10);
  REQUIRE(!exec.history().empty());
  CHECK(exec.history().back().status == ItemStatus::kFailed);
  CHECK(exec.history().back().explanation.at(0) == "bad OP: the queue is full (4 OPs)");
  CHECK(exec.history().size() <= static_cast<std::size_t>(options.history));
}

TEST_CASE("executive: a bad copy of a known OP leaves that OP as it is", "[executive]") {
  // The bus flood: a damaged copy of the running Deliver made it FAILED, and the mission failed.
  Recorder out;
  Executive exec(&Lib(), Plan, &out);
  exec.OnPower(0, AllPublishing());
  exec.OnOp(0, DropOp(9), OpCommand::kEnqueue);
  REQUIRE(exec.queue().size() == 1);
  REQUIRE(exec.state() == ExecState::kDispatching);
  exec.OnBadOp(10, 9, "Drop", "op_t.policy unknown");
  CHECK(exec.queue().size() == 1);
  CHECK(exec.queue().front().status != ItemStatus::kFailed);
  CHECK(exec.state() == ExecState::kDispatching);
  CHECK(exec.history().empty());
  CHECK(exec.last_failed_op_id() != 9);
  // An unknown id is still reported FAILED, naming the reason.
  exec.OnBadOp(20, 10, "Drop", "op_t.policy unknown");
  REQUIRE(exec.history().size() == 1);
  CHECK(exec.history().back().op.op_id == 10);
  CHECK(exec.history().back().status == ItemStatus::kFailed);
}

TEST_CASE("executive: a rejected OP's fields never break DBHG_STATUS", "[executive]") {
  Recorder out;
  Executive exec(&Lib(), Plan, &out);
  exec.OnBadOp(0, 7, std::string("Del\0iver", 8) + std::string(300, 'x'), "op_t.policy unknown");
  exec.OnBadOp(0, -5, "Drop", "op_t.op_id < 0");  // no OP has a negative id: no item for it
  REQUIRE(exec.history().size() == 1);
  CHECK(exec.history()[0].op.name == "Del");
  CHECK(exec.last_failed_op_id() == 7);
  dbhg::dbhg_status_t msg;  // not value-initialized: ToStatusMessage fills every field
  ToStatusMessage(exec, 1, 0, &msg);
  CHECK(bus::Check(msg) == nullptr);
}

}  // namespace
}  // namespace dbhg::sequencer

namespace dbhg::sequencer {
namespace {

TEST_CASE(
    "executive: a reset while dispatching, the cancelled hierarchy's echo is not the new item's",
    "[executive]") {
  Recorder out;
  Executive exec(&Lib(), Plan, &out);
  exec.OnPower(0, AllPublishing());
  exec.OnOp(0, DropOp(1), OpCommand::kEnqueue);
  const std::int64_t old_id = exec.dispatched_id();
  REQUIRE(exec.state() == ExecState::kDispatching);
  // Reset to a Deliver whose laser is off: the new item waits for it.
  PowerReport laser_off = AllPublishing();
  laser_off.state[static_cast<int>(Device::kLaser)] = DeviceState::kOff;
  exec.OnPower(1, laser_off);
  Op deliver;
  deliver.op_id = 2;
  deliver.name = "Deliver";
  Task go;
  go.goal = "GOTO_XYT";
  Task avoid;
  avoid.goal = "AVOID_OBSTACLE_TARGET";
  avoid.maintain = true;
  avoid.rank = 2;
  deliver.tasks = {avoid, go};
  exec.OnOp(2, deliver, OpCommand::kReset);
  REQUIRE(exec.state() == ExecState::kSwitchingOn);
  ControllerStatus status;
  status.hierarchy_id = old_id;  // the cancelled Drop arrives late
  status.condition_values.assign(exec.SentHierarchy(old_id)->conditions.size(), kCondUnknown);
  exec.OnStatus(3, status);
  CHECK(exec.state() == ExecState::kSwitchingOn);
  REQUIRE(exec.current() != nullptr);
  CHECK(exec.current()->op.op_id == 2);
  CHECK(exec.current()->status == ItemStatus::kPlanned);
  const std::size_t sent = out.hierarchies.size();
  exec.Tick(1'000'000);  // no resend of the cancelled hierarchy
  CHECK(out.hierarchies.size() == sent);
  // The laser publishes: Deliver is dispatched.
  exec.OnPower(1'100'000, AllPublishing());
  CHECK(exec.state() == ExecState::kDispatching);
  CHECK(exec.dispatched_id() > old_id);
}

}  // namespace
}  // namespace dbhg::sequencer

namespace dbhg::sequencer {
namespace {

TEST_CASE("executive: without any P2AT_POWER it waits for the robot instead of planning around it",
          "[executive]") {
  Recorder out;
  ExecutiveOptions options;
  options.switch_on_timeout_us = 1'000'000;
  Executive exec(&Lib(), Plan, &out, options);
  exec.OnOp(0, DropOp(1), OpCommand::kEnqueue);
  CHECK(exec.state() == ExecState::kSwitchingOn);
  REQUIRE(!out.devices.empty());
  CHECK(out.devices[0].switches.size() == 1);
  CHECK(out.devices[0].switches[0].device == Device::kGripper);
  CHECK(out.devices[0].switches[0].on);
  exec.Tick(1'500'000);
  exec.Tick(3'000'000);
  CHECK(exec.state() == ExecState::kSwitchingOn);  // not failed: the robot is not up
  CHECK_FALSE(exec.resources().not_starting(Device::kGripper));
  // The robot comes up with the gripper warming, then publishing: dispatched.
  PowerReport warming = AllPublishing();
  warming.state[static_cast<int>(Device::kGripper)] = DeviceState::kOn;
  exec.OnPower(3'100'000, warming);
  CHECK(exec.state() == ExecState::kSwitchingOn);
  exec.OnPower(3'200'000, AllPublishing());
  CHECK(exec.state() == ExecState::kDispatching);
}

}  // namespace
}  // namespace dbhg::sequencer

namespace dbhg::sequencer {
namespace {

TEST_CASE("a controller that lost the hierarchy gets it again under a new id", "[executive]") {
  const ScriptRun run = Run("controller_restart.yaml");
  const auto lost = Events(run, "hierarchy_lost", 1);
  REQUIRE(lost.size() == 1);
  CHECK(lost[0].time_us == Us(2.2));  // the third AllStop status
  const auto dispatches = Events(run, "dispatch", 1);
  REQUIRE(dispatches.size() == 2);
  CHECK(dispatches[1].time_us == Us(2.2));
  CHECK(dispatches[1].hierarchy_id > dispatches[0].hierarchy_id);
  CHECK(dispatches[1].behaviors == dispatches[0].behaviors);
  const auto complete = Events(run, "complete", 1);
  REQUIRE(complete.size() == 1);
  CHECK(complete[0].hierarchy_id == dispatches[1].hierarchy_id);
  // One or two AllStop statuses (a stale frame) are not a loss.
  const ScriptRun stale = Run("stale.yaml");
  CHECK(Events(stale, "hierarchy_lost").empty());
}

}  // namespace
}  // namespace dbhg::sequencer

namespace dbhg::sequencer {
namespace {

TEST_CASE("executive: a resent OP (reset or enqueue, running or finished) is not run twice",
          "[executive]") {
  Recorder out;
  Executive exec(&Lib(), Plan, &out);
  exec.OnPower(0, AllPublishing());
  exec.OnOp(0, DropOp(5), OpCommand::kReset);
  const std::int64_t id = exec.dispatched_id();
  const dbhg::core::HierarchyDescription* sent = exec.SentHierarchy(id);
  REQUIRE(sent != nullptr);
  ControllerStatus status;
  status.hierarchy_id = id;
  status.condition_values.assign(sent->conditions.size(), kCondUnknown);
  exec.OnStatus(1, status);
  REQUIRE(exec.state() == ExecState::kRunning);
  // The deliberator did not see the acknowledgement and resends the same reset.
  exec.OnOp(2, DropOp(5), OpCommand::kReset);
  CHECK(exec.state() == ExecState::kRunning);
  CHECK(exec.dispatched_id() == id);
  CHECK(exec.history().empty());  // nothing cancelled
  for (std::size_t i = 0; i < sent->conditions.size(); ++i) {
    status.condition_values[i] = sent->conditions[i].name == "carrying" ? kCondFalse : kCondTrue;
  }
  exec.OnStatus(3, status);
  REQUIRE(exec.last_completed_op_id() == 5);
  const std::size_t hierarchies = out.hierarchies.size();
  exec.OnOp(4, DropOp(5), OpCommand::kEnqueue);  // a late copy after completion
  CHECK(exec.queue().empty());
  CHECK(out.hierarchies.size() == hierarchies);
  // A failed OP may be sent again under its id: it is a new attempt.
  exec.OnBadOp(5, 6, "Drop", "test");
  exec.OnOp(6, DropOp(6), OpCommand::kEnqueue);
  CHECK(exec.queue().size() == 1);
}

}  // namespace
}  // namespace dbhg::sequencer

namespace dbhg::sequencer {
namespace {

TEST_CASE("AllStop's echo does not switch off what a new item is switching on", "[executive]") {
  const ScriptRun run = Run("allstop_then_op.yaml");
  const auto all_stop_running = Events(run, "all_stop_running");
  REQUIRE(!all_stop_running.empty());
  CHECK(all_stop_running[0].time_us == Us(1.1));  // the echo comes while Deliver switches on
  for (const auto& e : Events(run, "devices")) {
    if (e.time_us > Us(1.0) && e.time_us < Us(2.0)) {
      CHECK_FALSE(Contains(e.detail, "sonar off"));
      CHECK_FALSE(Contains(e.detail, "laser off"));
    }
  }
  const auto deliver = Events(run, "dispatch", 2);
  REQUIRE(deliver.size() == 1);
  CHECK(deliver[0].time_us == Us(1.4));  // switched on at 1.05, 0.3 s warm-up, next frame
  CHECK(Events(run, "device_not_starting").empty());
  CHECK(FinalStatus(run, 2) == ItemStatus::kComplete);
}

}  // namespace
}  // namespace dbhg::sequencer
