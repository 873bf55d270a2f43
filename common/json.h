#pragma once

// JSON text for every writer of the project (dbhg_plan, the executive's log, the deliberator's
// report, the recorder's summary, sim_log_extract, the benchmarks), on nlohmann-json: every writer
// builds a Json value and dumps it, nothing is laid out by hand. Strings are escaped by the
// library (control characters included); objects keep insertion order (ordered_json) so that the
// output is deterministic and keeps the key order the docs show.

#include <cmath>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace dbhg::json {

using Json = nlohmann::ordered_json;

/// Text of `value`, compact (or indented by `indent` spaces a level); bytes that are not UTF-8
/// become U+FFFD instead of throwing. Numbers: integers as integers, doubles in the shortest form
/// that reads back to the same double (1.0, 0.1, 1e-07), non-finite doubles as null.
inline std::string Dump(const Json& value, int indent = -1) {
  return value.dump(indent, ' ', false, Json::error_handler_t::replace);
}

/// `value` rounded to `decimals` decimal places, for figures whose writer fixes a precision:
/// round(value * 10^decimals) / 10^decimals is the double nearest that decimal, which Dump prints
/// as that decimal without trailing zeros (12.3, 12.0). Non-finite values become null.
inline Json Rounded(double value, int decimals) {
  if (!std::isfinite(value)) return nullptr;
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

/// A quoted, escaped JSON string.
inline std::string Quote(std::string_view text) { return Dump(Json(std::string(text))); }

}  // namespace dbhg::json
