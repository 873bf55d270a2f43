#pragma once

// The LCM side of core: UBF_HIERARCHY into the core description (the only place that reads
// ubf_hierarchy_t), and sensor messages into core::State. Allocation free.

#include <cstdint>

#include "core/hierarchy_description.h"
#include "core/reject.h"
#include "core/state.h"
#include "dbhg/blobs_t.hpp"
#include "dbhg/bumpers_t.hpp"
#include "dbhg/gripper_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/sonar_t.hpp"
#include "dbhg/ubf_hierarchy_t.hpp"

namespace dbhg::controller {

/// Converts `msg` (already through bus::Check) into `*desc`. Rejects names without NUL,
/// unknown node kinds, counts above capacity and malformed parameters; the tree itself is
/// checked by core::HierarchyBuilder.
bool ToDescription(const dbhg::ubf_hierarchy_t& msg, core::HierarchyDescription* desc,
                   core::BuildError* error) noexcept;

/// The inverse: writes `desc` as a UBF_HIERARCHY message (clear = false). For tests, tools and
/// benchmarks that describe hierarchies in core terms.
void ToMessage(const core::HierarchyDescription& desc, dbhg::ubf_hierarchy_t* msg) noexcept;

/// Copies sensor messages into the state, stamping them with `stamp_us` (header.utime in
/// lockstep, the controller's clock at reception in real time). Odometry also marks the pose in
/// state->visits, the memory of where the robot has been that outlives every hierarchy.
void Fill(const dbhg::odometry_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::sonar_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::laser_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::blobs_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::gripper_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::bumpers_t& m, std::int64_t stamp_us, core::State* state) noexcept;

/// Marks what the scan saw in the visit grid: every second beam from the laser's position at
/// `pose` (the robot's, odometry frame) to its return (a hit), or to 6 m when it returned
/// nothing (seen free, no hit).
void See(const core::LaserData& laser, const core::Pose2& pose, core::VisitGrid* grid) noexcept;
/// The same for the sonar ring, returns only (a sonar that hears nothing may have missed an
/// oblique face, so it marks nothing), out to 3 m (the cone is 0.5 m wide there).
void See(const core::SonarData& sonar, const core::Pose2& pose, core::VisitGrid* grid) noexcept;

}  // namespace dbhg::controller
