// bench_stack: how much faster than real time the whole stack runs the power scenario over LCM
// in lockstep, with all five processes (p2at_sim, ubf_controller, dbhg_sequencer,
// dbhg_deliberator, dbhg_recorder). One run: sim_ode/worlds/power.yaml, tools/plans/collect.yaml,
// strategy none, from the first DBHG_OP (the simulator holds its clock at 0 until then) to
// SIM_TRUTH at --sim-s (150 s, the paper's mission); the figure is simulated seconds over wall
// seconds of that span, the median of --runs (3). Process start-up is not in the span (it is
// printed on stderr). Run inside tools/netns-run; tools/bench --only stack does so with
// DBHG_BUILD_DIR set to the Release build. Progress on stderr; last stdout line:
//   {"stack_realtime_factor": X}

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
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
  for (int r = 0; r < runs; ++r) {
    const std::string dir = out + "/run" + std::to_string(r + 1);
    if (std::system(("mkdir -p '" + dir + "'").c_str()) != 0) Bad("cannot create " + dir);
    std::string error;
    auto bus = dbhg::bus::Bus::Open(dbhg::bus::kDefaultLcmUrl, &error);
    if (bus == nullptr) {
      std::cerr << "bench_stack: cannot open LCM (run through tools/netns-run): " << error << "\n";
      return 1;
    }
    BusLog log(bus.get());
    StackOptions o;
    o.out_dir = dir;
    o.world = std::string(DBHG_SOURCE_DIR) + "/sim_ode/worlds/power.yaml";
    o.plan = std::string(DBHG_SOURCE_DIR) + "/tools/plans/collect.yaml";
    o.strategy = strategy;
    o.seed = seed + r;
    o.behaviors = {std::string(DBHG_SOURCE_DIR) + "/behaviors/lib.yaml"};
    o.with_recorder = true;
    o.listener_participates = false;  // the benchmark's listener only watches the clock
    o.recorder_args = {"--until-sim-s", std::to_string(sim_s), "--wall-timeout-s", "300"};
    const double started = WallNowS();
    try {
      Stack stack(o, exe, &log);
      const double up_s = WallNowS() - started;
      log.HandleUntil([&] { return log.seen_op(); }, 10.0);
      log.Narrow();
      const bool reached = log.HandleUntil([&] { return log.sim_s() >= sim_s; }, 300.0);
      const double end = WallNowS();
      if (!log.seen_op() || !reached) {
        std::cerr << "bench_stack: run " << r + 1 << " did not reach " << sim_s
                  << " s of sim time (at " << log.sim_s() << " s)\n"
                  << stack.LogTails();
        return 1;
      }
      const double wall_s = end - log.first_op_wall_s();
      const double factor = log.sim_s() / wall_s;
      factors.push_back(factor);
      std::cerr << "bench_stack: run " << r + 1 << " (seed " << o.seed << "): " << log.sim_s()
                << " s simulated in " << wall_s << " s of wall time: " << factor
                << "x real time (start-up " << up_s << " s; delivered "
                << log.truth().delivered << ", deliberator "
                << (stack.deliberator().Running() ? "still running" : "exited") << ")\n";
    } catch (const std::exception& e) {
      std::cerr << "bench_stack: run " << r + 1 << ": " << e.what() << "\n";
      return 1;
    }
  }
  std::sort(factors.begin(), factors.end());
  const double median = factors.size() % 2 == 1
                            ? factors[factors.size() / 2]
                            : (factors[factors.size() / 2 - 1] + factors[factors.size() / 2]) / 2;
  if (scratch && std::system(("rm -rf '" + out + "'").c_str()) != 0) {
    std::cerr << "bench_stack: could not remove " << out << "\n";
  }
  std::printf(
      "%s\n",
      dbhg::json::Dump({{"stack_realtime_factor", dbhg::json::Rounded(median, 1)}}).c_str());
  return 0;
}
