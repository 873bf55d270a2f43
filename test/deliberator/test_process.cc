// dbhg_deliberator as a process. [bus]: over real LCM inside tools/netns-run, against a small
// scripted fake sequencer (this test process) that answers DBHG_OP with DBHG_STATUS and plays the
// battery on P2AT_POWER at 100x real time. [cli]: the command line, no bus.

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/process.h"
#include "core/vocabulary.h"
#include "lcmtypes/bus/bus.h"

extern char** environ;

namespace dbhg {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

// A deliberator as a child process (common/process.h): stdout in `out_path`, stderr in
// `out_path`.err; stopped and reaped when it goes out of scope.
process::Spec ChildSpec(std::vector<std::string> args, const std::string& out_path) {
  process::Spec spec;
  spec.argv = std::move(args);
  spec.stdout_path = out_path;
  spec.log_path = out_path + ".err";
  return spec;
}
std::string Out(const process::Child& child) { return ReadFile(child.spec().stdout_path); }
std::string Err(const process::Child& child) { return ReadFile(child.log_path()); }

std::string TempPath(const std::string& name) {
  return "/tmp/dbhg_deliberator_test_" + std::to_string(getpid()) + "_" + name;
}

// The fake sequencer: every accepted OP becomes an item that runs for two status rounds and then
// ends as `script` says. Statuses go out every 20 ms of wall time, each 2 s of sim time later.
class FakeSequencer {
 public:
  enum class Verdict : std::uint8_t { kComplete, kFail, kStuck };
  using Script = std::function<Verdict(const op_t& op, int index)>;

  explicit FakeSequencer(Script script)
      : bus_(bus::Bus::Open(bus::kDefaultLcmUrl, &error_)), script_(std::move(script)) {
    REQUIRE(bus_ != nullptr);
    status_pub_ =
        std::make_unique<bus::Publisher<dbhg_status_t>>(bus_.get(), bus::kChannelDbhgStatus, 8192);
    power_pub_ = std::make_unique<bus::Publisher<power_t>>(bus_.get(), bus::kChannelPower);
    op_sub_ = std::make_unique<bus::Subscriber<op_t>>(bus_.get(), bus::kChannelOp,
                                                      [this](const op_t& op) { OnOp(op); });
    for (auto n : core::kDataSourceNames) available_.emplace_back(n);
  }

  // Runs until `child` exits or `timeout_s` of wall time passes.
  void Serve(process::Child* child, double timeout_s) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    auto next = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < deadline && child->Running()) {
      bus_->Handle(5);
      const auto now = std::chrono::steady_clock::now();
      if (now >= next) {
        // From now, not from the last deadline: after a stall of this process (a loaded
        // machine) no burst of statuses races the fake clock past the deliberator's timeouts
        // before its OP has even been read.
        next = now + std::chrono::milliseconds(20);
        Publish();
      }
    }
    bus_->Drain();
  }

  std::vector<op_t> ops;  ///< distinct op_ids, in arrival order
  int copies = 0;         ///< every DBHG_OP datagram, duplicates included

 private:
  struct Item {
    int index;  // position in `ops`
    int rounds = 0;
    std::int8_t status = dbhg_item_t::QUEUED;
  };

  void OnOp(const op_t& op) {
    ++copies;
    for (const auto& seen : ops) {
      if (seen.op_id == op.op_id) return;  // a resend of an OP already taken
    }
    ops.push_back(op);
    if (op.command == op_t::COMMAND_RESET) items_.clear();
    if (op.task_count > 0) items_.push_back(Item{static_cast<int>(ops.size()) - 1});
  }

  void Publish() {
    time_us_ += 2'000'000;
    charge_pct_ -= 0.05;
    power_t p{};
    p.header.utime = time_us_;
    p.charge_pct = charge_pct_;
    p.capacity_wh = 2.8;
    p.energy_wh = 2.8 * charge_pct_ / 100.0;
    p.count = 8;
    for (std::int8_t d = 0; d < 8; ++d) {
      p.device[d] = d;
      p.state[d] = device_t::STATE_PUBLISHING;
    }
    power_pub_->Publish(p);

    dbhg_status_t s{};
    s.header.utime = time_us_;
    s.executive_state = dbhg_status_t::EXEC_IDLE;
    s.current_op_id = -1;
    s.last_completed_op_id = last_completed_;
    s.last_failed_op_id = last_failed_;
    s.charge_pct = charge_pct_;
    // As the real sequencer does: the data available under the current OP's allowed set.
    s.available_data = items_.empty()
                           ? available_
                           : ops[static_cast<std::size_t>(items_.back().index)].allowed_data;
    std::sort(s.available_data.begin(), s.available_data.end());
    s.available_count = static_cast<std::int16_t>(s.available_data.size());
    for (auto& item : items_) {
      const op_t& op = ops[static_cast<std::size_t>(item.index)];
      if (item.status != dbhg_item_t::COMPLETE && item.status != dbhg_item_t::FAILED) {
        ++item.rounds;
        if (item.rounds < 3) {
          item.status = dbhg_item_t::RUNNING;
        } else {
          switch (script_(op, item.index)) {
            case Verdict::kComplete:
              item.status = dbhg_item_t::COMPLETE;
              last_completed_ = op.op_id;
              break;
            case Verdict::kFail:
              item.status = dbhg_item_t::FAILED;
              last_failed_ = op.op_id;
              break;
            case Verdict::kStuck:
              item.status = dbhg_item_t::RUNNING;
              break;
          }
        }
      }
      dbhg_item_t it{};
      it.op_id = op.op_id;
      it.name = op.name;
      it.status = item.status;
      it.hierarchy_id = 5000 + item.index;
      it.arbiter = "utility_fusion";
      it.behaviors = {"Fake" + std::to_string(item.index)};
      it.behavior_count = 1;
      if (item.status == dbhg_item_t::FAILED) {
        it.explanation = {"GRAB_OBJECT: no viable achiever (fake)"};
        it.explanation_count = 1;
        s.executive_state = dbhg_status_t::EXEC_ALL_STOP;
      } else if (item.status == dbhg_item_t::RUNNING) {
        s.executive_state = dbhg_status_t::EXEC_RUNNING;
        s.current_op_id = op.op_id;
      }
      s.items.push_back(it);
    }
    s.last_completed_op_id = last_completed_;
    s.last_failed_op_id = last_failed_;
    s.item_count = static_cast<std::int16_t>(s.items.size());
    status_pub_->Publish(s);
  }

  std::string error_;
  std::unique_ptr<bus::Bus> bus_;
  Script script_;
  std::unique_ptr<bus::Publisher<dbhg_status_t>> status_pub_;
  std::unique_ptr<bus::Publisher<power_t>> power_pub_;
  std::unique_ptr<bus::Subscriber<op_t>> op_sub_;
  std::vector<Item> items_;
  std::vector<std::string> available_;
  std::int64_t time_us_ = 0;
  double charge_pct_ = 100.0;
  std::int64_t last_completed_ = 0;
  std::int64_t last_failed_ = 0;
};

