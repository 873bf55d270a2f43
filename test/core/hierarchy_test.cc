// Composites, gates, conditions, the hierarchy check (every rejection), building into the
// inactive arena and the swap at the tick boundary.

#include "core/hierarchy.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "core/arbiters/highest_activation.h"
#include "core/arbiters/utility_fusion.h"
#include "core/composite.h"
#include "test/core/describe.h"
#include "test/core/fake_behaviors.h"

namespace dbhg::test {
namespace {

using core::BuildError;
using core::Control;
using core::HierarchyDescription;
using core::RejectReason;

constexpr int kV = 1, kW = 2, kG = 4, kC = 8;

core::Registry FakeRegistry() {
  core::Registry r;
  RegisterFakes(&r);
  return r;
}

// A fake with a settable vote and velocity, constructed directly (no registry).
class Fixed final : public core::Behavior {
 public:
  Fixed(double vote, double v) : vote_(vote), v_(v) {}
  double vote_;
  double v_;

 protected:
  double DoTick(const core::State& /*s*/, core::Action* a) noexcept override {
    a->SetVelocity(v_);
    a->SetRotationVelocity(-v_);
    return vote_;
  }
};

TEST_CASE("fixed vector: push reports full, the base carries no capacity", "[core]") {
  core::FixedVector<int, 2> v;
  core::IFixedVector<int>& base = v;
  CHECK(base.push(1));
  CHECK(base.push(2));
  CHECK_FALSE(base.push(3));
  CHECK(base.size() == 2);
  core::FixedVector<int, 2> copy = v;
  copy[0] = 7;
  CHECK(v[0] == 1);  // the copy has its own storage
  CHECK(copy[0] == 7);
}

TEST_CASE("composite: nested composites pass on the winning leaf per control", "[core]") {
  // root utility_fusion { A: highest_activation { f0 (vote 2), f1 (vote 5) }, f2 (vote 1,
  // camera-only) }
  Fixed f0(2.0, 0.1), f1(5.0, 0.2);
  core::HighestActivationArbiter ha;
  core::UtilityFusionArbiter uf;
  core::FixedVector<core::Node*, 2> inner_children;
  core::FixedVector<core::Candidate, 2> inner_cands;
  core::CompositeBehavior inner(&ha, &inner_children, &inner_cands);
  core::FixedVector<core::Node*, 4> outer_children;
  core::FixedVector<core::Candidate, 4> outer_cands;
  core::CompositeBehavior outer(&uf, &outer_children, &outer_cands);
  class Cam final : public core::Behavior {
   protected:
    double DoTick(const core::State& /*s*/, core::Action* a) noexcept override {
      a->SetCamera({0.5F, 0.0F});
      a->SetVelocity(9.0);  // outside its declared controls: discarded
      return 1.0;
    }
  } cam;
  core::Node n_outer, n_inner, n0, n1, n2;
  n_outer.Configure({0, core::NodeKind::kArbiter, 0, core::kAllControls, 0, 100}, &outer, &outer);
  n_inner.Configure({1, core::NodeKind::kArbiter, 0, core::kAllControls, 0, 100}, &inner, &inner);
  n0.Configure({2, core::NodeKind::kBehavior, 0, kV | kW, 0, 10}, &f0, nullptr);
  n1.Configure({3, core::NodeKind::kBehavior, 0, kV | kW, 0, 10}, &f1, nullptr);
  n2.Configure({4, core::NodeKind::kBehavior, 0, kC, 0, 10}, &cam, nullptr);
  REQUIRE(inner.AddChild(&n0));
  REQUIRE(inner.AddChild(&n1));
  REQUIRE_FALSE(inner.AddChild(&n2));  // storage of 2: full
  REQUIRE(outer.AddChild(&n_inner));
  REQUIRE(outer.AddChild(&n2));

  core::State state;
  n_outer.Tick(state);
  const core::Action& a = n_outer.action();
  CHECK(a.velocity_m_s() == 0.2);
  CHECK(a.rotation_velocity_rad_s() == -0.2);
  CHECK(a.camera().pan_rad == 0.5F);
  CHECK(n_outer.winners()[0] == 3);
  CHECK(n_outer.winners()[1] == 3);
  CHECK(n_outer.winners()[2] == -1);
  CHECK(n_outer.winners()[3] == 4);
  CHECK(n_outer.vote() == 5.0);

  // The high voter drops out: the other leaf wins inside the inner composite.
  f1.vote_ = 0.0;
  n_outer.Tick(state);
  CHECK(n_outer.action().velocity_m_s() == 0.1);
  CHECK(n_outer.winners()[0] == 2);
  CHECK(n1.vote() == 0.0);
  CHECK(n1.action().empty());
}

TEST_CASE("node: votes are clamped into the declared range and counted", "[core]") {
  Fixed f(50.0, 1.0);
  core::Node n;
  n.Configure({0, core::NodeKind::kBehavior, 0, kV, 1.0, 7.0}, &f, nullptr);
  core::State s;
  n.Tick(s);
  CHECK(n.vote() == 7.0);
  CHECK(n.out_of_range_votes() == 1);
  CHECK_FALSE(n.action().Has(Control::kRotationVelocity));  // outside controls
  // NaN becomes 0 in Behavior::Tick, which is below this range's minimum: clamped up.
  f.vote_ = std::numeric_limits<double>::quiet_NaN();
  n.Tick(s);
  CHECK(n.vote() == 1.0);
  CHECK(n.out_of_range_votes() == 2);
  f.vote_ = 3.0;
  n.Tick(s);
  CHECK(n.vote() == 3.0);
  CHECK(n.out_of_range_votes() == 2);
}

HierarchyDescription TwoLeaves() {
  HierarchyDescription d;
  d.id = 10;
  d.name.Assign("two");
  d.nodes.push(Arbiter("highest_activation", -1));
  d.nodes.push(Leaf(0, 1, {{"vote", 2}, {"v", 0.3}, {"slot", 0}}, kV | kW));
  d.nodes.push(Leaf(0, 1, {{"vote", 4}, {"v", 0.6}, {"slot", 1}}, kV | kW));
  return d;
}

// A description is about 1 MB: many of them on one test's stack would overflow it.
std::unique_ptr<HierarchyDescription> TwoLeavesOnHeap() {
  auto d = std::make_unique<HierarchyDescription>();
  *d = TwoLeaves();
  return d;
}

TEST_CASE("gates: a closed gate votes 0 and acts on nothing, evaluated live every tick", "[core]") {
  core::Registry reg = FakeRegistry();
  core::HierarchyBuilder builder(&reg);
  core::HierarchySlot<> slot;
  HierarchyDescription d = TwoLeaves();
  d.conditions.push(Cond("x-above", {{"x", 1.0}}));
  d.conditions.push(Cond("holding"));
  // The strong leaf acts only while x > 1 and the gripper does not hold.
  d.nodes[2].gates.push({0, true});
  d.nodes[2].gates.push({1, false});
  BuildError e;
  REQUIRE(builder.Build(d, slot.hierarchy(), &e));
  core::Hierarchy& h = *slot.hierarchy();
  h.Reset();
  core::State s;
  core::Action a;

  h.Tick(s, &a);  // odometry never received: x-above is unknown, and unknown never opens a gate
  CHECK(h.conditions().value(0) == core::ConditionValue::kUnknown);
  CHECK_FALSE(h.node(2).gate_open());
  CHECK(h.node(2).vote() == 0.0);
  CHECK(a.velocity_m_s() == 0.3);
  CHECK(h.winners()[0] == 1);

  s.odometry.stamp_us = 0;
  s.odometry.pose.x_m = 2.0;
  h.Tick(s, &a);
  CHECK(h.conditions().value(0) == core::ConditionValue::kTrue);
  CHECK(h.conditions().value(1) == core::ConditionValue::kFalse);
  CHECK(h.node(2).gate_open());
  CHECK(h.node(2).vote() == 4.0);
  CHECK(a.velocity_m_s() == 0.6);
  CHECK(h.winners()[0] == 2);

  s.gripper.holding = true;  // second term fails: closed again, not latched
  h.Tick(s, &a);
  CHECK_FALSE(h.node(2).gate_open());
  CHECK(h.node(2).action().empty());
  CHECK(a.velocity_m_s() == 0.3);
}

TEST_CASE("gates: a closed gate on an arbiter silences its whole subtree", "[core]") {
  core::Registry reg = FakeRegistry();
  core::HierarchyBuilder builder(&reg);
  core::HierarchySlot<> slot;
  HierarchyDescription d;
  d.id = 3;
  d.nodes.push(Arbiter("utility_fusion", -1));
  d.nodes.push(Arbiter("highest_activation", 0));
  d.nodes.push(Leaf(1, 0, {{"vote", 3}, {"v", 1.0}, {"slot", 2}}, kV));
  d.nodes.push(Leaf(0, 0, {{"vote", 1}, {"pan", 0.2}}, kC));
  d.conditions.push(Cond("holding"));
  d.nodes[1].gates.push({0, true});
  BuildError e;
  REQUIRE(builder.Build(d, slot.hierarchy(), &e));
  core::Hierarchy& h = *slot.hierarchy();
  h.Reset();
  Log().Clear();
  core::State s;
  core::Action a;
  h.Tick(s, &a);
  CHECK_FALSE(h.node(1).gate_open());
  CHECK(h.node(2).gate_open());  // its own gate holds, but it was not ticked
  CHECK(h.node(2).vote() == 0.0);
  CHECK(Log().ticks[2] == 0);
  CHECK_FALSE(a.Has(Control::kVelocity));
  CHECK(a.Has(Control::kCamera));
  CHECK(h.winners()[3] == 3);
  s.gripper.holding = true;
  h.Tick(s, &a);
  CHECK(Log().ticks[2] == 1);
  CHECK(a.velocity_m_s() == 1.0);
  CHECK(h.winners()[0] == 2);
}

// Builds `d` and expects a rejection with `reason` whose detail contains `fragment`.
void ExpectReject(const HierarchyDescription& d, RejectReason reason, const char* fragment) {
  core::Registry reg = FakeRegistry();
  core::HierarchyBuilder builder(&reg);
  static core::HierarchySlot<> slot;
  BuildError e;
  CHECK_FALSE(builder.Build(d, slot.hierarchy(), &e));
  CHECK(e.reason == reason);
  INFO("detail: " << e.detail.c_str());
  CHECK(std::strstr(e.detail.c_str(), fragment) != nullptr);
  CHECK(slot.hierarchy()->empty());
}

TEST_CASE("check: every rejection names its reason", "[core]") {
  SECTION("no nodes") {
    auto dp = std::make_unique<HierarchyDescription>();
    HierarchyDescription& d = *dp;
    d.id = 1;
    ExpectReject(d, RejectReason::kShape, "no nodes");
  }
  SECTION("id not positive") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.id = 0;
    ExpectReject(d, RejectReason::kParameter, "hierarchy_id");
  }
  SECTION("root with a parent") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[0].parent = 1;
    ExpectReject(d, RejectReason::kShape, "node 0 is the root");
  }
  SECTION("parent out of range") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[2].parent = 7;
    ExpectReject(d, RejectReason::kShape, "parent 7 out of range 0..2");
  }
  SECTION("second root") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[2].parent = -1;
    ExpectReject(d, RejectReason::kShape, "second root");
  }
  SECTION("cycle") {
    auto dp = std::make_unique<HierarchyDescription>();
    HierarchyDescription& d = *dp;
    d.id = 5;
    d.nodes.push(Arbiter("highest_activation", -1));
    d.nodes.push(Arbiter("highest_activation", 2));
    d.nodes.push(Arbiter("highest_activation", 1));
    d.nodes.push(Leaf(0, 0, {}));
    ExpectReject(d, RejectReason::kShape, "cycle");
  }
  SECTION("parent later in the array (not pre-order)") {
    auto dp = std::make_unique<HierarchyDescription>();
    HierarchyDescription& d = *dp;
    d.id = 5;
    d.nodes.push(Arbiter("highest_activation", -1));
    d.nodes.push(Leaf(2, 0, {}));
    d.nodes.push(Arbiter("highest_activation", 0));
    ExpectReject(d, RejectReason::kShape, "pre-order");
  }
  SECTION("arbiter without children") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes.push(Arbiter("utility_fusion", 0));
    ExpectReject(d, RejectReason::kShape, "needs children");
  }
  SECTION("behavior with children") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes.push(Leaf(1, 0, {}));
    ExpectReject(d, RejectReason::kShape, "cannot have children");
  }
  SECTION("unknown behavior") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[1].type.Assign("teleport");
    ExpectReject(d, RejectReason::kUnknownBehavior, "teleport");
  }
  SECTION("unknown arbiter") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[0].type.Assign("subsumption");
    ExpectReject(d, RejectReason::kUnknownArbiter, "subsumption");
  }
  SECTION("unknown predicate") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.conditions.push(Cond("target-visible"));
    ExpectReject(d, RejectReason::kUnknownPredicate, "target-visible");
  }
  SECTION("predicate refuses its parameters") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.conditions.push(Cond("x-above"));
    ExpectReject(d, RejectReason::kParameter, "needs a number 'x'");
  }
  SECTION("NaN parameter") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[1].params.AddNumber("gain", std::numeric_limits<double>::quiet_NaN());
    ExpectReject(d, RejectReason::kParameter, "'gain' is not finite");
  }
  SECTION("NaN condition parameter") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.conditions.push(Cond("x-above", {{"x", std::numeric_limits<double>::infinity()}}));
    ExpectReject(d, RejectReason::kParameter, "'x' is not finite");
  }
  SECTION("vote range") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[1].vote_min = 5.0;
    d.nodes[1].vote_max = 1.0;
    ExpectReject(d, RejectReason::kParameter, "vote range");
  }
  SECTION("controls outside the vocabulary") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[1].controls = 0x30;
    ExpectReject(d, RejectReason::kParameter, "controls");
  }
  SECTION("data mask outside the vocabulary") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.data_mask = 0x200;
    ExpectReject(d, RejectReason::kParameter, "data_mask");
  }
  SECTION("gate names a missing condition") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[1].gates.push({0, true});
    ExpectReject(d, RejectReason::kGate, "condition 0 of 0");
  }
  SECTION("behavior refuses its parameters") {
    auto dp = TwoLeavesOnHeap();
    HierarchyDescription& d = *dp;
    d.nodes[2].params.AddNumber("fail", 1);
    ExpectReject(d, RejectReason::kParameter, "refused as scripted");
  }
  SECTION("over capacity: the arena cannot hold the behaviors") {
    auto dp = std::make_unique<HierarchyDescription>();
    HierarchyDescription& d = *dp;
    d.id = 9;
    d.nodes.push(Arbiter("highest_activation", -1));
    d.nodes.push(Leaf(0, 0, {}, kV, "huge"));
    d.nodes.push(Leaf(0, 0, {}, kV, "huge"));
    ExpectReject(d, RejectReason::kCapacity, "arena full");
  }
}

