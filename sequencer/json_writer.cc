#include "sequencer/json_writer.h"

#include <cmath>
#include <cstdio>

#include "common/json.h"

namespace dbhg::sequencer::json {

std::string Quote(std::string_view text) { return dbhg::json::Quote(text); }

std::string Number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  if (value == std::floor(value) && std::fabs(value) < 1e15) {
    std::snprintf(buffer, sizeof(buffer), "%.0f", value);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.15g", value);
  }
  return buffer;
}

std::string StringArray(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ",";
    out += Quote(items[i]);
  }
  return out + "]";
}

std::string Params(const ParamMap& params) {
  std::string out = "{";
  bool first = true;
  for (const auto& [name, value] : params) {
    if (!first) out += ",";
    first = false;
    out += Quote(name) + ":" + (value.is_text ? Quote(value.text) : Number(value.number));
  }
  return out + "}";
}

std::string Params(const core::Params& params) {
  std::string out = "{";
  for (int i = 0; i < params.size(); ++i) {
    const core::Param& p = params[i];
    if (i > 0) out += ",";
    out += Quote(p.name.view()) + ":" + (p.is_text ? Quote(p.text.view()) : Number(p.value));
  }
  return out + "}";
}

}  // namespace dbhg::sequencer::json
