// dbhg_deliberator: sends the plan's OPs (paper Table 5, once per target) to the sequencer with
// the power strategy's policy and allowed data, follows DBHG_STATUS, and decides again after a
// failure. The mission logic is tools/deliberator/mission.h; this file only adapts it to LCM.

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/cli.h"
#include "dbhg/device_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/lockstep.h"
#include "objectives/plan_msg.h"
#include "tools/deliberator/mission.h"
#include "tools/deliberator/plan.h"
#include "tools/deliberator/power_mdp.h"
#include "tools/deliberator/progress.h"
#include "tools/deliberator/report.h"
#include "tools/deliberator/strategy.h"

namespace dbhg::deliberator {
namespace {

volatile std::sig_atomic_t g_signal = 0;
void OnSignal(int sig) { g_signal = sig; }

constexpr char kAbout[] =
    "usage: dbhg_deliberator --plan PLAN.yaml --strategy none|strict|lenient|predictive\n"
    "                        [--lcm-url URL] [--json-summary PATH] [--op-id-base N]\n"
    "                        [--max-wall-s S] [--lockstep] [--state-file PATH]\n"
    "       dbhg_deliberator --plan PLAN.yaml --print-policy [--capacity-wh WH]\n"
    "                        [--objective charge|spudd_costs] [--json]\n"
    "\n"
    "Sends the plan's OPs (its `ops:` cycle, once per target of `deliberator.targets`) on DBHG_OP\n"
    "with the power policy and allowed data of the strategy, one at a time, waiting on "
    "DBHG_STATUS\n"
    "for each to complete; after a failure it decides again (never resending the same OP while\n"
    "the resources are unchanged) or reports the mission failed. Progress: one key=value line per\n"
    "event on stdout.\n"
    "Exit: 0 mission complete, 1 mission failed, 2 bad input.";

[[noreturn]] void BadInput(const std::string& message) { cli::Fail("dbhg_deliberator", message); }

struct Options {
  std::string plan;
  std::string strategy;
  std::string lcm_url;
  std::string json_summary;
  std::string state_file;
  std::optional<std::int64_t> op_id_base;
  double max_wall_s = 0.0;
  bool lockstep = false;
  bool print_policy = false;
  double capacity_wh = 0.0;
  std::string objective;
  bool json = false;
  std::string key;
};

Options ParseArgs(int argc, char** argv) {
  Options o;
  std::int64_t op_id_base = 0;
  cli::Program program("dbhg_deliberator", kAbout);
  CLI::App& app = program.app();
  app.add_option("--plan", o.plan,
                 "plan file (DESIGN.md section 11 OPs plus a `deliberator:` section)");
  app.add_option("--strategy", o.strategy,
                 "none: all sensors; strict: sonar only; lenient: both until 15 % charge "
                 "(applied by the sequencer); predictive: the power MDP's policy");
  program.AddLcmUrl(&o.lcm_url);
  app.add_option("--json-summary", o.json_summary,
                 "write the machine-readable summary there at the end");
  CLI::Option* id_base =
      app.add_option("--op-id-base", op_id_base,
                     "op_ids start at N (+1000 x the first frame in lockstep; default: from the "
                     "wall clock in real time, 1 in lockstep)")
          ->check(cli::Integer(1, 9'000'000'000'000'000LL));
  app.add_flag("--lockstep", o.lockstep,
               "take part in the simulator's lockstep as `deliberator`: act once per "
               "P2AT_FRAME, timers on sim time, acknowledge on LOCKSTEP_ACK");
  app.add_option("--max-wall-s", o.max_wall_s,
                 "give up after S seconds of wall time (default: no limit)")
      ->check(cli::Number(0.0, 1e12));
  app.add_option("--state-file", o.state_file,
                 "keep where the mission stands in PATH (rewritten as it changes); a deliberator "
                 "started with an existing PATH takes the mission up there (after a crash: no "
                 "delivered target is repeated)");
  app.add_flag("--print-policy", o.print_policy,
               "solve the predictive MDP offline, print its policy, exit (no bus)");
  app.add_option("--capacity-wh", o.capacity_wh,
                 "battery capacity for --print-policy (default: the plan's)")
      ->check(cli::Number(0.0, 1e12, /*lo_open=*/true));
  app.add_option("--objective", o.objective,
                 "objective for --print-policy (default: the plan's): charge, spudd_costs")
      ->check(CLI::IsMember({"charge", "spudd_costs"}));
  app.add_flag("--json", o.json, "with --print-policy: the policy as JSON");
  program.AddKey(&o.key);
  program.AddRobot();
  if (auto rc = program.Parse(argc, argv)) std::exit(*rc);
  if (*id_base) o.op_id_base = op_id_base;
  if (o.plan.empty()) BadInput("--plan is required");
  if (!o.print_policy && o.strategy.empty()) BadInput("--strategy is required");
  return o;
}

double WallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

StatusView ToView(const dbhg_status_t& m) {
  StatusView v;
  v.time_s = static_cast<double>(m.header.utime) * 1e-6;
  v.executive_state =
      objectives::ExecStateFromWire(m.executive_state).value_or(ExecutiveState::kIdle);
  v.current_op_id = m.current_op_id;
  v.hierarchy_id = m.hierarchy_id;
  v.last_completed_op_id = m.last_completed_op_id;
  v.last_failed_op_id = m.last_failed_op_id;
  v.available = m.available_data;
  std::sort(v.available.begin(), v.available.end());
  for (const auto& item : m.items) {
    const auto status = objectives::ItemStatusFromWire(item.status);
    if (!status) continue;  // not a dbhg_item_t status: nothing the mission can act on
    ItemView i;
    i.op_id = item.op_id;
    i.status = *status;
    i.hierarchy_id = item.hierarchy_id;
    i.arbiter = item.arbiter;
    i.behaviors = item.behaviors;
    i.explanation = item.explanation;
    v.items.push_back(std::move(i));
  }
  return v;
}

const char* DeviceName(std::int8_t id) {
  switch (id) {
    case device_t::ENCODERS:
      return "encoders";
    case device_t::SONAR:
      return "sonar";
    case device_t::LASER:
      return "laser";
    case device_t::CAMERA:
      return "camera";
    case device_t::GRIPPER:
      return "gripper";
    case device_t::BUMPERS:
      return "bumpers";
    case device_t::MOTORS:
      return "motors";
    case device_t::CONTROLLER_PC:
      return "controller_pc";
    default:
      return "unknown";
  }
}

PowerView ToView(const power_t& m) {
  PowerView v;
  v.time_s = static_cast<double>(m.header.utime) * 1e-6;
  v.charge_pct = m.charge_pct;
  v.capacity_wh = m.capacity_wh;
  v.devices_reported = m.count > 0;
  for (int i = 0; i < m.count && i < 8; ++i) {
    if (m.state[i] == device_t::STATE_FAILED) {
      v.failed_devices.emplace_back(DeviceName(m.device[i]));
    }
  }
  std::sort(v.failed_devices.begin(), v.failed_devices.end());
  return v;
}

op_t ToMessage(const OpMessage& msg, std::int64_t seq) {
  objectives::Op op = msg.op;
  op.op_id = msg.op_id;
  op.policy = msg.policy;
  op.allowed = std::set<core::DataSource>(msg.allowed.begin(), msg.allowed.end());
  op_t m;
  objectives::ToMessage(op, msg.command, static_cast<std::int64_t>(msg.time_s * 1e6), seq, &m);
  return m;
}

int PrintPolicy(const Plan& plan, const Options& o) {
  const double capacity = o.capacity_wh > 0 ? o.capacity_wh : plan.deliberator.mdp.capacity_wh;
  if (capacity <= 0) {
    BadInput("--print-policy needs a capacity: --capacity-wh, or deliberator.mdp.capacity_wh");
  }
  MdpSpec spec = plan.deliberator.mdp;
  if (!o.objective.empty()) {
    spec.objective = o.objective == "charge" ? Objective::kCharge : Objective::kSpuddCosts;
  }
  PowerMdp mdp(plan.deliberator.predictive, plan.deliberator.targets, spec, capacity);
  mdp.Solve();
  if (o.json) {
    std::cout << dbhg::json::Dump({{"capacity_wh", capacity},
                                   {"iterations", mdp.solution().iterations},
                                   {"residual", mdp.solution().residual},
                                   {"converged", mdp.solution().converged},
                                   {"policy", PolicyJson(mdp)}})
              << "\n";
  } else {
    std::cout << PolicyTable(mdp);
  }
  return mdp.solution().converged ? 0 : 1;
}

int Run(const Options& o) {
  Plan plan;
  std::unique_ptr<Strategy> strategy;
  try {
    plan = LoadPlan(o.plan);
    if (o.print_policy) return PrintPolicy(plan, o);
    strategy = MakeStrategy(ParseStrategy(o.strategy), plan);
  } catch (const PlanError& e) {
    BadInput(e.what());
  }

  std::unique_ptr<bus::auth::Session> auth;
  if (!o.key.empty()) {
    auth = bus::auth::OpenOrExit(
        o.key, "dbhg_deliberator",
        o.lockstep ? bus::auth::CounterMode::kSequence : bus::auth::CounterMode::kClock);
  }
  std::string error;
  auto bus = bus::Bus::Open(o.lcm_url, &error);
  if (!bus) BadInput("--lcm-url '" + o.lcm_url + "': " + error);

  const double start_wall = WallNow();
  // Real time: op_ids unique across restarts from the wall clock. Lockstep: from the run (the
  // base and the first frame acted on), so that two runs of one seed send the same OPs.
  std::unique_ptr<Mission> mission;
  std::optional<Progress> resumed;
  if (!o.state_file.empty()) {
    std::string state_error;
    resumed = ReadProgressFile(o.state_file, &state_error);
    if (!state_error.empty()) BadInput("--state-file: " + state_error);
  }
  std::string progress_written;  // what the state file holds
  auto start_mission = [&](std::int64_t first_op_id, double start_clock_s) {
    mission = std::make_unique<Mission>(
        plan, strategy.get(), first_op_id, start_clock_s,
        o.lockstep ? std::function<double()>(WallNow) : std::function<double()>());
    if (resumed) mission->Resume(*resumed);
  };
  auto save_progress = [&]() {
    if (o.state_file.empty() || mission->records().empty()) return;
    const Progress p = mission->progress();
    const std::string text = FormatProgress(p);
    if (text == progress_written) return;
    if (!WriteProgressFile(o.state_file, p)) {
      std::cerr << "dbhg_deliberator: cannot write --state-file " << o.state_file << "\n";
    }
    progress_written = text;
  };
  if (!o.lockstep) {
    start_mission(o.op_id_base.value_or(std::chrono::duration_cast<std::chrono::milliseconds>(
                                            std::chrono::system_clock::now().time_since_epoch())
                                            .count() *
                                        1000),
                  start_wall);
  }

  bus::Publisher<op_t> publisher(bus.get(), bus::kChannelOp, 4096);
  if (auth) publisher.Authenticate(auth->MakeSigner());
  std::vector<dbhg_status_t> statuses;  // lockstep: what arrived since the last frame
  std::vector<power_t> powers;
  bus::Subscriber<dbhg_status_t> status_sub(bus.get(), bus::kChannelDbhgStatus,
                                            [&](const dbhg_status_t& m) {
                                              if (o.lockstep) {
                                                if (m.header.frame >= 1) statuses.push_back(m);
                                              } else {
                                                mission->OnStatus(ToView(m), WallNow());
                                              }
                                            });
  std::unique_ptr<bus::LockstepParticipant> lockstep;
  bus::Subscriber<power_t> power_sub(
      bus.get(), bus::kChannelPower,
      [&](const power_t& m) {
        if (lockstep) lockstep->Seen(frame_t::HAS_POWER, m.header);
        if (o.lockstep) {
          if (m.header.frame >= 1) powers.push_back(m);
        } else {
          mission->OnPower(ToView(m), WallNow());
        }
      },
      // A rejected report still completes its frame (dropped, counted, not acted on).
      [&](const power_t& m, const char*) {
        if (lockstep) lockstep->Seen(frame_t::HAS_POWER, m.header);
      });

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::cout << "t_s=0.000 wall_s=0.000 event=start strategy=" << StrategyName(strategy->kind())
            << " plan=" << plan.path << " targets=" << plan.deliberator.targets.size()
            << " ops_per_target=" << plan.ops.size() << " lcm_url=\"" << o.lcm_url << "\""
            << (o.lockstep ? " lockstep=1" : "") << std::endl;

  std::int64_t seq = 0;
  std::int64_t frame = 0;  // header.frame of what is sent (the frame acted on, in lockstep)
  int published = 0;
  auto publish = [&](const std::vector<OpMessage>& messages) {
    for (const auto& msg : messages) {
      op_t m = ToMessage(msg, seq++);
      m.header.frame = frame;
      if (!publisher.Publish(m)) std::cerr << "dbhg_deliberator: publishing DBHG_OP failed\n";
      ++published;
      if (msg.op.tasks.empty()) {
        // The clearing RESET is the last word: repeat it (same op_id) against datagram loss.
        for (int i = 0; i < 2; ++i) {
          if (!o.lockstep) bus->Handle(30);  // never inside a handler (lockstep acts in one)
          publisher.Publish(m);
          ++published;
        }
      }
    }
  };
  auto flush_events = [&]() {
    save_progress();  // before anything is published
    for (const auto& e : mission->TakeEvents()) std::cout << FormatEvent(e) << "\n";
    std::cout.flush();
  };

  if (o.lockstep) {
    power_sub.DropRepeats();  // a republished frame repeats its P2AT_POWER
    lockstep =
        std::make_unique<bus::LockstepParticipant>(bus.get(), "deliberator", [&](const frame_t& f) {
          if (!mission) start_mission(o.op_id_base.value_or(1) + 1000 * f.header.frame, 0.0);
          frame = f.header.frame;
          published = 0;
          const double clock_s = static_cast<double>(f.header.utime) * 1e-6;
          bus::TakeDue(
              bus::kChannelPower, frame, &powers, [](const power_t& m) { return m.header; },
              [&](const power_t& m) { mission->OnPower(ToView(m), clock_s); });
          bus::TakeDue(
              bus::kChannelDbhgStatus, frame, &statuses,
              [](const dbhg_status_t& m) { return m.header; },
              [&](const dbhg_status_t& m) { mission->OnStatus(ToView(m), clock_s); });
          if (!mission->done()) {
            const auto out = mission->Step(clock_s);
            save_progress();  // before the OPs go out: a kill between leaves no OP unrecorded
            publish(out);
          }
          flush_events();
          lockstep->CountPublished(published);
          if (mission->done()) lockstep->Leave();  // this frame's acknowledgement says so
        });
    lockstep->Require(frame_t::HAS_POWER);
  }

  bus::ConfigureReceive(bus.get(), "dbhg_deliberator", bus::ReceiveMode::kDirect);
  // Lockstep: until the acknowledgement that leaves went out; real time: until the mission ends.
  auto running = [&] { return o.lockstep ? !lockstep->left() : !mission->done(); };
  while (running()) {
    bus->Handle(20);
    const double now = WallNow();
    if (g_signal != 0 || (o.max_wall_s > 0 && now - start_wall > o.max_wall_s)) {
      if (!mission) start_mission(o.op_id_base.value_or(1), 0.0);
      const std::string why = g_signal != 0
                                  ? std::string("interrupted by signal ") + std::to_string(g_signal)
                                  : "--max-wall-s " + std::to_string(o.max_wall_s) + " s elapsed";
      publish(mission->Abort(why, o.lockstep ? mission->time_s() : now));
      flush_events();
      break;
    }
    if (!o.lockstep) {
      const auto out = mission->Step(now);
      save_progress();
      publish(out);
      flush_events();
    }
  }
  Mission& m_done = *mission;
  if (!o.json_summary.empty()) {
    std::ofstream out(o.json_summary);
    out << SummaryJson(m_done) << "\n";
    if (!out) std::cerr << "dbhg_deliberator: cannot write " << o.json_summary << "\n";
  }
  if (status_sub.counters().rejected + power_sub.counters().rejected > 0) {
    std::cerr << "dbhg_deliberator: rejected " << status_sub.counters().rejected
              << " DBHG_STATUS and " << power_sub.counters().rejected << " P2AT_POWER messages\n";
  }
  return m_done.phase() == Mission::Phase::kComplete ? 0 : 1;
}

}  // namespace
}  // namespace dbhg::deliberator

int main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "dbhg_deliberator");  // --robot NAME (channels.h)
  try {
    const auto options = dbhg::deliberator::ParseArgs(argc, argv);
    return dbhg::deliberator::Run(options);
  } catch (const std::exception& e) {
    std::cerr << "dbhg_deliberator: " << e.what() << "\n";
    return 1;
  }
}
