// Integration tests of the whole stack over the real bus (issue 7, item 7): p2at_sim,
// ubf_controller, dbhg_sequencer and dbhg_deliberator as separate processes in lockstep, watched
// from this process on the bus. Each case is one ctest test inside tools/netns-run.
//   [collect]    a one-target collection completes: Find/Get, Deliver, Drop, target delivered
//   [laser_loss] the laser fails during Deliver: the sequencer replans onto the sonar, and the
//                collection still completes
//   [vfh]        adding behaviors/vfh.yaml changes the dispatched Deliver hierarchy by VFH, with
//                no code change
//   [run_trial]  tools/lib/run_trial.sh (what the demo and the experiments run) records the same
//                collection through dbhg_recorder: summary.json, ops.csv, trajectory.csv
//   [bridge]     the same collection in real time over p2at_bridge and p2at_sim --serial-pty
//                (the robot on the wire protocols, docs/ROBOT.md)
// Logs of every run stay in DBHG_INTEGRATION_RUNS_DIR/<case>/ (the build tree) for inspection.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include "dbhg/dbhg_item_t.hpp"
#include "dbhg/device_t.hpp"
#include "dbhg/ubf_node_t.hpp"
#include "test/integration/stack.h"

namespace dbhg::integration {
namespace {

const std::string kFixtures = DBHG_INTEGRATION_FIXTURES;
const std::string kWorld = kFixtures + "/one_target.yaml";
const std::string kPlan = kFixtures + "/collect_one.yaml";
const std::string kLib = std::string(DBHG_SOURCE_DIR) + "/behaviors/lib.yaml";
const std::string kVfh = std::string(DBHG_SOURCE_DIR) + "/behaviors/vfh.yaml";

// A fresh directory for one run's logs.
std::string RunDir(const std::string& name) {
  const std::string dir = std::string(DBHG_INTEGRATION_RUNS_DIR) + "/" + name;
  const std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return dir;
}

std::unique_ptr<bus::Bus> OpenBus() {
  std::string error;
  auto b = bus::Bus::Open(bus::kDefaultLcmUrl, &error);
  if (b == nullptr) FAIL("cannot open LCM (run through tools/netns-run): " << error);
  return b;
}

struct Area {
  double x_m, y_m, size_x_m, size_y_m;
  bool Contains(double x, double y) const {
    return std::abs(x - x_m) <= size_x_m / 2 && std::abs(y - y_m) <= size_y_m / 2;
  }
};

Area DeliveryArea(const std::string& world) {
  const YAML::Node d = YAML::LoadFile(world)["delivery"];
  return Area{d["center"][0].as<double>(), d["center"][1].as<double>(), d["size"][0].as<double>(),
              d["size"][1].as<double>()};
}

// The data sources of each behavior of a library file.
std::map<std::string, std::set<std::string>> LibraryData(const std::string& path) {
  std::map<std::string, std::set<std::string>> r;
  for (const YAML::Node& b : YAML::LoadFile(path)["behaviors"]) {
    auto& data = r[b["name"].as<std::string>()];
    for (const YAML::Node& d : b["data"]) data.insert(d.as<std::string>());
  }
  return r;
}

std::set<std::string> AsSet(const std::vector<std::string>& v) { return {v.begin(), v.end()}; }

std::string Join(const std::set<std::string>& s) {
  std::string r;
  for (const std::string& x : s) r += (r.empty() ? "" : ",") + x;
  return r;
}

// Runs the stack until the deliberator exits (mission complete or failed), then keeps listening
// briefly so the last DBHG_STATUS and SIM_TRUTH are in. @return the deliberator's exit status.
int RunMission(Stack* stack, BusLog* log, double timeout_s) {
  const bool ended = log->HandleUntil([&] { return !stack->deliberator().Running(); }, timeout_s);
  if (!ended) return -1;
  const double until = WallNowS() + 0.5;
  while (WallNowS() < until) log->Handle(20);
  return stack->deliberator().exit_status();
}

// The index of the first change with this status at or after `from`, or -1.
int FindChange(const OpHistory& op, std::int8_t status, std::size_t from = 0) {
  for (std::size_t i = from; i < op.changes.size(); ++i) {
    if (op.changes[i].status == status) return static_cast<int>(i);
  }
  return -1;
}

// The OPs a collection cycle must have sent and completed, in order.
void RequireCollectionComplete(const BusLog& log, const Area& area) {
  const std::vector<const OpHistory*> ops = log.Ops();
  std::vector<std::string> names;
  for (const OpHistory* op : ops) names.push_back(op->name);
  REQUIRE(names == std::vector<std::string>{"Find/Get", "Deliver", "Drop"});
  double previous_end_s = -1.0;
  for (const OpHistory* op : ops) {
    INFO("OP " << op->name);
    CHECK(op->last().status == dbhg_item_t::COMPLETE);
    const int running = FindChange(*op, dbhg_item_t::RUNNING);
    REQUIRE(running >= 0);
    const std::int64_t id = op->changes[static_cast<std::size_t>(running)].hierarchy_id;
    CHECK(id > 0);
    // The controller ran it: its statuses echoed the id, and it is the hierarchy that was sent.
    REQUIRE(log.Run(id) != nullptr);
    CHECK(log.Run(id)->statuses > 0);
    REQUIRE(log.Hierarchy(id) != nullptr);
    CHECK(AsSet(BusLog::BehaviorNames(*log.Hierarchy(id))) ==
          AsSet(op->changes[static_cast<std::size_t>(running)].behaviors));
    // One at a time: each OP runs after the previous one completed.
    CHECK(op->changes[static_cast<std::size_t>(running)].sim_s >= previous_end_s);
    previous_end_s = op->last().sim_s;
  }
  // Ground truth: the target was picked up during Find/Get and ended in the delivery area.
  const truth_t& t = log.truth();
  REQUIRE(t.target_count == 1);
  CHECK(t.target_state[0] == truth_t::TARGET_DELIVERED);
  CHECK(t.delivered == 1);
  CHECK(area.Contains(t.target_x_m[0], t.target_y_m[0]));
  const double held_s = log.TargetStateSinceS(0, truth_t::TARGET_HELD);
  const double delivered_s = log.TargetStateSinceS(0, truth_t::TARGET_DELIVERED);
  CHECK(held_s > 0.0);
  CHECK(held_s <= ops[0]->last().sim_s);  // held by the time Find/Get completed
  const int drop_running = FindChange(*ops[2], dbhg_item_t::RUNNING);
  REQUIRE(drop_running >= 0);
  CHECK(delivered_s >= ops[2]->changes[static_cast<std::size_t>(drop_running)].sim_s);
}

}  // namespace

TEST_CASE("a one-target collection completes over the bus: Find/Get, Deliver, Drop", "[collect]") {
  auto bus = OpenBus();
  BusLog log(bus.get());
  StackOptions o;
  o.out_dir = RunDir("collect");
  o.world = kWorld;
  o.plan = kPlan;
  o.behaviors = {kLib};
  Stack stack(o, Executables::FromBuild(), &log);
  const int rc = RunMission(&stack, &log, 90.0);
  INFO(Describe(log));
  INFO(stack.LogTails());
  REQUIRE(rc == 0);  // dbhg_deliberator: 0 when every target was delivered
  RequireCollectionComplete(log, DeliveryArea(kWorld));
  // Every process stops cleanly on SIGTERM (the deliberator has already exited 0).
  stack.StopAll();
  for (const auto& [name, status] : stack.ExitStatuses()) {
    INFO(name);
    CHECK(status == 0);
  }
}

TEST_CASE("losing the laser during Deliver replans it onto the sonar and the task completes",
          "[laser_loss]") {
  // In this world Deliver runs from about 15 s to 46 s of sim time (seeds 1-3); the laser fails
  // in between, with margin on both sides for the wall-time latencies of the deliberator and
  // the sequencer (the simulator does not wait for them).
  constexpr double kFailAtS = 28.0;
  auto bus = OpenBus();
  BusLog log(bus.get());
  StackOptions o;
  o.out_dir = RunDir("laser_loss");
  o.world = kWorld;
  o.plan = kPlan;
  o.behaviors = {kLib};
  o.sim_args = {"--fail", "laser@" + std::to_string(kFailAtS)};
  Stack stack(o, Executables::FromBuild(), &log);
  const int rc = RunMission(&stack, &log, 90.0);
  INFO(Describe(log));
  INFO(stack.LogTails());
  REQUIRE(rc == 0);

  // The simulator reported the laser failed from kFailAtS on.
  const double failed_s = log.FailedSinceS(device_t::LASER);
  REQUIRE(failed_s >= kFailAtS - 0.15);
  REQUIRE(failed_s <= kFailAtS + 0.25);
  CHECK(log.DeviceState(device_t::LASER) == device_t::STATE_FAILED);

  const OpHistory* deliver = log.LastOp("Deliver");
  REQUIRE(deliver != nullptr);
  // Deliver was running with a hierarchy that uses the laser when the laser failed ...
  const int first = FindChange(*deliver, dbhg_item_t::RUNNING);
  REQUIRE(first >= 0);
  const ItemChange& before = deliver->changes[static_cast<std::size_t>(first)];
  INFO("Deliver running from " << before.sim_s << " s; the laser failed at " << failed_s << " s");
  REQUIRE(before.sim_s < failed_s);  // else the fixture's timing moved: the fault missed Deliver
  const ubf_hierarchy_t* h_before = log.Hierarchy(before.hierarchy_id);
  REQUIRE(h_before != nullptr);
  CHECK((h_before->data_mask & ubf_hierarchy_t::DATA_LASER) != 0);

  // ... and then, still the same OP and not yet complete, ran a new hierarchy without it.
  int after_index = -1;
  for (std::size_t i = static_cast<std::size_t>(first) + 1; i < deliver->changes.size(); ++i) {
    const ItemChange& c = deliver->changes[i];
    if (c.status == dbhg_item_t::RUNNING && c.hierarchy_id != before.hierarchy_id) {
      after_index = static_cast<int>(i);
      break;
    }
    // Nothing but the replan's own steps (switching on is RUNNING, dispatch DISPATCHED).
    REQUIRE(c.status != dbhg_item_t::COMPLETE);
  }
  REQUIRE(after_index >= 0);
  const ItemChange& after = deliver->changes[static_cast<std::size_t>(after_index)];
  CHECK(after.sim_s >= failed_s);
  const ubf_hierarchy_t* h_after = log.Hierarchy(after.hierarchy_id);
  REQUIRE(h_after != nullptr);
  CHECK((h_after->data_mask & ubf_hierarchy_t::DATA_LASER) == 0);
  CHECK((h_after->data_mask & ubf_hierarchy_t::DATA_SONAR) != 0);
  REQUIRE(log.Run(after.hierarchy_id) != nullptr);  // the controller ran the replacement

  // The behaviors dropped are exactly the laser variants; what stays uses no laser and
  // includes a sonar one (by the library's own descriptions).
  const auto data = LibraryData(kLib);
  const std::set<std::string> b_before = AsSet(before.behaviors);
  const std::set<std::string> b_after = AsSet(after.behaviors);
  INFO("before: " << Join(b_before) << "; after: " << Join(b_after));
  CHECK(AsSet(BusLog::BehaviorNames(*h_after)) == b_after);
  std::set<std::string> dropped;
  std::set_difference(b_before.begin(), b_before.end(), b_after.begin(), b_after.end(),
                      std::inserter(dropped, dropped.end()));
  CHECK(std::includes(b_before.begin(), b_before.end(), b_after.begin(), b_after.end()));
  CHECK_FALSE(dropped.empty());
  for (const std::string& b : dropped) {
    INFO("dropped " << b);
    CHECK(data.at(b).count("laser") == 1);
  }
  bool sonar_avoider = false;
  for (const std::string& b : b_after) {
    INFO("kept " << b);
    CHECK(data.at(b).count("laser") == 0);
    sonar_avoider |= data.at(b).count("sonar") == 1;
  }
  CHECK(sonar_avoider);

  // Deliver completed on the sonar hierarchy, and the whole collection completed.
  CHECK(deliver->last().status == dbhg_item_t::COMPLETE);
  CHECK(deliver->last().hierarchy_id == after.hierarchy_id);
  RequireCollectionComplete(log, DeliveryArea(kWorld));
}

namespace {

struct DeliverRun {
  std::int64_t hierarchy_id = 0;
  std::unique_ptr<ubf_hierarchy_t> hierarchy;
  std::vector<std::string> item_behaviors;
  std::vector<int> velocity_winners;
  bool failed = false;
};

// Runs the stack with `libraries` until Deliver has run for 5 s of sim time (50 controller
// statuses) or ended.
DeliverRun RunToDeliver(const std::string& name, const std::vector<std::string>& libraries) {
  auto bus = OpenBus();
  BusLog log(bus.get());
  StackOptions o;
  o.out_dir = RunDir(name);
  o.world = kWorld;
  o.plan = kPlan;
  o.behaviors = libraries;
  Stack stack(o, Executables::FromBuild(), &log);
  auto deliver_state = [&](std::int64_t* id) {
    const OpHistory* d = log.LastOp("Deliver");
    if (d == nullptr) return 0;
    const int s = d->last().status;
    if (s == dbhg_item_t::FAILED || s == dbhg_item_t::PLAN_FAILED) return -1;
    const int r = FindChange(*d, dbhg_item_t::RUNNING);
    if (r < 0) return 0;
    *id = d->changes[static_cast<std::size_t>(r)].hierarchy_id;
    const RunStats* run = log.Run(*id);
    return (run != nullptr && run->statuses >= 50) || s == dbhg_item_t::COMPLETE ? 1 : 0;
  };
  std::int64_t id = 0;
  const bool done = log.HandleUntil(
      [&] { return deliver_state(&id) != 0 || !stack.deliberator().Running(); }, 60.0);
  INFO(name << ":\n" << Describe(log));
  INFO(stack.LogTails());
  REQUIRE(done);
  DeliverRun r;
  r.failed = deliver_state(&id) < 0;
  REQUIRE_FALSE(r.failed);
  REQUIRE(deliver_state(&id) == 1);
  r.hierarchy_id = id;
  REQUIRE(log.Hierarchy(id) != nullptr);
  r.hierarchy = std::make_unique<ubf_hierarchy_t>(*log.Hierarchy(id));
  r.item_behaviors = log.LastOp("Deliver")
                         ->changes[static_cast<std::size_t>(
                             FindChange(*log.LastOp("Deliver"), dbhg_item_t::RUNNING))]
                         .behaviors;
  r.velocity_winners = log.Run(id)->velocity_winners;
  return r;
}

}  // namespace

// The paper's claim (3.1, 4.1): a behavior is added by its description alone. VFH enters Deliver
// because behaviors/vfh.yaml lets it serve GOTO_XYT and AVOID_OBSTACLE_TARGET (since 4c613dc);
// with the earlier entry (XY_LOCATION only) this test fails at the VFH count, as it should.
TEST_CASE("adding behaviors/vfh.yaml changes the dispatched Deliver hierarchy by VFH", "[vfh]") {
  const DeliverRun base = RunToDeliver("vfh_baseline", {kLib});
  const DeliverRun vfh = RunToDeliver("vfh_added", {kLib, kVfh});
  const std::vector<std::string> base_names = BusLog::BehaviorNames(*base.hierarchy);
  const std::vector<std::string> vfh_names = BusLog::BehaviorNames(*vfh.hierarchy);
  INFO("Deliver without VFH: " << Join(AsSet(base_names))
                               << "; with VFH: " << Join(AsSet(vfh_names)));
  CHECK(std::count(base_names.begin(), base_names.end(), "VFH") == 0);
  REQUIRE(std::count(vfh_names.begin(), vfh_names.end(), "VFH") == 1);
  // The one difference is VFH: every behavior of the base hierarchy is still there.
  std::set<std::string> without_vfh = AsSet(vfh_names);
  without_vfh.erase("VFH");
  CHECK(without_vfh == AsSet(base_names));
  CHECK(AsSet(vfh.item_behaviors) == AsSet(vfh_names));
  // The node is the vfh implementation, and the controller ran it: VFH drove the robot.
  int vfh_node = -1;
  for (int i = 0; i < vfh.hierarchy->node_count; ++i) {
    if (bus::GetName(vfh.hierarchy->nodes[i].name) == "VFH") vfh_node = i;
  }
  REQUIRE(vfh_node > 0);
  CHECK(bus::GetName(vfh.hierarchy->nodes[vfh_node].type) == "vfh");
  CHECK(vfh.hierarchy->nodes[vfh_node].kind == ubf_node_t::KIND_BEHAVIOR);
  CHECK(std::count(vfh.velocity_winners.begin(), vfh.velocity_winners.end(), vfh_node) == 1);
}

}  // namespace dbhg::integration

