// bench_rt: ubf_controller's real-time loop at the limit. Runs a ControllerNode in real time at
// --period-us (1 ms: 10^5 ticks in 100 s), running paper Table 6a's Find/Get with the real
// behaviors, while a second thread feeds it a full sensor frame every period over LCM (361
// beams cast in a room along a driven loop, so that the laser odometry matches them; 16 sonars,
// blobs, ...: 10^5 frames), with the CPU saturated by `stress-ng --cpu 2`, twice in one run:
// with ordinary scheduling, then as `ubf_controller --rt-priority` runs, SCHED_FIFO at
// --rt-priority with memory locked (mlockall; needs CAP_SYS_NICE and CAP_IPC_LOCK). For each it
// reports how late every tick started after its absolute deadline (p50, p99, max), the deadline
// misses (a tick more than a whole period late), the frames received and the controller's
// phases per tick (core/phase_profile.h), and where the CPU went meanwhile (CpuAccount: the
// hypervisor's steal, the node thread's wait for a CPU). Run inside tools/netns-run. Last line:
//   {"rt_ticks":..,"rt_deadline_misses":..,"rt_lateness_p50_us":..,...,"plain_...":..}
//   bench_rt [--ticks N] [--period-us P] [--rt-priority N] [--no-stress] [--only plain|rt]

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include "behaviors/registry.h"
#include "common/cli.h"
#include "common/process.h"
#include "core/controller/controller_node.h"
#include "core/controller/phase_json.h"
#include "lcmtypes/bus/bus.h"
#include "test/core/find_get.h"
#include "test/core/laser_scene.h"
#include "test/core/sensor_script.h"

namespace {

[[noreturn]] void Bad(const std::string& what) { dbhg::cli::Fail("bench_rt", what); }

// Where the CPU went while a run lasted, from the kernel's own counters: the time this VM's CPUs
// were taken by the hypervisor (steal, all CPUs), the time the node's thread was runnable but
// waited for a CPU (schedstat's run delay) and how often it was taken off one
// (nonvoluntary_ctxt_switches). A SCHED_FIFO thread above every other runnable thread waits only
// for the hypervisor, the kernel's RT throttling, or interrupts and softirqs: the three figures
// tell a stall of the machine from a stall of ours. -1: the counter is not available.
struct CpuAccount {
  std::int64_t steal_us = -1;
  std::int64_t run_delay_us = -1;
  std::int64_t involuntary = -1;

