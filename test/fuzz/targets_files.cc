// File-loader targets: the bytes are the text of a file. A loader either returns a result or
// throws its typed error (naming file, line, column and field); any other exception, a crash or a
// sanitizer report is a finding. What a loader accepts is then used as its program would use it.

#include <cstdio>
#include <exception>
#include <string>

#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sequencer/script.h"
#include "sim_ode/simulator.h"
#include "sim_ode/world.h"
#include "test/fuzz/targets.h"
#include "tools/deliberator/plan.h"

namespace dbhg::fuzz {
namespace {

std::string Text(const std::uint8_t* d, std::size_t n) {
  return std::string(reinterpret_cast<const char*>(d), n);
}

/// Runs `load`: true when it returned, false when it threw its typed `Error`; any other
/// exception is a finding.
template <class Error, class F>
bool Load(const char* loader, F load) {
  try {
    load();
    return true;
  } catch (const Error&) {
    return false;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s threw an untyped error: %s\n", loader, e.what());
    Fail("a loader threw something other than its typed error");
  }
}

const sequencer::Library& ShippedLibrary() {
  static const sequencer::Library library =
      sequencer::LoadLibrary({DBHG_SOURCE_DIR "/behaviors/lib.yaml"});
  return library;
}
// The library the tests' scripts are written against.
const sequencer::Library& ScriptLibrary() {
  static const sequencer::Library library =
      sequencer::LoadLibrary({DBHG_SOURCE_DIR "/test/fixtures/sequencer/scripts/lib.yaml"});
  return library;
}
const std::vector<sequencer::Op>& ShippedOps() {
  static const std::vector<sequencer::Op> ops =
      sequencer::LoadOps(DBHG_SOURCE_DIR "/tools/plans/collect.yaml");
  return ops;
}
sequencer::PlanResult Plan(const sequencer::Library& lib, const sequencer::Op& op,
                           const sequencer::PlanContext& context) {
  return sequencer::PlanOp(lib, op, context);
}

}  // namespace

int FuzzLibrary(const std::uint8_t* d, std::size_t n) {
  sequencer::Library lib;
  if (!Load<sequencer::LoadError>("LoadLibraryFromString", [&] {
        lib = sequencer::LoadLibraryFromString(Text(d, n), "fuzz_lib.yaml");
      })) {
    return 0;
  }
  (void)sequencer::LibraryWarnings(lib);
  (void)sequencer::LibraryToJson(lib);
  for (const auto& op : ShippedOps()) (void)Plan(lib, op, sequencer::PlanContext{});
  return 0;
}

int FuzzOpPlan(const std::uint8_t* d, std::size_t n) {
  const std::string text = Text(d, n);
  Load<sequencer::LoadError>("LoadOpsFromString", [&] {
    for (const auto& op : sequencer::LoadOpsFromString(text, "fuzz_ops.yaml")) {
      (void)Plan(ShippedLibrary(), op, sequencer::PlanContext{});
    }
  });
  // The deliberator reads the same file, with its own `deliberator:` section.
  Load<deliberator::PlanError>("deliberator::ParsePlan", [&] {
    const deliberator::Plan plan = deliberator::ParsePlan(text, "fuzz_plan.yaml");
    for (const auto& op : plan.ops) {
      for (const auto& target : plan.deliberator.targets) {
        (void)deliberator::OpForTarget(op, target);
      }
    }
  });
  return 0;
}

int FuzzWorld(const std::uint8_t* d, std::size_t n) {
  sim::WorldSpec world;
  if (!Load<sim::WorldError>("ParseWorld",
                             [&] { world = sim::ParseWorld(Text(d, n), "fuzz_world.yaml"); })) {
    return 0;
  }
  // A world the loader accepts can be simulated: build it, step one frame, publish it.
  sim::Simulator simulator(world, sim::SimOptions{});
  auto frame = std::make_unique<sim::FrameMessages>();
  simulator.BuildFrame(true, frame.get());
  simulator.Step();
  simulator.BuildFrame(true, frame.get());
  return 0;
}

int FuzzScript(const std::uint8_t* d, std::size_t n) {
  sequencer::Script script;
  if (!Load<sequencer::LoadError>("LoadScriptFromString", [&] {
        script = sequencer::LoadScriptFromString(Text(d, n), "fuzz_script.yaml");
      })) {
    return 0;
  }
  // Run what is short enough to run within a fuzz iteration (a script may ask for up to 10^6 s
  // of executive time; see docs/RELIABILITY.md).
  std::int64_t last = 0;
  for (const auto& e : script.events) last = std::max(last, e.time_us);
  const std::int64_t end = script.end_us >= 0 ? script.end_us : last + 3'000'000;
  if (script.tick_us > 0 && end / script.tick_us <= 2'000) {
    (void)sequencer::RunScript(ScriptLibrary(), script, &Plan, nullptr);
  }
  return 0;
}

}  // namespace dbhg::fuzz
