// The arbitration rule of DESIGN.md section 12: groups by shared controls, highest_activation
// per group, utility_fusion over groups, child order, and the hierarchy's pre-order layout.

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "sequencer/arbitration.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"

namespace seq = dbhg::sequencer;
using dbhg::core::Control;

namespace {

seq::BehaviorDesc Desc(const std::string& name, std::vector<Control> controls, double vote_max,
                       std::vector<dbhg::core::DataSource> data = {}) {
  seq::BehaviorDesc d;
  d.name = name;
  d.implementation = "impl_" + name;
  d.controls = std::move(controls);
  d.vote_max = vote_max;
  d.data = std::move(data);
  return d;
}

seq::PlannedBehavior Planned(const seq::BehaviorDesc& d, int rank, int seq_step, int key) {
  seq::PlannedBehavior p;
  p.desc = &d;
  p.rank = rank;
  p.seq = seq_step;
  p.order_key = key;
  return p;
}

std::vector<std::string> Names(const dbhg::core::HierarchyDescription& h) {
  std::vector<std::string> out;
  for (const auto& n : h.nodes) out.emplace_back(n.name.view());
  return out;
}

std::string Build(const std::vector<seq::PlannedBehavior>& plan,
                  const std::vector<std::string>& extra, dbhg::core::HierarchyDescription* h) {
  std::string error;
  const std::string root = seq::BuildHierarchy(plan, extra, {}, h, &error);
  INFO(error);
  CHECK(error.empty());
  return root;
}

}  // namespace

TEST_CASE("behaviors sharing a control form one highest_activation group", "[arbitration]") {
  const auto go = Desc("GoToXY", {Control::kVelocity, Control::kRotationVelocity}, 3);
  const auto lao = Desc("LaserAroundObstacle", {Control::kVelocity, Control::kRotationVelocity}, 7);
  const auto sao = Desc("SonarAroundObstacle", {Control::kVelocity, Control::kRotationVelocity}, 4);
  const std::vector<seq::PlannedBehavior> plan = {Planned(go, 1, 1, 0), Planned(lao, 2, 1, 1),
                                                  Planned(sao, 2, 1, 2)};
  dbhg::core::HierarchyDescription h;
  CHECK(Build(plan, {}, &h) == "highest_activation");
  // Rank first (larger first), then the maximum vote.
  CHECK(Names(h) ==
        std::vector<std::string>{"root", "LaserAroundObstacle", "SonarAroundObstacle", "GoToXY"});
  CHECK(h.nodes[0].kind == dbhg::core::NodeKind::kArbiter);
  CHECK(h.nodes[0].rank == 2);
  CHECK(h.nodes[0].vote_max == 7);
  for (std::size_t i = 1; i < h.nodes.size(); ++i) CHECK(h.nodes[i].parent == 0);
}

TEST_CASE("disjoint controls: utility_fusion over groups, lone members sit under the root",
          "[arbitration]") {
  const auto wall = Desc("WallFollow", {Control::kVelocity, Control::kRotationVelocity}, 2);
  const auto approach = Desc("ApproachTarget", {Control::kVelocity}, 5);
  const auto locate = Desc("LocateTarget", {Control::kCamera}, 5);
  const auto grab = Desc("Grab", {Control::kGripper}, 5);
  const auto release = Desc("Release", {Control::kGripper}, 5);
  const std::vector<seq::PlannedBehavior> plan = {
      Planned(wall, 1, 1, 0), Planned(approach, 1, 2, 1), Planned(locate, 1, 1, 2),
      Planned(grab, 1, 2, 3), Planned(release, 1, 2, 4)};
  const auto groups = seq::ControlGroups(plan);
  REQUIRE(groups.size() == 3);
  dbhg::core::HierarchyDescription h;
  CHECK(Build(plan, {}, &h) == "utility_fusion");
  // Child order: rank, vote, seq (the later step first), description order. ApproachTarget
  // (vote 5, seq 2) leads; LocateTarget (vote 5, seq 1) comes after the seq-2 groups.
  CHECK(Names(h) == std::vector<std::string>{"root", "group-1", "ApproachTarget", "WallFollow",
                                             "group-2", "Grab", "Release", "LocateTarget"});
  CHECK(h.nodes[1].type == "highest_activation");
  CHECK(h.nodes[1].parent == 0);
  CHECK(h.nodes[2].parent == 1);
  CHECK(h.nodes[3].parent == 1);
  CHECK(h.nodes[4].parent == 0);
  CHECK(h.nodes[5].parent == 4);
  CHECK(h.nodes[6].parent == 4);
  CHECK(h.nodes[7].parent == 0);
  CHECK(h.nodes[1].controls ==
        (dbhg::core::Bit(Control::kVelocity) | dbhg::core::Bit(Control::kRotationVelocity)));
  // Pre-order: every parent comes before its children.
  for (std::size_t i = 1; i < h.nodes.size(); ++i) {
    CHECK(h.nodes[i].parent < static_cast<int>(i));
  }
}

