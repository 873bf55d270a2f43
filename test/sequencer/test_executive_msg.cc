// The executive's LCM conversions: hierarchies checked against UBF_HIERARCHY's capacities and
// encoded (read back with lcm-gen's decoder), DBHG_OP read into an Op, P2AT_POWER and UBF_STATUS
// read, P2AT_DEVICE_CMD filled.

#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <vector>

#include "lcmtypes/bus/bus.h"
#include "sequencer/arbitration.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/robot_clock.h"

namespace dbhg::sequencer {
namespace {

std::unique_ptr<core::HierarchyDescription> TwoBehaviors() {
  auto p = std::make_unique<core::HierarchyDescription>();
  core::HierarchyDescription& h = *p;
  core::NodeDescription root;
  root.kind = core::NodeKind::kArbiter;
  root.parent = -1;
  root.type.Assign("highest_activation");
  root.name.Assign("root");
  root.rank = 2;
  h.nodes.push(root);
  core::NodeDescription a;
  a.parent = 0;
  a.type.Assign("around_obstacle");
  a.name.Assign("SonarAroundObstacle");
  a.rank = 2;
  a.vote_max = 7;
  a.controls = core::Bit(core::Control::kVelocity) | core::Bit(core::Control::kRotationVelocity);
  a.params.AddText("sensor", "sonar");
  a.params.AddNumber("threshold_m", 0.6);
  a.gates.push({0, true});
  h.nodes.push(a);
  core::NodeDescription b = a;
  b.type.Assign("goto_xyt");
  b.name.Assign("GoToXYT");
  b.rank = 1;
  b.params.Clear();
  b.gates.clear();
  h.nodes.push(b);
  core::ConditionDescription* cond_not_carrying = h.conditions.emplace();
  REQUIRE(cond_not_carrying != nullptr);
  cond_not_carrying->name.Assign("not-carrying");
  core::ConditionDescription* x = h.conditions.emplace();
  REQUIRE(x != nullptr);
  x->name.Assign("desired-x-location");
  x->params.AddNumber("x", 5.5);
  h.data_mask = core::Bit(core::DataSource::kSonar) | core::Bit(core::DataSource::kPosition);
  return p;
}

// What lcm-gen's own C++ decoder (the tools' readers, the recorder) reads from the bytes.
dbhg::ubf_hierarchy_t Decoded(const std::vector<std::uint8_t>& bytes) {
  dbhg::ubf_hierarchy_t m;
  REQUIRE(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
          static_cast<int>(bytes.size()));
  return m;
}

TEST_CASE("a hierarchy travels as UBF_HIERARCHY field by field", "[executive_msg]") {
  HierarchyDispatch d;
  d.hierarchy_id = 123456789012345;
  d.name = "Deliver";
  d.hierarchy = *TwoBehaviors();
  std::vector<std::uint8_t> bytes;
  std::string error;
  REQUIRE(EncodeDispatch(d, 5, 6, &bytes, &error));
  const dbhg::ubf_hierarchy_t msg = Decoded(bytes);
  CHECK(bus::Check(msg) == nullptr);
  CHECK(msg.header.utime == 5);
  CHECK(msg.header.seq == 6);
  CHECK(msg.hierarchy_id == 123456789012345);
  CHECK(msg.seed == 123456789012345);
  CHECK_FALSE(msg.clear);
  CHECK(bus::GetName(msg.name) == "Deliver");
  CHECK(msg.node_count == 3);
  CHECK(msg.nodes[0].kind == dbhg::ubf_node_t::KIND_ARBITER);
  CHECK(msg.nodes[0].parent == -1);
  CHECK(bus::GetName(msg.nodes[0].type) == "highest_activation");
  CHECK(msg.nodes[1].kind == dbhg::ubf_node_t::KIND_BEHAVIOR);
  CHECK(bus::GetName(msg.nodes[1].name) == "SonarAroundObstacle");
  CHECK(msg.nodes[1].controls == (dbhg::ubf_hierarchy_t::CONTROL_VELOCITY |
                                  dbhg::ubf_hierarchy_t::CONTROL_ROTATION_VELOCITY));
  CHECK(msg.nodes[1].vote_max == Approx(7.0));
  // Parameters are one table of distinct entries that nodes and conditions index.
  REQUIRE(msg.param_count == 3);
  REQUIRE(msg.nodes[1].param_count == 2);
  const auto& sensor = msg.params[static_cast<std::size_t>(msg.nodes[1].params[0])];
  CHECK(bus::GetName(sensor.name) == "sensor");
  CHECK(sensor.is_text);
  CHECK(bus::GetName(sensor.text) == "sonar");
  CHECK(msg.params[static_cast<std::size_t>(msg.nodes[1].params[1])].value == Approx(0.6));
  REQUIRE(msg.nodes[1].gate_count == 1);
  CHECK(msg.nodes[1].gates[0].condition == 0);
  CHECK(msg.nodes[1].gates[0].value);
  CHECK(msg.condition_count == 2);
  CHECK(bus::GetName(msg.conditions[1].name) == "desired-x-location");
  REQUIRE(msg.conditions[1].param_count == 1);
  CHECK(msg.params[static_cast<std::size_t>(msg.conditions[1].params[0])].value == Approx(5.5));
  CHECK(msg.data_mask ==
        (dbhg::ubf_hierarchy_t::DATA_SONAR | dbhg::ubf_hierarchy_t::DATA_POSITION));
  // Only what is used travels: lcm-gen re-encodes the same bytes.
  CHECK(static_cast<std::size_t>(msg.getEncodedSize()) == bytes.size());
  CHECK(bytes.size() < 400);

  HierarchyDispatch clear;
  clear.hierarchy_id = 9;
  clear.clear = true;
  REQUIRE(EncodeDispatch(clear, 0, 0, &bytes, &error));
  const dbhg::ubf_hierarchy_t cleared = Decoded(bytes);
  CHECK(cleared.clear);
  CHECK(cleared.node_count == 0);
  CHECK(cleared.hierarchy_id == 9);
}

TEST_CASE("names must fit 31 bytes, capacities and shape are checked", "[executive_msg]") {
  std::string error;
  auto h = TwoBehaviors();
  CHECK(CheckFits(*h, "Deliver", &error));
  CHECK_FALSE(CheckFits(*h, std::string(40, 'o'), &error));
  CHECK(error.find("OP name") != std::string::npos);

  // Names and texts are checked when the planner's strings enter the description.
  ParamMap params;
  params["s"] = ParamValue{true, 0, std::string(33, 't')};
  core::Params out;
  CHECK_FALSE(ToCoreParams(params, "node", &out, &error));
  CHECK(MonitorCondition(std::string(32, 'c'), {}, h.get(), &error) < 0);
  params.clear();
  for (int i = 0; i <= core::kMaxNodeParams; ++i) params["p" + std::to_string(i)] = ParamValue{};
  CHECK_FALSE(ToCoreParams(params, "node", &out, &error));
  CHECK(error.find("at most 16") != std::string::npos);

  // The wire's totals: distinct parameters.
  h = TwoBehaviors();
  for (int i = 0; !h->conditions.full(); ++i) {
    core::ConditionDescription* c = h->conditions.emplace();
    c->name.Assign("c" + std::to_string(i));
    c->params.AddNumber("x", i);
    c->params.AddNumber("y", i);
  }
  CHECK_FALSE(CheckFits(*h, "Deliver", &error));
  CHECK(error.find("distinct parameters") != std::string::npos);

  h = TwoBehaviors();
  h->nodes[1].gates[0].condition = 2;  // only 2 conditions
  CHECK_FALSE(CheckFits(*h, "Deliver", &error));

  h = TwoBehaviors();
  h->nodes[2].parent = 2;  // not an earlier node
  CHECK_FALSE(CheckFits(*h, "Deliver", &error));
  CHECK(error.find("parent") != std::string::npos);
}

dbhg::op_t Deliver() {
  dbhg::op_t m;
  m.op_id = 42;
  m.name = "Deliver";
  m.command = dbhg::op_t::COMMAND_ENQUEUE;
  m.policy = dbhg::op_t::POLICY_LENIENT;
  m.allowed_data = {"position", "odometry", "sonar"};
  m.allowed_count = 3;
  dbhg::op_task_t t;
  t.goal = "GOTO_XYT";
  t.seq = 1;
  t.rank = 1;
  t.maintain = false;
  dbhg::op_param_t x;
  x.name = "x";
  x.is_text = false;
  x.value = 5.5;
  dbhg::op_param_t c;
  c.name = "color";
  c.is_text = true;
  c.text = "yellow";
  t.params = {x, c};
  t.param_count = 2;
  m.tasks = {t};
  m.task_count = 1;
  m.state = {"carrying"};
  m.state_count = 1;
  return m;
}

TEST_CASE("DBHG_OP reads into an Op, bad names refused", "[executive_msg]") {
  Op op;
  OpCommand command{};
  std::string error;
  REQUIRE(FromMessage(Deliver(), &op, &command, &error));
  CHECK(command == OpCommand::kEnqueue);
  CHECK(op.op_id == 42);
  CHECK(op.name == "Deliver");
  CHECK(op.policy == PowerPolicy::kLenient);
  REQUIRE(op.allowed.has_value());
  CHECK(op.allowed->size() == 3);
  CHECK(op.allowed->count(core::DataSource::kSonar) == 1);
  REQUIRE(op.tasks.size() == 1);
  CHECK(op.tasks[0].params.at("x").number == Approx(5.5));
  CHECK(op.tasks[0].params.at("color").is_text);
  CHECK(op.tasks[0].params.at("color").text == "yellow");
  CHECK(op.state.count("carrying") == 1);

  dbhg::op_t all = Deliver();
  all.allowed_data.clear();
  all.allowed_count = 0;
  REQUIRE(FromMessage(all, &op, &command, &error));
  CHECK_FALSE(op.allowed.has_value());  // no list: every data source allowed

  dbhg::op_t bad = Deliver();
  bad.allowed_data[2] = "lidar";
  CHECK_FALSE(FromMessage(bad, &op, &command, &error));
  CHECK(error.find("lidar") != std::string::npos);
  CHECK(error.find("valid:") != std::string::npos);

  bad = Deliver();
  bad.tasks.clear();
  bad.task_count = 0;
  CHECK_FALSE(FromMessage(bad, &op, &command, &error));
  bad.command = dbhg::op_t::COMMAND_RESET;
  CHECK(FromMessage(bad, &op, &command, &error));  // a reset may clear the queue only
  CHECK(command == OpCommand::kReset);

  bad = Deliver();
  bad.tasks[0].goal = "";
  CHECK_FALSE(FromMessage(bad, &op, &command, &error));
}

TEST_CASE("P2AT_POWER and UBF_STATUS read, P2AT_DEVICE_CMD filled", "[executive_msg]") {
  dbhg::power_t p{};
  p.charge_pct = 14.0;
  p.last_request_id = 17;
  p.count = 3;
  p.device[0] = dbhg::device_t::LASER;
  p.state[0] = dbhg::device_t::STATE_FAILED;
  p.device[1] = dbhg::device_t::SONAR;
  p.state[1] = dbhg::device_t::STATE_PUBLISHING;
  p.device[2] = dbhg::device_t::CAMERA;
  p.state[2] = dbhg::device_t::STATE_ON;
  const PowerReport r = FromMessage(p);
  CHECK(r.charge_pct == Approx(14.0));
  CHECK(r.last_request_id == 17);
  CHECK(r.state[static_cast<int>(Device::kLaser)] == DeviceState::kFailed);
  CHECK(r.state[static_cast<int>(Device::kSonar)] == DeviceState::kPublishing);
  CHECK(r.state[static_cast<int>(Device::kCamera)] == DeviceState::kOn);
  CHECK(r.state[static_cast<int>(Device::kGripper)] == DeviceState::kUnknown);

  dbhg::ubf_status_t s{};
  s.hierarchy_id = 5;
  s.condition_count = 2;
  s.condition_value = {dbhg::ubf_status_t::COND_TRUE, dbhg::ubf_status_t::COND_UNKNOWN};
  s.last_rejected_id = 4;
  s.reject_reason = dbhg::ubf_status_t::REJECT_UNKNOWN_PREDICATE;
  bus::SetName(s.reject_detail, "no predicate 'x'");
  const ControllerStatus c = FromMessage(s);
  CHECK(c.hierarchy_id == 5);
  CHECK(c.condition_values == std::vector<std::int8_t>{kCondTrue, kCondUnknown});
  CHECK(c.last_rejected_id == 4);
  CHECK(c.reject_reason == dbhg::ubf_status_t::REJECT_UNKNOWN_PREDICATE);
  CHECK(c.reject_detail == "no predicate 'x'");

  DeviceCommand command;
  command.request_id = 99;
  command.switches = {{Device::kLaser, true}, {Device::kCamera, false}};
  dbhg::device_cmd_t m;
  ToMessage(command, 1, 2, &m);
  CHECK(bus::Check(m) == nullptr);
  CHECK(m.request_id == 99);
  CHECK(m.count == 2);
  CHECK(m.device[0] == dbhg::device_t::LASER);
  CHECK(m.on[0]);
  CHECK(m.device[1] == dbhg::device_t::CAMERA);
  CHECK_FALSE(m.on[1]);
}

}  // namespace
}  // namespace dbhg::sequencer

