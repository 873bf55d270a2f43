#pragma once

// ConditionSet: the named conditions a hierarchy monitors, each with the predicate (registered by
// behaviors/) that evaluates it and the parameters that predicate parsed from the OP's when the
// hierarchy was built. Evaluated once per
// tick, before any gate is read, so every gate of a tick sees the same values.

#include <cstdint>

#include "core/capacities.h"
#include "core/fixed_string.h"
#include "core/fixed_vector.h"
#include "core/params.h"
#include "core/registry.h"
#include "core/state.h"

namespace dbhg::core {

struct Condition {
  ShortName name;
  PredicateFn evaluate = nullptr;
  PredicateArgs args{};
  ConditionValue value = ConditionValue::kUnknown;
};

class ConditionSet {
 public:
  static constexpr int kCapacity = kMaxConditions;

  void Clear() noexcept { items_.clear(); }
  /// Adds condition `name` evaluated by `type` with `params` parsed once here.
  /// @return nullptr, or why not: "full", or the predicate's reason for refusing the parameters.
  const char* Add(std::string_view name, const PredicateType& type, const Params& params) noexcept {
    if (type.evaluate == nullptr || type.configure == nullptr) return "no predicate";
    Condition* c = items_.emplace();
    if (c == nullptr) return "full";
    c->name.Assign(name);
    c->evaluate = type.evaluate;
    c->value = ConditionValue::kUnknown;
    if (const char* why = type.configure(params, &c->args)) {
      items_.pop();
      return why;
    }
    return nullptr;
  }
  /// Evaluates every condition from `state`; a predicate returning anything but the three
  /// values counts as kUnknown.
  void Evaluate(const State& state) noexcept {
    for (Condition& c : items_) {
      const ConditionValue v = c.evaluate(state, c.args);
      c.value = (v == ConditionValue::kTrue || v == ConditionValue::kFalse)
                    ? v
                    : ConditionValue::kUnknown;
    }
  }
  /// Forgets the values (all kUnknown), as before the first tick.
  void ResetValues() noexcept {
    for (Condition& c : items_) c.value = ConditionValue::kUnknown;
  }

  int size() const noexcept { return static_cast<int>(items_.size()); }
  const Condition& operator[](int i) const noexcept { return items_[static_cast<std::size_t>(i)]; }
  ConditionValue value(int i) const noexcept { return items_[static_cast<std::size_t>(i)].value; }

 private:
  FixedVector<Condition, kCapacity> items_;
};

}  // namespace dbhg::core
