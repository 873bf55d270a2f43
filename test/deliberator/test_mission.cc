// Strategies and the mission state machine against a scripted sequencer, with no bus: OPs go out
// in order and one at a time, a FAILED with unchanged resources makes the strategy decide again
// (never the same OP blindly), a stuck OP times out, and a mission with nothing left to decide
// fails and clears the sequencer's queue.

#include <catch2/catch.hpp>

#include <algorithm>
#include <functional>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "tools/deliberator/mission.h"
#include "tools/deliberator/progress.h"
#include "tools/deliberator/report.h"
#include "tools/deliberator/strategy.h"

namespace dbhg::deliberator {
namespace {

bool Allows(const OpMessage& m, core::DataSource d) {
  return std::find(m.allowed.begin(), m.allowed.end(), d) != m.allowed.end();
}

std::vector<std::string> AllData() {
  std::vector<std::string> v;
  for (auto n : core::kDataSourceNames) v.emplace_back(n);
  std::sort(v.begin(), v.end());
  return v;
}

// A sequencer reduced to what the deliberator sees: it takes each OP, reports it, and ends it as
// `decide` says (complete, fail, or keep running), one status per Tick of 1 s of sim time.
class ScriptedSequencer {
 public:
  enum class Verdict : std::uint8_t { kComplete, kFail, kRun, kIgnore };
  using Decide = std::function<Verdict(const OpMessage&)>;

  explicit ScriptedSequencer(Decide decide) : decide_(std::move(decide)) {}

  void Receive(const std::vector<OpMessage>& messages) {
    for (const auto& m : messages) {
      received.push_back(m);
      if (m.command == OpMessage::Command::kReset) items_.clear();
      if (m.op.tasks.empty()) continue;
      if (decide_(m) == Verdict::kIgnore) continue;  // as if the datagram were lost
      items_.push_back(Item{m, 0});
    }
  }

  StatusView Status() {
    StatusView s;
    s.time_s = time_s;
    s.last_completed_op_id = last_completed_;
    s.last_failed_op_id = last_failed_;
    for (auto& item : items_) {
      ItemView v;
      v.op_id = item.msg.op_id;
      v.hierarchy_id = 1000 + item.msg.op_id;
      v.behaviors = {"B_" + item.msg.op.name};
      const Verdict verdict = decide_(item.msg);
      ++item.ticks;
      if (item.ticks < 2) {
        v.status = ItemStatus::kRunning;
      } else if (verdict == Verdict::kComplete) {
        v.status = ItemStatus::kComplete;
        last_completed_ = item.msg.op_id;
      } else if (verdict == Verdict::kFail) {
        v.status = ItemStatus::kFailed;
        v.explanation = {"GOAL has no viable achiever"};
        last_failed_ = item.msg.op_id;
        s.executive_state = ExecutiveState::kAllStop;
      } else {
        v.status = ItemStatus::kRunning;
      }
      s.items.push_back(v);
    }
    s.last_completed_op_id = last_completed_;
    s.last_failed_op_id = last_failed_;
    s.available = available;
    return s;
  }

  /// A crash and restart: the new sequencer holds no OP and remembers nothing.
  void Restart() {
    items_.clear();
    last_completed_ = 0;
    last_failed_ = 0;
  }

  std::vector<OpMessage> received;
  std::vector<std::string> available = AllData();
  double time_s = 0.0;
  double charge_pct = 100.0;

