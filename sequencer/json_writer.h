#pragma once

// JSON values of the sequencer's model for dbhg_plan and the executive's logs, on nlohmann-json
// (common/json.h): objects keep insertion order, so the output is deterministic.

#include <string>
#include <string_view>
#include <vector>

#include "common/json.h"
#include "sequencer/model.h"

namespace dbhg::sequencer::json {

using dbhg::json::Dump;
using dbhg::json::Json;
using dbhg::json::Quote;

/// A JSON number: an integral value below 1e15 as an integer (`1`, not `1.0`), others in
/// nlohmann's shortest round-trip form, non-finite values as null.
Json Number(double value);

/// Number(value) as text, for messages ("vote 0.8").
std::string NumberText(double value);

/// ["a","b",...]
Json StringArray(const std::vector<std::string>& items);

/// Data sources by their vocabulary names: ["sonar","odometry",...]
Json DataArray(const std::vector<core::DataSource>& data);

/// {"key":value,...} from a parameter map: numbers as numbers, symbols as strings.
Json Params(const ParamMap& params);
Json Params(const core::Params& params);

}  // namespace dbhg::sequencer::json
