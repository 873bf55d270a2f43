#pragma once

// JSON text for every writer of the project (dbhg_plan, the executive's log, the deliberator's
// report, the recorder's summary, sim_log_extract), on nlohmann-json: strings escaped by the
// library (control characters included), objects in insertion order (ordered_json) so that the
// output is deterministic and keeps the key order the docs show.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace dbhg::json {

using Json = nlohmann::ordered_json;

/// Compact text of `value`; bytes that are not UTF-8 become U+FFFD instead of throwing.
inline std::string Dump(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

/// A quoted, escaped JSON string.
inline std::string Quote(std::string_view text) { return Dump(Json(std::string(text))); }

}  // namespace dbhg::json
