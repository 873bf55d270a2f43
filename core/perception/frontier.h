#pragma once

// FindFrontier: the nearest frontier of the visit grid (a cell seen free beside one never seen),
// by breadth-first search over free cells (4-connected, so that a diagonal does not slip between
// two wall cells) from the robot's cell. The controller runs it after a scan has been marked, at
// most twice a second, and stores the result in the grid (VisitGrid::frontier()), where the
// coverage explorer reads it. Classic frontier-based exploration (Yamauchi 1997) on the
// controller's coarse grid; the scratch arrays are the caller's, so nothing allocates.

#include <array>
#include <cstdint>

#include "core/state.h"

namespace dbhg::perception {

struct FrontierScratch {
  static constexpr int kCells = core::VisitGrid::kCells * core::VisitGrid::kCells;
  std::array<std::int16_t, kCells> parent{};  ///< -1: not reached
  std::array<std::int16_t, kCells> queue{};
};

/// The nearest frontier at least `min_m` from `pose` (closer ones are the edge of what the robot
/// sees right now), with the waypoint `waypoint_m` along the path to it. Invalid when the grid
/// has no laser sightings, the pose is outside it, or no frontier is reachable.
core::Frontier FindFrontier(const core::VisitGrid& grid, const core::Pose2& pose,
                            std::int64_t now_us, FrontierScratch* scratch, double min_m = 1.5,
                            double waypoint_m = 2.0) noexcept;

}  // namespace dbhg::perception
