#pragma once

// The deliberator's state file (`dbhg_deliberator --state-file PATH`): where the mission stands
// (Mission::progress()), rewritten whenever it changes, so that a deliberator killed and
// restarted takes the mission up where it stood (Mission::Resume) and repeats no delivered
// target. One `key=value` per line:
//   target=1  op_index=0  targets_completed=1  failures_at_target=0  op_id=2000000001012
//   command=reset|enqueue  option=laser  policy=none|strict|lenient  allowed=position,sonar,...
//   start_time_us=100000  sent_time_us=70600000  timeout_from_us=0   (sim time; -1: unknown)

#include <optional>
#include <string>

#include "tools/deliberator/mission.h"

namespace dbhg::deliberator {

std::string FormatProgress(const Progress& progress);
/// nullopt and *error set when the text is not a state file this deliberator wrote.
std::optional<Progress> ParseProgress(const std::string& text, std::string* error);

/// Writes atomically (a temporary file renamed over PATH). False when it cannot.
bool WriteProgressFile(const std::string& path, const Progress& progress);
/// nullopt without error when PATH does not exist; with *error set when it is not readable.
std::optional<Progress> ReadProgressFile(const std::string& path, std::string* error);

}  // namespace dbhg::deliberator