TEST_CASE("build: destroys what the arena held before", "[core]") {
  core::Registry reg = FakeRegistry();
  core::HierarchyBuilder builder(&reg);
  core::HierarchySlot<> slot;
  Log().Clear();
  BuildError e;
  REQUIRE(builder.Build(TwoLeaves(), slot.hierarchy(), &e));
  CHECK(slot.hierarchy()->node_count() == 3);
  CHECK(slot.hierarchy()->arena_used_bytes() > 0);
  REQUIRE(builder.Build(TwoLeaves(), slot.hierarchy(), &e));
  CHECK(Log().destroyed[0] == 1);
  CHECK(Log().destroyed[1] == 1);
}

TEST_CASE("runner: a staged hierarchy swaps in at the tick boundary, not before", "[core]") {
  core::Registry reg = FakeRegistry();
  core::HierarchyRunner runner(&reg);
  Log().Clear();
  BuildError e;
  core::State s;
  core::Action a;
  CHECK(runner.active() == nullptr);  // AllStop until a hierarchy arrives

  REQUIRE(runner.Stage(TwoLeaves(), &e) == core::HierarchyRunner::StageStatus::kStaged);
  CHECK(runner.active() == nullptr);  // still the old one until the boundary
  CHECK(runner.BeginTick());
  REQUIRE(runner.active() != nullptr);
  CHECK(runner.active_id() == 10);
  CHECK(Log().resets[0] == 1);  // swapped in: reset
  runner.active()->Tick(s, &a);
  CHECK(a.velocity_m_s() == 0.6);

  // The next hierarchy is built into the other arena while this one keeps ticking.
  HierarchyDescription next = TwoLeaves();
  next.id = 11;
  next.nodes[1].params.Clear();
  next.nodes[1].params.AddNumber("vote", 9);
  next.nodes[1].params.AddNumber("v", -0.1);
  next.nodes[1].params.AddNumber("slot", 3);
  REQUIRE(runner.Stage(next, &e) == core::HierarchyRunner::StageStatus::kStaged);
  CHECK(runner.active_id() == 10);
  runner.active()->Tick(s, &a);
  CHECK(a.velocity_m_s() == 0.6);
  CHECK(Log().destroyed[0] == 0);  // the running hierarchy was not touched
  CHECK(Log().ticks[3] == 0);
  CHECK(runner.BeginTick());
  CHECK(runner.active_id() == 11);
  runner.active()->Tick(s, &a);
  CHECK(a.velocity_m_s() == -0.1);
  CHECK(Log().ticks[3] == 1);
  CHECK_FALSE(runner.BeginTick());  // nothing pending

  SECTION("resending the running id is ignored") {
    CHECK(runner.Stage(next, &e) == core::HierarchyRunner::StageStatus::kIgnored);
    CHECK_FALSE(runner.BeginTick());
  }
  SECTION("a reused id is rejected and the running hierarchy stays") {
    CHECK(runner.Stage(TwoLeaves(), &e) == core::HierarchyRunner::StageStatus::kRejected);
    CHECK(e.reason == RejectReason::kDuplicateId);
    CHECK_FALSE(runner.BeginTick());
    CHECK(runner.active_id() == 11);
  }
  SECTION("a rejected message leaves the running hierarchy untouched") {
    HierarchyDescription bad = TwoLeaves();
    bad.id = 12;
    bad.nodes[1].type.Assign("nope");
    CHECK(runner.Stage(bad, &e) == core::HierarchyRunner::StageStatus::kRejected);
    CHECK(e.reason == RejectReason::kUnknownBehavior);
    CHECK_FALSE(runner.BeginTick());
    runner.active()->Tick(s, &a);
    CHECK(a.velocity_m_s() == -0.1);
  }
  SECTION("a refused message does not drop a hierarchy staged before it") {
    HierarchyDescription third = TwoLeaves();
    third.id = 13;
    REQUIRE(runner.Stage(third, &e) == core::HierarchyRunner::StageStatus::kStaged);
    HierarchyDescription bad = TwoLeaves();
    bad.id = 14;
    bad.conditions.push(Cond("no-such-condition"));
    CHECK(runner.Stage(bad, &e) == core::HierarchyRunner::StageStatus::kRejected);
    CHECK(e.reason == RejectReason::kUnknownPredicate);
    CHECK(runner.BeginTick());
    CHECK(runner.active_id() == 13);
  }
  SECTION("a change due at a later frame waits for that frame's boundary") {
    // Lockstep: a hierarchy the sequencer sent while acting on frame 7 runs from frame 8, also
    // when it arrived before the controller ticked frame 7 (docs/CONTRACTS.md, "Lockstep").
    HierarchyDescription third = TwoLeaves();
    third.id = 13;
    REQUIRE(runner.Stage(third, &e, 8) == core::HierarchyRunner::StageStatus::kStaged);
    CHECK_FALSE(runner.BeginTick(7));
    CHECK(runner.active_id() == 11);
    CHECK(runner.BeginTick(8));
    CHECK(runner.active_id() == 13);
    runner.StageClear(10);
    CHECK_FALSE(runner.BeginTick(9));
    CHECK(runner.active_id() == 13);
    CHECK(runner.BeginTick(10));
    CHECK(runner.active() == nullptr);
  }
  SECTION("clear returns to AllStop at the boundary") {
    runner.StageClear();
    CHECK(runner.active_id() == 11);
    CHECK(runner.BeginTick());
    CHECK(runner.active() == nullptr);
  }
}

}  // namespace
}  // namespace dbhg::test

