#pragma once

// Behavior: the UBF's unit. Each tick it reads the State and returns a vote with an Action
// (a recommendation per control). A vote of 0 means "not in my context": the action is ignored.
// Composite behaviors (an arbiter over children) are behaviors too, so hierarchies nest.
//
// Life cycle, all after the controller reports ready and therefore allocation free:
//   Configure(params) once when a hierarchy is built (may refuse bad parameters),
//   Reset() when the hierarchy is swapped in,
//   Tick(state, &action) every tick.

#include <cstdint>

#include "core/action.h"
#include "core/params.h"
#include "core/state.h"

namespace dbhg::core {

enum class ConfigureStatus : std::uint8_t { kOk = 0, kMissingParameter, kBadParameter };

struct ConfigureResult {
  ConfigureStatus status = ConfigureStatus::kOk;
  const char* detail = nullptr;  ///< static string naming the parameter and the rule

  static ConfigureResult Ok() noexcept { return {}; }
  static ConfigureResult Missing(const char* what) noexcept {
    return {ConfigureStatus::kMissingParameter, what};
  }
  static ConfigureResult Bad(const char* what) noexcept {
    return {ConfigureStatus::kBadParameter, what};
  }
  bool ok() const noexcept { return status == ConfigureStatus::kOk; }
};

class Behavior {
 public:
  virtual ~Behavior() = default;
  Behavior() = default;
  Behavior(const Behavior&) = delete;
  Behavior& operator=(const Behavior&) = delete;

  /// Reads parameters; called once when the hierarchy holding this behavior is built.
  ConfigureResult Configure(const Params& params) noexcept { return DoConfigure(params); }
  /// Clears internal state (phases, timers); called when the hierarchy is swapped in.
  void Reset() noexcept { DoReset(); }
  /// Clears `action`, computes the recommendation and returns the vote (>= 0).
  double Tick(const State& state, Action* action) noexcept {
    action->Clear();
    const double vote = DoTick(state, action);
    return vote > 0.0 ? vote : 0.0;
  }

 protected:
  virtual ConfigureResult DoConfigure(const Params& /*params*/) noexcept {
    return ConfigureResult::Ok();
  }
  virtual void DoReset() noexcept {}
  virtual double DoTick(const State& state, Action* action) noexcept = 0;
};

}  // namespace dbhg::core
