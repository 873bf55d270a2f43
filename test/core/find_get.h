#pragma once

// Paper Table 6a's Find/Get (laser and sonar) as the sequencer dispatches it, with the
// behaviors/ implementations and behaviors/lib.yaml's parameters: for the benchmarks that tick
// the real behaviors (bench_controller, bench_lcm).

#include <tuple>

#include "core/hierarchy_description.h"
#include "test/core/bench_behaviors.h"

namespace dbhg::test {

inline core::NodeDescription RealNode(int parent, const char* type, const char* name, int rank,
                                      int controls, double vote_max) {
  core::NodeDescription n =
      bench::Node(core::NodeKind::kBehavior, parent, type, rank, controls, vote_max);
  n.name.Assign(name);
  return n;
}

// Paper Table 6a, Find/Get with laser and sonar, with the library's implementations and params:
//   0 utility_fusion
//     1 highest_activation                         (velocity, rotation)
//       2 LaserAroundObstacle  around_obstacle  rank 2, 0..7   gate not-carrying
//       3 SonarAroundObstacle  around_obstacle  rank 2, 0..4   gate not-carrying
//       4 highest_activation   rank 1
//         5 LaserApproachTarget approach_target 0..6
//         6 SonarApproachTarget approach_target 0..5
//         7 SonarCoverageExplore coverage_explore 0..2 (sonar)
//         8 LaserCoverageExplore coverage_explore 0..3 (laser)
//     9 LocateTarget           locate_target   0..1         (camera)
//    10 Grab                   grab            0..5         (gripper) gate target-visible
inline core::HierarchyDescription RealFindGet(std::int64_t id) {
  using bench::Node;
  using core::NodeKind;
  constexpr int kVW = 3, kG = 4, kC = 8;
  core::HierarchyDescription d;
  d.id = id;
  d.name.Assign("Find/Get");
  d.data_mask = core::Bit(core::DataSource::kOdometry) | core::Bit(core::DataSource::kSonar) |
                core::Bit(core::DataSource::kLaser) | core::Bit(core::DataSource::kBlobfinder) |
                core::Bit(core::DataSource::kGripper);
  d.nodes.push(Node(NodeKind::kArbiter, -1, "utility_fusion", 2, 15, 100));
  d.nodes.push(Node(NodeKind::kArbiter, 0, "highest_activation", 2, kVW, 100));
  d.nodes.push(RealNode(1, "around_obstacle", "LaserAroundObstacle", 2, kVW, 7));
  d.nodes.back().params.AddText("sensor", "laser");
  d.nodes.back().params.AddNumber("threshold_m", 0.6);
  d.nodes.back().params.AddNumber("vote_close", 7);
  d.nodes.back().gates.push({0, true});
  d.nodes.push(RealNode(1, "around_obstacle", "SonarAroundObstacle", 2, kVW, 4));
  d.nodes.back().params.AddText("sensor", "sonar");
  d.nodes.back().params.AddNumber("threshold_m", 0.6);
  d.nodes.back().params.AddNumber("vote_close", 4);
  d.nodes.back().gates.push({0, true});
  d.nodes.push(Node(NodeKind::kArbiter, 1, "highest_activation", 1, kVW, 100));
  d.nodes.push(RealNode(4, "approach_target", "LaserApproachTarget", 1, kVW, 6));
  d.nodes.back().params.AddText("sensor", "laser");
  d.nodes.back().params.AddText("color", "yellow");
  d.nodes.push(RealNode(4, "approach_target", "SonarApproachTarget", 1, kVW, 5));
  d.nodes.back().params.AddText("sensor", "sonar");
  d.nodes.back().params.AddText("color", "yellow");
  // The explorers as behaviors/lib.yaml has them (SonarCoverageExplore and LaserCoverageExplore).
  for (const auto& [name, sensor, vote] : {std::tuple{"SonarCoverageExplore", "sonar", 2},
                                           std::tuple{"LaserCoverageExplore", "laser", 3}}) {
    d.nodes.push(RealNode(4, "coverage_explore", name, 1, kVW, vote));
    d.nodes.back().params.AddText("sensor", sensor);
    d.nodes.back().params.AddNumber("look_m", 4.0);
    d.nodes.back().params.AddNumber("open_m", 0.7);
    d.nodes.back().params.AddNumber("max_speed_m_s", 0.6);
    d.nodes.back().params.AddNumber("vote", vote);
  }
  d.nodes.push(RealNode(0, "locate_target", "LocateTarget", 1, kC, 1));
  d.nodes.back().params.AddText("color", "yellow");
  d.nodes.push(RealNode(0, "grab", "Grab", 1, kG, 5));
  d.nodes.back().gates.push({1, true});
  core::ConditionDescription c;
  c.name.Assign("not-carrying");
  d.conditions.push(c);
  c.name.Assign("target-visible");
  c.params.AddText("color", "yellow");
  d.conditions.push(c);
  c.name.Assign("threshold-min");
  c.params.Clear();
  c.params.AddNumber("threshold_m", 0.6);
  d.conditions.push(c);
  c.name.Assign("carrying");
  c.params.Clear();
  d.conditions.push(c);
  c.name.Assign("target-in-gripper");
  d.conditions.push(c);
  return d;
}

}  // namespace dbhg::test
