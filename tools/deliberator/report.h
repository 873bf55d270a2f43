#pragma once

// What the deliberator tells people and tools: one progress line per event on stdout, and the
// machine-readable summary of `--json-summary PATH` (docs/DELIBERATOR.md, "Output").

#include <string>

#include "common/json.h"
#include "tools/deliberator/mission.h"
#include "tools/deliberator/power_mdp.h"

namespace dbhg::deliberator {

/// `t_s=12.300 wall_s=0.512 event=send op_id=7 op=Deliver ...`: key=value, values with spaces,
/// quotes or '=' double-quoted with \" and \\ escaped.
std::string FormatEvent(const Event& event);

/// The summary as one JSON object (schema in docs/DELIBERATOR.md).
std::string SummaryJson(const Mission& mission);

/// The solved MDP's policy as JSON: per target and attempt, the choice over the charge range,
/// as runs of bins with the same choice.
dbhg::json::Json PolicyJson(const PowerMdp& mdp);

/// The policy as a readable table (for --print-policy).
std::string PolicyTable(const PowerMdp& mdp);

/// `text` as a JSON string literal.
std::string JsonString(const std::string& text);

}  // namespace dbhg::deliberator
