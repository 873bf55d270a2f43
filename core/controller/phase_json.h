#pragma once

// The phase profile as JSON, for the controller's last stderr line and the benchmarks (core/ itself
// stays free of the JSON library): {"frames":N,"receive_p50_us":..,"receive_p99_us":..,
// "receive_max_us":..,...,"total_max_us":..}, every phase then the total; p50 and p99 to 0.01 us,
// max to 0.1 us. Allocates (for the end of a run).

#include <string>

#include "common/json.h"
#include "core/phase_profile.h"

namespace dbhg::controller {

inline json::Json PhasesJson(const core::PhaseProfile& p) {
  json::Json out = {{"frames", p.frames()}};
  const auto add = [&out](const std::string& name, const core::DurationHistogram& h) {
    out[name + "_p50_us"] = json::Rounded(static_cast<double>(h.Percentile(0.50)) / 1000.0, 2);
    out[name + "_p99_us"] = json::Rounded(static_cast<double>(h.Percentile(0.99)) / 1000.0, 2);
    out[name + "_max_us"] = json::Rounded(static_cast<double>(h.max_ns()) / 1000.0, 1);
  };
  for (int i = 0; i < core::kPhaseCount; ++i) {
    const auto phase = static_cast<core::Phase>(i);
    add(core::PhaseName(phase), p.histogram(phase));
  }
  add("total", p.total());
  return out;
}

}  // namespace dbhg::controller
