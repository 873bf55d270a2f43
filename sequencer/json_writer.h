#pragma once

// A minimal, deterministic JSON writer for dbhg_plan and the executive's logs: no maps with
// unspecified order, numbers in shortest round-trip form.

#include <string>
#include <string_view>
#include <vector>

#include "sequencer/model.h"

namespace dbhg::sequencer::json {

/// A quoted, escaped JSON string (common/json.h, on nlohmann-json).
std::string Quote(std::string_view text);

/// A JSON number: integers without a fraction, others with up to 15 significant digits.
std::string Number(double value);

/// ["a","b",...]
std::string StringArray(const std::vector<std::string>& items);

/// {"key":value,...} from a parameter map: numbers as numbers, symbols as strings.
std::string Params(const ParamMap& params);
std::string Params(const core::Params& params);

}  // namespace dbhg::sequencer::json