 private:
  struct Item {
    OpMessage msg;
    int ticks;
  };
  Decide decide_;
  std::vector<Item> items_;
  std::int64_t last_completed_ = 0;
  std::int64_t last_failed_ = 0;
};

// Runs the mission against the sequencer: each round is 0.1 s of wall time and 1 s of sim time;
// the battery loses `drain_pct_per_s` of charge per sim second.
void RunMission(Mission* mission, ScriptedSequencer* seq, int rounds,
                double drain_pct_per_s = 0.1) {
  double wall = 0.0;
  for (int i = 0; i < rounds && !mission->done(); ++i) {
    wall += 0.1;
    seq->time_s += 1.0;
    seq->charge_pct -= drain_pct_per_s;
    mission->OnPower(PowerView{seq->time_s, seq->charge_pct, 2.8, false, {}}, wall);
    mission->OnStatus(seq->Status(), wall);
    seq->Receive(mission->Step(wall));
  }
}

Plan CollectPlan() { return LoadPlan(DBHG_COLLECT_PLAN); }

std::vector<std::string> Names(const std::vector<OpMessage>& msgs) {
  std::vector<std::string> names;
  for (const auto& m : msgs) names.push_back(m.op.tasks.empty() ? "clear" : m.op.name);
  return names;
}

TEST_CASE("fixed strategies send their policy and allowed data", "[strategy]") {
  const Plan plan = CollectPlan();
  DecisionContext ctx;
  auto strict = MakeStrategy(StrategyKind::kStrict, plan);
  Decision d = strict->Decide(ctx);
  REQUIRE(d.status == Decision::Status::kSend);
  CHECK(d.option.policy == PowerPolicy::kStrict);
  CHECK(std::find(d.option.allowed.begin(), d.option.allowed.end(), core::DataSource::kLaser) ==
        d.option.allowed.end());
  auto lenient = MakeStrategy(StrategyKind::kLenient, plan);
  CHECK(lenient->Decide(ctx).option.policy == PowerPolicy::kLenient);
  CHECK_FALSE(lenient->NeedsCharge());
  ctx.excluded = {"strict"};
  d = strict->Decide(ctx);
  CHECK(d.status == Decision::Status::kGiveUp);
  CHECK_THAT(d.reason, Catch::Contains("one option"));
}

TEST_CASE("the predictive strategy follows the MDP and needs the charge", "[strategy]") {
  const Plan plan = CollectPlan();
  auto predictive = MakeStrategy(StrategyKind::kPredictive, plan);
  REQUIRE(predictive->mdp() != nullptr);  // the plan gives a capacity
  DecisionContext ctx;
  CHECK(predictive->Decide(ctx).status == Decision::Status::kGiveUp);  // charge unknown
  ctx.charge_known = true;
  ctx.charge_pct = 100.0;
  Decision d = predictive->Decide(ctx);
  REQUIRE(d.status == Decision::Status::kSend);
  CHECK(d.option.name == "sonar");
  CHECK(d.q.size() == 2);
  ctx.target = 1;
  ctx.charge_pct = 60.0;
  CHECK(predictive->Decide(ctx).option.name == "laser");
  ctx.excluded = {"laser"};
  CHECK(predictive->Decide(ctx).option.name == "sonar");
  ctx.excluded = {"laser", "sonar"};
  CHECK(predictive->Decide(ctx).status == Decision::Status::kGiveUp);
  // A new capacity re-solves the MDP.
  predictive->SetCapacity(259.2);
  CHECK(predictive->mdp()->capacity_wh() == Approx(259.2));
}

TEST_CASE("OPs go out in order, one at a time, each after the previous completes", "[mission]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kPredictive, plan);
  Mission mission(plan, strategy.get(), 100, 0.0);
  ScriptedSequencer seq([](const OpMessage&) { return ScriptedSequencer::Verdict::kComplete; });

  // The predictive strategy sends nothing before it knows the charge.
  seq.Receive(mission.Step(0.05));
  CHECK(seq.received.empty());

  RunMission(&mission, &seq, 200);
  REQUIRE(mission.phase() == Mission::Phase::kComplete);
  CHECK(Names(seq.received) ==
        std::vector<std::string>{"Find/Get", "Deliver", "Drop", "Find/Get", "Deliver", "Drop"});
  CHECK(seq.received[0].command == OpMessage::Command::kReset);
  for (std::size_t i = 1; i < seq.received.size(); ++i) {
    CHECK(seq.received[i].command == OpMessage::Command::kEnqueue);
    CHECK(seq.received[i].op_id == seq.received[i - 1].op_id + 1);
  }
  // The paper's predictive plan: sonar for the first target, laser for the second.
  for (int i = 0; i < 3; ++i)
    CHECK_FALSE(Allows(seq.received[static_cast<std::size_t>(i)], core::DataSource::kLaser));
  for (int i = 3; i < 6; ++i)
    CHECK(Allows(seq.received[static_cast<std::size_t>(i)], core::DataSource::kLaser));
  CHECK(mission.targets_completed() == 2);
  // Each OP was sent only once its predecessor completed.
  const auto& recs = mission.records();
  REQUIRE(recs.size() == 6);
  for (std::size_t i = 1; i < recs.size(); ++i) {
    CHECK(recs[i - 1].outcome == Outcome::kComplete);
    CHECK(recs[i].sent_time_s >= recs[i - 1].end_time_s);
  }
  const auto json = nlohmann::ordered_json::parse(SummaryJson(mission));
  CHECK(json.begin().key() == "strategy");
  CHECK(json.at("result") == "complete");
  CHECK(json.at("targets_completed") == 2);
  const auto& ops = json.at("ops");
  REQUIRE(ops.size() == 6);
  CHECK(ops.back().at("op_id") == 105);
  // The summary's allowed data is what was sent: sonar for the first target, laser for the second.
  for (std::size_t i = 0; i < ops.size(); ++i) {
    INFO("op " << i);
    CHECK(ops[i].at("outcome") == "complete");
    CHECK(ops[i].at("duration_s").is_number());
    const auto data = ops[i].at("allowed_data").get<std::vector<std::string>>();
    CHECK((std::find(data.begin(), data.end(), "laser") != data.end()) == (i >= 3));
    CHECK(std::find(data.begin(), data.end(), "sonar") != data.end());
  }
  const auto second = ops[3].at("allowed_data").get<std::vector<std::string>>();
  REQUIRE(second.size() >= 4);
  CHECK(std::vector<std::string>(second.begin(), second.begin() + 4) ==
        std::vector<std::string>{"position", "odometry", "sonar", "laser"});
}

TEST_CASE("a FAILED OP with unchanged resources is decided again, not resent", "[mission]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kPredictive, plan);
  Mission mission(plan, strategy.get(), 1, 0.0);
  // Find/Get of the second target fails whenever the laser is allowed.
  ScriptedSequencer seq([](const OpMessage& m) {
    const bool second = m.op_id >= 4;
    if (second && m.op.name == "Find/Get" && Allows(m, core::DataSource::kLaser)) {
      return ScriptedSequencer::Verdict::kFail;
    }
    return ScriptedSequencer::Verdict::kComplete;
  });
  RunMission(&mission, &seq, 300);
  REQUIRE(mission.phase() == Mission::Phase::kComplete);
  CHECK(Names(seq.received) == std::vector<std::string>{"Find/Get", "Deliver", "Drop", "Find/Get",
                                                        "Find/Get", "Deliver", "Drop"});
  const OpMessage& failed = seq.received[3];
  const OpMessage& again = seq.received[4];
  CHECK(Allows(failed, core::DataSource::kLaser));
  CHECK_FALSE(Allows(again, core::DataSource::kLaser));  // decided again: sonar
  CHECK(again.op_id != failed.op_id);
  CHECK(again.command == OpMessage::Command::kReset);
  // The rest of the target keeps the new decision.
  CHECK_FALSE(Allows(seq.received[5], core::DataSource::kLaser));
  REQUIRE(mission.decisions().size() == 3);
  CHECK(mission.decisions()[2].excluded == std::vector<std::string>{"laser"});
  CHECK(mission.records()[3].outcome == Outcome::kFailed);
  CHECK(mission.records()[3].explanation ==
        std::vector<std::string>{"GOAL has no viable achiever"});
}

TEST_CASE("when nothing is left to decide the mission fails and clears the queue", "[mission]") {
  const Plan plan = CollectPlan();
  SECTION("predictive: both options fail") {
    auto strategy = MakeStrategy(StrategyKind::kPredictive, plan);
    Mission mission(plan, strategy.get(), 1, 0.0);
    ScriptedSequencer seq([](const OpMessage& m) {
      return m.op.name == "Deliver" ? ScriptedSequencer::Verdict::kFail
                                    : ScriptedSequencer::Verdict::kComplete;
    });
    RunMission(&mission, &seq, 300);
    REQUIRE(mission.phase() == Mission::Phase::kFailed);
    CHECK(Names(seq.received) ==
          std::vector<std::string>{"Find/Get", "Deliver", "Deliver", "clear"});
    CHECK_FALSE(Allows(seq.received[1], core::DataSource::kLaser));  // sonar first
    CHECK(Allows(seq.received[2], core::DataSource::kLaser));        // then laser
    CHECK(seq.received[3].command == OpMessage::Command::kReset);
    CHECK_THAT(mission.reason(),
               Catch::Contains("nothing left to decide") && Catch::Contains("Deliver"));
  }
  SECTION("strict: a failed OP is not resent") {
    auto strategy = MakeStrategy(StrategyKind::kStrict, plan);
    Mission mission(plan, strategy.get(), 1, 0.0);
    ScriptedSequencer seq([](const OpMessage& m) {
      return m.op.name == "Find/Get" ? ScriptedSequencer::Verdict::kFail
                                     : ScriptedSequencer::Verdict::kComplete;
    });
    RunMission(&mission, &seq, 300);
    REQUIRE(mission.phase() == Mission::Phase::kFailed);
    CHECK(Names(seq.received) == std::vector<std::string>{"Find/Get", "clear"});
    CHECK_THAT(mission.reason(), Catch::Contains("one option"));
  }
}

TEST_CASE("a failed option may be tried again once the resources change", "[mission]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kPredictive, plan);
  Mission mission(plan, strategy.get(), 1, 0.0);
  const std::vector<std::string> before = AllData();
  std::vector<std::string> after = before;
  after.erase(std::find(after.begin(), after.end(), "bumpers"));  // a device fails meanwhile
  ScriptedSequencer* seq_ptr = nullptr;
  ScriptedSequencer seq([&](const OpMessage& m) {
    if (m.op_id < 4 || m.op.name != "Find/Get") return ScriptedSequencer::Verdict::kComplete;
    if (!Allows(m, core::DataSource::kLaser)) {
      seq_ptr->available = after;  // while the sonar attempt runs, the resources change
      return ScriptedSequencer::Verdict::kRun;  // and it gets stuck
    }
    return seq_ptr->available == before ? ScriptedSequencer::Verdict::kFail
                                        : ScriptedSequencer::Verdict::kComplete;
  });
  seq_ptr = &seq;
  RunMission(&mission, &seq, 1000, 0.0);
  REQUIRE(mission.phase() == Mission::Phase::kComplete);
  CHECK(Names(seq.received) == std::vector<std::string>{"Find/Get", "Deliver", "Drop", "Find/Get",
                                                        "Find/Get", "Find/Get", "Deliver", "Drop"});
  CHECK(Allows(seq.received[3], core::DataSource::kLaser));        // failed with `before`
  CHECK_FALSE(Allows(seq.received[4], core::DataSource::kLaser));  // decided again: sonar, stuck
  CHECK(Allows(seq.received[5], core::DataSource::kLaser));        // resources changed: laser again
  CHECK(mission.records()[4].outcome == Outcome::kTimeout);
  CHECK(mission.decisions().back().excluded.empty());
}

TEST_CASE("unchanged resources means the same failed devices, not the OP's allowed data",
          "[mission]") {
  // The real sequencer reports available_data filtered by the current OP's allowed set, so it
  // changes with every sensor choice. With device reports on P2AT_POWER, the resources are the
  // hardware's: two options that both FAILED with no device failing leave nothing to decide.
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kPredictive, plan);
  Mission mission(plan, strategy.get(), 1, 0.0);
  ScriptedSequencer seq([](const OpMessage& m) {
    return m.op.name == "Deliver" ? ScriptedSequencer::Verdict::kFail
                                  : ScriptedSequencer::Verdict::kComplete;
  });
  double wall = 0.0;
  std::vector<std::string> failed_devices;
  for (int i = 0; i < 300 && !mission.done(); ++i) {
    wall += 0.1;
    seq.time_s += 1.0;
    if (!seq.received.empty()) {
      seq.available.clear();
      for (auto d : seq.received.back().allowed) seq.available.emplace_back(core::Name(d));
      std::sort(seq.available.begin(), seq.available.end());
    }
    mission.OnPower(PowerView{seq.time_s, 90.0, 2.8, true, failed_devices}, wall);
    mission.OnStatus(seq.Status(), wall);
    seq.Receive(mission.Step(wall));
  }
  REQUIRE(mission.phase() == Mission::Phase::kFailed);
  CHECK(Names(seq.received) == std::vector<std::string>{"Find/Get", "Deliver", "Deliver", "clear"});
  CHECK_THAT(mission.reason(), Catch::Contains("nothing left to decide"));
}

TEST_CASE("a device failure counts as changed resources", "[mission]") {
  // Laser FAILED with every device working; while the sonar attempt is stuck the bumpers fail;
  // after the timeout the laser is no longer excluded (and the sequencer now plans it).
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kPredictive, plan);
  Mission mission(plan, strategy.get(), 1, 0.0);
  std::vector<std::string> failed_devices;
  ScriptedSequencer seq([&](const OpMessage& m) {
    if (m.op_id < 4 || m.op.name != "Find/Get") return ScriptedSequencer::Verdict::kComplete;
    if (!Allows(m, core::DataSource::kLaser)) {
      failed_devices = {"bumpers"};
      return ScriptedSequencer::Verdict::kRun;
    }
    return failed_devices.empty() ? ScriptedSequencer::Verdict::kFail
                                  : ScriptedSequencer::Verdict::kComplete;
  });
  double wall = 0.0;
  for (int i = 0; i < 1000 && !mission.done(); ++i) {
    wall += 0.1;
    seq.time_s += 1.0;
    const StatusView status = seq.Status();
    mission.OnPower(PowerView{seq.time_s, 90.0, 2.8, true, failed_devices}, wall);
    mission.OnStatus(status, wall);
    seq.Receive(mission.Step(wall));
  }
  REQUIRE(mission.phase() == Mission::Phase::kComplete);
  CHECK(Names(seq.received) == std::vector<std::string>{"Find/Get", "Deliver", "Drop", "Find/Get",
                                                        "Find/Get", "Find/Get", "Deliver", "Drop"});
  CHECK(Allows(seq.received[3], core::DataSource::kLaser));
  CHECK_FALSE(Allows(seq.received[4], core::DataSource::kLaser));
  CHECK(Allows(seq.received[5], core::DataSource::kLaser));
  CHECK(mission.decisions().back().excluded.empty());
}

