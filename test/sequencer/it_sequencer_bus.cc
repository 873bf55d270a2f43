// Integration over the real bus, inside tools/netns-run: dbhg_sequencer runs as a child process;
// this program plays the deliberator (DBHG_OP, reads DBHG_STATUS) and a scripted controller and
// power board (reads UBF_HIERARCHY and P2AT_DEVICE_CMD, answers UBF_STATUS and P2AT_POWER).
//   it_sequencer_bus SEQUENCER_EXE LIB.yaml
// Checks: devices on before dispatch, resend until echoed, progress to COMPLETE, replanning when
// the laser fails, AllStop after the queue empties, a bad OP reported FAILED, and hierarchy ids
// unique across a restart of the sequencer. Every wait has a deadline; the child is always
// stopped.

#include <algorithm>
#include <array>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/process.h"
#include "lcmtypes/bus/bus.h"

extern char** environ;

namespace {

using dbhg::bus::GetName;

int g_failures = 0;
pid_t g_child = -1;

void Expect(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
  std::fflush(stdout);
  if (!ok) ++g_failures;
}

double Now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void OnAlarm(int /*signal*/) {
  // Last resort: never leave the child behind or hang the test.
  if (g_child > 0) kill(g_child, SIGKILL);
  _exit(3);
}

// The scripted controller and power board.
struct Robot {
  std::int64_t running_id = 0;
  std::vector<std::string> running_conditions;
  std::map<std::string, bool> world;
  std::array<std::int8_t, 8> state{};
  std::int64_t last_request_id = 0;
  int ignore_next_hierarchies = 0;
  std::vector<dbhg::ubf_hierarchy_t> received;  // every UBF_HIERARCHY, in order
  std::vector<std::pair<double, dbhg::device_cmd_t>> commands;
  std::vector<double> received_at;

  void OnHierarchy(const dbhg::ubf_hierarchy_t& h) {
    received.push_back(h);
    received_at.push_back(Now());
    if (ignore_next_hierarchies > 0) {
      --ignore_next_hierarchies;
      return;
    }
    if (h.clear) {
      running_id = 0;
      running_conditions.clear();
    } else if (h.hierarchy_id != running_id) {
      running_id = h.hierarchy_id;
      running_conditions.clear();
      for (int i = 0; i < h.condition_count; ++i) {
        running_conditions.emplace_back(GetName(h.conditions[i].name));
      }
    }
  }

  void OnDevices(const dbhg::device_cmd_t& c) {
    commands.emplace_back(Now(), c);
    for (int i = 0; i < c.count; ++i) {
      auto& s = state[static_cast<std::size_t>(c.device[i])];
      if (s == dbhg::device_t::STATE_FAILED) continue;
      // Instant warm-up: the next report shows the device publishing.
      s = c.on[i] ? dbhg::device_t::STATE_PUBLISHING : dbhg::device_t::STATE_OFF;
    }
    last_request_id = c.request_id;
  }

  dbhg::power_t Power(std::int64_t seq) const {
    dbhg::power_t p{};
    p.header.seq = seq;
    p.charge_pct = 80;
    p.capacity_wh = 100;
    p.energy_wh = 80;
    p.voltage_v = 12.7;
    p.last_request_id = last_request_id;
    p.count = 8;
    for (int i = 0; i < 8; ++i) {
      p.device[i] = static_cast<std::int8_t>(i);
      p.state[i] = state[static_cast<std::size_t>(i)];
    }
    return p;
  }

