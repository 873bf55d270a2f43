// bench_controller: tick time of the controller on paper Table 6a's Find/Get as the sequencer's
// planner builds it from behaviors/lib.yaml for tools/plans/collect.yaml (its arbiters nested
// two deep, conditions and gates, 361 laser beams, 16 sonars, blobs), with the behaviors/
// implementations (the headline figures), and heap allocations per tick, counted over the whole
// run including hierarchy swaps. The same hierarchy with the stand-ins of bench_behaviors.h is
// reported beside it. Also the BehaviorTree.CPP comparison tree (DESIGN.md section 9): 6 trivial
// actions under 2 arbiters under a root. Prints one flat JSON object as its last line.
//   bench_controller [--ticks N]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "behaviors/registry.h"
#include "common/cli.h"
#include "common/json.h"
#include "core/controller/controller.h"
#include "core/controller/convert.h"
#include "core/hierarchy.h"
#include "lcmtypes/bus/ubf_status.h"
#include "test/common/alloc_counter.h"
#include "test/common/planned_hierarchy.h"
#include "test/core/bench_behaviors.h"
#include "test/core/find_get.h"
#include "test/core/laser_scene.h"
#include "test/core/sensor_script.h"

namespace {

using Clock = std::chrono::steady_clock;
using dbhg::controller::Controller;

double Percentile(std::vector<double> v, double q) {
  const auto k =
      std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

struct Run {
  double p50 = 0, p99 = 0, max = 0, allocs_per_tick = 0;
  double sense_p50 = 0, sense_p99 = 0;  // the frame's messages into the state, scan match included
  std::int64_t scan_matches = 0, scan_rejects = 0;
  std::uint64_t swaps = 0, winner_changes = 0;
  int nodes = 0;
  bool ok = false;
};

// Ticks `ticks` frames of scripted sensor data through a Controller running the hierarchies
// `make(id)` gives, a fresh one every 1000 ticks; times Controller::Tick, counts allocations.
template <class Make>
Run Measure(const dbhg::core::Registry* registry, Make make, int ticks) {
  Run run;
  auto controller = std::make_unique<Controller>(
      registry,
      dbhg::controller::ControllerConfig{dbhg::controller::Mode::kLockstep, 100'000, 500'000, {}});
  auto frame = std::make_unique<dbhg::test::SensorFrame>();
  auto cmd = std::make_unique<dbhg::cmd_t>();
  auto status = dbhg::bus::MakeUbfStatus();
  constexpr int kSwapEvery = 1000;
  const int swaps = ticks / kSwapEvery + 2;
  std::vector<std::unique_ptr<dbhg::core::HierarchyDescription>> messages;
  for (int i = 0; i < swaps; ++i) {
    messages.push_back(std::make_unique<dbhg::core::HierarchyDescription>(make(100 + i)));
  }
  std::vector<double> tick_us(static_cast<std::size_t>(ticks));
  std::vector<double> sense_us(static_cast<std::size_t>(ticks));
  auto feed = [&](std::int64_t k) {
    frame->Make(k);
    controller->OnOdometry(frame->odometry, 0);
    controller->OnSonar(frame->sonar, 0);
    controller->OnLaser(frame->laser, 0);
    controller->OnBlobs(frame->blobs, 0);
    controller->OnGripper(frame->gripper, 0);
    controller->OnBumpers(frame->bumpers, 0);
    controller->OnPower(frame->power);
  };
  // Warm-up (not measured): caches, branch predictors, the first hierarchy.
  controller->OnHierarchy({}, *messages[0]);
  for (int k = 0; k < 2000; ++k) {
    feed(k);
    controller->Tick(k * 100'000, k * 100'000, k, cmd.get(), status.get());
  }
  if (status->hierarchy_id != 100) {
    std::fprintf(stderr, "bench_controller: the hierarchy did not run (reason %d: %s)\n",
                 status->reject_reason, reinterpret_cast<const char*>(status->reject_detail));
    return run;
  }
  run.nodes = status->node_count;
  std::int16_t last_winner = -2;
  const std::uint64_t swaps_before = controller->swaps();
  dbhg::test::AllocationGuard guard;
  for (int i = 0; i < ticks; ++i) {
    const std::int64_t k = 2000 + i;
    if (i % kSwapEvery == 0) {
      controller->OnHierarchy({}, *messages[1 + static_cast<std::size_t>(i / kSwapEvery)]);
    }
    const Clock::time_point sensed = Clock::now();
    feed(k);
    sense_us[static_cast<std::size_t>(i)] =
        std::chrono::duration<double, std::micro>(Clock::now() - sensed).count();
    const Clock::time_point start = Clock::now();
    controller->Tick(k * 100'000, k * 100'000, k, cmd.get(), status.get());
    tick_us[static_cast<std::size_t>(i)] =
        std::chrono::duration<double, std::micro>(Clock::now() - start).count();
    if (status->winner[0] != last_winner) ++run.winner_changes;
    last_winner = status->winner[0];
  }
  run.allocs_per_tick = static_cast<double>(guard.total()) / ticks;
  run.swaps = controller->swaps() - swaps_before;
  if (status->state != dbhg::ubf_status_t::STATE_RUNNING) {
    std::fprintf(stderr, "bench_controller: not running at the end (state %d)\n", status->state);
    return run;
  }
  run.p50 = Percentile(tick_us, 0.50);
  run.p99 = Percentile(tick_us, 0.99);
  run.max = *std::max_element(tick_us.begin(), tick_us.end());
  run.sense_p50 = Percentile(sense_us, 0.50);
  run.sense_p99 = Percentile(sense_us, 0.99);
  run.scan_matches = controller->laser_odometry().matches();
  run.scan_rejects = controller->laser_odometry().rejects();
  run.ok = true;
  return run;
}

// The laser odometry on scans that match: two laps of a loop in a room with two boxes (the
// test's scene, test/core/laser_scene.h), the odometry turning 0.5 deg per metre too far. Times
// LaserOdometry::OnScan per scan; `matched` counts the accepted ones.
struct MatchTimes {
  double p50 = 0, p99 = 0;
  std::int64_t scans = 0, matched = 0;
};
MatchTimes MeasureScanMatch(int repeats) {
  namespace ls = dbhg::test::laser_scene;
  const std::vector<ls::Segment> room = ls::Room();
  const std::vector<dbhg::core::Pose2> path = ls::Loop(2);
  std::vector<dbhg::core::LaserData> scans;
  scans.reserve(path.size());
  for (const auto& p : path) scans.push_back(ls::Scan(room, p));
  std::vector<double> us;
  MatchTimes m;
  for (int r = 0; r < repeats; ++r) {
    auto lo = std::make_unique<dbhg::perception::LaserOdometry>();
    dbhg::core::Pose2 odometry = path.front();
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (k > 0) {
        dbhg::core::Pose2 step =
            dbhg::perception::Compose(dbhg::perception::Invert(path[k - 1]), path[k]);
        step.theta_rad += 0.5 * ls::kPi / 180.0 * std::hypot(step.x_m, step.y_m);
        odometry = dbhg::perception::Compose(odometry, step);
      }
      lo->Correct(odometry);
      const Clock::time_point start = Clock::now();
      lo->OnScan(scans[k], static_cast<std::int64_t>(k) * 100'000);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
    }
    m.matched += lo->matches();
  }
  m.scans = static_cast<std::int64_t>(us.size());
  m.p50 = Percentile(us, 0.50);
  m.p99 = Percentile(us, 0.99);
  return m;
}

// The headline hierarchy: paper Table 6a's Find/Get as the sequencer's planner builds it from
// behaviors/lib.yaml for tools/plans/collect.yaml (both sensors), as the controller receives it.
dbhg::core::HierarchyDescription PlannedFindGet() {
  using dbhg::test::PlanHierarchy;
  return PlanHierarchy({dbhg::test::ShippedLibrary()}, dbhg::test::ShippedPlan("collect.yaml"),
                       "Find/Get", 1)
      .description;
}

dbhg::core::HierarchyDescription WithId(dbhg::core::HierarchyDescription d, std::int64_t id) {
  d.id = id;
  d.seed = static_cast<std::uint64_t>(id);
  return d;
}

int BehaviorCount(const dbhg::core::HierarchyDescription& d) {
  int n = 0;
  for (const auto& node : d.nodes) n += node.kind == dbhg::core::NodeKind::kBehavior ? 1 : 0;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  int ticks = 50'000;
  dbhg::cli::Program program(
      "bench_controller",
      "usage: bench_controller [--ticks N]\n"
      "The controller's tick on the Find/Get hierarchy, and a trivial tree.");
  program.app()
      .add_option("--ticks", ticks, "ticks to measure (>= 1000, default 50000)")
      ->check(dbhg::cli::Integer(1000, 1'000'000'000));
  if (auto rc = program.Parse(argc, argv)) return *rc;

  auto registry = std::make_unique<dbhg::core::Registry>();
  if (!dbhg::behaviors::RegisterAll(registry.get())) {
    std::fprintf(stderr, "bench_controller: behaviors::RegisterAll failed\n");
    return 1;
  }
  dbhg::test::bench::Register(registry.get());  // stand-ins under their own names

  dbhg::core::HierarchyDescription planned;
  try {
    planned = PlannedFindGet();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_controller: %s\n", e.what());
    return 1;
  }
  const dbhg::core::HierarchyDescription stand_ins = dbhg::test::bench::WithStandIns(planned);
  const int behaviors = BehaviorCount(planned);
  const Run real = Measure(
      registry.get(), [&](std::int64_t id) { return WithId(planned, id); }, ticks);
  const Run stand_in = Measure(
      registry.get(), [&](std::int64_t id) { return WithId(stand_ins, id); }, ticks);
  if (!real.ok || !stand_in.ok) return 1;

  // The comparison tree, on the hierarchy alone (what a behavior tree's tick does).
  dbhg::core::HierarchyBuilder builder(registry.get());
  auto slot = std::make_unique<dbhg::core::HierarchySlot<>>();
  dbhg::core::BuildError error;
  if (!builder.Build(dbhg::test::bench::Trivial8(1), slot->hierarchy(), &error)) {
    std::fprintf(stderr, "bench_controller: trivial tree rejected: %s\n", error.detail.c_str());
    return 1;
  }
  dbhg::core::State state;
  dbhg::core::Action action;
  constexpr int kInner = 100;  // ticks per sample: one tick is near the clock's resolution
  std::vector<double> trivial_us(static_cast<std::size_t>(ticks / 10));
  dbhg::test::AllocationGuard trivial_guard;
  for (std::size_t i = 0; i < trivial_us.size(); ++i) {
    const Clock::time_point start = Clock::now();
    for (int j = 0; j < kInner; ++j) {
      state.tick = static_cast<std::int64_t>(i) * kInner + j;
      slot->hierarchy()->Tick(state, &action);
    }
    trivial_us[i] =
        std::chrono::duration<double, std::micro>(Clock::now() - start).count() / kInner;
  }
  const std::uint64_t trivial_allocations = trivial_guard.total();
  const double t50 = Percentile(trivial_us, 0.50);

  auto report = [&](const char* what, const Run& r) {
    std::printf("%s: %d nodes (%d behaviors), 361 beams; %d ticks, %llu swaps\n", what, r.nodes,
                behaviors, ticks, static_cast<unsigned long long>(r.swaps));
    std::printf(
        "  Controller::Tick p50 %.3f us, p99 %.3f us, max %.3f us; velocity winner changed %llu "
        "times; "
        "%.4f allocations per tick\n",
        r.p50, r.p99, r.max, static_cast<unsigned long long>(r.winner_changes), r.allocs_per_tick);
    std::printf(
        "  the frame's messages into the state (laser odometry included: %lld scans matched, %lld "
        "refused) p50 %.3f us, p99 %.3f us\n",
        static_cast<long long>(r.scan_matches), static_cast<long long>(r.scan_rejects), r.sense_p50,
        r.sense_p99);
  };
  const MatchTimes match = MeasureScanMatch(5);
  report("Find/Get as planned from lib.yaml, behaviors/ implementations", real);
  report("the same Find/Get, bench stand-ins", stand_in);
  std::printf(
      "Comparison tree (6 trivial actions, 2 arbiters, root; 9 nodes): Hierarchy::Tick p50 %.3f us "
      "(%.1f ns per node), %llu allocations; BehaviorTree.CPP 4.10: 1.87 us, 11 allocations per "
      "tick\n",
      t50, t50 * 1000.0 / 9.0, static_cast<unsigned long long>(trivial_allocations));
  std::printf(
      "Laser odometry, scans that match (room loop, %lld scans, %lld accepted): OnScan p50 %.2f "
      "us, "
      "p99 %.2f us\n",
      static_cast<long long>(match.scans), static_cast<long long>(match.matched), match.p50,
      match.p99);
  using dbhg::json::Rounded;
  const dbhg::json::Json figures = {
      {"controller_tick_p50_us", Rounded(real.p50, 3)},
      {"controller_tick_p99_us", Rounded(real.p99, 3)},
      {"controller_tick_max_us", Rounded(real.max, 3)},
      {"controller_allocs_per_tick", Rounded(real.allocs_per_tick, 4)},
      {"controller_stand_in_tick_p50_us", Rounded(stand_in.p50, 3)},
      {"controller_stand_in_tick_p99_us", Rounded(stand_in.p99, 3)},
      {"controller_stand_in_allocs_per_tick", Rounded(stand_in.allocs_per_tick, 4)},
      {"controller_trivial_tree_tick_p50_us", Rounded(t50, 4)},
      {"controller_trivial_tree_allocs", trivial_allocations},
      {"controller_sense_p50_us", Rounded(real.sense_p50, 3)},
      {"controller_sense_p99_us", Rounded(real.sense_p99, 3)},
      {"laser_odometry_match_p50_us", Rounded(match.p50, 2)},
      {"laser_odometry_match_p99_us", Rounded(match.p99, 2)}};
  std::printf("%s\n", dbhg::json::Dump(figures).c_str());
  return 0;
}
