#pragma once

// Validation of decoded messages. lcm-gen's decoders do not bound counts (DESIGN.md section 8):
// every count is checked against its array's capacity, enumerations against their values and
// floating-point fields for NaN. Each Check() returns nullptr for a valid message, otherwise a
// static string naming the field and the rule ("sonar_t.count > 16").

#include "dbhg/ack_t.hpp"
#include "dbhg/blobs_t.hpp"
#include "dbhg/bumpers_t.hpp"
#include "dbhg/cmd_t.hpp"
#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/device_cmd_t.hpp"
#include "dbhg/device_t.hpp"
#include "dbhg/frame_t.hpp"
#include "dbhg/gripper_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/op_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/sonar_t.hpp"
#include "dbhg/truth_t.hpp"
#include "dbhg/ubf_hierarchy_t.hpp"
#include "dbhg/ubf_status_t.hpp"

namespace dbhg::bus {

/// The header rule every type's check starts with (stamps and sequence numbers not negative).
const char* Check(const dbhg::header_t& m) noexcept;
const char* Check(const dbhg::odometry_t& m) noexcept;
const char* Check(const dbhg::sonar_t& m) noexcept;
const char* Check(const dbhg::laser_t& m) noexcept;
const char* Check(const dbhg::blobs_t& m) noexcept;
const char* Check(const dbhg::gripper_t& m) noexcept;
const char* Check(const dbhg::bumpers_t& m) noexcept;
const char* Check(const dbhg::frame_t& m) noexcept;
const char* Check(const dbhg::cmd_t& m) noexcept;
const char* Check(const dbhg::device_cmd_t& m) noexcept;
const char* Check(const dbhg::power_t& m) noexcept;
const char* Check(const dbhg::truth_t& m) noexcept;
/// Capacities and name terminators only; the controller checks the tree itself.
const char* Check(const dbhg::ubf_hierarchy_t& m) noexcept;
const char* Check(const dbhg::ubf_status_t& m) noexcept;
const char* Check(const dbhg::op_t& m) noexcept;
const char* Check(const dbhg::dbhg_status_t& m) noexcept;
const char* Check(const dbhg::ack_t& m) noexcept;

}  // namespace dbhg::bus