  static CpuAccount Now() {
    CpuAccount a;
    std::ifstream stat("/proc/stat");
    std::string cpu;
    long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
    if (stat >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal &&
        cpu == "cpu") {
      a.steal_us = steal * 1'000'000 / sysconf(_SC_CLK_TCK);
    }
    std::ifstream sched("/proc/thread-self/schedstat");
    long long on_cpu_ns = 0, waiting_ns = 0;
    if (sched >> on_cpu_ns >> waiting_ns) a.run_delay_us = waiting_ns / 1000;
    std::ifstream status("/proc/thread-self/status");
    std::string line;
    while (std::getline(status, line)) {
      if (line.rfind("nonvoluntary_ctxt_switches:", 0) == 0) {
        a.involuntary = std::atoll(line.c_str() + std::strlen("nonvoluntary_ctxt_switches:"));
      }
    }
    return a;
  }
  CpuAccount Since(const CpuAccount& start) const {
    CpuAccount d;
    auto diff = [](std::int64_t end, std::int64_t begin) {
      return end < 0 || begin < 0 ? -1 : end - begin;
    };
    d.steal_us = diff(steal_us, start.steal_us);
    d.run_delay_us = diff(run_delay_us, start.run_delay_us);
    d.involuntary = diff(involuntary, start.involuntary);
    return d;
  }
};

// The kernel's budget for real-time threads (sched_rt_runtime_us of every 1 s; -1: unlimited).
long RtRuntimeUs() {
  std::ifstream f("/proc/sys/kernel/sched_rt_runtime_us");
  long v = -2;
  f >> v;
  return v;
}

struct Figures {
  CpuAccount cpu;  // during node->Run
  std::uint64_t ticks = 0;
  std::int64_t misses = 0;
  std::int64_t p50 = 0, p99 = 0, max = 0;
  std::uint64_t frames = 0, scans_matched = 0;
  dbhg::json::Json phases;  // controller::PhasesJson
};

// One run of the node in real time; `rt_priority` 0: ordinary scheduling.
Figures RunOnce(const std::string& url, const dbhg::core::Registry* registry, long ticks,
                long period_us, int rt_priority) {
  dbhg::controller::ControllerConfig config;
  config.mode = dbhg::controller::Mode::kRealtime;
  config.period_us = period_us;
  std::string error;
  std::atomic<bool> stop{false};
  std::atomic<bool> feeding{true};
  std::atomic<bool> counting{false};        // the node is running
  std::atomic<std::uint64_t> published{0};  // frames the feeder sent while it ran
  // The feeder (the robot's sensor drivers' stand-in) starts first, so that it does not inherit
  // the node's policy; in the SCHED_FIFO run it takes one priority below the node's, as drivers
  // on the robot's PC would (left at ordinary priority, stress-ng starved it: a quarter of the
  // frames).
  std::thread feeder([&] {
    if (rt_priority > 1) {
      sched_param feeder_param{};
      feeder_param.sched_priority = rt_priority - 1;
      sched_setscheduler(0, SCHED_FIFO, &feeder_param);
    }
    std::string feeder_error;
    auto bus = dbhg::bus::Bus::Open(url, &feeder_error);
    if (bus == nullptr) return;
    dbhg::test::SensorPublishers sensors(bus.get());
    namespace ls = dbhg::test::laser_scene;
    const std::vector<dbhg::core::Pose2> path = ls::Loop(2);
    const std::vector<dbhg::core::LaserData> scans = ls::Scans(ls::Room(), path);
    auto frame = std::make_unique<dbhg::test::SensorFrame>();
    // One frame per period, on an absolute schedule (the robot's sensors do not wait).
    auto next = std::chrono::steady_clock::now();
    for (std::int64_t k = 0; feeding.load(); ++k) {
      frame->Make(k, period_us);
      ls::DriveFrame(path, scans, k, &frame->odometry, &frame->laser);
      sensors.Publish(*frame);
      if (counting.load()) published.fetch_add(1);
      next += std::chrono::microseconds(period_us);
      std::this_thread::sleep_until(next);
    }
  });
  if (rt_priority > 0) {
    // Before the node exists: LCM's receive thread, created with it, inherits the policy (a
    // receive thread left at ordinary priority holds LCM's lock while starved: an inversion).
    sched_param param{};
    param.sched_priority = rt_priority;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0 || sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
      feeding = false;
      feeder.join();
      Bad(std::string("--rt-priority: ") + std::strerror(errno) +
          " (needs CAP_SYS_NICE and CAP_IPC_LOCK)");
    }
  }
  auto node = dbhg::controller::ControllerNode::Create(url, registry, config, &error);
  if (node == nullptr) Bad("LCM: " + error);
  node->controller().OnHierarchy({}, dbhg::test::RealFindGet(1));
  counting = true;
  const CpuAccount before = CpuAccount::Now();
  node->Run(stop, ticks);
  const CpuAccount used = CpuAccount::Now().Since(before);
  counting = false;
  if (rt_priority > 0) {
    sched_param normal{};
    sched_setscheduler(0, SCHED_OTHER, &normal);
    munlockall();
  }
  feeding = false;
  feeder.join();
  Figures f;
  f.cpu = used;
  const auto& late = node->lateness();
  f.ticks = late.count();
  f.misses = node->last_status().deadline_misses;
  f.p50 = late.Percentile(0.50);
  f.p99 = late.Percentile(0.99);
  f.max = late.max_us();
  f.frames = published.load();
  f.scans_matched = static_cast<std::uint64_t>(node->controller().laser_odometry().matches());
  f.phases = dbhg::controller::PhasesJson(node->controller().phases());
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  long ticks = 100'000;
  long period_us = 1000;
  int rt_priority = 50;
  bool stress = true;
  std::string only;
  bool no_stress = false;
  dbhg::cli::Program program(
      "bench_rt",
      "usage: bench_rt [--ticks N] [--period-us P] [--rt-priority N] [--no-stress]\n"
      "                [--only plain|rt]\n"
      "The controller's real-time loop under `stress-ng --cpu 2`, without and with\n"
      "SCHED_FIFO: tick lateness p50/p99/max and deadline misses. Run it inside\n"
      "tools/netns-run.");
  CLI::App& app = program.app();
  app.add_option("--ticks", ticks, "ticks per run (>= 1000, default 100000)")
      ->check(dbhg::cli::Integer(1000, 1'000'000'000));
  app.add_option("--period-us", period_us, "tick period (100..1e6, default 1000)")
      ->check(dbhg::cli::Integer(100, 1'000'000));
  app.add_option("--rt-priority", rt_priority, "SCHED_FIFO priority (1..99, default 50)")
      ->check(dbhg::cli::Integer(1, 99));
  app.add_flag("--no-stress", no_stress, "no stress-ng load");
  app.add_option("--only", only, "run only the plain or the rt loop")
      ->check(CLI::IsMember({"plain", "rt"}));
  if (auto rc = program.Parse(argc, argv)) return *rc;
  stress = !no_stress;
  if (std::getenv("DBHG_NETNS") == nullptr) Bad("run me inside tools/netns-run");
  auto registry = std::make_unique<dbhg::core::Registry>();
  if (!dbhg::behaviors::RegisterAll(registry.get())) Bad("RegisterAll failed");
  // stress-ng (common/process.h: a missing one fails here, naming it), stopped at the end.
  std::unique_ptr<dbhg::process::Child> stressor;
  if (stress) {
    try {
      stressor = std::make_unique<dbhg::process::Child>(
          dbhg::process::Spec{{"stress-ng", "--cpu", "2", "--quiet"}});
    } catch (const dbhg::process::StartError& e) {
      Bad(e.what());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if (!stressor->Running()) Bad("stress-ng did not start");
  }
  const std::string url = dbhg::bus::kDefaultLcmUrl;
  dbhg::json::Json json = dbhg::json::Json::object();
  for (const char* mode : {"plain", "rt"}) {
    if (!only.empty() && only != mode) continue;
    const bool rt = std::strcmp(mode, "rt") == 0;
    std::fprintf(stderr, "bench_rt: %s: %ld ticks of %ld us%s%s\n", mode, ticks, period_us,
                 rt ? ", SCHED_FIFO, memory locked" : ", ordinary scheduling",
                 stress ? ", CPU saturated by stress-ng --cpu 2" : "");
    const Figures f = RunOnce(url, registry.get(), ticks, period_us, rt ? rt_priority : 0);
    std::fprintf(stderr,
                 "bench_rt: %s: %llu ticks, lateness p50 %lld us, p99 %lld us, max %lld us, %lld "
                 "deadline misses; %llu frames, %llu scans matched; steal %lld us (all CPUs), "
                 "the node's thread waited %lld us for a CPU and was preempted %lld times; "
                 "phases %s\n",
                 mode, static_cast<unsigned long long>(f.ticks), static_cast<long long>(f.p50),
                 static_cast<long long>(f.p99), static_cast<long long>(f.max),
                 static_cast<long long>(f.misses), static_cast<unsigned long long>(f.frames),
                 static_cast<unsigned long long>(f.scans_matched),
                 static_cast<long long>(f.cpu.steal_us), static_cast<long long>(f.cpu.run_delay_us),
                 static_cast<long long>(f.cpu.involuntary), dbhg::json::Dump(f.phases).c_str());
    const std::string m = mode;
    json[m + "_ticks"] = f.ticks;
    json[m + "_deadline_misses"] = f.misses;
    json[m + "_lateness_p50_us"] = f.p50;
    json[m + "_lateness_p99_us"] = f.p99;
    json[m + "_lateness_max_us"] = f.max;
    json[m + "_frames"] = f.frames;
    json[m + "_scans_matched"] = f.scans_matched;
    json[m + "_steal_us"] = f.cpu.steal_us;
    json[m + "_run_delay_us"] = f.cpu.run_delay_us;
    json[m + "_involuntary_switches"] = f.cpu.involuntary;
    // The phases' figures under the mode's prefix: "receive_p50_us" -> "rt_phase_receive_p50_us"
    // (the frames count left out: it is the ticks).
    for (const auto& [key, value] : f.phases.items()) {
      if (key != "frames") json[m + "_phase_" + key] = value;
    }
  }
  stressor.reset();
  json["rt_period_us"] = period_us;
  json["rt_sched_rt_runtime_us"] = RtRuntimeUs();
  json["rt_stress"] = stress;
  std::printf("%s\n", dbhg::json::Dump(json).c_str());
  return 0;
}
