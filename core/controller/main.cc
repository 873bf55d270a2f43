// ubf_controller: the fixed-memory UBF runtime for the P2AT on the LCM bus.

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <sched.h>
#include <sys/mman.h>

#include "behaviors/registry.h"
#include "common/cli.h"
#include "core/controller/controller_node.h"
#include "core/controller/phase_json.h"
#include "core/controller/replay.h"
#include "lcmtypes/bus/channels.h"

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int /*signal*/) { g_stop.store(true); }

constexpr char kAbout[] =
    "usage: ubf_controller [options]\n"
    "  Runs the active behavior hierarchy (from UBF_HIERARCHY; the built-in AllStop until one\n"
    "  arrives) on the P2AT's sensor channels and publishes P2AT_CMD and UBF_STATUS.";

}  // namespace

namespace {

int Main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "ubf_controller");  // --robot NAME (channels.h)
  using dbhg::controller::ControllerConfig;
  using dbhg::controller::Mode;
  std::string url;
  ControllerConfig config;
  std::int64_t max_ticks = 0;
  bool list_behaviors = false;
  bool list_predicates = false;
  int rt_priority = 0;
  std::string replay;
  std::string state_file;
  std::int64_t period_ms = config.period_us / 1000;
  double stale_limit_s = static_cast<double>(config.stale_limit_us) / 1e6;
  bool lockstep = false;
  bool no_laser_odometry = false;
  bool perceive_after = false, perceive_before = false;
  std::string key;

  dbhg::cli::Program program("ubf_controller", kAbout);
  CLI::App& app = program.app();
  program.AddLcmUrl(&url);
  app.add_option("--period-ms", period_ms, "real-time tick period, 1..10000 ms (default 100)")
      ->check(dbhg::cli::Integer(1, 10000));
  app.add_flag("--lockstep", lockstep,
               "tick once per P2AT_FRAME (sim time) instead of on the clock");
  app.add_option("--stale-limit-s", stale_limit_s,
                 "needed data older than X s stops the robot, 0 < X <= 60 (default 0.5)")
      ->check(dbhg::cli::Number(0.0, 60.0, /*lo_open=*/true));
  app.add_flag("--no-laser-odometry", no_laser_odometry,
               "use the wheel odometry as it comes (default: corrected by matching each laser "
               "scan against the last keyframe, docs/RUNTIME.md)");
  app.add_flag("--perceive-after-command", perceive_after,
               "lockstep: match scans and mark the grid after the frame's command, for the next "
               "tick (the default; docs/RUNTIME.md)");
  app.add_flag("--perceive-before-tick", perceive_before,
               "lockstep: before the tick, as the messages arrive (the order before 18 Dec 2026)");
  app.add_option("--ticks", max_ticks, "exit after N ticks (default: run until SIGINT/SIGTERM)")
      ->check(dbhg::cli::Integer(1, 1'000'000'000'000'000));
  app.add_option("--rt-priority", rt_priority,
                 "run SCHED_FIFO at priority 1..99 with memory locked (needs CAP_SYS_NICE and "
                 "CAP_IPC_LOCK; default: ordinary scheduling)")
      ->check(dbhg::cli::Integer(1, 99));
  app.add_option("--max-odometry-step-m", config.laser_odometry.max_odometry_step_m,
                 "an odometry message more than M m from the one before is a glitch the pose "
                 "estimate does not follow (default 0: off)")
      ->check(dbhg::cli::Number(0.0, 100.0));
  app.add_option("--state-file", state_file,
                 "keep the laser odometry's correction and the visit grid in PATH (saved at "
                 "every status); started with an existing PATH, take them up (a restart keeps "
                 "its pose estimate and the ground it covered; core/controller/pose_state.h)");
  app.add_option("--replay", replay,
                 "feed a recorded run's inputs into a fresh controller and check every P2AT_CMD "
                 "and UBF_STATUS against the recorded ones: exit 0 \"N outputs reproduced\", 1 "
                 "naming the first divergence (no bus)");
  program.AddKey(&key);
  program.AddRobot();
  app.add_flag("--list-behaviors", list_behaviors,
               "print the behavior implementations compiled in, one a line, and exit");
  app.add_flag("--list-predicates", list_predicates,
               "print the condition predicates compiled in, one a line, and exit");
  if (auto rc = program.Parse(argc, argv)) return *rc;
  config.period_us = period_ms * 1000;
  config.stale_limit_us = static_cast<std::int64_t>(std::llround(stale_limit_s * 1e6));
  if (lockstep) config.mode = Mode::kLockstep;
  if (no_laser_odometry) config.laser_odometry.enabled = false;
  if (perceive_after && perceive_before) {
    program.Fail("--perceive-after-command and --perceive-before-tick exclude each other");
  }
  // Lockstep perceives after the command unless told otherwise (docs/RUNTIME.md, "Perception
  // after the command"); the flag only matters in lockstep.
  config.perceive_after_command = perceive_after || !perceive_before;

  auto registry = std::make_unique<dbhg::core::Registry>();
  if (!dbhg::behaviors::RegisterAll(registry.get())) {
    std::fprintf(stderr,
                 "ubf_controller: behaviors::RegisterAll failed (registry full or a name twice)\n");
    return 1;
  }
  if (list_behaviors || list_predicates) {
    if (list_behaviors) {
      for (const auto& t : registry->behaviors.types()) {
        std::printf("%.*s\n", static_cast<int>(t.name.size()), t.name.data());
      }
    }
    if (list_predicates) {
      for (const auto& t : registry->predicates.types()) {
        std::printf("%.*s\n", static_cast<int>(t.condition.size()), t.condition.data());
      }
    }
    return 0;
  }

  if (!replay.empty()) {
    const int rc = dbhg::controller::ReplayLog(replay, registry.get(), config, std::cout);
    if (rc == 2) std::exit(2);
    return rc;
  }
  if (rt_priority > 0) {
    // Lock the memory and take a real-time priority before the node exists: LCM's receive
    // thread, created with the node, inherits the policy. (Left at ordinary priority, a starved
    // receive thread holds LCM's lock while the real-time tick waits for it: an inversion that
    // cost ticks of 24 ms under stress-ng in bench_rt.)
    sched_param param{};
    param.sched_priority = rt_priority;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0 || sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
      std::fprintf(stderr,
                   "ubf_controller: --rt-priority %d: %s (needs CAP_SYS_NICE and CAP_IPC_LOCK)\n",
                   rt_priority, std::strerror(errno));
      return 1;
    }
  }
  std::string error;
  auto node = dbhg::controller::ControllerNode::Create(url, registry.get(), config, &error);
  if (node == nullptr) program.Fail("--lcm-url: " + error);
  dbhg::controller::PoseStateFile pose_state;
  if (!state_file.empty()) {
    std::optional<dbhg::core::Pose2> saved;
    if (!pose_state.Open(state_file, &saved, &error)) program.Fail("--state-file: " + error);
    if (saved) {
      node->controller().laser_odometry().Restore(*saved);
      std::fprintf(stderr,
                   "ubf_controller: pose correction from %s: x %.3f m, y %.3f m, theta %.4f rad\n",
                   state_file.c_str(), saved->x_m, saved->y_m, saved->theta_rad);
    }
    auto visits = std::make_unique<dbhg::core::VisitGrid>();
    if (pose_state.LoadVisits(visits.get())) {
      node->controller().RestoreVisits(*visits);
      std::fprintf(stderr, "ubf_controller: visit grid from %s\n", state_file.c_str());
    }
    node->KeepPoseState(&pose_state);
  }
  std::unique_ptr<dbhg::bus::auth::Session> auth;
  if (!key.empty()) {
    auth = dbhg::bus::auth::OpenOrExit(key, "ubf_controller",
                                       config.mode == Mode::kLockstep
                                           ? dbhg::bus::auth::CounterMode::kSequence
                                           : dbhg::bus::auth::CounterMode::kClock);
    node->Authenticate(auth.get());
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  // Configure is over: from here on nothing allocates.
  std::fprintf(
      stderr,
      "ubf_controller: ready (%s, %s, stale limit %.3f s, laser odometry %s, %d behaviors, %d "
      "predicates)\n",
      url.c_str(),
      config.mode == Mode::kLockstep
          ? "lockstep"
          : ("real time " + std::to_string(config.period_us / 1000) + " ms").c_str(),
      static_cast<double>(config.stale_limit_us) / 1e6,
      config.laser_odometry.enabled ? "on" : "off", registry->behaviors.types().size(),
      registry->predicates.types().size());
  const int rc = node->Run(g_stop, max_ticks);
  const auto& lo = node->controller().laser_odometry();
  const auto& c = node->controller();
  if (config.mode != Mode::kLockstep) {
    const auto& late = node->lateness();
    std::fprintf(stderr,
                 "ubf_controller: tick lateness over %llu ticks: p50 %lld us, p99 %lld us, max "
                 "%lld us; %lld deadline misses\n",
                 static_cast<unsigned long long>(late.count()),
                 static_cast<long long>(late.Percentile(0.50)),
                 static_cast<long long>(late.Percentile(0.99)),
                 static_cast<long long>(late.max_us()),
                 static_cast<long long>(node->last_status().deadline_misses));
  }
  std::fprintf(stderr,
               "ubf_controller: stopped after %lld ticks (scans matched %lld, rejected %lld; tick "
               "p50 %.1f us, p99 %.1f us, max %.1f us)\n",
               static_cast<long long>(c.ticks()), static_cast<long long>(lo.matches()),
               static_cast<long long>(lo.rejects()), static_cast<double>(c.tick_us_p50()),
               static_cast<double>(c.tick_us_p99()), static_cast<double>(c.tick_us_max()));
  if (c.frozen_scan().frozen_runs() > 0) {
    std::fprintf(stderr,
                 "ubf_controller: the laser repeated its scan while the robot moved: %lld scans "
                 "in %lld runs, not taken as news\n",
                 static_cast<long long>(c.frozen_scan().frozen_scans()),
                 static_cast<long long>(c.frozen_scan().frozen_runs()));
  }
  if (auth != nullptr) std::fputs(auth->Report().c_str(), stderr);
  // Per frame, each phase's wall time (in lockstep the status carries none of it).
  std::fprintf(stderr, "ubf_controller: phases %s\n",
               dbhg::json::Dump(dbhg::controller::PhasesJson(c.phases())).c_str());
  return rc;
}

}  // namespace

int main(int argc, char** argv) { return dbhg::cli::Guarded("ubf_controller", Main, argc, argv); }
