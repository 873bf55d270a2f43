#pragma once

// Sightings: what the range sensors saw, marked in the visit grid (core::VisitGrid, the `map`
// data source of docs/LIBRARY.md, "Derived data"). Part of the controller's perception (run in
// the tick's perception phase); std only, allocation free.

#include "core/state.h"

namespace dbhg::perception {

/// Marks what the scan saw in the visit grid: every second beam from the laser's position at
/// `pose` (the robot's, odometry frame) to its return (a hit), or to 6 m when it returned
/// nothing (seen free, no hit).
void See(const core::LaserData& laser, const core::Pose2& pose, core::VisitGrid* grid) noexcept;
/// The same for the sonar ring, returns only (a sonar that hears nothing may have missed an
/// oblique face, so it marks nothing), out to 3 m (the cone is 0.5 m wide there).
void See(const core::SonarData& sonar, const core::Pose2& pose, core::VisitGrid* grid) noexcept;

}  // namespace dbhg::perception
