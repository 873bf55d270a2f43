#pragma once

// What the deliberator, the sequencer and their tools say about objectives plans in common: the
// command and power policy an OP carries, the status of a queued OP and the executive's state,
// each once, with its names (the OP model itself is plan.h). The values are DBHG_OP's and
// DBHG_STATUS's constants (checked at compile time in objectives.cc), so a value crosses the bus
// as it is.

#include <cstdint>
#include <optional>
#include <string_view>

namespace dbhg::objectives {

/// op_t COMMAND_*: what the sequencer does with a DBHG_OP.
enum class OpCommand : std::uint8_t { kEnqueue = 0, kReset = 1 };

/// op_t POLICY_*: which data the Resource Manager forbids (DESIGN.md section 12).
enum class PowerPolicy : std::int8_t { kNone = 0, kStrict = 1, kLenient = 2 };
/// "none", "strict", "lenient"; "unknown" for a value outside the enumeration.
const char* PolicyName(PowerPolicy policy) noexcept;
std::optional<PowerPolicy> ParsePolicy(std::string_view name) noexcept;

/// dbhg_item_t status values: one OP in the sequencer's queue.
enum class ItemStatus : std::int8_t {
  kQueued = 0,
  kPlanned = 1,
  kPlanFailed = 2,
  kDispatched = 3,
  kRunning = 4,
  kComplete = 5,
  kFailed = 6,
  kCancelled = 7,
};
/// The constant's name: "QUEUED", "PLAN_FAILED", ...; "UNKNOWN" outside the enumeration.
const char* ItemStatusName(ItemStatus status) noexcept;

/// dbhg_status_t EXEC_*: the Behavior Executive's state.
enum class ExecState : std::int8_t {
  kIdle = 0,
  kSwitchingOn = 1,
  kDispatching = 2,
  kRunning = 3,
  kAllStop = 4,
};
/// "IDLE", "SWITCHING_ON", ...; "UNKNOWN" outside the enumeration.
const char* ExecStateName(ExecState state) noexcept;

}  // namespace dbhg::objectives
