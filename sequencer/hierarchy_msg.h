#pragma once

// Conversions between the executive's plain data and the LCM messages of docs/CONTRACTS.md:
// a dispatch -> UBF_HIERARCHY bytes (through lcmtypes/bus/hierarchy_codec.h), DBHG_OP -> Op,
// P2AT_POWER -> PowerReport, UBF_STATUS -> ControllerStatus, DeviceCommand -> P2AT_DEVICE_CMD,
// and the executive's queue -> DBHG_STATUS. No bus: the adapters publish what these fill.

#include <cstdint>
#include <string>
#include <vector>

#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/device_cmd_t.hpp"
#include "dbhg/op_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "objectives/plan_msg.h"
#include "sequencer/executive.h"
#include "sequencer/model.h"

namespace dbhg::sequencer {

/// Whether `hierarchy` (named `name`) fits UBF_HIERARCHY: the wire's totals, a name of at most
/// 31 bytes, parents before children, gates naming a monitored condition, sequence steps within
/// int16, finite votes. @return false with the first problem in `*error`.
bool CheckFits(const core::HierarchyDescription& hierarchy, const std::string& name,
               std::string* error);

/// The UBF_HIERARCHY datagram of `dispatch` (stamped `utime`, seed = its id).
/// @return false with `*error` when it does not fit.
bool EncodeDispatch(const HierarchyDispatch& dispatch, std::int64_t utime, std::int64_t seq,
                    std::vector<std::uint8_t>* bytes, std::string* error, std::int64_t frame = 0);

/// DBHG_OP -> Op: objectives/plan_msg.h (the deliberator's conversion too).
using objectives::FromMessage;

PowerReport FromMessage(const dbhg::power_t& msg);
ControllerStatus FromMessage(const dbhg::ubf_status_t& msg);

void ToMessage(const DeviceCommand& command, std::int64_t utime, std::int64_t seq,
               dbhg::device_cmd_t* msg);

/// DBHG_STATUS: the executive's state, current item, queue and recent history.
void ToStatusMessage(const Executive& executive, std::int64_t utime, std::int64_t seq,
                     dbhg::dbhg_status_t* msg);

}  // namespace dbhg::sequencer