TEST_CASE("control sharing is transitive", "[arbitration]") {
  const auto a = Desc("A", {Control::kVelocity}, 1);
  const auto b = Desc("B", {Control::kVelocity, Control::kCamera}, 1);
  const auto c = Desc("C", {Control::kCamera}, 1);
  const std::vector<seq::PlannedBehavior> plan = {Planned(a, 1, 1, 0), Planned(b, 1, 1, 1),
                                                  Planned(c, 1, 1, 2)};
  CHECK(seq::ControlGroups(plan).size() == 1);
  dbhg::core::HierarchyDescription h;
  CHECK(Build(plan, {}, &h) == "highest_activation");
}

TEST_CASE("a lone behavior sits under highest_activation (Table 6c)", "[arbitration]") {
  const auto r = Desc("Release", {Control::kGripper}, 5, {dbhg::core::DataSource::kGripper});
  seq::PlannedBehavior p = Planned(r, 1, 1, 0);
  p.gates = {{"carrying", true}};
  dbhg::core::HierarchyDescription h;
  CHECK(Build({p}, {"gripper-open", "carrying"}, &h) == "highest_activation");
  REQUIRE(h.nodes.size() == 2);
  CHECK(h.nodes[1].name == "Release");
  CHECK(h.nodes[1].type == "impl_Release");
  // Gate conditions first, then the extra ones, each once.
  REQUIRE(h.conditions.size() == 2);
  CHECK(h.conditions[0].name == "carrying");
  CHECK(h.conditions[1].name == "gripper-open");
  REQUIRE(h.nodes[1].gates.size() == 1);
  CHECK(h.nodes[1].gates[0].condition == 0);
  CHECK(h.nodes[1].gates[0].value);
  CHECK(h.data_mask == dbhg::core::Bit(dbhg::core::DataSource::kGripper));
}

TEST_CASE("a full tie is broken by the planner's description order", "[arbitration]") {
  const auto x = Desc("X", {Control::kVelocity}, 3);
  const auto y = Desc("Y", {Control::kVelocity}, 3);
  dbhg::core::HierarchyDescription h1, h2;
  Build({Planned(x, 1, 1, 1), Planned(y, 1, 1, 0)}, {}, &h1);
  Build({Planned(y, 1, 1, 0), Planned(x, 1, 1, 1)}, {}, &h2);
  CHECK(Names(h1) == std::vector<std::string>{"root", "Y", "X"});
  CHECK(Names(h1) == Names(h2));
}

TEST_CASE("the planner applies the rule: Table 5 OPs with the paper's library", "[arbitration]") {
  const std::string fixtures = DBHG_SEQ_FIXTURES;
  const auto lib = seq::LoadLibrary({fixtures + "/paper_lib.yaml", fixtures + "/vfh.yaml"});
  const auto ops = seq::LoadOps(fixtures + "/hallway_op.yaml");
  const auto r = seq::PlanOp(lib, ops.at(0), seq::OfflineContext(ops.at(0), {}));
  REQUIRE(r.status == seq::PlanStatus::kOk);
  // All four movers share velocity: one highest_activation; VFH (rank 2, vote 6) leads, then the
  // laser avoider (rank 2, vote 7 -- vote max 7 > 6, so it comes first), ...
  CHECK(r.arbiter == "highest_activation");
  CHECK(r.behaviors ==
        std::vector<std::string>{"LaserAroundObstacle", "VFH", "SonarAroundObstacle", "GoToXY"});
  CHECK(r.composite.controls ==
        std::vector<Control>{Control::kVelocity, Control::kRotationVelocity});
  CHECK(r.composite.vote_min == 0);
  CHECK(r.composite.vote_max == 7);
}