TEST_CASE("a stuck OP times out in sim time", "[mission]") {
  const Plan plan = CollectPlan();
  ScriptedSequencer::Decide stuck_at_second_deliver = [](const OpMessage& m) {
    const bool second_target = m.op_id >= 4;
    return second_target && m.op.name == "Find/Get" && !Allows(m, core::DataSource::kLaser)
               ? ScriptedSequencer::Verdict::kRun
               : ScriptedSequencer::Verdict::kComplete;
  };
  SECTION("strict gets stuck at the second target and gives up") {
    auto strategy = MakeStrategy(StrategyKind::kStrict, plan);
    Mission mission(plan, strategy.get(), 1, 0.0);
    ScriptedSequencer seq(stuck_at_second_deliver);
    RunMission(&mission, &seq, 400, 0.0);
    REQUIRE(mission.phase() == Mission::Phase::kFailed);
    CHECK(Names(seq.received) ==
          std::vector<std::string>{"Find/Get", "Deliver", "Drop", "Find/Get", "clear"});
    CHECK(mission.records()[3].outcome == Outcome::kTimeout);
    const double waited = mission.records()[3].end_time_s - mission.records()[3].sent_time_s;
    // The plan's Find/Get timeout, in sim time (a little over it: the mission sees it at a tick).
    const double timeout = plan.ops[0].timeout_s;
    CHECK(waited > timeout);
    CHECK(waited < timeout + 3.0);
    CHECK(mission.targets_completed() == 1);
  }
  SECTION("predictive retries as its model says, up to max_attempts") {
    // With the laser always failing at the second target, the MDP's retries are the sonar
    // after the laser is excluded; a sonar that never completes times out, and the third failure
    // ends the mission.
    auto strategy = MakeStrategy(StrategyKind::kPredictive, plan);
    Mission mission(plan, strategy.get(), 1, 0.0);
    ScriptedSequencer seq([](const OpMessage& m) {
      if (m.op_id < 4) return ScriptedSequencer::Verdict::kComplete;
      if (m.op.name != "Find/Get") return ScriptedSequencer::Verdict::kComplete;
      return Allows(m, core::DataSource::kLaser) ? ScriptedSequencer::Verdict::kFail
                                                 : ScriptedSequencer::Verdict::kRun;
    });
    RunMission(&mission, &seq, 2000, 0.0);
    REQUIRE(mission.phase() == Mission::Phase::kFailed);
    int attempts = 0;
    for (const auto& r : mission.records()) attempts += r.target == 1 ? 1 : 0;
    CHECK(attempts == 3);
    CHECK_THAT(mission.reason(), Catch::Contains("max_attempts 3"));
    CHECK(mission.records()[3].outcome == Outcome::kFailed);
    CHECK(mission.records()[4].outcome == Outcome::kTimeout);
  }
}

