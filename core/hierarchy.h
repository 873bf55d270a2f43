#pragma once

// Hierarchy: a built behavior hierarchy (nodes, composites, arbiters, monitored conditions)
// living in one fixed arena, and HierarchyRunner: the two arenas of DESIGN.md section 7. A new
// hierarchy is checked and built into the inactive arena while the active one keeps running,
// and becomes active at the next tick boundary (BeginTick), never in the middle of a tick.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "core/action.h"
#include "core/arbiter.h"
#include "core/arena.h"
#include "core/condition_set.h"
#include "core/fixed_string.h"
#include "core/hierarchy_description.h"
#include "core/node.h"
#include "core/registry.h"
#include "core/reject.h"
#include "core/state.h"

namespace dbhg::core {

/// Bytes per arena: behaviors, composites and arbiters of one hierarchy.
inline constexpr std::size_t kArenaBytes = std::size_t{64} * 1024;

class Hierarchy {
 public:
  explicit Hierarchy(Arena* arena) noexcept : arena_(arena) {}
  ~Hierarchy() { Destroy(); }
  Hierarchy(const Hierarchy&) = delete;
  Hierarchy& operator=(const Hierarchy&) = delete;

  /// One tick: evaluates the conditions, then the tree from the root; `*action` is the root's.
  /// Records per node gate, vote and winners (read them through node()).
  void Tick(const State& state, Action* action) noexcept;
  /// Restarts behaviors and arbiters and forgets condition values; done when swapped in.
  void Reset() noexcept;

  bool empty() const noexcept { return node_count_ == 0; }
  std::int64_t id() const noexcept { return id_; }
  const ShortName& name() const noexcept { return name_; }
  DataMask data_mask() const noexcept { return data_mask_; }
  int node_count() const noexcept { return node_count_; }
  const Node& node(int i) const noexcept;
  const ConditionSet& conditions() const noexcept { return conditions_; }
  /// After Tick(): per control, the leaf node whose recommendation reached the action, or -1.
  const Node::Winners& winners() const noexcept;
  /// Leaf votes clamped into their declared range, summed over nodes.
  std::uint64_t out_of_range_votes() const noexcept;
  std::size_t arena_used_bytes() const noexcept { return arena_->used(); }

 private:
  friend class HierarchyBuilder;
  /// Runs every destructor and empties the arena.
  void Destroy() noexcept;

  Arena* arena_;
  std::int64_t id_ = 0;
  ShortName name_;
  DataMask data_mask_ = 0;
  int node_count_ = 0;
  std::array<Node, kMaxNodes> nodes_;
  std::array<Arbiter*, kMaxNodes> arbiters_{};
  ConditionSet conditions_;
};

/// A hierarchy with its own arena.
template <std::size_t Bytes = kArenaBytes>
class HierarchySlot {
 public:
  HierarchySlot() noexcept : hierarchy_(arena_.arena()) {}
  Hierarchy* hierarchy() noexcept { return &hierarchy_; }

 private:
  FixedArena<Bytes> arena_;
  Hierarchy hierarchy_;
};

/// Checks descriptions against the registry and builds them; allocation free.
class HierarchyBuilder {
 public:
  explicit HierarchyBuilder(const Registry* registry) noexcept : registry_(registry) {}

  /// Checks `desc` (shape, capacities, known names, parameters) without building it.
  bool Check(const HierarchyDescription& desc, BuildError* error) const noexcept;
  /// Checks `desc` and builds it into `*out`, destroying what `*out` held first. On failure
  /// `*out` is left empty and `*error` says why.
  bool Build(const HierarchyDescription& desc, Hierarchy* out, BuildError* error) const noexcept;

 private:
  bool BuildChecked(const HierarchyDescription& desc, Hierarchy* out,
                    BuildError* error) const noexcept;
  const Registry* registry_;
};

/// Checks only what needs no registry: tree shape, gate indexes, finiteness and ranges.
bool CheckShape(const HierarchyDescription& desc, BuildError* error) noexcept;

class HierarchyRunner {
 public:
  enum class StageStatus : std::uint8_t {
    kStaged = 0,  ///< built; swapped in at the next BeginTick()
    kIgnored,     ///< the running (or already staged) id again: an idempotent resend
    kRejected,    ///< see the BuildError; the running hierarchy is untouched
  };
  /// How many accepted ids are remembered to refuse reuse.
  static constexpr int kIdHistory = 256;

  explicit HierarchyRunner(const Registry* registry) noexcept;
  HierarchyRunner(const HierarchyRunner&) = delete;
  HierarchyRunner& operator=(const HierarchyRunner&) = delete;

  /// A staged change with this due frame is taken at the next tick boundary, whatever its frame.
  static constexpr std::int64_t kDueNow = std::numeric_limits<std::int64_t>::min();

  /// Builds `desc` into the inactive arena (replacing anything staged there before). It becomes
  /// active at the first tick boundary of frame `due_frame` or later (lockstep: a hierarchy sent
  /// while the sequencer acted on frame k is taken at frame k + 1, docs/CONTRACTS.md).
  StageStatus Stage(const HierarchyDescription& desc, BuildError* error,
                    std::int64_t due_frame = kDueNow) noexcept;
  /// Asks for the built-in AllStop (no hierarchy) from the tick boundary of `due_frame` on.
  void StageClear(std::int64_t due_frame = kDueNow) noexcept;
  /// The tick boundary of frame `frame`: swaps in what was staged, if it is due, and resets it.
  /// @return true when it changed.
  bool BeginTick(std::int64_t frame = std::numeric_limits<std::int64_t>::max()) noexcept;

  /// The running hierarchy, or nullptr while the built-in AllStop runs.
  Hierarchy* active() noexcept { return active_ < 0 ? nullptr : slots_[active_].hierarchy(); }
  const Hierarchy* staged() noexcept;
  std::int64_t active_id() noexcept;
  std::uint64_t swaps() const noexcept { return swaps_; }

 private:
  enum class Pending : std::uint8_t { kNone, kSwap, kClear };
  bool Seen(std::int64_t id) const noexcept;
  void Remember(std::int64_t id) noexcept;

  HierarchyBuilder builder_;
  std::array<HierarchySlot<>, 2> slots_;
  int active_ = -1;
  int staged_ = -1;
  Pending pending_ = Pending::kNone;
  std::int64_t due_frame_ = kDueNow;
  std::array<std::int64_t, kIdHistory> seen_ids_{};
  int seen_count_ = 0;
  int seen_next_ = 0;
  std::uint64_t swaps_ = 0;
};

}  // namespace dbhg::core
