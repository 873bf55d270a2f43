#pragma once

// The LCM side of core: sensor messages into core::State. Allocation free. (UBF_HIERARCHY has
// its own codec next to the bus: lcmtypes/bus/hierarchy_codec.h.)

#include <cstdint>

#include "core/state.h"
#include "dbhg/blobs_t.hpp"
#include "dbhg/bumpers_t.hpp"
#include "dbhg/gripper_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/sonar_t.hpp"

namespace dbhg::controller {

/// Copies sensor messages into the state, stamping them with `stamp_us` (header.utime in
/// lockstep, the controller's clock at reception in real time). Odometry also marks the pose in
/// state->visits, the memory of where the robot has been that outlives every hierarchy.
void Fill(const dbhg::odometry_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::sonar_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::laser_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::blobs_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::gripper_t& m, std::int64_t stamp_us, core::State* state) noexcept;
void Fill(const dbhg::bumpers_t& m, std::int64_t stamp_us, core::State* state) noexcept;

}  // namespace dbhg::controller
