#pragma once

// Scripted fake behaviors and predicates for the core and controller tests. A Scripted behavior
// votes and acts as its parameters say; per-`slot` counters let a test see ticks and resets.

#include <array>
#include <cmath>
#include <cstdint>

#include "core/behavior.h"
#include "core/registry.h"

namespace dbhg::test {

/// Per-slot observations of Scripted behaviors (tests run single-threaded).
struct ScriptLog {
  static constexpr int kSlots = 16;
  std::array<int, kSlots> ticks{};
  std::array<int, kSlots> resets{};
  std::array<int, kSlots> destroyed{};
  void Clear() { *this = ScriptLog{}; }
};
inline ScriptLog& Log() {
  static ScriptLog log;
  return log;
}

/// Parameters: vote, v (velocity), w (rotation velocity), grip (gripper command), pan (camera),
/// slot (0..15, for the log), vote_from_x (text "yes": the vote is odometry x), fail (refuse).
/// A control is set only when its parameter is present.
class Scripted final : public core::Behavior {
 public:
  ~Scripted() override {
    if (slot_ >= 0) ++Log().destroyed[slot_];
  }

 protected:
  core::ConfigureResult DoConfigure(const core::Params& p) noexcept override {
    if (p.Find("fail") != nullptr) return core::ConfigureResult::Bad("fail: refused as scripted");
    vote_ = p.NumberOr("vote", 1.0);
    has_v_ = p.Number("v").has_value();
    v_ = p.NumberOr("v", 0.0);
    has_w_ = p.Number("w").has_value();
    w_ = p.NumberOr("w", 0.0);
    has_grip_ = p.Number("grip").has_value();
    grip_ = static_cast<int>(p.NumberOr("grip", 0.0));
    has_pan_ = p.Number("pan").has_value();
    pan_ = p.NumberOr("pan", 0.0);
    slot_ = static_cast<int>(p.NumberOr("slot", -1.0));
    if (slot_ >= ScriptLog::kSlots) return core::ConfigureResult::Bad("slot: 0..15");
    vote_from_x_ = p.Text("vote_from_x").has_value();
    return core::ConfigureResult::Ok();
  }
  void DoReset() noexcept override {
    if (slot_ >= 0) ++Log().resets[slot_];
  }
  double DoTick(const core::State& state, core::Action* action) noexcept override {
    if (slot_ >= 0) ++Log().ticks[slot_];
    if (has_v_) action->SetVelocity(v_);
    if (has_w_) action->SetRotationVelocity(w_);
    if (has_grip_) action->SetGripper(static_cast<core::GripperCommand>(grip_));
    if (has_pan_) action->SetCamera(core::CameraCommand{static_cast<float>(pan_), 0.0F});
    return vote_from_x_ ? state.odometry.pose.x_m : vote_;
  }

 private:
  double vote_ = 1.0;
  bool has_v_ = false, has_w_ = false, has_grip_ = false, has_pan_ = false, vote_from_x_ = false;
  double v_ = 0.0, w_ = 0.0, pan_ = 0.0;
  int grip_ = 0;
  int slot_ = -1;
};

/// Far larger than an arena allows twice: for the capacity rejection.
class Huge final : public core::Behavior {
 protected:
  double DoTick(const core::State& /*state*/, core::Action* action) noexcept override {
    action->SetVelocity(static_cast<double>(padding_[0]));
    return 1.0;
  }

 private:
  std::array<std::uint8_t, 40 * 1024> padding_{};
};

/// "x-above": odometry x > params.x (unknown while odometry was never received).
struct XAboveArgs {
  double x = 0.0;
};
inline core::ConditionValue XAbove(const core::State& s, const XAboveArgs& a) noexcept {
  if (s.odometry.stamp_us == core::kNever) return core::ConditionValue::kUnknown;
  return core::FromBool(s.odometry.pose.x_m > a.x);
}
inline const char* XAboveConfigure(const core::Params& p, XAboveArgs* a) noexcept {
  if (!p.Number("x").has_value()) return "needs a number 'x'";
  a->x = *p.Number("x");
  return nullptr;
}
/// "holding": the gripper holds something.
inline core::ConditionValue Holding(const core::State& s, const core::NoArgs& /*a*/) noexcept {
  return core::FromBool(s.gripper.holding);
}

inline void RegisterFakes(core::Registry* r) {
  r->behaviors.Add<Scripted>("scripted");
  r->behaviors.Add<Huge>("huge");
  r->predicates.Add<XAbove, XAboveConfigure>("x-above");
  r->predicates.Add<Holding>("holding");
}

}  // namespace dbhg::test