  dbhg::ubf_status_t Status(std::int64_t seq) const {
    dbhg::ubf_status_t s{};
    s.header.seq = seq;
    s.tick = seq;
    for (auto& w : s.winner) w = -1;  // no node wins: the status has no nodes
    s.hierarchy_id = running_id;
    s.state =
        running_id == 0 ? dbhg::ubf_status_t::STATE_ALL_STOP : dbhg::ubf_status_t::STATE_RUNNING;
    s.condition_count = static_cast<std::int8_t>(running_conditions.size());
    s.condition_value.resize(running_conditions.size());
    for (std::size_t i = 0; i < running_conditions.size(); ++i) {
      const auto it = world.find(running_conditions[i]);
      s.condition_value[i] = it == world.end() ? dbhg::ubf_status_t::COND_UNKNOWN
                             : it->second      ? dbhg::ubf_status_t::COND_TRUE
                                               : dbhg::ubf_status_t::COND_FALSE;
    }
    return s;
  }
};

dbhg::op_t MakeOp(std::int64_t id, const std::string& name) {
  dbhg::op_t m{};  // value-initialized: the stamp rule reads header.utime
  m.op_id = id;
  m.name = name;
  m.command = dbhg::op_t::COMMAND_ENQUEUE;
  m.policy = dbhg::op_t::POLICY_NONE;
  m.allowed_count = 0;
  m.state_count = 0;
  if (name == "Deliver") {
    dbhg::op_task_t avoid;
    avoid.goal = "AVOID_OBSTACLE_TARGET";
    avoid.seq = 1;
    avoid.rank = 2;
    avoid.maintain = true;
    avoid.param_count = 0;
    dbhg::op_task_t go;
    go.goal = "GOTO_XYT";
    go.seq = 1;
    go.rank = 1;
    go.maintain = false;
    dbhg::op_param_t x;
    x.name = "x";
    x.is_text = false;
    x.value = 5.5;
    go.params = {x};
    go.param_count = 1;
    m.tasks = {avoid, go};
  } else {
    dbhg::op_task_t release;
    release.goal = "RELEASE_OBJECT";
    release.seq = 1;
    release.rank = 1;
    release.maintain = false;
    release.param_count = 0;
    m.tasks = {release};
  }
  m.task_count = static_cast<std::int16_t>(m.tasks.size());
  return m;
}

struct World {
  std::unique_ptr<dbhg::bus::Bus> bus;
  Robot robot;
  std::map<std::int64_t, dbhg::dbhg_item_t> items;  // latest DBHG_STATUS item per op id
  dbhg::dbhg_status_t last_status;
  int status_count = 0;
  std::int64_t seq = 0;
  double last_report = 0;