namespace dbhg::integration {
namespace {

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::size_t start = 0;
    for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos;
         start = comma + 1) {
      row.push_back(line.substr(start, comma - start));
    }
    row.push_back(line.substr(start));
    rows.push_back(row);
  }
  return rows;
}

// Runs tools/lib/run_trial.sh on the power world and the test plan with `args`, output in `out`;
// returns its exit status (std::system's) and its output in *log.
int RunTrialScript(const std::string& out, const std::string& args, std::string* log) {
  const std::string cmd = std::string("build_dir='") + DBHG_CONFIGURED_BUILD_DIR + "' bash '" +
                          DBHG_SOURCE_DIR + "/tools/lib/run_trial.sh' --out '" + out +
                          "' --world '" + kWorld + "' --plan '" + kPlan + "' " + args +
                          " --quiet >'" + out + "/run_trial.log' 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream log_in(out + "/run_trial.log");
  std::ostringstream text;
  text << log_in.rdbuf();
  *log = text.str();
  return status;
}

}  // namespace

TEST_CASE("tools/lib/run_trial.sh records a one-target collection through dbhg_recorder",
          "[run_trial]") {
  const std::string out = RunDir("run_trial");
  std::string log;
  const int status = RunTrialScript(
      out, "--strategy none --seed 1 --until-delivered 1 --until-sim-s 200 --timeout-s 60", &log);
  INFO("run_trial.sh output:\n" << log);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);

  // summary.json: ended on the delivery, with Find/Get and Deliver complete and Drop started.
  const YAML::Node summary = YAML::LoadFile(out + "/summary.json");
  CHECK(summary["ended_by"].as<std::string>() == "delivered");
  CHECK(summary["delivered"].as<int>() == 1);
  const double sim_time_s = summary["sim_time_s"].as<double>();
  CHECK(sim_time_s > 20.0);
  CHECK(sim_time_s < 200.0);
  const YAML::Node ops = summary["ops"];
  REQUIRE(ops.size() == 3);
  CHECK(ops[0]["name"].as<std::string>() == "Find/Get");
  CHECK(ops[0]["status"].as<std::string>() == "complete");
  CHECK(ops[1]["name"].as<std::string>() == "Deliver");
  CHECK(ops[1]["status"].as<std::string>() == "complete");
  CHECK(ops[1]["behaviors"].as<std::string>().find("GoToXYT") != std::string::npos);
  CHECK(ops[2]["name"].as<std::string>() == "Drop");
  CHECK(ops[0]["ended_s"].as<double>() <= ops[1]["first_seen_s"].as<double>());
  CHECK(ops[1]["ended_s"].as<double>() <= sim_time_s);

  // ops.csv: one row per change, Deliver's completion among them.
  const auto op_rows = ReadCsv(out + "/ops.csv");
  REQUIRE(op_rows.size() >= 2);
  CHECK(op_rows[0] ==
        std::vector<std::string>{"t_s", "op_id", "name", "status", "hierarchy_id", "behaviors"});
  CHECK(std::any_of(op_rows.begin() + 1, op_rows.end(), [](const std::vector<std::string>& r) {
    return r.size() == 6 && r[2] == "Deliver" && r[3] == "complete";
  }));
  // trajectory.csv: 10 rows a simulated second, ending with the delivery.
  const auto trajectory = ReadCsv(out + "/trajectory.csv");
  REQUIRE(trajectory.size() > 1);
  REQUIRE(trajectory[0].size() == 15);
  CHECK(trajectory[0][8] == "delivered");
  CHECK(trajectory[0][12] == "est_x_m");
  CHECK(static_cast<double>(trajectory.size() - 1) == Approx(sim_time_s * 10).margin(3));
  CHECK(trajectory.back()[8] == "1");
  // The controller's estimate (odometry corrected by the laser) ends near the truth.
  const auto& last = trajectory.back();
  REQUIRE(last.size() == 15);
  const double est_error = std::hypot(std::stod(last[12]) - std::stod(last[1]),
                                      std::stod(last[13]) - std::stod(last[2]));
  CHECK(est_error < 0.3);
}

