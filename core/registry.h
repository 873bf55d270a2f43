#pragma once

// Registries filled at start-up (configure time) by behaviors/'s RegisterAll(): the behavior
// implementations the controller can instantiate, and the condition predicates it can monitor.
// Lookups are allocation free; registration happens before the controller reports ready.

#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <string_view>
#include <type_traits>

#include "core/behavior.h"
#include "core/params.h"
#include "core/state.h"

namespace dbhg::core {

/// Value of a monitored condition; values match dbhg::ubf_status_t COND_*.
enum class ConditionValue : std::int8_t { kUnknown = -1, kFalse = 0, kTrue = 1 };

inline ConditionValue FromBool(bool b) noexcept {
  return b ? ConditionValue::kTrue : ConditionValue::kFalse;
}

/// Constructs a behavior in `memory` (size and alignment from its BehaviorType).
using BehaviorFactory = Behavior* (*)(void* memory) noexcept;

struct BehaviorType {
  std::string_view name;  ///< the `implementation` of library entries
  std::size_t size = 0;
  std::size_t align = 0;
  BehaviorFactory create = nullptr;
};

/// A monitored condition's parameters as its predicate parsed them: the predicate's own typed
/// struct (trivially copyable, at most kBytes), stored inline with the condition.
struct alignas(8) PredicateArgs {
  static constexpr std::size_t kBytes = 64;
  unsigned char bytes[kBytes];
};

/// Evaluates a condition from the state and its parsed parameters: every tick, no lookups.
using PredicateFn = ConditionValue (*)(const State& state, const PredicateArgs& args) noexcept;
/// Parses a condition's OP parameters into `*args`, once when a hierarchy is built.
/// @return nullptr, or a static reason for refusing them (the hierarchy is rejected).
using PredicateConfigureFn = const char* (*)(const Params& params, PredicateArgs* args) noexcept;

struct PredicateType {
  std::string_view condition;  ///< kebab-case condition name
  PredicateFn evaluate = nullptr;
  PredicateConfigureFn configure = nullptr;
};

/// A predicate that reads no parameters takes these.
struct NoArgs {};

namespace internal {
template <class F>
struct PredicateArgsOf;
template <class A>
struct PredicateArgsOf<ConditionValue (*)(const State&, const A&) noexcept> {
  using type = A;
};
}  // namespace internal

template <class T, int N>
class FixedTable {
 public:
  static constexpr int kCapacity = N;
  bool Add(const T& item) noexcept {
    if (size_ >= N) return false;
    items_[size_++] = item;
    return true;
  }
  int size() const noexcept { return size_; }
  const T& operator[](int i) const noexcept { return items_[i]; }
  const T* begin() const noexcept { return items_.data(); }
  const T* end() const noexcept { return items_.data() + size_; }

 private:
  std::array<T, N> items_{};
  int size_ = 0;
};

class BehaviorRegistry {
 public:
  static constexpr int kCapacity = 64;

  /// Registers `B` (default constructible) as implementation `name` (a string literal).
  /// @return false when full or the name is taken.
  template <class B>
  bool Add(std::string_view name) noexcept {
    return Add(BehaviorType{name, sizeof(B), alignof(B),
                            [](void* memory) noexcept -> Behavior* { return new (memory) B(); }});
  }
  bool Add(const BehaviorType& type) noexcept {
    if (Find(type.name) != nullptr) return false;
    return types_.Add(type);
  }
  const BehaviorType* Find(std::string_view name) const noexcept {
    for (const auto& t : types_) {
      if (t.name == name) return &t;
    }
    return nullptr;
  }
  const FixedTable<BehaviorType, kCapacity>& types() const noexcept { return types_; }

 private:
  FixedTable<BehaviorType, kCapacity> types_;
};

class PredicateRegistry {
 public:
  static constexpr int kCapacity = 256;  // a hierarchy may monitor kMaxConditions

  /// Registers condition `condition` (a string literal), evaluated by
  /// `ConditionValue Evaluate(const State&, const Args&) noexcept` from the `Args` that
  /// `const char* Configure(const Params&, Args*) noexcept` parsed (Args value-initialized first;
  /// no Configure: the predicate reads no parameters). @return false when full or taken.
  template <auto Evaluate, auto Configure = nullptr>
  bool Add(std::string_view condition) noexcept {
    using Args = typename internal::PredicateArgsOf<decltype(Evaluate)>::type;
    static_assert(std::is_trivially_copyable_v<Args> && sizeof(Args) <= PredicateArgs::kBytes &&
                      alignof(Args) <= alignof(PredicateArgs),
                  "a predicate's Args must be trivially copyable and fit PredicateArgs");
    PredicateType t;
    t.condition = condition;
    t.evaluate = [](const State& state, const PredicateArgs& args) noexcept {
      return Evaluate(state, *std::launder(reinterpret_cast<const Args*>(args.bytes)));
    };
    t.configure = [](const Params& params, PredicateArgs* args) noexcept -> const char* {
      Args* typed = ::new (static_cast<void*>(args->bytes)) Args{};
      if constexpr (std::is_same_v<decltype(Configure), std::nullptr_t>) {
        (void)params;
        (void)typed;
        return nullptr;
      } else {
        return Configure(params, typed);
      }
    };
    if (Find(condition) != nullptr) return false;
    return types_.Add(t);
  }
  const PredicateType* Find(std::string_view condition) const noexcept {
    for (const auto& t : types_) {
      if (t.condition == condition) return &t;
    }
    return nullptr;
  }
  const FixedTable<PredicateType, kCapacity>& types() const noexcept { return types_; }

 private:
  FixedTable<PredicateType, kCapacity> types_;
};

/// What behaviors/ registers and the controller looks up.
struct Registry {
  BehaviorRegistry behaviors;
  PredicateRegistry predicates;
};

}  // namespace dbhg::core