bool AllowsLaser(const op_t& op) {
  for (const auto& d : op.allowed_data) {
    if (d == "laser") return true;
  }
  return false;
}

std::vector<std::string> Names(const std::vector<op_t>& ops) {
  std::vector<std::string> names;
  for (const auto& op : ops) names.push_back(op.task_count == 0 ? "clear" : op.name);
  return names;
}

std::vector<std::string> DeliberatorArgs(const std::string& strategy, const std::string& summary) {
  return {DBHG_DELIBERATOR_EXE, "--plan", DBHG_COLLECT_PLAN, "--strategy", strategy,
          "--json-summary",     summary,  "--max-wall-s",    "60"};
}

TEST_CASE("bus: predictive collection decides again after a FAILED and completes", "[bus]") {
  const std::string summary = TempPath("predictive.json");
  std::remove(summary.c_str());
  // The second target's Find/Get fails whenever the laser is allowed (index 3 is its first OP).
  FakeSequencer seq([](const op_t& op, int index) {
    return index >= 3 && op.name == "Find/Get" && AllowsLaser(op)
               ? FakeSequencer::Verdict::kFail
               : FakeSequencer::Verdict::kComplete;
  });
  process::Child child(
      ChildSpec(DeliberatorArgs("predictive", summary), TempPath("predictive.out")));
  seq.Serve(&child, 30.0);
  const int code = child.Wait(5.0);
  INFO(Out(child) << Err(child));
  CHECK(code == 0);

  REQUIRE(Names(seq.ops) == std::vector<std::string>{"Find/Get", "Deliver", "Drop", "Find/Get",
                                                     "Find/Get", "Deliver", "Drop"});
  CHECK(seq.ops[0].command == op_t::COMMAND_RESET);
  CHECK(seq.ops[1].command == op_t::COMMAND_ENQUEUE);
  // The paper's predictive plan: sonar for the first target, laser for the second...
  for (int i = 0; i < 3; ++i) CHECK_FALSE(AllowsLaser(seq.ops[static_cast<std::size_t>(i)]));
  CHECK(AllowsLaser(seq.ops[3]));
  // ...and after the FAILED, with the resources unchanged, a new decision (sonar), not a resend.
  CHECK_FALSE(AllowsLaser(seq.ops[4]));
  CHECK(seq.ops[4].op_id != seq.ops[3].op_id);
  CHECK(seq.ops[4].command == op_t::COMMAND_RESET);
  for (const auto& op : seq.ops) CHECK(op.policy == op_t::POLICY_NONE);
  // Table 5's parameters travel with the OP.
  REQUIRE(seq.ops[1].task_count == 2);
  CHECK(seq.ops[1].tasks[1].goal == "GOTO_XYT");
  // (in name order: lead_m, theta, x, y; lead_m places the held target, docs/BEHAVIORS.md)
  REQUIRE(seq.ops[1].tasks[1].param_count == 4);
  CHECK(seq.ops[1].tasks[1].params[0].name == "lead_m");
  CHECK(seq.ops[1].tasks[1].params[2].name == "x");
  CHECK(seq.ops[1].tasks[1].params[2].value == Approx(5.5));

  const std::string out = Out(child);
  CHECK(Count(out, "event=send ") == 7);
  CHECK(Count(out, "event=complete ") == 6);
  CHECK(Count(out, "event=failed ") == 1);
  CHECK(Count(out, "event=mission_complete") == 1);
  const auto json = nlohmann::json::parse(ReadFile(summary));
  std::remove(summary.c_str());
  CHECK(json.at("result") == "complete");
  int complete = 0;
  std::vector<nlohmann::json> failed;
  for (const auto& op : json.at("ops")) {
    if (op.at("outcome") == "complete") ++complete;
    if (op.at("outcome") == "failed") failed.push_back(op);
  }
  CHECK(complete == 6);
  REQUIRE(failed.size() == 1);
  CHECK(failed[0].at("explanation") ==
        nlohmann::json::array({"GRAB_OBJECT: no viable achiever (fake)"}));
  CHECK(json.at("mdp").at("converged") == true);
}

