#pragma once

// The one place that turns an ArbiterKind (core/arbiter.h's table of names) into the arbiter
// object: the controller's hierarchies construct them in their arena, the sequencer's validation
// owns them (OwnedArbiter), so both arbitrate with the same code.

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "core/arbiter.h"
#include "core/arbiters/highest_activation.h"
#include "core/arbiters/monte_carlo.h"
#include "core/arbiters/priority.h"
#include "core/arbiters/utility_fusion.h"

namespace dbhg::core {

inline constexpr std::size_t kArbiterBytes =
    std::max({sizeof(HighestActivationArbiter), sizeof(UtilityFusionArbiter),
              sizeof(PriorityArbiter), sizeof(MonteCarloArbiter)});
inline constexpr std::size_t kArbiterAlign =
    std::max({alignof(HighestActivationArbiter), alignof(UtilityFusionArbiter),
              alignof(PriorityArbiter), alignof(MonteCarloArbiter)});

/// Constructs the arbiter of `kind` in `memory` (kArbiterBytes, aligned to kArbiterAlign);
/// `seed` feeds monte_carlo. The caller runs its destructor.
Arbiter* ConstructArbiter(ArbiterKind kind, std::uint64_t seed, void* memory) noexcept;

/// An arbiter with its own storage.
class OwnedArbiter {
 public:
  OwnedArbiter(ArbiterKind kind, std::uint64_t seed) noexcept
      : arbiter_(ConstructArbiter(kind, seed, memory_)) {}
  ~OwnedArbiter() { arbiter_->~Arbiter(); }
  OwnedArbiter(const OwnedArbiter&) = delete;
  OwnedArbiter& operator=(const OwnedArbiter&) = delete;
  Arbiter* get() const noexcept { return arbiter_; }

 private:
  alignas(kArbiterAlign) unsigned char memory_[kArbiterBytes];
  Arbiter* arbiter_;
};

}  // namespace dbhg::core
