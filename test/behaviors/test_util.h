#pragma once

#include <initializer_list>
#include <string_view>
#include <utility>

#include "core/action.h"
#include "core/behavior.h"
#include "core/params.h"
#include "core/state.h"

namespace dbhg::behaviors::test {

/// Params from numbers and texts: P({{"x", 2.0}}, {{"sensor", "laser"}}).
inline core::Params P(
    std::initializer_list<std::pair<std::string_view, double>> numbers,
    std::initializer_list<std::pair<std::string_view, std::string_view>> texts = {}) {
  core::Params p;
  for (const auto& [name, value] : numbers) p.AddNumber(name, value);
  for (const auto& [name, text] : texts) p.AddText(name, text);
  return p;
}

struct TickResult {
  double vote = 0.0;
  core::Action action;
};

inline TickResult TickOnce(core::Behavior* b, const core::State& s) {
  TickResult r;
  r.vote = b->Tick(s, &r.action);
  return r;
}

/// Ticks n times, advancing every stamp by 100 ms per tick; returns the last result.
inline TickResult TickN(core::Behavior* b, core::State s, int n) {
  TickResult r;
  for (int i = 0; i < n; ++i) {
    r = TickOnce(b, s);
    s.now_us += 100000;
    for (std::int64_t* stamp : {&s.odometry.stamp_us, &s.sonar.stamp_us, &s.laser.stamp_us,
                                &s.blobs.stamp_us, &s.gripper.stamp_us, &s.bumpers.stamp_us}) {
      if (*stamp != core::kNever) *stamp += 100000;
    }
  }
  return r;
}

}  // namespace dbhg::behaviors::test