TEST_CASE(
    "tools/lib/run_trial.sh --realtime runs on the wall clock and the recorder counts from its "
    "start",
    "[run_trial]") {
  // Real time: the simulator paces itself and stamps everything with CLOCK_REALTIME; the
  // recorder's times must still start near 0 and --until-sim-s must mean seconds of the run
  // (it once ended such a trial at once: 1.8e9 s > 5 s).
  const std::string out = RunDir("run_trial_realtime");
  std::string log;
  const int status = RunTrialScript(
      out, "--strategy none --seed 1 --realtime --until-sim-s 5 --timeout-s 30", &log);
  INFO("run_trial.sh output:\n" << log);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  const YAML::Node summary = YAML::LoadFile(out + "/summary.json");
  CHECK(summary["ended_by"].as<std::string>() == "sim_time");
  const double t = summary["sim_time_s"].as<double>();
  CHECK(t >= 5.0);
  CHECK(t < 8.0);
  // The first Find/Get was dispatched and the robot drove off.
  const YAML::Node ops = summary["ops"];
  REQUIRE(ops.size() >= 1);
  CHECK(ops[0]["name"].as<std::string>() == "Find/Get");
  CHECK(ops[0]["first_seen_s"].as<double>() < 5.0);
  CHECK(summary["path_length_m"].as<double>() > 0.3);
  const auto trajectory = ReadCsv(out + "/trajectory.csv");
  REQUIRE(trajectory.size() > 20);
  CHECK(std::stod(trajectory[1][0]) < 1.0);
}