// Strategy none sends its first OP at once, before any message has given the clock; `before`
// runs against the sequencer before the stamps of the wall clock (about 1.8e9 s) arrive. The
// OP's timeout must count from the first of them, not from 0 (which timed Find/Get out at once).
void CheckFirstOpTimedFromFirstStamp(
    const std::function<void(Mission*, ScriptedSequencer*)>& before) {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kNone, plan);
  Mission mission(plan, strategy.get(), 1, 0.0);
  ScriptedSequencer seq([](const OpMessage&) { return ScriptedSequencer::Verdict::kComplete; });
  seq.Receive(mission.Step(0.0));
  REQUIRE(seq.received.size() == 1);
  before(&mission, &seq);
  seq.time_s = 1.8e9;
  RunMission(&mission, &seq, 100, 0.0);
  REQUIRE(mission.records().size() >= 2);
  CHECK(mission.records()[0].outcome == Outcome::kComplete);
  CHECK(mission.records()[0].sent_time_s > 1.0e9);
  CHECK(mission.phase() == Mission::Phase::kComplete);
}

TEST_CASE("in real time an OP sent before the first stamp counts from that stamp", "[mission]") {
  CheckFirstOpTimedFromFirstStamp([](Mission*, ScriptedSequencer*) {});
}

TEST_CASE("a status stamped 0 (no clock yet) does not fix the clock", "[mission]") {
  // Across a lossy link (docs/LINKS.md): the sequencer's first DBHG_STATUS left before any
  // P2AT_POWER had reached it, stamped 0 ("no time yet", docs/CONTRACTS.md). Taken as the clock,
  // the first real stamp then timed the first Find/Get out at once.
  CheckFirstOpTimedFromFirstStamp([](Mission* mission, ScriptedSequencer* seq) {
    mission->OnStatus(seq->Status(), 0.05);  // seq->time_s is still 0
    seq->Receive(mission->Step(0.05));
  });
}