namespace dbhg::test {
namespace {

// Every arbiter through a built hierarchy of Scripted behaviors, nested under a utility_fusion
// root beside a camera-only behavior: the winners per control reported by the hierarchy trace
// through the composite to the leaf.
struct Scripts {
  core::Registry registry = FakeRegistry();
  core::HierarchyBuilder builder{&registry};
  core::HierarchySlot<> slot;
  core::Action action;

  // root utility_fusion { 1: <arbiter> { leaves... }, last: camera leaf (vote 1) }
  core::Hierarchy& Build(const char* arbiter, std::initializer_list<core::NodeDescription> leaves) {
    HierarchyDescription d;
    d.id = 1;
    d.seed = 99;
    d.nodes.push(Arbiter("utility_fusion", -1));
    d.nodes.push(Arbiter(arbiter, 0));
    for (core::NodeDescription leaf : leaves) {
      leaf.parent = 1;
      REQUIRE(d.nodes.push(leaf));
    }
    d.nodes.push(Leaf(0, 0, {{"vote", 1}, {"pan", 0.25}}, kC));
    BuildError e;
    INFO(e.detail.c_str());
    REQUIRE(builder.Build(d, slot.hierarchy(), &e));
    slot.hierarchy()->Reset();
    return *slot.hierarchy();
  }
  const core::Node::Winners& Tick() {
    core::State s;
    slot.hierarchy()->Tick(s, &action);
    return slot.hierarchy()->winners();
  }
};

TEST_CASE("arbiters with scripted behaviors: highest_activation", "[core]") {
  Scripts t;
  // Rank over vote: node 3 (rank 2, vote 1) beats node 2 (rank 1, vote 9); its whole action only.
  t.Build("highest_activation", {Leaf(1, 1, {{"vote", 9}, {"v", 0.1}, {"w", 0.1}}, kV | kW),
                                 Leaf(1, 2, {{"vote", 1}, {"v", 0.2}}, kV | kW),
                                 Leaf(1, 2, {{"vote", 0}, {"v", 0.3}}, kV | kW)});
  auto w = t.Tick();
  CHECK(w[0] == 3);
  CHECK(w[1] == -1);  // the winner leaves rotation unset: nobody else supplies it
  CHECK(w[3] == 5);   // camera from the sibling of the composite
  CHECK(t.action.velocity_m_s() == 0.2);
  CHECK_FALSE(t.action.Has(Control::kRotationVelocity));
  // A full tie goes to the earlier child.
  t.Build("highest_activation",
          {Leaf(1, 1, {{"vote", 3}, {"v", 0.1}}, kV), Leaf(1, 1, {{"vote", 3}, {"v", 0.2}}, kV)});
  CHECK(t.Tick()[0] == 2);
  // All votes zero: nothing from the composite, the camera still acts.
  t.Build("highest_activation",
          {Leaf(1, 5, {{"vote", 0}, {"v", 0.1}}, kV), Leaf(1, 1, {{"vote", 0}, {"v", 0.2}}, kV)});
  w = t.Tick();
  CHECK(w[0] == -1);
  CHECK(w[3] == 4);
  CHECK_FALSE(t.action.Has(Control::kVelocity));
  CHECK(t.slot.hierarchy()->node(1).vote() == 0.0);
}

TEST_CASE("arbiters with scripted behaviors: utility_fusion", "[core]") {
  Scripts t;
  t.Build("utility_fusion", {Leaf(1, 9, {{"vote", 2}, {"v", 0.1}, {"w", 0.1}}, kV | kW),
                             Leaf(1, 0, {{"vote", 5}, {"w", -0.5}}, kW),
                             Leaf(1, 0, {{"vote", 5}, {"w", -0.9}, {"grip", 2}}, kW | kG)});
  const auto w = t.Tick();
  CHECK(w[0] == 2);  // only node 2 sets velocity
  CHECK(w[1] == 3);  // vote 5 beats 2 (rank ignored), the earlier of the two fives
  CHECK(w[2] == 4);  // disjoint control: acts together
  CHECK(t.action.rotation_velocity_rad_s() == -0.5);
  CHECK(t.action.gripper() == core::GripperCommand::kClose);
  CHECK(t.slot.hierarchy()->node(1).vote() == 5.0);
}

TEST_CASE("arbiters with scripted behaviors: priority", "[core]") {
  Scripts t;
  t.Build("priority",
          {Leaf(1, 1, {{"vote", 9}, {"v", 0.1}, {"w", 0.1}}, kV | kW),
           Leaf(1, 3, {{"vote", 0.5}, {"w", 0.7}}, kW), Leaf(1, 3, {{"vote", 8}, {"w", 0.9}}, kW)});
  const auto w = t.Tick();
  CHECK(w[1] == 3);  // rank 3, earlier child: the vote size does not matter
  CHECK(w[0] == 2);  // the lower rank fills the control the higher ones do not set
  CHECK(t.action.rotation_velocity_rad_s() == 0.7);
  CHECK(t.action.velocity_m_s() == 0.1);
}

TEST_CASE("arbiters with scripted behaviors: monte_carlo is seeded and vote-proportional",
          "[core]") {
  Scripts t;
  t.Build("monte_carlo",
          {Leaf(1, 0, {{"vote", 1}, {"v", 0.1}}, kV), Leaf(1, 0, {{"vote", 3}, {"v", 0.2}}, kV)});
  std::array<int, 2> wins{};
  std::vector<int> first;
  for (int i = 0; i < 4000; ++i) {
    const int w = t.Tick()[0];
    REQUIRE((w == 2 || w == 3));
    ++wins[static_cast<std::size_t>(w - 2)];
    if (i < 32) first.push_back(w);
  }
  CHECK(static_cast<double>(wins[1]) / 4000.0 == Approx(0.75).margin(0.03));
  t.slot.hierarchy()->Reset();  // swapped in again: the same draws
  for (int i = 0; i < 32; ++i) CHECK(t.Tick()[0] == first[static_cast<std::size_t>(i)]);
}

}  // namespace
}  // namespace dbhg::test
