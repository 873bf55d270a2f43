#pragma once

// ubf_controller --replay: a recorded run's controller inputs (sensor channels, P2AT_POWER,
// P2AT_FRAME, UBF_HIERARCHY) fed into a fresh ControllerNode, every P2AT_CMD and UBF_STATUS it
// would publish checked against the recorded one (docs/CONTRACTS.md, "Replay").
//  - Lockstep log: frame by frame, each input at the frame the live controller acted on it.
//  - Real-time log (lcm-logger): the inputs in recorded order at their receive times, a tick at
//    each recorded P2AT_CMD; the log does not say when the live ticks fell between the inputs,
//    so some outputs may differ: the replay counts them.

#include <ostream>
#include <string>

#include "core/controller/controller.h"
#include "core/registry.h"

namespace dbhg::controller {

/// @return 0 when every compared output was reproduced, 1 when one diverged (the first is named
/// on `out`), 2 when the log cannot be read.
int ReplayLog(const std::string& path, const core::Registry* registry,
              const ControllerConfig& config, std::ostream& out);

}  // namespace dbhg::controller