TEST_CASE("an OP is resent with the same op_id until the sequencer shows it", "[mission]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kNone, plan);
  // Lockstep's dbhg_deliberator times on sim time and reports on the steady clock (tens of
  // thousands of seconds since boot): the resend must follow the timers' clock. (Until 17 Dec
  // 2026 it compared sim time with the steady clock and never resent in lockstep: an OP lost
  // on its way to a restarted sequencer hung the mission until the OP's timeout.)
  std::function<double()> report_wall;
  SECTION("one clock") {}
  SECTION("a report clock far from the timers' clock") {
    report_wall = [] { return 49'500.0; };
  }
  Mission mission(plan, strategy.get(), 1, 0.0, report_wall);
  int deliveries = 0;
  ScriptedSequencer seq([&](const OpMessage& m) {
    // The first two copies of the first OP are "lost".
    if (m.op_id == 1 && deliveries < 2) {
      ++deliveries;
      return ScriptedSequencer::Verdict::kIgnore;
    }
    return ScriptedSequencer::Verdict::kComplete;
  });
  RunMission(&mission, &seq, 300);
  REQUIRE(mission.phase() == Mission::Phase::kComplete);
  REQUIRE(seq.received.size() >= 3);
  CHECK(seq.received[0].op_id == 1);
  CHECK(seq.received[1].op_id == 1);
  CHECK(seq.received[2].op_id == 1);
  CHECK(mission.records()[0].resends == 2);
  CHECK(mission.records().size() == 6);
}

TEST_CASE("a silent or absent sequencer ends the mission", "[mission]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kNone, plan);
  SECTION("absent") {
    // The first OP goes out at once and is resent until max_resends, then the mission fails.
    Mission mission(plan, strategy.get(), 1, 0.0);
    int sent = 0;
    for (double wall = 0.0; wall < 30.0 && !mission.done(); wall += 0.1) {
      for (const auto& m : mission.Step(wall)) {
        CHECK(m.op_id == 1);
        ++sent;
      }
    }
    REQUIRE(mission.phase() == Mission::Phase::kFailed);
    CHECK_THAT(mission.reason(),
               Catch::Contains("no DBHG_STATUS") && Catch::Contains("20 resends"));
    CHECK(sent == 21);
    REQUIRE(mission.records().size() == 1);
    CHECK(mission.records()[0].outcome == Outcome::kUnacknowledged);
  }
  SECTION("predictive without power") {
    auto predictive = MakeStrategy(StrategyKind::kPredictive, plan);
    Mission mission(plan, predictive.get(), 1, 0.0);
    for (double wall = 0.0; wall < 11.0 && !mission.done(); wall += 0.5) {
      CHECK(mission.Step(wall).empty());
    }
    REQUIRE(mission.phase() == Mission::Phase::kFailed);
    CHECK_THAT(mission.reason(), Catch::Contains("no P2AT_POWER"));
  }
  SECTION("silent after the first OP") {
    Mission mission(plan, strategy.get(), 1, 0.0);
    ScriptedSequencer seq([](const OpMessage&) { return ScriptedSequencer::Verdict::kRun; });
    RunMission(&mission, &seq, 5);
    REQUIRE(mission.phase() == Mission::Phase::kRunning);
    std::vector<OpMessage> out;
    for (double wall = 0.5; wall < 7.0 && !mission.done(); wall += 0.5) out = mission.Step(wall);
    REQUIRE(mission.phase() == Mission::Phase::kFailed);
    CHECK_THAT(mission.reason(), Catch::Contains("silent"));
    CHECK(mission.records()[0].outcome == Outcome::kAbandoned);
    REQUIRE(out.size() == 1);
    CHECK(out[0].op.tasks.empty());
  }
}

TEST_CASE("battery progress: one line per 5 % band, not repeated by a noisy gauge", "[mission]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kNone, plan);
  Mission mission(plan, strategy.get(), 1, 0.0);
  int lines = 0;
  for (double charge : {96.0, 95.2, 94.9, 95.1, 94.8, 95.05, 90.3, 89.9, 90.2, 89.7}) {
    mission.OnPower(PowerView{0.0, charge, 3.0, false, {}}, 0.0);
    for (const auto& e : mission.TakeEvents()) lines += e.name == "battery" ? 1 : 0;
  }
  CHECK(lines == 2);  // below 95 %, below 90 %
}

TEST_CASE("progress lines are key=value with quoted free text", "[report]") {
  Event e{12.3456, 0.5, "failed", {{"op", "Find/Get"}, {"why", "no \"achiever\" = x"}}};
  CHECK(FormatEvent(e) ==
        "t_s=12.346 wall_s=0.500 event=failed op=Find/Get why=\"no \\\"achiever\\\" = x\"");
  CHECK(JsonString("a\"b\\c\n") == "\"a\\\"b\\\\c\\n\"");
}

TEST_CASE("a restarted sequencer gets the OP in flight again, with its op_id, as a reset",
          "[mission][recovery]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kNone, plan);
  Mission mission(plan, strategy.get(), 1, 0.0);
  bool restarted = false;
  // The first Deliver (op_id 2) runs until the sequencer has been restarted, then completes.
  ScriptedSequencer seq([&](const OpMessage& m) {
    return m.op_id == 2 && !restarted ? ScriptedSequencer::Verdict::kRun
                                      : ScriptedSequencer::Verdict::kComplete;
  });
  RunMission(&mission, &seq, 20);
  REQUIRE(mission.records().size() == 2);
  REQUIRE(mission.records()[1].acknowledged);
  const std::size_t before = seq.received.size();
  seq.Restart();
  restarted = true;
  RunMission(&mission, &seq, 300);
  REQUIRE(mission.phase() == Mission::Phase::kComplete);
  CHECK(mission.targets_completed() == 2);
  // Resent once (not a new OP): same op_id, as a reset, and nothing else in between.
  REQUIRE(seq.received.size() > before);
  CHECK(seq.received[before].op_id == 2);
  CHECK(seq.received[before].command == OpMessage::Command::kReset);
  CHECK(mission.records()[1].lost == 1);
  CHECK(mission.records()[1].outcome == Outcome::kComplete);
  CHECK(mission.records().size() == 6);  // no OP repeated under a new op_id
}

TEST_CASE("an OP shown once is not resent while the sequencer shows it", "[mission][recovery]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kNone, plan);
  Mission mission(plan, strategy.get(), 1, 0.0);
  ScriptedSequencer seq([](const OpMessage&) { return ScriptedSequencer::Verdict::kComplete; });
  RunMission(&mission, &seq, 300);
  REQUIRE(mission.phase() == Mission::Phase::kComplete);
  for (const auto& r : mission.records()) CHECK(r.lost == 0);
  CHECK(seq.received.size() == 6);
}

TEST_CASE("a deliberator restarted from its state file repeats no delivered target",
          "[mission][recovery]") {
  const Plan plan = CollectPlan();
  auto strategy = MakeStrategy(StrategyKind::kNone, plan);
  auto first = std::make_unique<Mission>(plan, strategy.get(), 1, 0.0);
  // The second target's Find/Get (op_id 4) runs while the first deliberator is "killed".
  bool killed = false;
  ScriptedSequencer seq([&](const OpMessage& m) {
    return m.op_id == 4 && !killed ? ScriptedSequencer::Verdict::kRun
                                   : ScriptedSequencer::Verdict::kComplete;
  });
  RunMission(first.get(), &seq, 40);
  REQUIRE(first->targets_completed() == 1);
  REQUIRE(first->records().back().op_id == 4);
  const std::string saved = FormatProgress(first->progress());
  first.reset();
  killed = true;

  std::string error;
  const auto progress = ParseProgress(saved, &error);
  REQUIRE(progress.has_value());
  CHECK(progress->op_id == 4);
  CHECK(progress->target == 1);
  Mission second(plan, strategy.get(), 1000, 0.0);
  second.Resume(*progress);
  const std::size_t before = seq.received.size();
  RunMission(&second, &seq, 300);
  REQUIRE(second.phase() == Mission::Phase::kComplete);
  CHECK(second.targets_completed() == 2);
  // It took up op 4 where it stood (no resend: the sequencer still held it), then sent only
  // the second target's Deliver and Drop.
  REQUIRE(seq.received.size() == before + 2);
  for (std::size_t i = before; i < seq.received.size(); ++i) {
    CHECK(seq.received[i].op.name != "Find/Get");
    CHECK(seq.received[i].op_id >= 1000);
  }
  CHECK(second.records()[0].op_id == 4);
  CHECK(second.records()[0].lost == 0);
}

TEST_CASE("a deliberator restarted from its state file keeps the OP's timeout where it stood",
          "[mission][recovery]") {
  const Plan plan = CollectPlan();
  const double timeout_s = plan.ops[0].timeout_s;  // Find/Get's
  auto strategy = MakeStrategy(StrategyKind::kNone, plan);
  auto first = std::make_unique<Mission>(plan, strategy.get(), 1, 0.0);
  // The second target's Find/Get (op_id 4) never completes: the search is stuck.
  ScriptedSequencer seq([](const OpMessage& m) {
    return m.op_id == 4 ? ScriptedSequencer::Verdict::kRun : ScriptedSequencer::Verdict::kComplete;
  });
  RunMission(first.get(), &seq, 60);
  REQUIRE(first->records().back().op_id == 4);
  const double sent_s = first->records().back().sent_time_s;
  REQUIRE(sent_s > 0.0);
  REQUIRE(seq.time_s - sent_s > 30.0);  // killed well into the OP
  const std::string saved = FormatProgress(first->progress());
  const double start_s = first->start_time_s().value();
  first.reset();

  std::string error;
  const auto progress = ParseProgress(saved, &error);
  REQUIRE(progress.has_value());
  Mission second(plan, strategy.get(), 1000, 0.0);
  second.Resume(*progress);
  RunMission(&second, &seq, 400);
  REQUIRE(second.phase() == Mission::Phase::kFailed);
  const OpRecord& resumed = second.records()[0];
  CHECK(resumed.op_id == 4);
  CHECK(resumed.outcome == Outcome::kTimeout);
  CHECK(resumed.sent_time_s == Approx(sent_s));
  // Timed out when it would have without the restart (the first tick past the timeout), not a
  // whole timeout after the restart.
  CHECK(resumed.end_time_s > sent_s + timeout_s);
  CHECK(resumed.end_time_s <= sent_s + timeout_s + 1.0);
  REQUIRE(second.start_time_s().has_value());
  CHECK(*second.start_time_s() == Approx(start_s));

  // A state file of before the times were kept still resumes; its OP's timeout then counts from
  // the restart (nothing better is known).
  std::string old_file;
  for (const char* line : {"target=1", "op_index=0", "targets_completed=1", "failures_at_target=0",
                           "op_id=4", "command=enqueue", "option=none", "policy=none"}) {
    old_file += std::string(line) + "\n";
  }
  const auto old = ParseProgress(old_file + "allowed=position,odometry\n", &error);
  REQUIRE(old.has_value());
  CHECK(old->sent_time_us == -1);
  CHECK(old->timeout_from_us == -1);
  CHECK(old->start_time_us == -1);
  Mission third(plan, strategy.get(), 2000, 0.0);
  third.Resume(*old);
  const double restart_s = seq.time_s;
  RunMission(&third, &seq, 400);
  REQUIRE(third.phase() == Mission::Phase::kFailed);
  CHECK(third.records()[0].end_time_s > restart_s + timeout_s);
}

TEST_CASE("state files: what is written reads back, anything else is refused", "[recovery]") {
  Progress p;
  p.target = 1;
  p.op_index = 2;
  p.targets_completed = 1;
  p.failures_at_target = 1;
  p.op_id = 2000275002;
  p.command = OpMessage::Command::kEnqueue;
  p.option.name = "laser";
  p.option.policy = PowerPolicy::kLenient;
  p.option.allowed = {core::DataSource::kPosition, core::DataSource::kLaser};
  p.start_time_us = 100000;
  p.sent_time_us = 70600000;
  p.timeout_from_us = 97800000;
  std::string error;
  const auto back = ParseProgress(FormatProgress(p), &error);
  REQUIRE(back.has_value());
  CHECK(FormatProgress(*back) == FormatProgress(p));
  CHECK(back->option.allowed == p.option.allowed);
  CHECK(back->sent_time_us == 70600000);
  CHECK(back->timeout_from_us == 97800000);
  for (const char* bad : {"target=x\n", "garbage", "target=1\nop_index=0\n"}) {
    error.clear();
    CHECK_FALSE(ParseProgress(bad, &error).has_value());
    CHECK_FALSE(error.empty());
  }
  const std::string text = FormatProgress(p);
  const std::string bad_time = text.substr(0, text.find("sent_time_us=")) + "sent_time_us=-5\n";
  error.clear();
  CHECK_FALSE(ParseProgress(bad_time, &error).has_value());
  CHECK(error.find("sent_time_us") != std::string::npos);
}
}  // namespace
}  // namespace dbhg::deliberator