namespace dbhg::sequencer {
namespace {

TEST_CASE("the live clock counts sim time in lockstep and wall time otherwise", "[executive_msg]") {
  RobotClock clock;
  CHECK(clock.Now(1'000) == 0);
  CHECK(clock.Now(501'000) == 500'000);  // real time: the monotonic clock
  CHECK(clock.stamp() == 0);
  // Lockstep: the first stamp anchors, later stamps advance; wall time does not count.
  clock.OnStamp(10'000'000, true, 600'000);
  CHECK(clock.Now(600'000) == 599'000);
  CHECK(clock.lockstep());
  clock.OnStamp(10'100'000, true, 610'000);
  CHECK(clock.Now(5'000'000) == 699'000);
  CHECK(clock.stamp() == 10'100'000);
  // P2AT_POWER of the same frame and a reordered older stamp change nothing.
  clock.OnStamp(10'100'000, std::nullopt, 5'000'000);
  clock.OnStamp(10'050'000, std::nullopt, 5'000'000);
  CHECK(clock.Now(5'000'000) == 699'000);
  // A simulator restart (time back to 0) re-anchors without going back.
  clock.OnStamp(0, true, 5'100'000);
  CHECK(clock.Now(5'100'000) == 699'000);
  clock.OnStamp(100'000, true, 5'100'000);
  CHECK(clock.Now(5'200'000) == 799'000);
  // Back to real time: wall time counts again.
  clock.OnStamp(1'700'000'000'000'000, false, 6'000'000);
  CHECK(clock.Now(6'250'000) == 1'049'000);
  CHECK(clock.stamp() == 1'700'000'000'000'000);
}

}  // namespace
}  // namespace dbhg::sequencer
