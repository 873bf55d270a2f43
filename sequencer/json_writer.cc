#include "sequencer/json_writer.h"

#include <cmath>
#include <cstdint>

namespace dbhg::sequencer::json {

Json Number(double value) {
  if (!std::isfinite(value)) return nullptr;
  if (value == std::floor(value) && std::fabs(value) < 1e15) {
    return static_cast<std::int64_t>(value);
  }
  return value;
}

std::string NumberText(double value) { return Dump(Number(value)); }

Json StringArray(const std::vector<std::string>& items) {
  Json out = Json::array();
  for (const auto& item : items) out.push_back(item);
  return out;
}

Json DataArray(const std::vector<core::DataSource>& data) {
  Json out = Json::array();
  for (auto d : data) out.push_back(std::string(core::Name(d)));
  return out;
}

Json Params(const ParamMap& params) {
  Json out = Json::object();
  for (const auto& [name, value] : params) {
    out[name] = value.is_text ? Json(value.text) : Number(value.number);
  }
  return out;
}

Json Params(const core::Params& params) {
  Json out = Json::object();
  for (int i = 0; i < params.size(); ++i) {
    const core::Param& p = params[i];
    out[std::string(p.name.view())] =
        p.is_text ? Json(std::string(p.text.view())) : Number(p.value);
  }
  return out;
}

}  // namespace dbhg::sequencer::json
