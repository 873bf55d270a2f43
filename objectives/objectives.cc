#include "objectives/objectives.h"

#include "dbhg/dbhg_item_t.hpp"
#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/op_t.hpp"

namespace dbhg::objectives {

static_assert(static_cast<int>(OpCommand::kEnqueue) == dbhg::op_t::COMMAND_ENQUEUE &&
                  static_cast<int>(OpCommand::kReset) == dbhg::op_t::COMMAND_RESET,
              "OpCommand must match op_t COMMAND_*");
static_assert(static_cast<int>(PowerPolicy::kNone) == dbhg::op_t::POLICY_NONE &&
                  static_cast<int>(PowerPolicy::kStrict) == dbhg::op_t::POLICY_STRICT &&
                  static_cast<int>(PowerPolicy::kLenient) == dbhg::op_t::POLICY_LENIENT,
              "PowerPolicy must match op_t POLICY_*");
static_assert(static_cast<int>(ItemStatus::kQueued) == dbhg::dbhg_item_t::QUEUED &&
                  static_cast<int>(ItemStatus::kPlanned) == dbhg::dbhg_item_t::PLANNED &&
                  static_cast<int>(ItemStatus::kPlanFailed) == dbhg::dbhg_item_t::PLAN_FAILED &&
                  static_cast<int>(ItemStatus::kDispatched) == dbhg::dbhg_item_t::DISPATCHED &&
                  static_cast<int>(ItemStatus::kRunning) == dbhg::dbhg_item_t::RUNNING &&
                  static_cast<int>(ItemStatus::kComplete) == dbhg::dbhg_item_t::COMPLETE &&
                  static_cast<int>(ItemStatus::kFailed) == dbhg::dbhg_item_t::FAILED &&
                  static_cast<int>(ItemStatus::kCancelled) == dbhg::dbhg_item_t::CANCELLED,
              "ItemStatus must match dbhg_item_t");
static_assert(static_cast<int>(ExecState::kIdle) == dbhg::dbhg_status_t::EXEC_IDLE &&
                  static_cast<int>(ExecState::kSwitchingOn) ==
                      dbhg::dbhg_status_t::EXEC_SWITCHING_ON &&
                  static_cast<int>(ExecState::kDispatching) ==
                      dbhg::dbhg_status_t::EXEC_DISPATCHING &&
                  static_cast<int>(ExecState::kRunning) == dbhg::dbhg_status_t::EXEC_RUNNING &&
                  static_cast<int>(ExecState::kAllStop) == dbhg::dbhg_status_t::EXEC_ALL_STOP,
              "ExecState must match dbhg_status_t EXEC_*");

namespace {
template <class E, std::size_t N>
const char* NameOf(E value, const char* const (&names)[N]) noexcept {
  const int i = static_cast<int>(value);
  return i >= 0 && static_cast<std::size_t>(i) < N ? names[i] : nullptr;
}
constexpr const char* kPolicies[] = {"none", "strict", "lenient"};
constexpr const char* kItemStatuses[] = {"QUEUED",  "PLANNED",  "PLAN_FAILED", "DISPATCHED",
                                         "RUNNING", "COMPLETE", "FAILED",      "CANCELLED"};
constexpr const char* kExecStates[] = {"IDLE", "SWITCHING_ON", "DISPATCHING", "RUNNING",
                                       "ALL_STOP"};
}  // namespace

const char* PolicyName(PowerPolicy policy) noexcept {
  const char* name = NameOf(policy, kPolicies);
  return name == nullptr ? "unknown" : name;
}

std::optional<PowerPolicy> ParsePolicy(std::string_view name) noexcept {
  for (int i = 0; i < 3; ++i) {
    if (name == kPolicies[i]) return static_cast<PowerPolicy>(i);
  }
  return std::nullopt;
}

const char* ItemStatusName(ItemStatus status) noexcept {
  const char* name = NameOf(status, kItemStatuses);
  return name == nullptr ? "UNKNOWN" : name;
}

const char* ExecStateName(ExecState state) noexcept {
  const char* name = NameOf(state, kExecStates);
  return name == nullptr ? "UNKNOWN" : name;
}

}  // namespace dbhg::objectives