TEST_CASE("bus: strict gets stuck at the second target and reports the mission failed", "[bus]") {
  const std::string summary = TempPath("strict.json");
  std::remove(summary.c_str());
  FakeSequencer seq([](const op_t& op, int index) {
    return index >= 3 && op.name == "Find/Get" ? FakeSequencer::Verdict::kStuck
                                               : FakeSequencer::Verdict::kComplete;
  });
  process::Child child(ChildSpec(DeliberatorArgs("strict", summary), TempPath("strict.out")));
  seq.Serve(&child, 30.0);
  const int code = child.Wait(5.0);
  INFO(Out(child) << Err(child));
  CHECK(code == 1);
  // Never resent: the stuck OP is followed only by the RESET that clears the queue.
  REQUIRE(Names(seq.ops) ==
          std::vector<std::string>{"Find/Get", "Deliver", "Drop", "Find/Get", "clear"});
  CHECK(seq.ops[4].command == op_t::COMMAND_RESET);
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(seq.ops[i].policy == op_t::POLICY_STRICT);
    CHECK_FALSE(AllowsLaser(seq.ops[i]));
  }
  const auto json = nlohmann::json::parse(ReadFile(summary));
  std::remove(summary.c_str());
  CHECK(json.at("result") == "failed");
  const auto& ops = json.at("ops");
  CHECK(std::count_if(ops.begin(), ops.end(),
                      [](const nlohmann::json& op) { return op.at("outcome") == "timeout"; }) == 1);
  CHECK(json.at("targets_completed") == 1);
  CHECK_THAT(Out(child), Catch::Contains("event=mission_failed"));
}

TEST_CASE("bus: with no sequencer the deliberator gives up by itself", "[bus]") {
  const std::string summary = TempPath("alone.json");
  process::Child child(ChildSpec({DBHG_DELIBERATOR_EXE, "--plan", DBHG_COLLECT_PLAN, "--strategy",
                                  "none", "--json-summary", summary},
                                 TempPath("alone.out")));
  const int code = child.Wait(20.0);
  CHECK(code == 1);
  CHECK_THAT(ReadFile(summary), Catch::Contains("no DBHG_STATUS"));
  std::remove(summary.c_str());
}

TEST_CASE("cli: --help, bad input and the offline policy", "[cli]") {
  {
    process::Child child(ChildSpec({DBHG_DELIBERATOR_EXE, "--help"}, TempPath("help.out")));
    CHECK(child.Wait(10.0) == 0);
    CHECK_THAT(Out(child), Catch::Contains("--strategy") && Catch::Contains("--json-summary"));
  }
  {
    process::Child child(
        ChildSpec({DBHG_DELIBERATOR_EXE, "--plan", DBHG_COLLECT_PLAN, "--strategy", "greedy"},
                  TempPath("bad.out")));
    CHECK(child.Wait(10.0) == 2);
    CHECK_THAT(Err(child), Catch::Contains("greedy") && Catch::Contains("predictive"));
  }
  {
    process::Child child(
        ChildSpec({DBHG_DELIBERATOR_EXE, "--plan", "/nonexistent.yaml", "--strategy", "none"},
                  TempPath("missing.out")));
    CHECK(child.Wait(10.0) == 2);
    CHECK_THAT(Err(child), Catch::Contains("/nonexistent.yaml"));
  }
  {
    process::Child child(
        ChildSpec({DBHG_DELIBERATOR_EXE, "--plan", DBHG_COLLECT_PLAN, "--print-policy", "--json"},
                  TempPath("policy.out")));
    CHECK(child.Wait(10.0) == 0);
    const auto policy = nlohmann::ordered_json::parse(Out(child));
    CHECK(policy.begin().key() == "capacity_wh");
    CHECK(policy.at("converged") == true);
    const auto& runs = policy.at("policy");
    REQUIRE(!runs.empty());
    CHECK(runs[0].at("target") == "first");
    CHECK(runs[0].at("attempt") == 1);
    CHECK(runs[0].at("charge_from_pct").is_number());
    CHECK(runs[0].at("choice").is_string());
  }
}

}  // namespace
}  // namespace dbhg