  // Runs the bus and the robot's 10 Hz reports until `done` or the deadline.
  bool RunUntil(const std::function<bool()>& done, double timeout_s,
                dbhg::bus::Publisher<dbhg::power_t>* power,
                dbhg::bus::Publisher<dbhg::ubf_status_t>* status) {
    const double deadline = Now() + timeout_s;
    while (Now() < deadline) {
      bus->Handle(10);
      if (Now() - last_report >= 0.1) {
        last_report = Now();
        power->Publish(robot.Power(seq));
        status->Publish(robot.Status(seq));
        ++seq;
      }
      if (done()) return true;
    }
    return false;
  }
};

bool HasNode(const dbhg::ubf_hierarchy_t& h, const std::string& name) {
  for (int i = 0; i < h.node_count; ++i) {
    if (GetName(h.nodes[i].name) == name) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: it_sequencer_bus SEQUENCER_EXE LIB.yaml\n");
    return 2;
  }
  signal(SIGALRM, OnAlarm);
  alarm(90);
  const std::string url = dbhg::bus::kDefaultLcmUrl;
  const std::vector<std::string> args = {argv[1], "--behaviors", argv[2], "--lcm-url",
                                         url,     "--resend-ms", "100",   "--status-period-ms",
                                         "100",   "--quiet"};
  World w;
  std::string error;
  w.bus = dbhg::bus::Bus::Open(url, &error);
  if (!w.bus) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  w.robot.state.fill(dbhg::device_t::STATE_OFF);
  w.robot.state[dbhg::device_t::ENCODERS] = dbhg::device_t::STATE_PUBLISHING;
  w.robot.state[dbhg::device_t::MOTORS] = dbhg::device_t::STATE_PUBLISHING;
  w.robot.state[dbhg::device_t::CONTROLLER_PC] = dbhg::device_t::STATE_PUBLISHING;

  dbhg::bus::Publisher<dbhg::op_t> ops(w.bus.get(), dbhg::bus::kChannelOp);
  dbhg::bus::Publisher<dbhg::power_t> power(w.bus.get(), dbhg::bus::kChannelPower);
  dbhg::bus::Publisher<dbhg::ubf_status_t> status(w.bus.get(), dbhg::bus::kChannelUbfStatus);
  dbhg::bus::Subscriber<dbhg::ubf_hierarchy_t> hierarchies(
      w.bus.get(), dbhg::bus::kChannelHierarchy,
      [&](const dbhg::ubf_hierarchy_t& h) { w.robot.OnHierarchy(h); });
  dbhg::bus::Subscriber<dbhg::device_cmd_t> devices(
      w.bus.get(), dbhg::bus::kChannelDeviceCmd,
      [&](const dbhg::device_cmd_t& c) { w.robot.OnDevices(c); });
  dbhg::bus::Subscriber<dbhg::dbhg_status_t> dbhg_status(w.bus.get(), dbhg::bus::kChannelDbhgStatus,
                                                         [&](const dbhg::dbhg_status_t& s) {
                                                           ++w.status_count;
                                                           w.last_status = s;
                                                           for (const auto& item : s.items) {
                                                             w.items[item.op_id] = item;
                                                           }
                                                         });
  auto item_is = [&](std::int64_t op, std::int8_t st) {
    return [&w, op, st] { return w.items.count(op) == 1 && w.items[op].status == st; };
  };

  auto sequencer = std::make_unique<dbhg::process::Child>(dbhg::process::Spec{args});
  g_child = sequencer->pid();
  Expect(w.RunUntil([&] { return w.status_count > 0; }, 10, &power, &status),
         "DBHG_STATUS published");

  // 1. Deliver: devices on first, then the hierarchy (first copy ignored: resent), running.
  w.robot.ignore_next_hierarchies = 1;
  ops.Publish(MakeOp(11, "Deliver"));
  Expect(w.RunUntil(item_is(11, dbhg::dbhg_item_t::RUNNING), 10, &power, &status),
         "Deliver RUNNING in DBHG_STATUS");
  Expect(w.robot.received.size() >= 2 &&
             w.robot.received[0].hierarchy_id == w.robot.received[1].hierarchy_id,
         "the ignored hierarchy was resent under the same id");
  bool laser_on_first = false;
  for (const auto& [t, c] : w.robot.commands) {
    for (int i = 0; i < c.count; ++i) {
      if (c.device[i] == dbhg::device_t::LASER && c.on[i] && !w.robot.received_at.empty() &&
          t <= w.robot.received_at.front()) {
        laser_on_first = true;
      }
    }
  }
  Expect(laser_on_first, "the laser was switched on before the hierarchy was sent");
  const dbhg::ubf_hierarchy_t first = w.robot.received.front();
  Expect(HasNode(first, "LaserAroundObstacle") && HasNode(first, "SonarAroundObstacle") &&
             HasNode(first, "GoToXYT"),
         "Deliver's hierarchy has both obstacle avoiders and GoToXYT");
  Expect((first.data_mask & dbhg::ubf_hierarchy_t::DATA_LASER) != 0,
         "data_mask includes the laser");

  // 2. The laser fails: a new hierarchy without LaserAroundObstacle.
  w.robot.state[dbhg::device_t::LASER] = dbhg::device_t::STATE_FAILED;
  const std::int64_t first_id = first.hierarchy_id;
  Expect(w.RunUntil([&] { return w.robot.running_id != first_id && w.robot.running_id != 0; }, 10,
                    &power, &status),
         "a new hierarchy after the laser failed");
  const dbhg::ubf_hierarchy_t second = w.robot.received.back();
  Expect(!HasNode(second, "LaserAroundObstacle") && HasNode(second, "SonarAroundObstacle"),
         "the replanned hierarchy avoids obstacles by sonar only");
  Expect(second.hierarchy_id > first_id, "the replanned hierarchy has a new, larger id");

  // 3. Progress: the goal conditions come true: COMPLETE, then AllStop (the queue is empty).
  for (const char* c :
       {"desired-x-location", "desired-y-location", "desired-theta", "avoid-obstacle-target"}) {
    w.robot.world[c] = true;
  }
  Expect(w.RunUntil(item_is(11, dbhg::dbhg_item_t::COMPLETE), 10, &power, &status),
         "Deliver COMPLETE in DBHG_STATUS");
  Expect(w.RunUntil([&] { return !w.robot.received.empty() && w.robot.received.back().clear; }, 5,
                    &power, &status),
         "AllStop (clear) sent after the last OP");

  // 4. A bad OP is reported FAILED with the reason.
  dbhg::op_t bad = MakeOp(12, "Drop");
  bad.allowed_data = {"lidar"};
  bad.allowed_count = 1;
  ops.Publish(bad);
  Expect(w.RunUntil(item_is(12, dbhg::dbhg_item_t::FAILED), 5, &power, &status) &&
             !w.items[12].explanation.empty() &&
             w.items[12].explanation[0].find("lidar") != std::string::npos,
         "a bad OP is FAILED, naming the bad field");

  // 4b. Issue 14's flood: a P2AT_POWER with 54,861 % charge stamped -4.8e12 s was taken (the
  // executive logged charge_restored, then low_charge, and its clock moved to the stamp). Now it
  // is dropped whole, and DBHG_STATUS counts it per channel and reason.
  dbhg::power_t flood = w.robot.Power(w.seq);
  flood.charge_pct = 54861.0;
  flood.header.utime = -4'800'000'000'000'000'000LL;
  power.Publish(flood);
  auto dropped = [&](const std::string& key) {
    for (int i = 0; i < w.last_status.input_reject_count; ++i) {
      if (w.last_status.input_reject_key[static_cast<std::size_t>(i)] == key) {
        return w.last_status.input_reject_total[static_cast<std::size_t>(i)];
      }
    }
    return std::int64_t{0};
  };
  Expect(
      w.RunUntil([&] { return dropped("P2AT_POWER: header.utime < 0") == 1; }, 5, &power, &status),
      "DBHG_STATUS counts the dropped P2AT_POWER under its channel and reason");
  Expect(w.last_status.charge_pct == 80.0 && w.last_status.header.utime >= 0,
         "the sequencer kept the charge and the clock of the valid reports");
  flood.header.utime = 0;
  power.Publish(flood);
  const std::string charge_key = "P2AT_POWER: power_t.charge_pct outside 0..100";
  Expect(w.RunUntil([&] { return dropped(charge_key) == 1; }, 5, &power, &status) &&
             w.last_status.charge_pct == 80.0,
         "a charge of 54,861 % is dropped and counted; the charge stays 80 %");

  // 4c. The bus flood: a damaged copy of an OP (here the finished Deliver, 11) that fails the
  // checks made that OP FAILED (a running Deliver failed, and the mission with it). It is
  // dropped whole: counted, and the OP keeps its state; the next new OP is not FAILED ahead.
  dbhg::op_t copy = MakeOp(11, "Deliver");
  copy.header.seq = -1;
  ops.Publish(copy);
  dbhg::op_t next = MakeOp(14, "Deliver");
  next.header.frame = -7;
  ops.Publish(next);
  Expect(
      w.RunUntil([&] { return dropped("DBHG_OP: header.frame < -1") == 1; }, 5, &power, &status) &&
          dropped("DBHG_OP: header.seq < 0") == 1,
      "DBHG_STATUS counts the damaged OPs under DBHG_OP and their reasons");
  Expect(w.items[11].status == dbhg::dbhg_item_t::COMPLETE && w.items.count(14) == 0,
         "a damaged OP names no item: Deliver stays COMPLETE, and OP 14 has none");

  // 5. Restart: ids stay unique.
  std::int64_t max_id = 0;
  for (const auto& h : w.robot.received) max_id = std::max(max_id, h.hierarchy_id);
  sequencer->Stop(1.0);
  sequencer = std::make_unique<dbhg::process::Child>(dbhg::process::Spec{args});
  g_child = sequencer->pid();
  const int statuses_before = w.status_count;
  Expect(w.RunUntil([&] { return w.status_count > statuses_before; }, 10, &power, &status),
         "the restarted sequencer publishes DBHG_STATUS");
  w.robot.world["not-carrying"] = false;
  ops.Publish(MakeOp(13, "Drop"));
  const std::size_t before = w.robot.received.size();
  bool sent = w.RunUntil(
      [&] {
        for (std::size_t i = before; i < w.robot.received.size(); ++i) {
          if (!w.robot.received[i].clear) return true;
        }
        return false;
      },
      10, &power, &status);
  // The OP may have been published before the new process subscribed: publish again if needed.
  if (!sent) {
    ops.Publish(MakeOp(13, "Drop"));
    sent = w.RunUntil([&] { return w.robot.received.size() > before; }, 10, &power, &status);
  }
  Expect(sent, "the restarted sequencer dispatched Drop");
  bool fresh = sent;
  for (std::size_t i = before; i < w.robot.received.size(); ++i) {
    fresh = fresh && w.robot.received[i].hierarchy_id > max_id;
  }
  Expect(fresh, "hierarchy ids after the restart are above every id before it");
  w.robot.world["not-carrying"] = true;
  w.robot.world["carrying"] = false;
  Expect(w.RunUntil(item_is(13, dbhg::dbhg_item_t::COMPLETE), 10, &power, &status),
         "Drop COMPLETE after the restart");

  sequencer->Stop(1.0);
  g_child = -1;
  std::printf("%d failure(s)\n", g_failures);
  return g_failures == 0 ? 0 : 1;
}
