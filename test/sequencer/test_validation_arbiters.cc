// One arbitration semantics: on random hierarchies and random condition assignments, the
// validator's abstract model (sequencer/validation.cc) picks the same winner per control as the
// runtime (core::Hierarchy::Tick with core/arbiters/): gates, votes, ranks, tie-breaks and
// nesting included.

#include <catch2/catch.hpp>

#include <array>
#include <memory>
#include <random>
#include <set>
#include <string>

#include "core/hierarchy.h"
#include "core/registry.h"
#include "sequencer/validation.h"

namespace {

namespace core = dbhg::core;
namespace seq = dbhg::sequencer;

constexpr int kConditions = 8;
// The value each probe condition has in this round of the test.
std::array<bool, kConditions> g_truth{};
const std::array<std::string, kConditions> kNames = {"c0", "c1", "c2", "c3",
                                                     "c4", "c5", "c6", "c7"};

struct IndexArgs {
  int index = 0;
};
const char* ConfigureIndex(const core::Params& p, IndexArgs* a) noexcept {
  a->index = static_cast<int>(p.NumberOr("index", 0.0));
  return a->index >= 0 && a->index < kConditions ? nullptr : "index out of range";
}
core::ConditionValue Probe(const core::State& /*s*/, const IndexArgs& a) noexcept {
  return core::FromBool(g_truth[static_cast<std::size_t>(a.index)]);
}

// The abstract model's behavior without passive conditions or adds: in context whenever its gate
// holds, then votes its maximum and sets every control (the node keeps its declared ones).
class Constant final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& p) noexcept override {
    vote_ = p.NumberOr("vote", 1.0);
    return core::ConfigureResult::Ok();
  }
  double DoTick(const core::State& /*s*/, core::Action* a) noexcept override {
    a->SetVelocity(vote_);
    a->SetRotationVelocity(vote_);
    a->SetGripper(core::GripperCommand::kOpen);
    a->SetCamera(core::CameraCommand{});
    return vote_;
  }

 private:
  double vote_ = 1.0;
};

struct Random {
  std::mt19937 rng;
  int Pick(int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); }
};

// Adds node `parent`'s subtree in pre-order; arbiters get 1..4 children.
void AddSubtree(Random* r, int parent, int depth, core::HierarchyDescription* d,
                seq::ValidationProblem* problem) {
  static const char* kArbiters[] = {"highest_activation", "utility_fusion", "priority"};
  const int index = static_cast<int>(d->nodes.size());
  core::NodeDescription* n = d->nodes.emplace();
  n->parent = parent;
  n->rank = r->Pick(3);
  const int gates = r->Pick(3) == 0 ? 1 + r->Pick(2) : 0;
  for (int g = 0; g < gates; ++g) {
    n->gates.push({static_cast<std::int16_t>(r->Pick(kConditions)), r->Pick(2) == 0});
  }
  const bool arbiter = parent < 0 || (depth < 3 && r->Pick(3) == 0);
  if (arbiter) {
    n->kind = core::NodeKind::kArbiter;
    n->type.Assign(kArbiters[r->Pick(3)]);
    n->name.Assign("arbiter");
    n->vote_max = 100.0;
    if (parent < 0) n->gates.clear();  // the root's gate would only stop everything
    const int children = 1 + r->Pick(4);
    for (int c = 0; c < children && d->nodes.size() < 40; ++c) {
      AddSubtree(r, index, depth + 1, d, problem);
    }
    return;
  }
  n->kind = core::NodeKind::kBehavior;
  n->type.Assign("constant");
  n->name.Assign("B" + std::to_string(index));
  n->vote_min = 0.0;
  n->vote_max = 1 + r->Pick(4);
  n->controls = r->Pick(16);
  n->params.AddNumber("vote", n->vote_max);
  problem->behaviors.push_back({index, {}, {}, {}, false});
}

}  // namespace

TEST_CASE("validation arbitrates as the runtime: random hierarchies and assignments",
          "[validation][arbiters]") {
  core::Registry registry;
  REQUIRE(registry.behaviors.Add<Constant>("constant"));
  for (const auto& name : kNames) REQUIRE(registry.predicates.Add<Probe, ConfigureIndex>(name));
  const core::HierarchyBuilder builder(&registry);
  auto slot = std::make_unique<core::HierarchySlot<>>();
  auto d = std::make_unique<core::HierarchyDescription>();
  Random r{std::mt19937(20110701U)};
  int compared = 0;
  int with_winner = 0;
  for (int trial = 0; trial < 300; ++trial) {
    d->Clear();
    d->id = trial + 1;
    seq::ValidationProblem problem;
    problem.hierarchy = d.get();
    AddSubtree(&r, -1, 0, d.get(), &problem);
    for (int c = 0; c < kConditions; ++c) {
      core::ConditionDescription* cond = d->conditions.emplace();
      cond->name.Assign(kNames[static_cast<std::size_t>(c)]);
      cond->params.AddNumber("index", c);
    }
    // The node budget can leave an arbiter without children: not a hierarchy, skipped.
    core::BuildError error;
    if (!builder.Build(*d, slot->hierarchy(), &error)) {
      INFO(error.detail.c_str());
      REQUIRE(error.reason == core::RejectReason::kShape);
      continue;
    }
    for (int round = 0; round < 8; ++round) {
      std::set<std::string> truth;
      for (int c = 0; c < kConditions; ++c) {
        g_truth[static_cast<std::size_t>(c)] = r.Pick(2) == 0;
        if (g_truth[static_cast<std::size_t>(c)]) truth.insert(kNames[static_cast<std::size_t>(c)]);
      }
      core::State state;
      core::Action action;
      slot->hierarchy()->Tick(state, &action);
      const auto expected = seq::AbstractWinners(problem, truth);
      const auto& actual = slot->hierarchy()->winners();
      for (int c = 0; c < core::kControlCount; ++c) {
        INFO("trial " << trial << " round " << round << " control " << c);
        CHECK(actual[static_cast<std::size_t>(c)] == expected[static_cast<std::size_t>(c)]);
        with_winner += expected[static_cast<std::size_t>(c)] >= 0 ? 1 : 0;
      }
      ++compared;
    }
  }
  // The comparison covered many hierarchies, most with someone acting.
  CHECK(compared >= 1000);
  CHECK(with_winner >= compared);
}