TEST_CASE(
    "a one-target collection completes in real time over p2at_bridge and the simulator's "
    "serial devices",
    "[bridge]") {
  const std::string out = RunDir("run_trial_bridge");
  std::string log;
  const int status = RunTrialScript(
      out,
      "--strategy none --seed 1 --realtime --bridge --until-delivered 1 --until-sim-s 150 "
      "--timeout-s 150",
      &log);
  INFO("run_trial.sh output:\n" << log);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  const YAML::Node summary = YAML::LoadFile(out + "/summary.json");
  CHECK(summary["ended_by"].as<std::string>() == "delivered");
  CHECK(summary["delivered"].as<int>() == 1);
  const YAML::Node ops = summary["ops"];
  REQUIRE(ops.size() == 3);
  CHECK(ops[0]["name"].as<std::string>() == "Find/Get");
  CHECK(ops[0]["status"].as<std::string>() == "complete");
  CHECK(ops[1]["name"].as<std::string>() == "Deliver");
  CHECK(ops[1]["status"].as<std::string>() == "complete");
  // The robot's channels came from the bridge: the simulator printed its terminals and the
  // bridge connected to them.
  std::ifstream sim_out(out + "/sim.out");
  std::string first;
  std::getline(sim_out, first);
  CHECK(first.rfind("p2os: /dev/", 0) == 0);
  std::ifstream bridge_log(out + "/bridge.log");
  std::ostringstream bridge_text;
  bridge_text << bridge_log.rdbuf();
  CHECK(bridge_text.str().find("connected to 'dbhg_sim'") != std::string::npos);
}

}  // namespace dbhg::integration
