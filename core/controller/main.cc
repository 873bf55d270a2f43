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
#include "core/controller/controller_node.h"
#include "core/controller/replay.h"
#include "lcmtypes/bus/channels.h"

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int /*signal*/) { g_stop.store(true); }

constexpr char kUsage[] =
    "usage: ubf_controller [options]\n"
    "  Runs the active behavior hierarchy (from UBF_HIERARCHY; the built-in AllStop until one\n"
    "  arrives) on the P2AT's sensor channels and publishes P2AT_CMD and UBF_STATUS.\n"
    "options:\n"
    "  --lcm-url URL         LCM URL (default udpm://239.255.76.67:7667?ttl=0)\n"
    "  --robot NAME          robot namespace of the channels (docs/CONTRACTS.md)\n"
    "  --period-ms N         real-time tick period, 1..10000 ms (default 100)\n"
    "  --lockstep            tick once per P2AT_FRAME (sim time) instead of on the clock\n"
    "  --stale-limit-s X     needed data older than X s stops the robot, 0 < X <= 60 (default "
    "0.5)\n"
    "  --no-laser-odometry   use the wheel odometry as it comes (default: corrected by matching\n"
    "                        each laser scan against the last keyframe, docs/RUNTIME.md)\n"
    "  --perceive-after-command  lockstep: match scans and mark the grid after the frame's\n"
    "                        command, for the next tick (docs/RUNTIME.md)\n"
    "  --perceive-before-tick  lockstep: before the tick, as the messages arrive (the default)\n"
    "  --ticks N             exit after N ticks (default: run until SIGINT/SIGTERM)\n"
    "  --rt-priority N       run SCHED_FIFO at priority 1..99 with memory locked (needs\n"
    "                        CAP_SYS_NICE and CAP_IPC_LOCK; default: ordinary scheduling)\n"
    "  --max-odometry-step-m M  an odometry message more than M m from the one before is a\n"
    "                        glitch the pose estimate does not follow (default 0: off)\n"
    "  --state-file PATH     keep the laser odometry's correction in PATH (saved at every\n"
    "                        status); started with an existing PATH, take it up (a restart\n"
    "                        keeps its pose estimate; core/controller/pose_state.h)\n"
    DBHG_KEY_USAGE
    "  --replay LOG          feed a recorded run's inputs into a fresh controller and check\n"
    "                        every P2AT_CMD and UBF_STATUS against the recorded ones: exit 0\n"
    "                        \"N outputs reproduced\", 1 naming the first divergence (no bus)\n"
    "  --list-behaviors      print the behavior implementations compiled in, one a line, and exit\n"
    "  --list-predicates     print the condition predicates compiled in, one a line, and exit\n"
    "  --help                this text\n";

[[noreturn]] void Bad(const std::string& message) {
  std::fprintf(stderr, "ubf_controller: %s\n(see ubf_controller --help)\n", message.c_str());
  std::exit(2);
}

double ParseNumber(const std::string& flag, const char* text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || errno != 0 || !std::isfinite(v)) {
    Bad(flag + ": '" + text + "' is not a number");
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "ubf_controller");  // --robot NAME (channels.h)
  using dbhg::controller::ControllerConfig;
  using dbhg::controller::Mode;
  std::string url = dbhg::bus::kDefaultLcmUrl;
  ControllerConfig config;
  std::int64_t max_ticks = 0;
  bool list_behaviors = false;
  bool list_predicates = false;
  int rt_priority = 0;
  std::string replay;
  std::string state_file;
  std::string key;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) Bad(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--lcm-url") {
      url = value();
      if (url.empty()) Bad("--lcm-url: empty URL");
    } else if (arg == "--period-ms") {
      const double ms = ParseNumber(arg, value());
      if (ms < 1.0 || ms > 10000.0 || ms != std::floor(ms))
        Bad("--period-ms: an integer in 1..10000");
      config.period_us = static_cast<std::int64_t>(ms) * 1000;
    } else if (arg == "--lockstep") {
      config.mode = Mode::kLockstep;
    } else if (arg == "--stale-limit-s") {
      const double s = ParseNumber(arg, value());
      if (!(s > 0.0) || s > 60.0) Bad("--stale-limit-s: a number with 0 < X <= 60");
      config.stale_limit_us = static_cast<std::int64_t>(std::llround(s * 1e6));
    } else if (arg == "--no-laser-odometry") {
      config.laser_odometry.enabled = false;
    } else if (arg == "--perceive-before-tick") {
      config.perceive_after_command = false;
    } else if (arg == "--perceive-after-command") {
      config.perceive_after_command = true;
    } else if (arg == "--ticks") {
      const double n = ParseNumber(arg, value());
      if (n < 1.0 || n != std::floor(n) || n > 1e15) Bad("--ticks: a positive integer");
      max_ticks = static_cast<std::int64_t>(n);
    } else if (arg == "--rt-priority") {
      const double p = ParseNumber(arg, value());
      if (p < 1.0 || p > 99.0 || p != std::floor(p)) Bad("--rt-priority: an integer in 1..99");
      rt_priority = static_cast<int>(p);
    } else if (arg == "--replay") {
      replay = value();
    } else if (arg == "--max-odometry-step-m") {
      const double m = ParseNumber(arg, value());
      if (!(m >= 0.0) || m > 100.0) Bad("--max-odometry-step-m: a number with 0 <= X <= 100");
      config.laser_odometry.max_odometry_step_m = m;
    } else if (arg == "--state-file") {
      state_file = value();
    } else if (arg == "--key") {
      key = value();
    } else if (arg == "--list-behaviors") {
      list_behaviors = true;
    } else if (arg == "--list-predicates") {
      list_predicates = true;
    } else {
      Bad("unknown option '" + arg + "'");
    }
  }

  auto registry = std::make_unique<dbhg::core::Registry>();
  if (!dbhg::behaviors::RegisterAll(registry.get())) {
    std::fprintf(stderr,
                 "ubf_controller: behaviors::RegisterAll failed (registry full or a name twice)\n");
    return 1;
  }
  if (list_behaviors || list_predicates) {
    if (list_behaviors) {
      for (const auto& t : registry->behaviors.types())
        std::printf("%.*s\n", static_cast<int>(t.name.size()), t.name.data());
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
  if (node == nullptr) Bad("--lcm-url: " + error);
  dbhg::controller::PoseStateFile pose_state;
  if (!state_file.empty()) {
    std::optional<dbhg::core::Pose2> saved;
    if (!pose_state.Open(state_file, &saved, &error)) Bad("--state-file: " + error);
    if (saved) {
      node->controller().laser_odometry().Restore(*saved);
      std::fprintf(stderr, "ubf_controller: pose correction from %s: x %.3f m, y %.3f m, theta %.4f rad\n",
                   state_file.c_str(), saved->x_m, saved->y_m, saved->theta_rad);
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
  std::fprintf(stderr,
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
  if (auth != nullptr) std::fputs(auth->Report().c_str(), stderr);
  // Per frame, each phase's wall time (in lockstep the status carries none of it).
  std::fprintf(stderr, "ubf_controller: phases %s\n", c.phases().Json().c_str());
  return rc;
}
