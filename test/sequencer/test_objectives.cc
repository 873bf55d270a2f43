// objectives/: the plan format the deliberator and the sequencer share: each name and value
// once, an OP read from a file and carried by DBHG_OP arriving as it left.

#include <catch2/catch.hpp>

#include <string>

#include "objectives/objectives.h"
#include "objectives/plan_file.h"
#include "objectives/plan_msg.h"

namespace {

namespace obj = dbhg::objectives;

TEST_CASE("objectives: policy names parse back, unknown ones are refused", "[objectives]") {
  for (auto p : {obj::PowerPolicy::kNone, obj::PowerPolicy::kStrict, obj::PowerPolicy::kLenient}) {
    CHECK(obj::ParsePolicy(obj::PolicyName(p)) == p);
  }
  CHECK_FALSE(obj::ParsePolicy("predictive").has_value());
  CHECK(std::string(obj::PolicyName(static_cast<obj::PowerPolicy>(9))) == "unknown");
}

TEST_CASE("objectives: item and executive states are named as their LCM constants",
          "[objectives]") {
  CHECK(std::string(obj::ItemStatusName(obj::ItemStatus::kPlanFailed)) == "PLAN_FAILED");
  CHECK(std::string(obj::ItemStatusName(obj::ItemStatus::kCancelled)) == "CANCELLED");
  CHECK(std::string(obj::ItemStatusName(static_cast<obj::ItemStatus>(-1))) == "UNKNOWN");
  CHECK(std::string(obj::ExecStateName(obj::ExecState::kSwitchingOn)) == "SWITCHING_ON");
  CHECK(std::string(obj::ExecStateName(obj::ExecState::kAllStop)) == "ALL_STOP");
}

TEST_CASE("objectives: an OP crosses DBHG_OP and comes back as it was", "[objectives]") {
  const auto ops = obj::LoadOpsFromString(R"(ops:
  - name: Deliver
    state: [not-carrying, carrying]
    policy: lenient
    allowed: [sonar, position]
    tasks:
      - {goal: AVOID_OBSTACLE_TARGET, seq: 1, rank: 2, maintain: true}
      - {goal: GOTO_XYT, seq: 2, rank: 1, params: {y: -5.5, x: 5.5, theta: 0.0, mode: fast}}
)",
                                          "deliver.yaml");
  REQUIRE(ops.size() == 1);
  obj::Op sent = ops[0];
  sent.op_id = 42;
  dbhg::op_t msg;
  obj::ToMessage(sent, obj::OpCommand::kReset, 1'000'000, 7, &msg);
  CHECK(msg.header.utime == 1'000'000);
  CHECK(msg.header.seq == 7);
  CHECK(msg.command == dbhg::op_t::COMMAND_RESET);
  CHECK(msg.policy == dbhg::op_t::POLICY_LENIENT);
  CHECK(msg.allowed_count == 2);
  REQUIRE(msg.task_count == 2);
  REQUIRE(msg.tasks[1].param_count == 4);
  CHECK(msg.tasks[1].params[0].name == "mode");  // name order: the model's map
  CHECK(msg.tasks[1].params[0].is_text);

  obj::Op received;
  obj::OpCommand command = obj::OpCommand::kEnqueue;
  std::string error;
  REQUIRE(obj::FromMessage(msg, &received, &command, &error));
  CHECK(command == obj::OpCommand::kReset);
  CHECK(received.op_id == 42);
  CHECK(received.name == "Deliver");
  CHECK(received.state == sent.state);
  CHECK(received.policy == obj::PowerPolicy::kLenient);
  REQUIRE(received.allowed.has_value());
  CHECK(*received.allowed == *sent.allowed);
  REQUIRE(received.tasks.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const obj::Task& a = sent.tasks[i];
    const obj::Task& b = received.tasks[i];
    CHECK(a.goal == b.goal);
    CHECK(a.seq == b.seq);
    CHECK(a.rank == b.rank);
    CHECK(a.maintain == b.maintain);
    REQUIRE(a.params.size() == b.params.size());
    for (const auto& [name, value] : a.params) {
      const auto it = b.params.find(name);
      REQUIRE(it != b.params.end());
      CHECK(it->second.is_text == value.is_text);
      CHECK(it->second.number == value.number);
      CHECK(it->second.text == value.text);
    }
  }
}

TEST_CASE("objectives: DBHG_OP values outside the enumerations are refused", "[objectives]") {
  dbhg::op_t msg;
  obj::Op op;
  op.name = "Drop";
  op.tasks.push_back(obj::Task{"RELEASE_OBJECT", 1, 1, false, {}});
  obj::ToMessage(op, obj::OpCommand::kEnqueue, 0, 0, &msg);
  obj::Op out;
  obj::OpCommand command = obj::OpCommand::kEnqueue;
  std::string error;
  CHECK(msg.allowed_count == 0);  // unset: every data source allowed
  REQUIRE(obj::FromMessage(msg, &out, &command, &error));
  CHECK_FALSE(out.allowed.has_value());
  msg.policy = 3;
  CHECK_FALSE(obj::FromMessage(msg, &out, &command, &error));
  CHECK(error.find("policy 3") != std::string::npos);
  msg.policy = 0;
  msg.command = 2;
  CHECK_FALSE(obj::FromMessage(msg, &out, &command, &error));
  CHECK(error.find("command 2") != std::string::npos);

  CHECK(obj::ItemStatusFromWire(dbhg::dbhg_item_t::PLAN_FAILED) == obj::ItemStatus::kPlanFailed);
  CHECK(obj::ItemStatusFromWire(obj::ToWire(obj::ItemStatus::kCancelled)) ==
        obj::ItemStatus::kCancelled);
  CHECK_FALSE(obj::ItemStatusFromWire(8).has_value());
  CHECK_FALSE(obj::ItemStatusFromWire(-1).has_value());
  CHECK(obj::ExecStateFromWire(dbhg::dbhg_status_t::EXEC_ALL_STOP) == obj::ExecState::kAllStop);
  CHECK_FALSE(obj::ExecStateFromWire(5).has_value());
}

}  // namespace
