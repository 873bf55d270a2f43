#include "sequencer/json_writer.h"

#include <cmath>
#include <cstdio>

namespace dbhg::sequencer::json {

std::string Quote(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back('"');
  for (char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", static_cast<unsigned>(c));
          out += buffer;
        } else {
          out.push_back(c);
        }
    }
  }
  out.push_back('"');
  return out;
}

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
