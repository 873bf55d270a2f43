// bench_stack: how much faster than real time the whole stack runs the power scenario over LCM
// in lockstep, with all five processes (p2at_sim, ubf_controller, dbhg_sequencer,
// dbhg_deliberator, dbhg_recorder). One run: sim_ode/worlds/power.yaml, tools/plans/collect.yaml,
// strategy none, from the first DBHG_OP (the simulator holds its clock at 0 until then) to
// the recorder's exit at --sim-s (150 s, the paper's mission; its summary.json says the sim time
// it reached); the figure is simulated seconds over wall seconds of that span, the median of
// --runs (3). The benchmark's own listener leaves the bus at the first OP, so that it does not
// weigh on the span. Process start-up is not in the span (it is printed on stderr). Beside it,
// each process's time on a CPU per simulated frame over the span (/proc schedstat, every
// thread). Run inside tools/netns-run; tools/bench --only stack does so with DBHG_BUILD_DIR set
// to the Release build. Progress on stderr; last stdout line:
//   {"stack_realtime_factor": X, "stack_cpu_us_per_frame_PROCESS": Y, ...}

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/cli.h"
#include "common/json.h"
#include "test/integration/stack.h"

namespace {

using dbhg::integration::BusLog;
using dbhg::integration::Executables;
using dbhg::integration::Stack;
using dbhg::integration::StackOptions;
using dbhg::integration::WallNowS;

[[noreturn]] void Bad(const std::string& what) { dbhg::cli::Fail("bench_stack", what); }

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  double sim_s = 150.0;
  std::string strategy = "none";
  int seed = 1;
  std::string out;
  std::string placement = "split";
  std::vector<std::string> controller_args;
  dbhg::cli::Program program(
      "bench_stack",
      "usage: bench_stack [--runs N] [--sim-s S] [--strategy S] [--seed N] [--out DIR]\n"
      "Runs inside tools/netns-run. Executables: this build's, or those under\n"
      "$DBHG_BUILD_DIR. Last stdout line: {\"stack_realtime_factor\": X}");
  CLI::App& app = program.app();
  app.add_option("--runs", runs, "runs, the figure is their median (default 3)")
      ->check(dbhg::cli::Integer(1, 100));
  app.add_option("--sim-s", sim_s, "simulated seconds per run (default 150)")
      ->check(dbhg::cli::Number(1, 3600));
  app.add_option("--strategy", strategy, "the deliberator's strategy (default none)")
      ->check(CLI::IsMember({"none", "strict", "lenient", "predictive"}));
  app.add_option("--seed", seed, "the simulator's seed of the first run, +1 per run (default 1)")
      ->check(dbhg::cli::Integer(0, 1'000'000'000));
  app.add_option("--placement", placement,
                 "CPU placement: split (the simulator alone on one CPU, the default), controller "
                 "(the controller alone on one CPU), none, or FIRST:REST (process names sim, "
                 "controller, sequencer, deliberator, recorder: FIRST on one CPU, REST on the "
                 "others)");
  app.add_option("--controller-arg", controller_args,
                 "an extra ubf_controller argument (repeatable; --controller-arg=--flag)");
  app.add_option("--out", out,
                 "keep logs and the recorder's files there (default: a scratch directory, "
                 "removed after a successful run, kept after a failure)");
  if (auto rc = program.Parse(argc, argv)) return *rc;
  const bool scratch = out.empty();
  if (scratch) {
    char tmpl[] = "/tmp/bench_stack.XXXXXX";
    if (mkdtemp(tmpl) == nullptr) Bad("cannot create a directory under /tmp");
    out = tmpl;
  }
  const Executables exe = Executables::FromBuild();
  std::cerr << "bench_stack: " << runs << " runs of " << sim_s << " s (power world, strategy "
            << strategy << "), executables from " << exe.sim.substr(0, exe.sim.rfind("/sim_ode"))
            << ", logs in " << out << "\n";

  std::vector<double> factors;
  std::map<std::string, std::vector<double>> cpu_per_frame;
  for (int r = 0; r < runs; ++r) {
    const std::string dir = out + "/run" + std::to_string(r + 1);
    if (std::system(("mkdir -p '" + dir + "'").c_str()) != 0) Bad("cannot create " + dir);
    std::string error;
    auto bus = dbhg::bus::Bus::Open(dbhg::bus::kDefaultLcmUrl, &error);
    if (bus == nullptr) {
      std::cerr << "bench_stack: cannot open LCM (run through tools/netns-run): " << error << "\n";
      return 1;
    }
    auto log = std::make_unique<BusLog>(bus.get());
    StackOptions o;
    o.out_dir = dir;
    o.world = std::string(DBHG_SOURCE_DIR) + "/sim_ode/worlds/power.yaml";
    o.plan = std::string(DBHG_SOURCE_DIR) + "/tools/plans/collect.yaml";
    o.strategy = strategy;
    o.seed = seed + r;
    o.behaviors = {std::string(DBHG_SOURCE_DIR) + "/behaviors/lib.yaml"};
    o.with_recorder = true;
    o.placement = placement;
    o.controller_args = controller_args;
    o.listener_participates = false;  // the benchmark's listener only watches the clock
    o.recorder_args = {"--until-sim-s", std::to_string(sim_s), "--wall-timeout-s", "300"};
    const double started = WallNowS();
    try {
      Stack stack(o, exe, log.get());
      const double up_s = WallNowS() - started;
      log->HandleUntil([&] { return log->seen_op(); }, 10.0);
      if (!log->seen_op()) {
        std::cerr << "bench_stack: run " << r + 1 << ": no DBHG_OP\n" << stack.LogTails();
        return 1;
      }
      const double first_op_wall_s = log->first_op_wall_s();
      const double sim_start_s = log->sim_s();
      // The listener leaves the bus for the span: every process on the group takes every
      // datagram, so listening would cost the stack a sixth process's share. The span ends when
      // the recorder, whose --until-sim-s ends it, has exited.
      log.reset();
      bus.reset();
      const std::vector<dbhg::integration::Process*> procs = stack.Processes();
      dbhg::integration::Process* recorder = stack.recorder();
      std::vector<std::int64_t> cpu_start;
      for (auto* p : procs) cpu_start.push_back(p->CpuUs());
      std::vector<std::int64_t> cpu_last = cpu_start;
      for (int i = 0; recorder->Running(); ++i) {
        if (WallNowS() - first_op_wall_s > 300.0) {
          std::cerr << "bench_stack: run " << r + 1 << ": the recorder did not end\n"
                    << stack.LogTails();
          return 1;
        }
        if (i % 10 == 0) {
          for (std::size_t k = 0; k < procs.size(); ++k) {
            // The largest reading: a process that is ending loses its threads' times (the
            // recorder's LCM receive thread ends before the process does).
            cpu_last[k] = std::max(cpu_last[k], procs[k]->CpuUs());
          }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      const double end = WallNowS();
      std::ifstream summary_file(dir + "/summary.json");
      std::stringstream summary_text;
      summary_text << summary_file.rdbuf();
      const dbhg::json::Json summary = dbhg::json::Json::parse(summary_text.str());  // throws
      const double reached_s = summary.at("sim_time_s").get<double>();
      if (reached_s < sim_s) {
        std::cerr << "bench_stack: run " << r + 1 << " did not reach " << sim_s
                  << " s of sim time (the recorder's summary.json: " << reached_s << " s)\n"
                  << stack.LogTails();
        return 1;
      }
      const double span_s = reached_s - sim_start_s;
      // Where the CPU went: each process's time on a CPU per simulated frame over the span.
      const double frames = span_s / 0.1;
      std::string shares;
      for (std::size_t k = 0; k < procs.size(); ++k) {
        const double per_frame =
            cpu_start[k] < 0 ? -1.0 : static_cast<double>(cpu_last[k] - cpu_start[k]) / frames;
        cpu_per_frame[procs[k]->name()].push_back(per_frame);
        shares += " " + procs[k]->name() + " " + std::to_string(static_cast<int>(per_frame));
      }
      const double wall_s = end - first_op_wall_s;
      const double factor = span_s / wall_s;
      factors.push_back(factor);
      std::cerr << "bench_stack: run " << r + 1 << " (seed " << o.seed << "): " << span_s
                << " s simulated in " << wall_s << " s of wall time: " << factor
                << "x real time (start-up " << up_s << " s; delivered "
                << summary.at("delivered").get<int>() << "); CPU per frame [us]:" << shares
                << ", wall per frame " << static_cast<int>(wall_s / frames * 1e6) << " us\n";
    } catch (const std::exception& e) {
      std::cerr << "bench_stack: run " << r + 1 << ": " << e.what() << "\n";
      return 1;
    }
  }
  auto median_of = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 == 1 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  };
  const double median = median_of(factors);
  dbhg::json::Json figures = {{"stack_realtime_factor", dbhg::json::Rounded(median, 1)}};
  for (const auto& [name, v] : cpu_per_frame) {
    figures["stack_cpu_us_per_frame_" + name] = dbhg::json::Rounded(median_of(v), 1);
  }
  if (scratch && std::system(("rm -rf '" + out + "'").c_str()) != 0) {
    std::cerr << "bench_stack: could not remove " << out << "\n";
  }
  std::printf("%s\n", dbhg::json::Dump(figures).c_str());
  return 0;
}
