#pragma once

// Node: one place in a hierarchy, wrapping a behavior (a leaf implementation or a composite)
// with what the hierarchy message says about it: rank, declared controls and vote range, and
// its gate (enable_when). Node::Tick applies them around the behavior's own Tick and records
// what the status reports: gate, vote after gating, and the winning leaf per control.

#include <array>
#include <cstdint>
#include <limits>

#include "core/action.h"
#include "core/behavior.h"
#include "core/capacities.h"
#include "core/condition_set.h"
#include "core/fixed_vector.h"
#include "core/state.h"
#include "core/vocabulary.h"

namespace dbhg::core {

/// Node kinds; values match dbhg::ubf_node_t KIND_*.
enum class NodeKind : std::uint8_t { kArbiter = 0, kBehavior = 1 };

/// One term of enable_when: condition `condition` of the hierarchy must have value `value`.
struct GateTerm {
  std::int16_t condition = 0;  ///< index into the hierarchy's conditions (< kMaxConditions)
  bool value = true;
};

inline constexpr ControlMask kAllControls = static_cast<ControlMask>((1U << kControlCount) - 1U);

class CompositeBehavior;

class Node {
 public:
  using Winners = std::array<std::int16_t, kControlCount>;

  struct Config {
    int index = 0;  ///< position in the hierarchy; what winners and the status report
    NodeKind kind = NodeKind::kBehavior;
    std::int32_t rank = 0;
    ControlMask controls = kAllControls;  ///< leaf only: anything set outside is discarded
    double vote_min = 0.0;                ///< leaf only: votes are clamped into the range
    double vote_max = std::numeric_limits<double>::max();
  };

  Node() = default;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Sets what the node wraps. `composite` is the same object as `behavior` for an arbiter node.
  void Configure(const Config& config, Behavior* behavior, CompositeBehavior* composite) noexcept;
  /// Gate terms index into `conditions`, which must outlive the node.
  bool AddGate(GateTerm term) noexcept { return gates_.push(term); }
  void SetConditions(const ConditionSet* conditions) noexcept { conditions_ = conditions; }
  void Clear() noexcept;

  /// Evaluates the gate; when open ticks the behavior and applies controls and vote range.
  void Tick(const State& state) noexcept;
  /// Records "not ticked this tick" (vote 0, no action) with the gate as it stands.
  void MarkIdle() noexcept;
  /// Whether enable_when holds now (an unknown condition value never matches).
  bool GateHolds() const noexcept;

  const Config& config() const noexcept { return config_; }
  int index() const noexcept { return config_.index; }
  std::int32_t rank() const noexcept { return config_.rank; }
  Behavior* behavior() const noexcept { return behavior_; }
  CompositeBehavior* composite() const noexcept { return composite_; }
  const IFixedVector<GateTerm>& gates() const noexcept { return gates_; }

  bool gate_open() const noexcept { return gate_open_; }
  double vote() const noexcept { return vote_; }
  const Action& action() const noexcept { return action_; }
  /// Per control, the index of the leaf node whose recommendation this node passes on, or -1.
  const Winners& winners() const noexcept { return winners_; }
  /// Votes outside [vote_min, vote_max] (or NaN) that were clamped, since Configure.
  std::uint64_t out_of_range_votes() const noexcept { return out_of_range_votes_; }

 private:
  Config config_;
  Behavior* behavior_ = nullptr;
  CompositeBehavior* composite_ = nullptr;
  FixedVector<GateTerm, kMaxNodeGates> gates_;
  const ConditionSet* conditions_ = nullptr;

  bool gate_open_ = true;
  double vote_ = 0.0;
  Action action_;
  Winners winners_{};
  std::uint64_t out_of_range_votes_ = 0;
};

}  // namespace dbhg::core
